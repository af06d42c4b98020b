"""Reading back what a Rerun file holds: entity paths, rows and time range per entity, blueprints."""

from pathlib import Path

import rerun.chunk as rrc

from pipeline.viz.episode import TIMELINE


def recording_contents(path: Path) -> dict:
    """{"entities": {path: {"rows", "start_s", "end_s"}}, "blueprints": count, "bytes": file size}.

    Static entities have no time range (`start_s` and `end_s` are None).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such recording")
    reader = rrc.RrdReader(path)
    entities: dict[str, dict] = {}
    for chunk in reader.stream():
        entry = entities.setdefault(chunk.entity_path, {"rows": 0, "start_s": None, "end_s": None})
        entry["rows"] += chunk.num_rows
        if TIMELINE in chunk.timeline_names:
            times = chunk.to_record_batch().column(TIMELINE).cast("int64").to_numpy() / 1e9
            if times.size:
                entry["start_s"] = min(float(times.min()), entry["start_s"] if entry["start_s"] is not None else float("inf"))
                entry["end_s"] = max(float(times.max()), entry["end_s"] if entry["end_s"] is not None else float("-inf"))
    return {"entities": entities, "blueprints": len(reader.blueprints()), "bytes": path.stat().st_size}

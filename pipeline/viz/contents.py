"""Reading back what a Rerun file holds: entity paths, rows and time range per entity, name, blueprint."""

from pathlib import Path

import rerun.chunk as rrc

from pipeline.viz.episode import TIMELINE

NAME_COLUMN = "RecordingInfo:name"
TRACKING_COLUMN = "EyeControls3D:tracking_entity"


def recording_contents(path: Path) -> dict:
    """What the recording at `path` holds.

    `{"entities": {path: {"rows", "start_s", "end_s"}}, "name": recording name or None, "application_id",
    "recording_id", "blueprints": count, "views": blueprint view classes ("3D", "TimeSeries", ...),
    "tracked": entities the 3-D views follow, "bytes": file size}`. Static entities have no time range
    (`start_s` and `end_s` are None).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such recording")
    reader = rrc.RrdReader(path)
    [store] = reader.recordings()
    entities: dict[str, dict] = {}
    name = None
    for chunk in reader.stream(store=store):
        batch = chunk.to_record_batch()
        if chunk.entity_path == "/__properties":
            if NAME_COLUMN in batch.schema.names:
                name = batch.column(NAME_COLUMN).to_pylist()[-1][0]
            continue
        entry = entities.setdefault(chunk.entity_path, {"rows": 0, "start_s": None, "end_s": None})
        entry["rows"] += chunk.num_rows
        if TIMELINE in chunk.timeline_names:
            times = batch.column(TIMELINE).cast("int64").to_numpy() / 1e9
            if times.size:
                entry["start_s"] = min(float(times.min()), entry["start_s"] if entry["start_s"] is not None else float("inf"))
                entry["end_s"] = max(float(times.max()), entry["end_s"] if entry["end_s"] is not None else float("-inf"))
    views, tracked = [], []
    for blueprint in reader.blueprints():
        for chunk in reader.stream(store=blueprint):
            batch = chunk.to_record_batch()
            if "ViewBlueprint:class_identifier" in batch.schema.names:
                views += [v[0] for v in batch.column("ViewBlueprint:class_identifier").to_pylist()]
            if TRACKING_COLUMN in batch.schema.names:
                tracked += [v[0] for v in batch.column(TRACKING_COLUMN).to_pylist()]
    return {"entities": entities, "name": name, "application_id": store.application_id,
            "recording_id": store.recording_id, "blueprints": len(reader.blueprints()), "views": sorted(views),
            "tracked": sorted(tracked), "bytes": path.stat().st_size}

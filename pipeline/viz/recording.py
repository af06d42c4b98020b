"""Writing a Rerun recording whose bytes depend only on what it holds (see `pipeline.viz.rrd_bytes`).

`write_recording(path, recording_id, name, blueprint, log)` calls `log(stream)` on a fresh stream, then
reads what Rerun wrote back, renumbers every id, writes the file again and fixes the ids Rerun stamps on
the file itself. Two calls with the same arguments and the same logged data give the same bytes, in one
process or two. The file appears at `path` only once complete; a failure leaves nothing behind.
"""

import uuid
from collections.abc import Callable
from pathlib import Path

import rerun as rr
import rerun.blueprint as rrb
import rerun.chunk as rrc
import rerun_bindings

from pipeline.viz.rrd_bytes import canonical_chunks, canonical_file, store_id_like

APPLICATION_ID = "quadrl"
"""The application every recording belongs to (the viewer groups recordings by it)."""
_ID_NAMESPACE = uuid.UUID("5f1d0a52-6d59-4c3e-9d0b-7a4c4a3e2b10")


def fix_blueprint_ids(blueprint: rrb.Blueprint, key: str) -> rrb.Blueprint:
    """Give every container and view of `blueprint` an id derived from `key` and its place in the tree
    (Rerun draws them from `uuid4`)."""

    def visit(node, place: str) -> None:
        node.id = uuid.uuid5(_ID_NAMESPACE, f"{key}/{place}")
        for k, child in enumerate(getattr(node, "contents", None) or ()):
            if hasattr(child, "id"):
                visit(child, f"{place}/{k}")

    visit(blueprint.root_container, "root")
    return blueprint


def write_recording(
    path: Path, recording_id: str, name: str, blueprint: rrb.Blueprint, log: Callable[[rr.RecordingStream], None]
) -> Path:
    """Write the recording `recording_id` (shown as `name`, laid out by `blueprint`) that `log` fills."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    raw = path.with_name(path.name + ".raw.partial")
    temporary = path.with_name(path.name + ".partial")
    blueprint = fix_blueprint_ids(blueprint, recording_id)
    try:
        stream = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id, send_properties=False)
        try:
            stream.save(str(raw), default_blueprint=blueprint)
            stream.send_recording_name(name)
            log(stream)
        finally:
            stream.disconnect()  # flushes
        reader = rrc.RrdReader(raw)
        [data_store], [blueprint_store] = reader.recordings(), reader.blueprints()
        data_chunks = canonical_chunks(reader.stream(store=data_store))
        blueprint_chunks = canonical_chunks(reader.stream(store=blueprint_store))
        blueprint_id = _write_chunks(temporary, recording_id, data_chunks, blueprint_chunks)
        renames = {blueprint_id: store_id_like(blueprint_id, f"blueprint of {recording_id}")}
        temporary.write_bytes(canonical_file(temporary.read_bytes(), renames))
        temporary.replace(path)
    finally:
        raw.unlink(missing_ok=True)
        temporary.unlink(missing_ok=True)  # no half-written recording is left behind
    return path


def _write_chunks(path: Path, recording_id: str, data_chunks, blueprint_chunks) -> str:
    """Write both stores' chunks (ids kept) to `path`; return the blueprint store's (random) id."""
    blueprint_stream = rr.RecordingStream._from_native(
        rerun_bindings.new_blueprint(application_id=APPLICATION_ID, make_default=False, make_thread_default=False,
                                     default_enabled=True)
    )
    storage = blueprint_stream.memory_recording()
    rr.send_chunks(blueprint_chunks, recording=blueprint_stream)
    blueprint_stream.flush()
    stream = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id, send_properties=False)
    rerun_bindings.save(path=str(path), default_blueprint=storage.storage, recording=stream.to_native(),
                        write_footer=True)
    rr.send_chunks(data_chunks, recording=stream)
    stream.flush()
    stream.disconnect()
    blueprint_id = blueprint_stream.get_recording_id()
    blueprint_stream.disconnect()
    return blueprint_id

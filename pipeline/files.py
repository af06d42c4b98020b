"""Crash-safe file writing: every output appears whole or not at all."""

import fcntl
import hashlib
import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from pipeline.errors import PipelineError


class OutputLockedError(PipelineError):
    """Another process is writing the same outputs."""


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _remove_stale_temporaries(path: Path) -> None:
    """Temporary folders of `path` left by writers that were killed (their process is gone)."""
    for stale in path.parent.glob(f".{path.name}.*.tmp"):
        pid = stale.name[len(path.name) + 2 : -len(".tmp")]
        if stale.is_dir() and pid.isdigit() and int(pid) != os.getpid() and not _pid_alive(int(pid)):
            shutil.rmtree(stale, ignore_errors=True)


@contextmanager
def atomic_path(path: Path | str) -> Iterator[Path]:
    """Yield a temporary path with `path`'s own file name, in a hidden folder beside it; on success move it
    onto `path`, on error delete it.

    Writers that need a file name (numpy, matplotlib, rerun, torch, SB3) write to the yielded path. Keeping the
    real name matters: torch and zip archives record it, so the output's bytes do not depend on a random
    temporary name. A writer killed outright leaves its folder (`.<name>.<pid>.tmp`); the next write of the
    same file removes it.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    _remove_stale_temporaries(path)
    folder = path.parent / f".{path.name}.{os.getpid()}.tmp"
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir()
    temporary = folder / path.name
    try:
        yield temporary
        os.replace(temporary, path)
    finally:
        shutil.rmtree(folder, ignore_errors=True)


@contextmanager
def exclusive_lock(path: Path | str, what: str) -> Iterator[None]:
    """Hold an exclusive lock on `path` (created if needed) for the block; if another process holds it, raise
    `OutputLockedError` naming `what` and that process."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a+") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            holder = handle.read().strip() or "another process"
            raise OutputLockedError(f"{what} is in use by {holder} (lock {path}); wait for it to finish") from None
        handle.seek(0)
        handle.truncate()
        handle.write(f"process {os.getpid()}")
        handle.flush()
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def atomic_write_text(path: Path | str, text: str) -> None:
    """Write `text` to `path` atomically."""
    with atomic_path(path) as temporary:
        temporary.write_text(text)


def sha256_of(path: Path | str) -> str:
    """Hex SHA-256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


class OutputNotWritableError(PipelineError):
    """A stage output cannot be written where it is asked to go."""


def _probe_folder(folder: Path, for_path: Path) -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / f".write-probe.{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as error:
        raise OutputNotWritableError(f"{for_path}: cannot be written ({error.strerror or error})") from None


def ensure_writable(files: tuple[Path, ...] = (), folders: tuple[Path, ...] = ()) -> None:
    """Fail now, before any expensive work, if an output file or folder cannot be written: its folder cannot be
    created or written to, or a file's path is taken by a folder (or a folder's by a file). Creates the folders."""
    for folder in map(Path, folders):
        if folder.exists() and not folder.is_dir():
            raise OutputNotWritableError(f"{folder}: is a file, but the stage writes a folder there")
        _probe_folder(folder, folder)
    for file in map(Path, files):
        if file.is_dir():
            raise OutputNotWritableError(f"{file}: is a folder, but the stage writes a file there")
        _probe_folder(file.parent, file)

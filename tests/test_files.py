"""Crash-safe writes, stale temporaries, exclusive locks and early write checks."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from pipeline.files import (
    OutputLockedError, OutputNotWritableError, atomic_path, atomic_write_text, ensure_writable, exclusive_lock,
)


def test_atomic_path_keeps_the_file_name_and_leaves_nothing_on_error(tmp_path: Path):
    target = tmp_path / "model.zip"
    with atomic_path(target) as temporary:
        assert temporary.name == "model.zip" and temporary.parent != tmp_path
        temporary.write_text("whole")
    assert target.read_text() == "whole"
    with pytest.raises(RuntimeError):
        with atomic_path(target) as temporary:
            temporary.write_text("half")
            raise RuntimeError("killed")
    assert target.read_text() == "whole" and sorted(p.name for p in tmp_path.iterdir()) == ["model.zip"]


def test_a_killed_writers_temporary_folder_is_removed_by_the_next_write(tmp_path: Path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    stale = tmp_path / f".out.rrd.{int(dead.stdout)}.tmp"
    stale.mkdir()
    (stale / "out.rrd.partial").write_text("half")
    atomic_write_text(tmp_path / "out.rrd", "whole")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.rrd"]


def test_a_second_lock_holder_is_refused_with_the_first_named(tmp_path: Path):
    with exclusive_lock(tmp_path / ".lock", "the folder"):
        with pytest.raises(OutputLockedError, match=rf"the folder is in use by process {os.getpid()}"):
            with exclusive_lock(tmp_path / ".lock", "the folder"):
                pass
    with exclusive_lock(tmp_path / ".lock", "the folder"):  # released
        pass


def test_ensure_writable_names_what_cannot_be_written(tmp_path: Path):
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    with pytest.raises(OutputNotWritableError, match=r"a_file/metrics.json: cannot be written"):
        ensure_writable(files=(a_file / "metrics.json",))
    with pytest.raises(OutputNotWritableError, match=r"a_file: is a file, but the stage writes a folder there"):
        ensure_writable(folders=(a_file,))
    (tmp_path / "folder").mkdir()
    with pytest.raises(OutputNotWritableError, match=r"folder: is a folder, but the stage writes a file there"):
        ensure_writable(files=(tmp_path / "folder",))
    ensure_writable(files=(tmp_path / "new" / "m.json",), folders=(tmp_path / "out",))
    assert (tmp_path / "new").is_dir() and (tmp_path / "out").is_dir()
    assert not list((tmp_path / "new").iterdir()), "the probe leaves nothing behind"

"""Writing into OUT: a file is either as it was or complete, never half-written."""
from __future__ import annotations

import os

import pytest

from ikeabot.assemble.files import clean_scratch, staged_dir, staged_file, write_text


class Boom(Exception):
    pass


def test_write_text_replaces_whole_file(tmp_path):
    target = tmp_path / "a.json"
    target.write_text("old")
    write_text(target, "new")
    assert target.read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json"]
    mask = os.umask(0)
    os.umask(mask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~mask


def test_staged_file_keeps_the_old_file_when_the_writer_fails(tmp_path):
    target = tmp_path / "picture.png"
    target.write_bytes(b"old")
    with pytest.raises(Boom):
        with staged_file(target) as tmp:
            assert tmp.suffix == ".png" and tmp.parent == tmp_path
            tmp.write_bytes(b"half")
            raise Boom
    assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["picture.png"]


def test_staged_dir_moves_everything_or_nothing(tmp_path):
    (tmp_path / "frames").mkdir()
    (tmp_path / "frames" / "stale.png").write_bytes(b"stale")
    with staged_dir(tmp_path) as scratch:
        (scratch / "frames").mkdir()
        (scratch / "frames" / "f1.png").write_bytes(b"1")
        (scratch / "sim.json").write_text("{}")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frames", "sim.json"]
    assert [p.name for p in (tmp_path / "frames").iterdir()] == ["f1.png"]
    with pytest.raises(Boom):
        with staged_dir(tmp_path) as scratch:
            (scratch / "sim.json").write_text('{"half": ')
            raise Boom
    assert (tmp_path / "sim.json").read_text() == "{}"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frames", "sim.json"]


def test_clean_scratch_removes_what_a_killed_run_left(tmp_path):
    (tmp_path / ".tmp-sim.json.x1.part").write_text("half")
    (tmp_path / ".tmp-stage.abc").mkdir()
    (tmp_path / ".tmp-stage.abc" / "sim.json").write_text("half")
    (tmp_path / "keep.json").write_text("{}")
    clean_scratch(tmp_path)
    assert [p.name for p in tmp_path.iterdir()] == ["keep.json"]

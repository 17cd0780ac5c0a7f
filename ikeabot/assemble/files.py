"""Writing into OUT without ever leaving a file half-written.

Every artefact is written under a temporary name in its own directory and
renamed into place (`os.replace` is atomic on one file system), so a run that
is interrupted or fails leaves each file either as it was or complete. Stages
whose libraries write files themselves write into a scratch directory inside
OUT (`staged_dir`); the files are moved into OUT only when the stage succeeded.
"""
from __future__ import annotations

import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

TMP = ".tmp-"  # the prefix of every temporary name in OUT


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _publish(tmp: str, path: Path) -> None:
    """Give the temporary file the mode a plain open() would have, then rename it into place."""
    os.chmod(tmp, 0o666 & ~_umask())
    os.replace(tmp, path)


def write_bytes(path: Path, data: bytes) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f"{TMP}{path.name}.", suffix=".part", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        _publish(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_text(path: Path, text: str) -> Path:
    return write_bytes(path, text.encode("utf-8"))


@contextmanager
def staged_file(path: Path):
    """A temporary path (same directory, same suffix) that becomes `path` if the block succeeds."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f"{TMP}{path.stem}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        _publish(tmp, path)
    finally:
        Path(tmp).unlink(missing_ok=True)


@contextmanager
def staged_dir(out: Path):
    """A scratch directory inside `out`; on success every file in it is moved into `out`
    (sub-directories as a whole, replacing what was there), on failure it is removed."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    scratch = Path(tempfile.mkdtemp(prefix=f"{TMP}stage.", dir=out))
    os.chmod(scratch, 0o777 & ~_umask())
    try:
        yield scratch
        for item in sorted(scratch.iterdir()):
            target = out / item.name
            if item.is_dir():
                if target.exists():
                    shutil.rmtree(target)
                os.replace(item, target)
            else:
                os.replace(item, target)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def clean_scratch(out: Path) -> None:
    """Remove what a run killed mid-write left behind (temporary files and scratch directories)."""
    out = Path(out)
    if not out.is_dir():
        return
    for item in out.iterdir():
        if item.name.startswith(TMP):
            if item.is_dir():
                shutil.rmtree(item, ignore_errors=True)
            else:
                item.unlink(missing_ok=True)

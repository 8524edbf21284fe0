"""Crash-safe files: atomic writes, and reads that name a corrupt file.

A run of the RL sweep or of the comparison can be killed at any moment (a session ends every
running command). Every file is therefore written to a temporary file in its folder, flushed
to disk and moved over its name with ``os.replace``: a reader sees the old file or the new
one, never part of one.
A file that is unreadable anyway (written by something else, or damaged) raises
:class:`CorruptFileError` naming it, so that a resume can set it aside and redo that run.

``durable=False`` skips the ``fsync``: the write stays atomic against a killed process (the
rename happens after the data are written), but after a power cut the new name may point at
an empty or partial file. Only for files whose reader detects that and redoes the work: the
comparison's episode cache entries (each read back through its schema check and flown again
if damaged), where the ``fsync`` is about half of a write's cost.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path
from typing import Any

__all__ = ["CorruptFileError", "atomic_write_bytes", "atomic_write_json", "read_json"]


class CorruptFileError(ValueError):
    """A file of the protocol that cannot be read; ``path`` names it."""

    def __init__(self, path: Path, reason: str) -> None:
        super().__init__(f"{path} is corrupt ({reason}); delete it or move it aside to redo it")
        self.path = path
        self.reason = reason


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes, *,
                       durable: bool = True) -> Path:
    """Write ``data`` to ``path`` atomically (module notes); the folder is created.

    ``durable=False``: no ``fsync`` (module notes).
    """
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            if durable:
                os.fsync(fh.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, out)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    return out


def atomic_write_json(path: str | os.PathLike[str], data: Any, *, durable: bool = True
                      ) -> Path:
    """Write ``data`` as indented JSON to ``path`` atomically.

    ``durable``: as :func:`atomic_write_bytes`.
    """
    return atomic_write_bytes(path, (json.dumps(data, indent=2, default=float) + "\n").encode(),
                              durable=durable)


def read_json(path: str | os.PathLike[str], keys: tuple[str, ...] = ()) -> Any:
    """The JSON object at ``path``, which must hold ``keys``.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    CorruptFileError
        If it is not valid JSON, not an object, or lacks one of ``keys`` (named).
    """
    p = Path(path)
    try:
        data = json.loads(p.read_bytes().decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise CorruptFileError(p, f"not UTF-8 text: {exc}") from None
    except json.JSONDecodeError as exc:
        raise CorruptFileError(p, f"not valid JSON: {exc}") from None
    if not isinstance(data, dict):
        raise CorruptFileError(p, f"a JSON {type(data).__name__}, not an object")
    missing = [k for k in keys if k not in data]
    if missing:
        raise CorruptFileError(p, f"missing {missing}")
    return data

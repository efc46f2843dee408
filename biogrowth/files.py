"""Output files written whole or not at all (MODEL-independent plumbing of the CLI and the sweeps)."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path, write):
    """Write through a temporary file in the same folder, then rename (no partial outputs).

    ``write(tmp_path)`` writes the content; it is flushed to disk before the rename, and the
    file gets the permissions of a normally created one.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    try:
        write(tmp)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def atomic_text(path, text: str):
    """:func:`atomic_write` of a text (newlines as given)."""
    atomic_write(path, lambda tmp: Path(tmp).write_text(text, newline=""))

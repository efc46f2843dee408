"""Output files written whole or not at all, in a folder that one command writes at a time
(MODEL-independent plumbing of the CLI and the sweeps)."""
from __future__ import annotations

import json
import os
import re
import tempfile
from pathlib import Path

from .errors import InvalidInputError

try:
    import fcntl
except ImportError:                                 # not POSIX: folders are not locked
    fcntl = None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path, write, before_rename=None):
    """Write through a temporary file in the same folder, then rename (no partial outputs).

    ``write(tmp_path)`` writes the content; it is flushed to disk before the rename, and the
    file gets the permissions of a normally created one. ``before_rename(tmp_path)``, if given,
    is called just before the rename. An I/O error names ``path`` (a full disk, ``ulimit -f``).
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    try:
        try:
            write(tmp)
            with open(tmp, "rb") as fh:
                os.fsync(fh.fileno())
        except OSError as err:
            raise OSError(err.errno, err.strerror or str(err), str(path)) from err
        os.chmod(tmp, 0o666 & ~_umask())
        if before_rename is not None:
            before_rename(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def atomic_text(path, text: str):
    """:func:`atomic_write` of a text (newlines as given)."""
    atomic_write(path, lambda tmp: Path(tmp).write_text(text, newline=""))


def _identity(st) -> list:
    return [st.st_ino, st.st_size, st.st_mtime_ns]


class OutputFolder:
    """The folder ``--out`` of one command: created if missing, written by one command at a time,
    and holding a record of the files biogrowth wrote there, so that it never removes any other.

    * **One at a time.** While open (``with OutputFolder(...)``) the folder is locked (``flock`` on
      the folder itself: released by the system however the process ends, SIGKILL included); a
      second command refuses it at once (:class:`InvalidInputError`).
    * **Only its own files.** ``MANIFEST`` lists every file written through :meth:`write` by its
      inode, size and modification time, recorded before the file is renamed into place; only
      such a file, unchanged since, is removed by :meth:`clear`. A file of one of ``names`` that
      biogrowth did not write (or that was changed since) makes the folder refused before anything
      is touched.
    """

    #: the record of what biogrowth wrote (a hidden JSON file in the folder)
    MANIFEST = ".biogrowth.json"

    def __init__(self, text, names=(), flag="--out"):
        if not str(text).strip():
            raise InvalidInputError(f"{flag} must name a folder; got {str(text)!r} (an empty {flag} would "
                                    "be the current folder)", key=flag)
        self.path, self.names, self.flag = Path(text), tuple(names), flag
        self._fd = None
        self._manifest = {}

    def _refuse(self, why):
        raise InvalidInputError(f"{self.flag} {str(self.path)!r} {why}", key=self.flag)

    def __enter__(self) -> OutputFolder:
        out = self.path
        if out.exists() and not out.is_dir():
            self._refuse("is a file, not a folder; choose another " + self.flag)
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            self._refuse(f"cannot be created ({err.strerror}); choose another {self.flag}")
        if not os.access(out, os.W_OK | os.X_OK):
            self._refuse(f"is not writable; choose another {self.flag}")
        self._lock()
        try:
            self._manifest = self._read_manifest()
            foreign = [name for name in self.names if (out / name).exists() and not self._ours(name)]
            if foreign:
                self._refuse(f"holds {foreign[0]}, which biogrowth did not write (or which was changed since); "
                             f"move it away or choose another {self.flag} (biogrowth never removes a file it did "
                             "not write)")
        except BaseException:
            self._unlock()
            raise
        return self

    def __exit__(self, *exc):
        self._unlock()

    # ------------------------------------------------------------------ lock
    def _lock(self):
        if fcntl is None:
            return
        self._fd = os.open(self.path, os.O_RDONLY)
        try:
            fcntl.flock(self._fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(self._fd)
            self._fd = None
            self._refuse(f"is in use by another biogrowth command; wait for it to finish or choose another "
                         f"{self.flag}")

    def _unlock(self):
        if self._fd is not None:
            os.close(self._fd)                      # closing the descriptor releases the lock
            self._fd = None

    # ------------------------------------------------------------------ the record of what biogrowth wrote
    def _read_manifest(self) -> dict:
        try:
            data = json.loads((self.path / self.MANIFEST).read_text())
        except (OSError, ValueError):
            return {}
        return data if isinstance(data, dict) and isinstance(data.get("files"), dict) else {}

    def _ours(self, name) -> bool:
        try:
            return self._manifest.get("files", {}).get(name) == _identity(os.stat(self.path / name))
        except OSError:
            return False

    def _record(self, name, st):
        files = dict(self._manifest.get("files", {}))
        if st is None:
            files.pop(name, None)
        else:
            files[name] = _identity(st)
        self._manifest = {"files": files}
        atomic_text(self.path / self.MANIFEST, json.dumps(self._manifest) + "\n")

    def clear(self, names=None):
        """Remove the files of ``names`` (default: all) that biogrowth wrote, in that order, and
        leftover temporary files of theirs (:func:`atomic_write`'s ``.NAME.XXXXXXXX.SUFFIX``, from a run
        that was killed; a user's ``.NAME.bak`` is not one)."""
        for name in self.names if names is None else names:
            if self._ours(name):
                (self.path / name).unlink(missing_ok=True)
                self._record(name, None)
            suffix = Path(name).suffix
            for tmp in self.path.glob(f".{name}.*{suffix}"):
                if re.fullmatch(re.escape(f".{name}.") + r"[A-Za-z0-9_]{8}" + re.escape(suffix), tmp.name):
                    tmp.unlink(missing_ok=True)

    def write(self, name, writer):
        """:func:`atomic_write` of ``folder/name``, recorded as biogrowth's before it is renamed into place."""
        atomic_write(self.path / name, writer, before_rename=lambda tmp: self._record(name, os.stat(tmp)))
        return self.path / name

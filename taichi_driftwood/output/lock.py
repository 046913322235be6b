"""One writer per result: ``DIR/<name>.lock``, held with an exclusive ``flock`` for as long as a run (or
the demo) writes ``DIR/<name>.h5``, and taken before anything else is touched. The file holds the
holder's pid and host, for the refusal's message.

The kernel holds the lock, not the file: a run that dies, even by SIGKILL, releases it, and the lock
file it leaves behind blocks nobody (a stale lock needs no clean-up and no pid check). A run that ends
removes its lock file; a writer that locked a file just removed that way finds it is no longer the
one at the path, and locks the new one instead.
"""

from __future__ import annotations

import fcntl
import os
import socket
from pathlib import Path

from .hdf5 import OutputError


class ResultLocked(OutputError):
    """Another process writes this result; ``str(err)`` is one line."""


def lock_path(result: str | Path) -> Path:
    return Path(result).with_suffix(".lock")


class ResultLock:
    """The lock of the result file ``result`` (its folder must exist); :meth:`release` or ``with``."""

    def __init__(self, result: str | Path):
        self.path = lock_path(result)
        self._fd = None
        while self._fd is None:
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as err:
                raise OutputError(f"lock file {str(self.path)!r} cannot be made: {err.strerror or err}") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = _read(fd)
                os.close(fd)
                raise ResultLocked(f"output {str(Path(result))!r} is being written by another run ({holder}, lock "
                                   f"file {str(self.path)!r}); wait for it to end, or choose another --out") from None
            if _same_file(fd, self.path):
                self._fd = fd
            else:  # the holder removed it between our open and our lock: lock the file now at the path
                os.close(fd)
        os.ftruncate(self._fd, 0)
        os.write(self._fd, f"pid {os.getpid()} on {socket.gethostname()}\n".encode())

    def release(self) -> None:
        if self._fd is not None:
            self.path.unlink(missing_ok=True)  # while still held: nobody else can hold this file now
            os.close(self._fd)  # closing the descriptor releases the flock
            self._fd = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.release()
        return False


def _same_file(fd: int, path: Path) -> bool:
    try:
        return os.path.samestat(os.fstat(fd), os.stat(path))
    except FileNotFoundError:
        return False


def _read(fd: int) -> str:
    try:
        return os.pread(fd, 200, 0).decode(errors="replace").strip() or "pid unknown"
    except OSError:
        return "pid unknown"

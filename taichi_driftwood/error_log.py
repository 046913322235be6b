"""Unexpected errors of the command line and the demo: never a traceback on the terminal, but one line
saying what failed and where its full traceback was written: ``LOG_NAME`` in the output folder
(appended to, with the time and the command line), or a temporary file where there is no output
folder to write to (``check``, or a folder that cannot be written)."""

from __future__ import annotations

import datetime
import os
import sys
import tempfile
import traceback
from pathlib import Path

from . import __version__

LOG_NAME = "taichi_driftwood.log"


def write_traceback(err: BaseException, folder: str | Path | None) -> Path:
    """Append the traceback of ``err`` to ``folder/LOG_NAME`` (else to a new temporary file); its path."""
    when = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    text = (f"{when} taichi_driftwood {__version__}: {' '.join(sys.argv)}\n"
            + "".join(traceback.format_exception(type(err), err, err.__traceback__)) + "\n")
    if folder is not None and Path(folder).is_dir():
        path = Path(folder) / LOG_NAME
        try:
            with open(path, "a", encoding="utf-8") as f:
                f.write(text)
            return path
        except OSError:
            pass  # a full disk or a read-only folder: the temporary file below
    fd, name = tempfile.mkstemp(prefix="taichi_driftwood-", suffix=".log")
    with os.fdopen(fd, "w", encoding="utf-8") as f:
        f.write(text)
    return Path(name)


def report_unexpected(err: BaseException, folder: str | Path | None) -> str:
    """The one line for an unexpected error, its traceback written (:func:`write_traceback`)."""
    what = " ".join(f"{type(err).__name__}: {err}".split())
    try:
        where = f"the full traceback is in {str(write_traceback(err, folder))!r}"
    except OSError as log_err:
        where = f"no traceback could be written ({log_err.strerror or log_err})"
    return f"unexpected error: {what} ({where}; please report it)"

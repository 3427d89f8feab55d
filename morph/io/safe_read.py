"""Reading input files without surprises: regular files only, a bound on what is read.

``Path.read_bytes`` on a FIFO or ``/dev/stdin`` waits for a writer for ever, and on
``/dev/zero`` reads until memory runs out. Every input file morph parses itself goes through
:func:`read_regular_file`: the file is opened without blocking, checked to be a regular file on
the open descriptor (so it cannot be swapped between the check and the read), and read up to its
size, or up to a bound.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from ..errors import KeyframeError

__all__ = ["read_regular_file"]


def read_regular_file(path: str | os.PathLike, *, size: int | None = None,
                      label: str | None = None, error: type[Exception] = KeyframeError) -> bytes:
    """The bytes of a regular file (the first ``size`` bytes when given).

    Parameters
    ----------
    path : path
    size : int, optional
        Read exactly this many bytes: the file must hold at least that many.
    label : str, optional
        How the file is named in messages (default: its name).
    error : exception type, default: KeyframeError
        What to raise.

    Returns
    -------
    bytes

    Raises
    ------
    error
        No such file, not a regular file (a folder, a FIFO, a device), unreadable, or shorter
        than ``size``.
    """
    path = Path(path)
    label = label or path.name
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        raise error(f"{label}: no such file") from None
    except OSError as exc:
        raise error(f"{label}: cannot be read ({exc.strerror})") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            kind = "a folder" if stat.S_ISDIR(info.st_mode) else "not a regular file"
            raise error(f"{label}: {kind}; expected a file")
        want = info.st_size if size is None else size
        if want > info.st_size:
            raise error(f"{label}: holds {info.st_size} bytes, {want} declared")
        chunks, left = [], want
        with os.fdopen(os.dup(fd), "rb", buffering=0) as fh:
            while left > 0:
                chunk = fh.read(min(left, 1 << 24))
                if not chunk:
                    raise error(f"{label}: ended after {want - left} of {want} bytes")
                chunks.append(chunk)
                left -= len(chunk)
        return b"".join(chunks)
    except OSError as exc:
        raise error(f"{label}: cannot be read ({exc.strerror})") from None
    finally:
        os.close(fd)

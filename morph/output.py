"""Safe output: every file morph writes goes through here.

The rules (README, "What morph writes"):

- An output **file** (GIF, MP4, PNG, a mesh) is written to a temporary file with a unique name in
  the target's folder, checked, and renamed over the target only on success. A failure, Ctrl-C,
  SIGTERM or SIGHUP removes the temporary file (only that one: never a file of another run) and
  leaves an older target untouched.
- An output **folder** (a PNG frame sequence, a mesh sequence) is never removed or replaced as a
  whole. morph writes only its own file names into it (``frame-0000.png``, ...), records them in a
  marker file, and on success moves them in one by one (each an atomic rename) and removes the
  frames of its own previous sequence that the new one does not have, so that two sequences are
  never mixed. It refuses, unless ``force=True``, a folder that is the current folder, one of its
  ancestors, the home folder, a folder holding an input, or a non-empty folder that is not a
  previous morph output of the same kind; even with ``force`` it never touches files it would not
  have written, and it never overwrites an input.

Only SIGKILL can leave a temporary file behind (hidden, named ``.morph-tmp-*``); later runs use
other unique names and ignore such leftovers.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import re
import shutil
import signal
import tempfile
import uuid
from collections.abc import Callable, Iterable
from pathlib import Path

from .errors import Terminated, UnsafeOutputError

__all__ = ["AtomicFile", "OutputFolder", "MARKER", "TMP_PREFIX", "check_not_an_input",
           "is_temporary", "note_signal", "check_signals", "clear_signals"]

#: Name of the marker file that makes a folder a morph output (it lists the files written).
MARKER = ".morph-output.json"
#: Prefix of every temporary file and folder morph creates.
TMP_PREFIX = ".morph-tmp-"


#: Signals received by this process's handlers (see :func:`note_signal`).
_received: list[int] = []


def note_signal(signum: int) -> None:
    """Record that a stopping signal arrived (called by the command line's handlers).

    A handler's exception can be lost: raised inside a weakref callback or a ``__del__``
    (numba's, say), Python prints "Exception ignored" and goes on. The record is not lost:
    every commit checks it (:func:`check_signals`), so a run that was told to stop never
    writes its output and reports success.

    Parameters
    ----------
    signum : int
    """
    _received.append(signum)


def check_signals() -> None:
    """Raise :class:`KeyboardInterrupt` (SIGINT) or :class:`~morph.errors.Terminated` if a
    stopping signal was recorded."""
    if _received:
        signum = _received[0]
        if signum == signal.SIGINT:
            raise KeyboardInterrupt
        raise Terminated(signum)


def clear_signals() -> None:
    """Forget recorded signals (at the start of a command)."""
    _received.clear()


def is_temporary(name: str) -> bool:
    """Whether a file name is one of morph's temporary names (possibly another run's).

    Parameters
    ----------
    name : str

    Returns
    -------
    bool
    """
    return name.startswith(TMP_PREFIX)


def _resolved(path: str | os.PathLike) -> Path:
    return Path(os.path.abspath(os.path.expanduser(os.fspath(path)))).resolve()


def check_not_an_input(target: str | os.PathLike, inputs: Iterable[str | os.PathLike]) -> None:
    """Raise :class:`UnsafeOutputError` if ``target`` is one of the input files.

    Parameters
    ----------
    target : path
    inputs : iterable of paths
    """
    t = _resolved(target)
    for p in inputs:
        if _resolved(p) == t:
            raise UnsafeOutputError(f"{target}: is an input file; choose another output")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _default_mode() -> int:
    """Permissions of a new file under the current umask (mkstemp makes them 0600)."""
    return 0o666 & ~_umask()


class AtomicFile:
    """A temporary file beside ``target``, renamed over it by :meth:`commit`.

    The temporary file is created at once (which checks that the folder is writable) with a
    unique name (:func:`tempfile.mkstemp`), so concurrent runs never share one. Use as a context
    manager: a normal exit commits, an exception (any, Ctrl-C included) discards.

    Parameters
    ----------
    target : path
        The file to write. Its folder must exist; it must not be a folder or a special file.
    inputs : iterable of paths, optional
        Files that must not be overwritten (the inputs of the command).
    check : callable, optional
        ``check(tmp_path)`` runs before the rename and raises if the written file is bad.
    """

    def __init__(self, target: str | os.PathLike, *, inputs: Iterable = (),
                 check: Callable[[Path], None] | None = None):
        self.target = Path(target)
        self.check = check
        check_not_an_input(self.target, inputs)
        parent = self.target.parent
        if not parent.is_dir():
            raise UnsafeOutputError(f"{self.target}: the folder {parent} does not exist")
        if self.target.is_dir():
            raise UnsafeOutputError(f"{self.target}: is a folder, expected a file name")
        if self.target.exists() and not self.target.is_file():
            raise UnsafeOutputError(f"{self.target}: exists and is not a regular file")
        try:
            fd, name = tempfile.mkstemp(prefix=f"{TMP_PREFIX}{self.target.stem[:40]}-",
                                        suffix=self.target.suffix, dir=parent)
        except OSError as exc:
            raise UnsafeOutputError(
                f"{self.target}: cannot write in {parent} ({exc.strerror})") from None
        os.close(fd)
        self.tmp = Path(name)
        self.done = False

    def commit(self) -> Path:
        """Check the temporary file, give it the usual permissions and rename it over the
        target. On a failed check the temporary file is removed and the error re-raised."""
        try:
            check_signals()
            if self.check is not None:
                self.check(self.tmp)
            mode = (self.target.stat().st_mode & 0o777 if self.target.is_file()
                    else _default_mode())
            os.chmod(self.tmp, mode)
            os.replace(self.tmp, self.target)
        except BaseException:
            self.discard()
            raise
        self.done = True
        return self.target

    def discard(self) -> None:
        """Remove the temporary file (ours only); the target is left as it was."""
        if not self.done:
            self.tmp.unlink(missing_ok=True)
            self.done = True

    def __enter__(self) -> Path:
        return self.tmp

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.discard()


def _read_marker(folder: Path) -> dict | None:
    try:
        data = json.loads((folder / MARKER).read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("tool") != "morph":
        return None
    files = data.get("files")
    if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
        return None
    return data


def _protected_folders() -> list[tuple[Path, str]]:
    cwd = Path.cwd().resolve()
    out = [(cwd, "the current folder")]
    out += [(p, "an ancestor of the current folder") for p in cwd.parents]
    home = Path.home().resolve()
    out.append((home, "your home folder"))
    return out


@contextlib.contextmanager
def _locked(folder: Path):
    """An exclusive advisory lock on a folder (flock on its descriptor), so that two runs
    committing into it take turns."""
    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # releases the lock


class OutputFolder:
    """A folder of numbered output files (``frame-0000.png``, ...) written safely.

    Files are written into a hidden staging folder (inside the target when it exists, beside it
    otherwise) and moved into place by :meth:`commit`. See the module docstring for what is
    refused and what is never touched.

    Parameters
    ----------
    target : path
    kind : str
        What the folder holds, e.g. ``"png"`` or ``"ply"``: a folder marked with another kind is
        not replaced without ``force``.
    pattern : str
        Regular expression that every file name morph writes here matches
        (e.g. ``r"frame-\\d{4}\\.png"``).
    inputs : iterable of paths, optional
        The command's input files: never overwritten, and their folders are refused.
    force : bool, default: False
        Write into a folder that would otherwise be refused (still only morph's own file names).
    """

    def __init__(self, target: str | os.PathLike, *, kind: str, pattern: str,
                 inputs: Iterable = (), force: bool = False):
        self.target = Path(target)
        self.kind = kind
        self.pattern = re.compile(pattern)
        self.inputs = {_resolved(p) for p in inputs}
        self.force = bool(force)
        self.names: list[str] = []
        self.done = False
        self.run = uuid.uuid4().hex  # tells this run's marker from another's
        self.seen_run: str | None = None
        self.stale = self._check()
        parent = self.target if self.target.is_dir() else self.target.parent
        try:
            self.staging = Path(tempfile.mkdtemp(prefix=f"{TMP_PREFIX}{self.target.name[:40]}-",
                                                 dir=parent))
        except OSError as exc:
            raise UnsafeOutputError(
                f"{self.target}: cannot write in {parent} ({exc.strerror})") from None

    # -- checks ------------------------------------------------------------------------------
    def _refuse(self, why: str) -> None:
        if not self.force:
            raise UnsafeOutputError(
                f"{self.target}: refusing to write into {why}; choose a new folder or pass "
                "--force (morph then writes only its own file names there)")

    def _check(self) -> set[str]:
        """Refusals; return the names of this folder's previous morph sequence (to replace)."""
        target = self.target
        if target.exists() and not target.is_dir():
            raise UnsafeOutputError(f"{target}: exists and is not a folder")
        if not target.parent.is_dir():
            raise UnsafeOutputError(f"{target}: the folder {target.parent} does not exist")
        if _resolved(target) in self.inputs:
            raise UnsafeOutputError(f"{target}: is an input; choose another output")
        res = _resolved(target)
        for folder, what in _protected_folders():
            if res == folder:
                self._refuse(what)
        if any(p.parent == res for p in self.inputs):
            self._refuse("a folder holding an input")
        if not target.is_dir():
            return set()
        entries = [e.name for e in os.scandir(target)
                   if not is_temporary(e.name) and e.name != MARKER]
        marker = _read_marker(target)
        self.seen_run = None if marker is None else marker.get("run")
        if marker is not None:
            if marker.get("kind") != self.kind:
                self._refuse(f"a morph output of another kind ({marker.get('kind')!r} files)")
                return set()
            return {n for n in marker["files"] if self.pattern.fullmatch(n)}
        if entries:
            # Files named like ours but no marker (frames a user extracted with ffmpeg's
            # frame-%04d.png, say) are not ours: only a marker makes a folder morph's.
            self._refuse("a folder that holds other files (no morph marker)")
        return set()  # empty, or forced: nothing of the old content is ours

    # -- writing -----------------------------------------------------------------------------
    def path(self, name: str) -> Path:
        """Where to write the output file ``name`` (in the staging folder)."""
        if not self.pattern.fullmatch(name):
            raise UnsafeOutputError(f"{name}: not a file name this output may write")
        if _resolved(self.target / name) in self.inputs:
            raise UnsafeOutputError(f"{self.target / name}: is an input; choose another output")
        self.names.append(name)
        return self.staging / name

    def _write_marker(self, folder: Path) -> None:
        data = {"tool": "morph", "kind": self.kind, "run": self.run,
                "files": sorted(self.names)}
        fd, tmp = tempfile.mkstemp(prefix=TMP_PREFIX, dir=folder)
        with os.fdopen(fd, "w") as fp:
            json.dump(data, fp)
        os.chmod(tmp, _default_mode())
        os.replace(tmp, folder / MARKER)

    def commit(self) -> list[Path]:
        """Move the new files into place, remove the previous sequence's other files."""
        try:
            check_signals()
            for name in self.names:
                os.chmod(self.staging / name, _default_mode())
            if not self.target.exists():
                self._write_marker(self.staging)
                os.chmod(self.staging, 0o777 & ~_umask())
                try:
                    os.rename(self.staging, self.target)  # atomic; fails if made non-empty
                except OSError:  # another process made the folder meanwhile
                    self._concurrent()
                else:
                    self.done = True
                    return [self.target / n for n in self.names]
            with _locked(self.target):
                marker = _read_marker(self.target)
                if (None if marker is None else marker.get("run")) != self.seen_run:
                    self._concurrent()
                for name in self.names:
                    os.replace(self.staging / name, self.target / name)
                for name in self.stale - set(self.names):
                    if _resolved(self.target / name) not in self.inputs:
                        (self.target / name).unlink(missing_ok=True)
                self._write_marker(self.target)
            shutil.rmtree(self.staging, ignore_errors=True)
        except BaseException:
            self.discard()
            raise
        self.done = True
        return [self.target / n for n in self.names]

    def _concurrent(self) -> None:
        raise UnsafeOutputError(
            f"{self.target}: another run wrote into this folder while this one ran; nothing "
            "of this run was written (run it again)")

    def discard(self) -> None:
        """Remove the staging folder (ours only); the target is left as it was."""
        if not self.done and self.staging.exists():
            shutil.rmtree(self.staging, ignore_errors=True)
        self.done = True

    def __enter__(self) -> OutputFolder:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.discard()

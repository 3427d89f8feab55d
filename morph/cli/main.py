"""The ``morph`` command: parse, run one command, and turn every failure into one line on
stderr with exit code 2 (130 for Ctrl-C, 128 + the signal for SIGTERM/SIGHUP), no traceback and
no partial output.
"""

from __future__ import annotations

import functools
import logging
import os
import signal
import sys
import warnings

from ..errors import InputWarning, MorphError, Terminated
from ..output import clear_signals, note_signal
from .inputs import expand_folders
from .options import COMMAND_DEFAULTS, EXIT_INTERRUPTED, EXIT_USAGE
from .parser import build_parser


def _one_line(text: str) -> str:
    """Messages are one line, whatever a file name contains."""
    return text.replace("\r", "\\r").replace("\n", "\\n")


def _raise_terminated(signum, frame):
    note_signal(signum)  # kept even if the exception below lands where Python drops it
    raise Terminated(signum)


def _raise_interrupt(signum, frame):
    note_signal(signum)
    raise KeyboardInterrupt


def quiet_unraisable(previous):
    """sys.unraisablehook that drops the stopping signals' exceptions: raised by the handlers
    above inside a finalizer (a VTK object's __del__), Python would print them with a
    traceback; they are recorded by note_signal, and check_signals raises them where they
    land."""
    def hook(unraisable):
        if not isinstance(unraisable.exc_value, Terminated | KeyboardInterrupt):
            previous(unraisable)
    return hook


def main(argv: list[str] | None = None) -> int:
    # Library log records (e.g. matplotlib's font cache) would reach stderr through logging's
    # last-resort handler: a successful run prints only its result.
    logging.getLogger().addHandler(logging.NullHandler())
    # The stopping signals' handlers first: parsing already imports the rendering libraries
    # (to check colours), and Ctrl-C there must be one line too, not their traceback.
    previous = {}
    clear_signals()
    handlers = {signal.SIGTERM: _raise_terminated, signal.SIGHUP: _raise_terminated}
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:  # not if ignored
        handlers[signal.SIGINT] = _raise_interrupt
    for sig, handler in handlers.items():
        try:
            previous[sig] = signal.signal(sig, handler)
        except ValueError:  # not the main thread: leave the signals alone
            pass
    unraisable = sys.unraisablehook
    sys.unraisablehook = quiet_unraisable(unraisable)
    args = None
    try:
        parser = build_parser()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            args = parser.parse_args(argv)
        for name, value in COMMAND_DEFAULTS.items():
            if not hasattr(args, name):
                setattr(args, name, value)
        with warnings.catch_warnings():
            # A successful run prints only its result: numerical or library warnings are
            # either handled (and reported by the command) or noise. morph's own warnings
            # about suspicious input are one line each.
            warnings.simplefilter("ignore")
            warnings.simplefilter("always", InputWarning)
            warnings.showwarning = functools.partial(_show_warning, args)
            expand_folders(args)
            return args.func(args)
    except MorphError as exc:
        return _fail(args, str(exc))
    except OSError as exc:
        if isinstance(exc, BrokenPipeError):
            return _broken_pipe()
        return _fail(args, f"{exc.filename or ''}: {exc.strerror or exc}")
    except MemoryError:
        hint = OUT_OF_MEMORY_HINTS.get(getattr(args, "command", None), "")
        return _fail(args, f"out of memory; {hint}".rstrip("; "))
    except KeyboardInterrupt:
        return _fail(args, "interrupted, no output written", EXIT_INTERRUPTED)
    except Terminated as exc:
        name = signal.Signals(exc.signum).name
        return _fail(args, f"terminated by {name}, no output written", 128 + exc.signum)
    finally:
        sys.unraisablehook = unraisable
        for sig, handler in previous.items():
            signal.signal(sig, handler)


#: What to try after running out of memory, by command.
OUT_OF_MEMORY_HINTS = {
    "animate": "ask for fewer frames or a smaller --size",
    "modes": "ask for fewer frames or a smaller --size",
    "view": "ask for fewer frames",
    "demo": "ask for fewer frames or a smaller --size",
    "export": "ask for fewer frames (--frames) or fewer targets (--targets)",
    "info": "use fewer shapes",
    "procrustes": "use fewer shapes",
    "plot": "use fewer shapes",
}


def _show_warning(args, message, category, filename, lineno, file=None, line=None) -> None:
    try:
        print(_one_line(f"morph {args.command}: warning: {message}"), file=sys.stderr)
    except OSError:
        pass


def _fail(args, message: str, code: int = EXIT_USAGE) -> int:
    """One line on stderr, naming the command (just ``morph`` if stopped while parsing)."""
    prog = f"morph {args.command}" if args is not None else "morph"
    try:
        print(_one_line(f"{prog}: error: {message}"), file=sys.stderr)
    except OSError:
        pass
    return code


def _broken_pipe() -> int:
    """The reader of stdout went away (``morph info | head -1``): stop quietly, like ``cat``."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    return 128 + signal.SIGPIPE

"""SIGINT and SIGTERM for the command line: one flag, so an interrupt is recognised whoever wraps it.

`install` sets a handler for SIGINT (Ctrl-C) and SIGTERM (what a batch scheduler or ``kill`` sends)
that records the signal and raises KeyboardInterrupt in the main thread.  Exudyn catches exceptions
raised in Python user functions and reports them as a generic solver failure (which `cosim.timeloop`
turns into a CosimError), so the exception type alone cannot tell an interrupt from a failed run:
`received` returns the recorded signal name, and `raise_if_received` re-raises the interrupt where
the run driver, the sweep or the multi-pass loop sees such a wrapped error.

SIGKILL cannot be caught; the output-folder discipline (`cosim.outdir`) keeps the previous results in
that case.
"""
from __future__ import annotations

import signal
import threading

__all__ = ["install", "restore", "received", "raise_if_received", "reset", "Interrupted"]

_received: str | None = None


class Interrupted(KeyboardInterrupt):
    """Raised by the handler: a KeyboardInterrupt that names the signal (``signal_name``)."""

    def __init__(self, signal_name: str):
        super().__init__(signal_name)
        self.signal_name = signal_name


def _handler(signum, frame) -> None:
    global _received
    name = signal.Signals(signum).name
    if _received is None:
        _received = name
    raise Interrupted(name)


def install() -> dict:
    """Handle SIGINT and SIGTERM in this (main) thread as described in the module docstring; returns
    the previous handlers for `restore`."""
    reset()
    if threading.current_thread() is not threading.main_thread():
        return {}  # signals reach the main thread only; a command run in a thread keeps the defaults
    previous = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    for sig in previous:
        signal.signal(sig, _handler)
    return previous


def restore(previous: dict) -> None:
    """Put back the handlers `install` replaced."""
    for sig, handler in previous.items():
        signal.signal(sig, handler if handler is not None else signal.SIG_DFL)


def reset() -> None:
    """Forget a recorded signal (a new command starts)."""
    global _received
    _received = None


def received() -> str | None:
    """Name of the first SIGINT/SIGTERM received since `install` ("SIGINT", "SIGTERM"), or None."""
    return _received


def raise_if_received() -> None:
    """Raise `Interrupted` if a signal was received (call where an error may be a wrapped interrupt)."""
    if _received is not None:
        raise Interrupted(_received)

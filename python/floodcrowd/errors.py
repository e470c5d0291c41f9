"""Exceptions of floodcrowd. The native ones come from the Rust core; the
scenario loader raises :class:`ScenarioError` with the file, field, value and
what would be valid."""

from __future__ import annotations

import contextlib

from floodcrowd._floodcrowd import (  # noqa: F401  (re-exported)
    BlowUpError,
    FloodcrowdError,
    SceneTooLargeError,
)
from floodcrowd._floodcrowd import ScenarioError as _NativeScenarioError


class ScenarioError(_NativeScenarioError):
    """A scenario file or dict is invalid.

    Attributes: ``file`` (path or None), ``field`` (dotted path), ``value``,
    ``expected`` (what would be valid), ``line`` (1-based, or None).
    """

    def __init__(self, message: str, *, file=None, field=None, value=None, expected=None, line=None):
        super().__init__(message)
        self.file = file
        self.field = field
        self.value = value
        self.expected = expected
        self.line = line


class Terminated(KeyboardInterrupt):
    """The process was asked to stop by SIGTERM or SIGHUP (a batch scheduler's
    time limit, ``docker stop``, a closed terminal): handled as Ctrl-C is, so a
    run keeps what it wrote and is marked interrupted. ``signum`` is the signal."""

    def __init__(self, signum: int):
        import signal

        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def exit_status(e: KeyboardInterrupt) -> int:
    """The shell's status for a stop by signal: 128 + the signal (130 for Ctrl-C)."""
    return 128 + getattr(e, "signum", 2)


_held: dict = {"depth": 0, "pending": None}


@contextlib.contextmanager
def stop_deferred():
    """Hold a stop signal (SIGINT, SIGTERM, SIGHUP, as installed by
    :func:`handle_stop_signals`) until the block ends, then raise it: what the
    block writes (one output frame of a run: water, agents, hazard fields,
    block, checkpoint) is written whole. A stop that landed between a frame's
    water and its agents left a run whose last water frame had no trajectory
    row (measured under load, tests/test_interrupt.py)."""
    _held["depth"] += 1
    try:
        yield
    finally:
        _held["depth"] -= 1
        if _held["depth"] == 0 and _held["pending"] is not None:
            e, _held["pending"] = _held["pending"], None
            raise e


def handle_stop_signals() -> None:
    """Turn SIGTERM and SIGHUP into :class:`Terminated` and SIGINT into
    ``KeyboardInterrupt`` in the main thread (the core releases the GIL between
    chunks of steps, so they land within a chunk), held while a
    :func:`stop_deferred` block runs. A signal the process was started with
    ignored stays ignored (``nohup`` ignores SIGHUP so that a run outlives its
    terminal; a shell's background job ignores SIGINT), as Python itself does
    for SIGINT."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return

    def stop(signum, frame):
        e = KeyboardInterrupt() if signum == signal.SIGINT else Terminated(signum)
        if _held["depth"] > 0:
            _held["pending"] = e
            return
        raise e

    for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        if signal.getsignal(s) is not signal.SIG_IGN:
            signal.signal(s, stop)

"""Exceptions of floodcrowd. The native ones come from the Rust core; the
scenario loader raises :class:`ScenarioError` with the file, field, value and
what would be valid."""

from __future__ import annotations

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


def handle_stop_signals() -> None:
    """Turn SIGTERM and SIGHUP into :class:`Terminated` in the main thread (the
    core releases the GIL between chunks of steps, so they land within a chunk).
    A signal the process was started with ignored stays ignored (``nohup``
    ignores SIGHUP so that a run outlives its terminal; a shell's background job
    ignores SIGINT), as Python itself does for SIGINT."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return

    def raise_terminated(signum, frame):
        raise Terminated(signum)

    for s in (signal.SIGTERM, signal.SIGHUP):
        if signal.getsignal(s) is not signal.SIG_IGN:
            signal.signal(s, raise_terminated)

"""Exceptions of floodcrowd. The native ones come from the Rust core; the
scenario loader raises :class:`ScenarioError` with the file, field, value and
what would be valid."""

from __future__ import annotations

from floodcrowd._floodcrowd import (  # noqa: F401  (re-exported)
    BlowUpError,
    FloodcrowdError,
    SceneTooLargeError,
    ScenarioError as _NativeScenarioError,
)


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

"""One exception family for everything pcseg refuses.

The CLI turns each :class:`PcsegError` into a one-line message on stderr and
exit code 2; anything else is a bug and keeps its traceback.
"""

from __future__ import annotations

__all__ = ["PcsegError", "InputError", "ReadError", "WriteError"]


class PcsegError(Exception):
    """Base of every error pcseg raises on purpose."""


class InputError(PcsegError, ValueError):
    """The data (points, labels, landmarks, options) cannot be used as given."""


class ReadError(PcsegError):
    """A file is missing, of an unknown format, corrupt or empty."""


class WriteError(PcsegError):
    """An output cannot be written (or would overwrite an input)."""

"""The one error type for bad user input.

Commands turn an :class:`InputError` into a one-line message and exit status 2
(see ``../shared/docs/formats.md``, command contract).
"""

from __future__ import annotations

import os


class InputError(ValueError):
    """Bad input from a user: a missing file, malformed JSON/XML, an unknown action.

    Args:
        message: what is wrong, and where possible what was expected.
        path: the file the problem is in, if any; it leads the one-line message.
    """

    def __init__(self, message: str, path: str | os.PathLike | None = None):
        self.path = None if path is None else os.fspath(path)
        self.message = message
        super().__init__(f"{self.path}: {message}" if self.path else message)

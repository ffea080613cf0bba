"""Library errors as a command-line user reads them: the flags to pass, not the Python arguments."""

from __future__ import annotations

#: Python keyword arguments named in library messages -> the command-line flag doing the same.
_FLAGS = (("recover=True", "--recover"), ("overwrite=True", "--overwrite"))


def error_text(error: BaseException) -> str:
    """``error``'s message with each Python argument it names as the command-line flag, and the flag that
    replaces an existing bag after an existing-bag error."""
    from frictiondamper_ros.bag.writer import BagExistsError  # here, not at import: the writer loads mcap

    text = str(error)
    for argument, flag in _FLAGS:
        text = text.replace(argument, flag)
    if isinstance(error, BagExistsError):
        text += " (--overwrite replaces it)"
    return text

"""Library errors as a command-line user reads them (the flags to pass, not the Python arguments), and the one
check every writing command makes before it writes: existing outputs are kept unless ``--overwrite``."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from frictiondamper_ros.errors import InputError

#: Python keyword arguments named in library messages -> the command-line flag doing the same.
_FLAGS = (("recover=True", "--recover"), ("overwrite=True", "--overwrite"))


def flag_text(text: str) -> str:
    """``text`` with each Python argument it names as the command-line flag that does the same."""
    for argument, flag in _FLAGS:
        text = text.replace(argument, flag)
    return text


def error_text(error: BaseException) -> str:
    """``error``'s message with each Python argument it names as the command-line flag, and the flag that
    replaces an existing bag after an existing-bag error."""
    from frictiondamper_ros.bag.writer import BagExistsError  # here, not at import: the writer loads mcap

    text = flag_text(str(error) or type(error).__name__)
    if isinstance(error, BagExistsError) and "--overwrite" not in text:
        text += " (--overwrite replaces it)"
    return text


class OutputExistsError(InputError):
    """An output file the command would write is already there, and ``--overwrite`` was not given."""


def refuse_existing(paths: Iterable[str | Path], *, overwrite: bool) -> None:
    """Raise :class:`OutputExistsError` naming the first of ``paths`` that exists, unless ``overwrite``."""
    if overwrite:
        return
    for path in paths:
        if Path(path).exists():
            raise OutputExistsError(f"{path} exists (--overwrite replaces it)")

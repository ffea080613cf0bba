"""Logging set-up shared by the subcommands that report progress on stderr (play, record)."""

from __future__ import annotations

import logging
import sys


def configure_logging(quiet: bool = False) -> None:
    """Log ``INFO`` and above (``WARNING`` with ``quiet``) to stderr, once."""
    root = logging.getLogger()
    if not root.handlers:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("[%(levelname)s] %(message)s"))
        root.addHandler(handler)
    root.setLevel(logging.WARNING if quiet else logging.INFO)

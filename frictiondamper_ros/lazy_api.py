"""A package's public names loaded on first use (PEP 562), so that importing the package stays cheap.

A package ``__init__`` that maps each public name to the submodule defining it writes::

    __getattr__, __dir__ = lazy_api(__name__, {"BagReader": "reader", ...})

and ``package.BagReader`` imports ``package.reader`` the first time it is read, then keeps it as an attribute.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping

__all__ = ["lazy_api"]


def lazy_api(package: str, api: Mapping[str, str]) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """The module-level ``__getattr__`` and ``__dir__`` of ``package``, whose names ``api`` maps to submodules."""
    module = sys.modules[package]

    def attribute(name: str) -> object:
        if name not in api:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f"{package}.{api[name]}"), name)
        setattr(module, name, value)
        return value

    def names() -> list[str]:
        return sorted({*vars(module), *api})

    return attribute, names

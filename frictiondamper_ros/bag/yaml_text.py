"""YAML for bag metadata (metadata.yaml, ``offered_qos_profiles``): PyYAML, with libyaml's C loader and dumper when
PyYAML was built with them (a metadata.yaml of a few topics then takes well under a millisecond either way)."""

from __future__ import annotations

from typing import Any

import yaml

LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def dump(value: Any) -> str:
    """Block-style YAML of nested dicts, lists and scalars, keys in their given order, no line wrapping."""
    return yaml.dump(value, Dumper=DUMPER, default_flow_style=False, sort_keys=False, allow_unicode=True,
                     width=1 << 20)


def load(text: str) -> Any:
    """Parse YAML text safely (plain data only)."""
    return yaml.load(text, Loader=LOADER)

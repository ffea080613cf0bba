"""Rewrite the parameter tables of docs/parameters.md from the code's tables (run after changing a parameter).

Run: ``.venv/bin/python docs/update_parameter_tables.py``. test/test_docs.py fails while the document and the code
disagree.
"""

from __future__ import annotations

from pathlib import Path

from frictiondamper_ros.monitor.parameter_docs import markdown_table, replace_between_markers
from frictiondamper_ros.monitor.parameter_table import PARAMETERS
from frictiondamper_ros.scenario.rig import RIG_PARAMETERS

DOCUMENT = Path(__file__).resolve().parent / "parameters.md"
#: Marker name in the document -> the table it holds.
TABLES = {"squeal_monitor parameters": PARAMETERS, "wheel_rig parameters": RIG_PARAMETERS}


def updated(text: str) -> str:
    for name, specs in TABLES.items():
        text = replace_between_markers(text, name, markdown_table(specs))
    return text


if __name__ == "__main__":
    DOCUMENT.write_text(updated(DOCUMENT.read_text(encoding="utf-8")), encoding="utf-8")
    print(f"wrote {DOCUMENT}")

"""The READMEs name what the code has: every topic of the monitor in the node table, every bundled recording in
bags/README.md."""

from __future__ import annotations

from pathlib import Path

from frictiondamper_ros.monitor import topics

ROOT = Path(__file__).resolve().parents[1]


def _node_table() -> str:
    text = (ROOT / "README.md").read_text()
    start = text.index("### squeal_monitor interface")
    return text[start:text.index("\n\n", text.index("| --- |", start))]


def test_the_node_table_names_every_topic_of_the_monitor():
    table = _node_table()
    names = [*topics.OUTPUT_TYPES, topics.VIBRATION_TOPIC, topics.APPLIED_NORMAL_FORCE_TOPIC]
    missing = [name for name in names if f"`{name}`" not in table]
    assert missing == []
    (row,) = [line for line in table.splitlines() if f"`{topics.APPLIED_NORMAL_FORCE_TOPIC}`" in line]
    assert row.startswith("| subscribes |")  # a subscription, not an output


def test_bags_readme_names_every_bundled_recording():
    text = (ROOT / "bags" / "README.md").read_text()
    bags = sorted(p.name for p in (ROOT / "bags").iterdir() if (p / "metadata.yaml").is_file())
    assert [name for name in bags if f"| `{name}` |" not in text] == []

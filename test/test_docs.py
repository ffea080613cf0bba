"""The documentation against the code: generated parameter tables, links that lead somewhere, the license."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

from frictiondamper_ros.monitor.config import PARAMETERS, ParameterSpec
from frictiondamper_ros.monitor.parameter_docs import markdown_table, replace_between_markers

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
DOCUMENTS = [ROOT / "README.md", *sorted(DOCS.glob("*.md"))]
#: Markdown links [text](target) and images ![alt](target); a target's optional #anchor.
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


def _updater():
    spec = importlib.util.spec_from_file_location("update_parameter_tables", DOCS / "update_parameter_tables.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_parameter_tables_match_the_code():
    """docs/parameters.md holds exactly what the parameter tables render (regenerate with
    ``python docs/update_parameter_tables.py``)."""
    text = (DOCS / "parameters.md").read_text(encoding="utf-8")
    assert _updater().updated(text) == text


def test_every_parameter_has_a_row_with_its_default_and_range():
    rows = markdown_table(PARAMETERS).splitlines()[2:]
    assert [row.split(" | ")[0] for row in rows] == [f"| `{spec.name}`" for spec in PARAMETERS]
    mass = next(row for row in rows if row.startswith("| `damper.mass`"))
    assert mass == "| `damper.mass` | double | `2.0` | (0.0, 10000.0] | yes | Modal mass of the ring damper [kg]. |"
    table = markdown_table([ParameterSpec("mode", "a", "A | B.", choices=("a", "b"), read_only=True),
                            ParameterSpec("on", True, "Switch."), ParameterSpec("n", 3, "Count [-].", 1, 1 << 20)])
    assert table.splitlines()[2:] == ['| `mode` | string | `"a"` | `a`, `b` | no | A \\| B. |',
                                      "| `on` | bool | `true` |  | yes | Switch. |",
                                      "| `n` | integer | `3` | [1, 1048576] | yes | Count [-]. |"]


def test_a_document_without_its_markers_is_refused():
    with pytest.raises(ValueError, match="no '<!-- BEGIN squeal_monitor parameters -->'"):
        replace_between_markers("# Parameters\n", "squeal_monitor parameters", "| x |\n")
    assert replace_between_markers("a\n<!-- BEGIN t -->\nold\n<!-- END t -->\nb", "t", "new\n") == (
        "a\n<!-- BEGIN t -->\nnew\n<!-- END t -->\nb")


def _anchors(markdown: str) -> set[str]:
    """GitHub's heading anchors: lower case, punctuation other than - and _ dropped, spaces to -."""
    headings = re.findall(r"^#+ (.+)$", markdown, flags=re.MULTILINE)
    return {re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-") for heading in headings}


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_links_lead_somewhere(document):
    text = document.read_text(encoding="utf-8")
    broken = []
    for target in LINK.findall(text):
        if re.match(r"[a-z]+://", target) or target.startswith("mailto:"):
            continue
        path, _, anchor = target.partition("#")
        resolved = (document.parent / path).resolve() if path else document
        if not resolved.exists():
            broken.append(f"{target}: no {resolved.relative_to(ROOT) if resolved.is_relative_to(ROOT) else resolved}")
        elif anchor and resolved.suffix == ".md" and anchor not in _anchors(resolved.read_text(encoding="utf-8")):
            broken.append(f"{target}: no heading #{anchor}")
    assert not broken, broken


def test_the_architecture_document_is_the_one_the_contracts_cite():
    assert (DOCS / "architecture.md").is_file()
    assert "docs/architecture.md" in (ROOT / ".importlinter").read_text(encoding="utf-8")
    assert "docs/architecture.md" in (ROOT / "test" / "test_packaging.py").read_text(encoding="utf-8")
    # Every subpackage of physics is named where the document draws the physics layers.
    architecture = (DOCS / "architecture.md").read_text(encoding="utf-8")
    physics = sorted(p.name for p in (ROOT / "frictiondamper_ros" / "physics").iterdir()
                     if (p / "__init__.py").exists())
    layer_lines = re.findall(r"^[a-z_]+(?: \| [a-z_]+)* {2,}", architecture, flags=re.MULTILINE)
    assert [name for name in physics if not any(re.search(rf"\b{name}\b", line) for line in layer_lines)] == []


def test_the_license_file_is_the_declared_apache_2():
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert "Apache License" in text and "Version 2.0, January 2004" in text
    assert "END OF TERMS AND CONDITIONS" in text  # the full text, not a notice
    assert 'license="Apache-2.0"' in (ROOT / "setup.py").read_text(encoding="utf-8")
    assert "<license>Apache-2.0</license>" in (ROOT / "package.xml").read_text(encoding="utf-8")

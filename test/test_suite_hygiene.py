"""The test suite's own rules: every test checks something, and tests share helpers only through helper modules.

**A test checks something** when its body (a ``test*`` function at module level or in a class) contains

- an ``assert`` statement, or
- a call of ``pytest.raises``, ``pytest.warns``, ``pytest.fail`` or ``pytest.deprecated_call``, or of a function
  whose name starts with ``assert`` (``np.testing.assert_allclose``, a helper ``assert_same_recording``), or
- a call of a function defined in test/ (this module or a helper module) that checks something by the same rule,
  followed through helpers calling helpers.

Functions are matched by name (the last part of a dotted call), so a test calling a helper that happens to share a
name with an asserting one passes: the rule catches tests that check nothing at all, not weak checks. That a call
"must not raise" is not a check: a test of that says so with an assert on what the call returned.

**Tests share helpers through helper modules** (``conftest.py`` fixtures, ``ros_harness.py``, ``replay_checks.py``,
...): a ``test_*.py`` module never imports another ``test_*.py`` module, whose helpers are its own (and importing it
would also collect its tests twice).
"""

from __future__ import annotations

import ast
from pathlib import Path

TEST_DIR = Path(__file__).resolve().parent
#: pytest's own checks (``pytest.<name>(...)``, usually as ``with pytest.raises(...)``).
PYTEST_CHECKS = frozenset({"raises", "warns", "fail", "deprecated_call"})


def _called_names(node: ast.AST) -> set[str]:
    names = set()
    for child in ast.walk(node):
        if isinstance(child, ast.Call):
            if isinstance(child.func, ast.Name):
                names.add(child.func.id)
            elif isinstance(child.func, ast.Attribute):
                names.add(child.func.attr)
    return names


def _checks_directly(node: ast.AST) -> bool:
    if any(isinstance(child, ast.Assert) for child in ast.walk(node)):
        return True
    return any(name in PYTEST_CHECKS or name.startswith("assert") for name in _called_names(node))


def _functions(tree: ast.Module) -> list[ast.FunctionDef | ast.AsyncFunctionDef]:
    return [node for node in ast.walk(tree) if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)]


def _tests(tree: ast.Module) -> list[ast.FunctionDef | ast.AsyncFunctionDef]:
    """Module-level ``test*`` functions and ``test*`` methods of ``Test*`` classes."""
    found = []
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) and node.name.startswith("test"):
            found.append(node)
        elif isinstance(node, ast.ClassDef) and node.name.startswith("Test"):
            found += [m for m in node.body if isinstance(m, ast.FunctionDef | ast.AsyncFunctionDef)
                      and m.name.startswith("test")]
    return found


def checking_functions(trees: list[ast.Module]) -> set[str]:
    """Names of the functions of ``trees`` that check something (directly or through other such functions)."""
    bodies: dict[str, list[ast.AST]] = {}
    for tree in trees:
        for function in _functions(tree):
            bodies.setdefault(function.name, []).append(function)
    checking = {name for name, nodes in bodies.items() if any(_checks_directly(n) for n in nodes)}
    grown = True
    while grown:
        grown = False
        for name, nodes in bodies.items():
            if name not in checking and any(_called_names(n) & checking for n in nodes):
                checking.add(name)
                grown = True
    return checking


def unchecked_tests(modules: dict[str, ast.Module]) -> list[str]:
    checking = checking_functions(list(modules.values()))
    return [f"{name}:{test.lineno} {test.name}" for name, tree in modules.items() if name.startswith("test_")
            for test in _tests(tree) if not (_checks_directly(test) or _called_names(test) & checking)]


def imports_of_test_modules(modules: dict[str, ast.Module]) -> list[str]:
    found = []
    for name, tree in modules.items():
        for node in ast.walk(tree):
            imported = ([alias.name for alias in node.names] if isinstance(node, ast.Import)
                        else [node.module] if isinstance(node, ast.ImportFrom) and node.module else [])
            found += [f"{name}:{node.lineno} imports {module}" for module in imported
                      if module.split(".")[0].startswith("test_")]
    return found



def _suite() -> dict[str, ast.Module]:
    return {path.name: ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
            for path in sorted(TEST_DIR.glob("*.py"))}


def test_every_test_checks_something():
    assert unchecked_tests(_suite()) == []


def test_no_test_module_imports_another():
    assert imports_of_test_modules(_suite()) == []


def test_the_rules_catch_what_they_forbid():
    """Each rule on a small suite that breaks it: the walks above would pass vacuously on nothing."""
    suite = {
        "test_a.py": ast.parse(
            "import pytest\n"
            "from test_b import _helper\n"
            "def checks(x):\n    assert x\n"
            "def via_helper(x):\n    checks(x)\n"
            "def test_runs_only(): compute()\n"
            "def test_asserts(): assert 1\n"
            "def test_raises():\n    with pytest.raises(ValueError):\n        int('x')\n"
            "def test_through_helpers(): via_helper(1)\n"
            "class TestGroup:\n    def test_method_runs_only(self): compute()\n"),
        "helpers.py": ast.parse("def assert_close(a, b): pass\n"),
        "test_b.py": ast.parse("def test_numpy(): np.testing.assert_allclose(1, 1)\n"
                               "def test_helper_module(): assert_close(1, 1)\n"),
    }
    assert unchecked_tests(suite) == ["test_a.py:7 test_runs_only", "test_a.py:14 test_method_runs_only"]
    assert imports_of_test_modules(suite) == ["test_a.py:2 imports test_b"]
    assert len(_suite()) > 40

"""The package's layout rules (docs/architecture.md): public subpackage APIs, one meaning per name, short functions.

The layers themselves are `.importlinter`'s (test_packaging.py runs it); these are the rules it cannot state.
"""

from __future__ import annotations

import ast
import importlib
from collections import defaultdict
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "frictiondamper_ros"
PHYSICS = "frictiondamper_ros.physics"

#: Longest function (``def`` line to last line, docstring included): what a reader takes in at once.
MAX_FUNCTION_LINES = 80

#: Public names that several modules define on purpose, each with one meaning:
#: the CLI's subcommand protocol (every ``cli/<command>.py`` has ``add_parser`` and ``run``), the entry points
#: (``main`` of each console script), and the moving base's closed forms, which are the r = 0 limits of the
#: spring-mass-damper's functions of the same name (physics/closed_forms/__init__.py).
SHARED_NAMES = {
    "add_parser": "cli subcommand protocol",
    "run": "cli subcommand protocol",
    "main": "console-script entry point",
    "sliding_threshold": "moving_base: the r = 0 limit",
    "stick_slip_threshold": "moving_base: the r = 0 limit",
    "sliding_energy_from_angle": "moving_base: the r = 0 limit",
}


def _modules() -> list[tuple[str, Path, ast.Module]]:
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        found.append((name, path, ast.parse(path.read_text(encoding="utf-8"), filename=str(path))))
    return found


MODULES = _modules()


def _physics_children() -> list[str]:
    root = PACKAGE / "physics"
    return sorted(p.name for p in root.iterdir() if (p / "__init__.py").is_file())


@pytest.mark.parametrize("child", _physics_children())
def test_each_physics_subpackage_declares_its_api(child):
    package = importlib.import_module(f"{PHYSICS}.{child}")
    names = getattr(package, "__all__", None)
    assert names, f"{package.__name__} has no __all__"
    missing = [name for name in names if not hasattr(package, name)]
    assert not missing, f"{package.__name__}.__all__ names what it does not define: {missing}"
    assert package.__doc__, f"{package.__name__} says nothing of what it holds"


def _physics_imports(tree: ast.Module) -> list[tuple[int, str, list[str]]]:
    """(line, module, names) of every import of the physics package in ``tree`` (``import x.y`` has no names)."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith(PHYSICS):
            found.append((node.lineno, node.module, [alias.name for alias in node.names]))
        elif isinstance(node, ast.Import):
            found += [(node.lineno, alias.name, []) for alias in node.names if alias.name.startswith(PHYSICS)]
    return found


def _api_violations(label: str, tree: ast.Module) -> list[str]:
    """Imports in ``tree`` that reach behind a physics subpackage's API (see the test below)."""
    problems = []
    submodules = {*_physics_children(), "kernel", "parameters"}
    for line, module, names in _physics_imports(tree):
        where = f"{label}:{line}"
        if module.count(".") > 2:
            problems.append(f"{where} imports {module}, behind {'.'.join(module.split('.')[:3])}'s API")
            continue
        api = getattr(importlib.import_module(module), "__all__", None)
        hidden = [n for n in names if api is not None and n not in api and not (module == PHYSICS and n in submodules)]
        if hidden:
            problems.append(f"{where} imports {hidden} from {module}, not in its __all__")
    return problems


def test_physics_is_used_through_its_subpackages_apis():
    """Outside physics/ (charts, cli, monitor, scenario, ...), physics is imported as ``physics`` or
    ``physics.<subpackage>`` (``kernel`` and ``parameters`` are modules of their own), never a module behind a
    subpackage, and only names the subpackage lists in ``__all__``."""
    problems = []
    for name, path, tree in MODULES:
        if name != PHYSICS and not name.startswith(PHYSICS + "."):
            problems += _api_violations(str(path.relative_to(PACKAGE.parent)), tree)
    assert not problems, "\n".join(problems)


def _defined_twice(modules) -> dict[str, list[str]]:
    defined = defaultdict(list)
    for name, _, tree in modules:
        for node in tree.body:
            public = not node.name.startswith("_") if hasattr(node, "name") else False
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef) and public:
                defined[node.name].append(name)
    return {n: where for n, where in defined.items() if len(where) > 1 and n not in SHARED_NAMES}


def test_no_public_name_means_two_things():
    """A public top-level function or class is defined in one module of the package (SHARED_NAMES: one meaning
    in each of the modules that define it, said there)."""
    twice = _defined_twice(MODULES)
    assert not twice, f"defined in more than one module: {twice}"


def _long_functions(label: str, tree: ast.Module) -> list[str]:
    long = []
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            start = min([node.lineno, *(d.lineno for d in node.decorator_list)])
            length = node.end_lineno - start + 1
            if length > MAX_FUNCTION_LINES:
                long.append(f"{label}:{node.lineno} {node.name}: {length} lines")
    return long


def test_no_function_is_longer_than_a_screen():
    long = [line for _, path, tree in MODULES for line in _long_functions(str(path.relative_to(PACKAGE.parent)), tree)]
    assert not long, f"functions over {MAX_FUNCTION_LINES} lines:\n" + "\n".join(long)


def test_the_checks_catch_what_they_forbid():
    """Each rule fails on a module that breaks it (the walks above would pass vacuously on nothing)."""
    assert len(MODULES) > 100
    assert {"closed_forms", "simulation", "steady_state", "optimum", "dimensional", "coupled"} <= set(
        _physics_children())
    behind = ast.parse("from frictiondamper_ros.physics.simulation.events import propagate\n"
                       "from frictiondamper_ros.physics.steady_state import lockup\n"
                       "from frictiondamper_ros.physics.steady_state import solve_steady_state\n"
                       "from frictiondamper_ros.physics import closed_forms, OperatingPoint\n")
    assert [v.split(" imports")[0] for v in _api_violations("m", behind)] == ["m:1", "m:2"]
    twice = [("a", None, ast.parse("def simulate(): pass\ndef run(): pass")),
             ("b", None, ast.parse("class simulate: pass\ndef run(): pass"))]
    assert _defined_twice(twice) == {"simulate": ["a", "b"]}
    body = "    x = 1\n" * (MAX_FUNCTION_LINES - 1)
    lengths = ast.parse(f"def short():\n{body}\n@decorated\ndef long():\n{body}")
    # short: def + 79 lines = the limit; long: its decorator, def and 79 lines, one over (def on line 83).
    assert _long_functions("m", lengths) == [f"m:83 long: {MAX_FUNCTION_LINES + 1} lines"]

"""The packages' public names load on first use (frictiondamper_ros/lazy_api.py), and only those names exist."""

from __future__ import annotations

import subprocess
import sys

import pytest


def _run(code: str) -> str:
    return subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout.strip()


def test_a_name_imports_its_submodule_only_when_it_is_read():
    out = _run("import sys, frictiondamper_ros.bag as bag\n"
               "before = 'frictiondamper_ros.bag.reader' in sys.modules\n"
               "reader = bag.BagReader\n"
               "print(before, 'frictiondamper_ros.bag.reader' in sys.modules, reader.__module__, "
               "'BagReader' in vars(bag))")
    assert out == "False True frictiondamper_ros.bag.reader True"


PACKAGES = ["frictiondamper_ros.bag", "frictiondamper_ros.monitor", "frictiondamper_ros.physics"]


@pytest.mark.parametrize("package", PACKAGES)
def test_every_public_name_is_the_object_its_module_defines(package):
    out = _run(f"import importlib, {package} as package\n"
               "for name in package.__all__:\n"
               "    value = getattr(package, name)\n"
               "    home = importlib.import_module(f'{package.__name__}.{package._API[name]}')\n"
               "    print(name, value is getattr(home, name))")
    assert out.split("\n") == [f"{name} True" for name in __import__(package, fromlist=["__all__"]).__all__]


@pytest.mark.parametrize("package", PACKAGES)
def test_dir_lists_the_api_and_an_unknown_name_is_an_attribute_error(package):
    module = __import__(package, fromlist=["__all__"])
    assert set(module.__all__) <= set(dir(module))
    with pytest.raises(AttributeError, match=f"module '{package}' has no attribute 'no_such_name'"):
        module.no_such_name  # noqa: B018

import doctest
import importlib
import pkgutil

import pytest

import worlds

MODULES = sorted(
    m.name for m in pkgutil.walk_packages(worlds.__path__, prefix="worlds.")
)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_hold(name: str) -> None:
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.failed == 0

"""The deferred-factory environment is unified-planning's, with the factory built late."""

from __future__ import annotations

from importlib.util import find_spec

from unified_planning.environment import Environment

from planner.classical.engines import ENGINES, PACKAGES, available_engines, check_engine
from planner.lazy.environment import DeferredFactoryEnvironment


def test_it_has_every_member_of_an_environment():
    deferred, real = DeferredFactoryEnvironment(), Environment()
    assert set(vars(deferred)) == set(vars(real))
    assert not deferred.factory_built
    assert sorted(deferred.factory.engines) == sorted(real.factory.engines)
    assert deferred.factory_built and deferred.factory is deferred.factory


def test_the_engine_check_agrees_with_the_factory():
    assert set(PACKAGES) == set(ENGINES)
    available = available_engines()
    for name in ENGINES:
        assert (name in available) == (find_spec(PACKAGES[name]) is not None)
    for name in available:
        assert check_engine(name) == ENGINES[name]

"""Load ConfigSpace (and with it scipy.stats) only if an engine's configuration space is asked.

unified-planning 1.3's engine base class and up-pyperplan import ``ConfigurationSpace`` at
module level, for ``get_configuration_space`` alone (engine tuning, which anchorplan never
uses); ConfigSpace imports scipy.stats. That is most of the engine layer's import time (3.4 of
3.9 s at load 9, ``python -X importtime -c "import unified_planning.engines"``), paid by every
``anchorplan plan`` before anything is planned. :func:`defer` registers, before the engine
layer is imported, a stand-in module whose ``ConfigurationSpace`` builds the real one on first
call; any other attribute loads the real package and answers from it.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
import types
from typing import Any

_NAME = "ConfigSpace"


class _Deferred(types.ModuleType):
    """Stand-in for ConfigSpace until something other than ``ConfigurationSpace`` is used."""

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):  # the import system probing (``__path__``): not a use
            raise AttributeError(name)
        return getattr(_real(), name)


def _real() -> types.ModuleType:
    """Import the real ConfigSpace (replacing the stand-in in ``sys.modules``)."""
    module = sys.modules.get(_NAME)
    if isinstance(module, _Deferred):
        del sys.modules[_NAME]
        module = importlib.import_module(_NAME)
    assert module is not None
    return module


def _configuration_space(*args: Any, **kwargs: Any) -> Any:
    """Build a real ``ConfigSpace.ConfigurationSpace`` (loading the package now)."""
    return _real().ConfigurationSpace(*args, **kwargs)


def defer() -> None:
    """Register the stand-in, unless ConfigSpace is loaded already or not installed."""
    if _NAME in sys.modules or importlib.util.find_spec(_NAME) is None:
        return
    stand_in = _Deferred(
        _NAME, "ConfigSpace, loaded on first use (planner.lazy.configspace)"
    )
    stand_in.ConfigurationSpace = _configuration_space  # type: ignore[attr-defined]
    sys.modules[_NAME] = stand_in

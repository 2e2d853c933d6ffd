"""pybullet, imported once with its build-time banner kept off stderr.

pybullet's C module prints ``pybullet build time: ...`` on the process's stderr
(file descriptor 2, below Python's ``sys.stderr``) when it is first imported: in
every run, and in every worker of a sweep, in the middle of a progress bar.
``worlds`` imports this module before any module that uses pybullet, so the
first import happens here, with descriptor 2 pointed at ``os.devnull`` for its
duration; the modules that follow get the module already loaded.
"""

from __future__ import annotations

import os
import sys
from types import ModuleType


def import_quietly() -> ModuleType:
    """Return the ``pybullet`` module, importing it with its banner silenced.

    An error in the import itself is raised as usual; only what the C module
    prints while it loads is dropped.
    """
    loaded = sys.modules.get("pybullet")
    if loaded is not None:
        return loaded
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):  # no descriptor 2 to silence
        import pybullet

        return pybullet
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 2)
            import pybullet
    finally:
        os.dup2(saved, 2)
        os.close(saved)
    return pybullet


pybullet = import_quietly()

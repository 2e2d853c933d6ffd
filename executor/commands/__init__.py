"""The CLI's subcommands, registered explicitly: name -> module with ``add_parser``/``run``."""

from __future__ import annotations

import importlib
from types import ModuleType

#: Subcommand name -> module path. Each module defines ``HELP`` (one line),
#: ``add_arguments(parser)`` and ``run(args) -> int`` (the exit code).
COMMANDS: dict[str, str] = {
    "plan": "executor.commands.plan",
    "validate": "executor.commands.validate",
    "bench": "executor.commands.bench",
    "experiment": "executor.commands.experiment",
    "run": "executor.commands.run",
    "scenarios": "executor.commands.scenarios",
}


def load(name: str) -> ModuleType:
    """Import the module of the subcommand ``name``."""
    return importlib.import_module(COMMANDS[name])

"""Connecting to pybullet: one client per world, headless unless a display exists."""

from __future__ import annotations

import os
import sys
import warnings

from worlds.bullet import pybullet as p


def has_display() -> bool:
    """Say whether a GUI window could open (an X or Wayland display is set)."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def connect(gui: bool = False) -> int:
    """Open a pybullet client and return its id.

    Args:
        gui: Ask for a window; without a display this warns and runs headless.

    Returns:
        The client id, to pass on every pybullet call.
    """
    if gui and not has_display():
        warnings.warn(
            "--gui asked for a window but no display was found (DISPLAY is unset); "
            "running headless with pybullet DIRECT",
            RuntimeWarning,
            stacklevel=2,
        )
        gui = False
    client = p.connect(p.GUI if gui else p.DIRECT)
    if client < 0:
        raise RuntimeError("pybullet could not start a physics client")
    return client

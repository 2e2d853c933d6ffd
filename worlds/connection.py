"""Connecting to pybullet: one client per world, headless unless a display exists."""

from __future__ import annotations

import os
import re
import socket
import sys
import warnings

from worlds.bullet import pybullet as p


def has_display() -> bool:
    """Say whether a GUI window could open (an X or Wayland display is set)."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def x_server_answers(display: str, timeout: float = 1.0) -> bool:
    """Say whether an X server answers at ``display`` (``:0``, ``host:1.0``).

    pybullet's window needs one; without it the C library ends the process
    (``cannot connect to X server``, exit 1) instead of raising.

    >>> x_server_answers("no display at all")
    False
    """
    match = re.fullmatch(r"(?P<host>[^:]*):(?P<number>\d+)(\.\d+)?", display)
    if match is None:
        return False
    host, number = match["host"], int(match["number"])
    if host in ("", "unix"):
        path = f"/tmp/.X11-unix/X{number}"
        addresses: list[tuple[int, object]] = [
            (socket.AF_UNIX, path),
            (socket.AF_UNIX, "\0" + path),  # Linux's abstract socket namespace
        ]
    else:
        addresses = [(socket.AF_INET, (host, 6000 + number))]
    for family, address in addresses:
        try:
            with socket.socket(family, socket.SOCK_STREAM) as probe:
                probe.settimeout(timeout)
                probe.connect(address)  # type: ignore[arg-type]
                return True
        except OSError:
            continue
    return False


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
    display = os.environ.get("DISPLAY")
    if gui and sys.platform.startswith("linux") and display:
        if not x_server_answers(display):
            warnings.warn(
                f"--gui asked for a window but no X server answers at DISPLAY="
                f"{display!r}; running headless with pybullet DIRECT",
                RuntimeWarning,
                stacklevel=2,
            )
            gui = False
    client = p.connect(p.GUI if gui else p.DIRECT)
    if client < 0:
        raise RuntimeError("pybullet could not start a physics client")
    return client

"""``anchorplan bench perception``: camera percept cycles per second, one core.

``hz`` is cycles per second of CPU time with the process pinned to one core:
what that core delivers, independent of other processes sharing the machine.
``wall_hz`` is the wall-clock rate of the same run; the two agree on an idle
core.
"""

from __future__ import annotations

import argparse
import json
import os
import time

from executor import arguments
from executor.errors import CliError

HELP = "camera percept cycle (render + extraction) rate with N objects in view"

TARGET_HZ = 30.0

#: Bounds of the image's sides (px): the renderer's smallest useful image, and
#: the largest it renders without running out of memory (far larger ones crash
#: the simulator).
MIN_SIDE = 8
MAX_SIDE = 4096
SIDE = arguments.count(MIN_SIDE, MAX_SIDE)

#: The most objects in the clutter scene, and timed cycles.
MAX_OBJECTS = 200
MAX_CYCLES = 100_000


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the benchmark's options."""
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    add = arguments.add_number
    add(parser, "--objects", arguments.count(1, MAX_OBJECTS), 20, "objects in view")
    add(parser, "--cycles", arguments.count(1, MAX_CYCLES), 60, "timed cycles")
    add(parser, "--width", SIDE, 320, "image width (px)", metavar="PX")
    add(parser, "--height", SIDE, 240, "image height (px)", metavar="PX")
    arguments.add_seed(parser, "scene seed")


def run(args: argparse.Namespace) -> int:
    """Time camera acquisitions on the clutter scene and print the rate."""
    pinned = hasattr(os, "sched_setaffinity")
    if pinned:
        # The target is for one core: pin so the renderer cannot spread out.
        cores = os.sched_getaffinity(0)
        os.sched_setaffinity(0, {min(cores)})
    try:
        hz, cpu_hz, in_view = _measure(args)
    finally:
        if pinned:
            os.sched_setaffinity(0, cores)
    result = {
        "hz": round(cpu_hz, 2),
        "objects": in_view,
        "width": args.width,
        "height": args.height,
        "wall_hz": round(hz, 2),
    }
    if args.json:
        print(json.dumps(result))
    else:
        verdict = "meets" if cpu_hz >= TARGET_HZ else "misses"
        print(
            f"perception: {cpu_hz:.1f} Hz ({1000.0 / cpu_hz:.1f} ms CPU a cycle) with "
            f"{in_view} objects in view at {args.width}x{args.height} on one core "
            f"({verdict} the {TARGET_HZ:.0f} Hz target); wall-clock {hz:.1f} Hz"
        )
    return 0


def _measure(args: argparse.Namespace) -> tuple[float, float, int]:
    """Return (wall-clock Hz, CPU-time Hz, objects detected) on the clutter scene.

    The CPU-time rate is what the core delivers when it is not shared; the
    wall-clock rate (the reported figure) also pays for other processes.
    """
    from worlds import CameraRequest, make_world  # pybullet prints a banner on import
    from worlds.camera import CameraConfig

    try:
        camera = CameraConfig(width=args.width, height=args.height)
        world = make_world("clutter", n=args.objects, seed=args.seed, camera=camera)
    except ValueError as error:
        raise CliError(str(error)) from error
    with world:
        request = CameraRequest("thing")
        in_view = len(world.sense(request))  # also warms up the renderer
        start, cpu = time.perf_counter(), time.process_time()
        for _ in range(args.cycles):
            world.sense(request)
        wall = time.perf_counter() - start
        return args.cycles / wall, args.cycles / (time.process_time() - cpu), in_view

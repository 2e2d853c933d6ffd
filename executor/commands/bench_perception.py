"""``anchorplan bench perception``: camera percept cycles per second, one core.

``hz`` is cycles per second of CPU time with the process pinned to one core:
what that core delivers, independent of other processes sharing the machine.
``wall_hz`` is the wall-clock rate of the same run; the two agree on an idle
core. A cycle is one head-camera acquisition: the render and the detector
(the pixel detector's segmentation, measurement, classification, label reading
and calibration included). With the pixel detector the oracle is timed too, in
interleaved rounds in the same process, and ``oracle_ratio`` is the pixel
detector's rate over the oracle's.
"""

from __future__ import annotations

import argparse
import json
import os
import time

from executor import arguments
from executor.errors import CliError

HELP = "camera percept cycle (render + extraction) rate with N objects in view"

#: The rate targets (Hz, one core, 20 objects) by image size; 30 Hz for the rest.
TARGETS_HZ = {(320, 240): 100.0, (640, 480): 30.0}
DEFAULT_TARGET_HZ = 30.0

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
    parser.add_argument(
        "--detector",
        choices=("pixels", "oracle"),
        default="pixels",
        help="the detector to time (pixels: also the oracle, as a ratio)",
    )


def run(args: argparse.Namespace) -> int:
    """Time camera acquisitions on the clutter scene and print the rate."""
    pinned = hasattr(os, "sched_setaffinity")
    if pinned:
        # The target is for one core: pin so the renderer cannot spread out.
        cores = os.sched_getaffinity(0)
        os.sched_setaffinity(0, {min(cores)})
    detectors = [args.detector] + (["oracle"] if args.detector == "pixels" else [])
    try:
        rates = _measure(args, detectors)
    finally:
        if pinned:
            os.sched_setaffinity(0, cores)
    hz, cpu_hz, in_view = rates[args.detector]
    result: dict[str, object] = {
        "detector": args.detector,
        "hz": round(cpu_hz, 2),
        "objects": in_view,
        "width": args.width,
        "height": args.height,
        "wall_hz": round(hz, 2),
    }
    if "oracle" in rates and args.detector != "oracle":
        result["oracle_hz"] = round(rates["oracle"][1], 2)
        result["oracle_objects"] = rates["oracle"][2]
        result["oracle_ratio"] = round(cpu_hz / rates["oracle"][1], 3)
    if args.json:
        print(json.dumps(result))
    else:
        target = TARGETS_HZ.get((args.width, args.height), DEFAULT_TARGET_HZ)
        verdict = "meets" if cpu_hz >= target else "misses"
        line = (
            f"perception ({args.detector}): {cpu_hz:.1f} Hz ({1000.0 / cpu_hz:.1f} ms "
            f"CPU a cycle) with {in_view} objects detected at "
            f"{args.width}x{args.height} on one core ({verdict} the "
            f"{target:.0f} Hz target); wall-clock {hz:.1f} Hz"
        )
        if "oracle_ratio" in result:
            line += f"; oracle {result['oracle_hz']} Hz, ratio {result['oracle_ratio']}"
        print(line)
    return 0


#: Interleaved timing rounds when two detectors are compared.
ROUNDS = 3


def _measure(
    args: argparse.Namespace, detectors: list[str]
) -> dict[str, tuple[float, float, int]]:
    """Return detector -> (wall-clock Hz, CPU-time Hz, objects detected).

    The CPU-time rate is what the core delivers when it is not shared; the
    wall-clock rate also pays for other processes. Several detectors are timed
    in interleaved rounds of ``cycles / ROUNDS`` acquisitions each.
    """
    from worlds import CameraRequest, make_world  # pybullet prints a banner on import
    from worlds.camera import CameraConfig

    made = {}
    try:
        camera = CameraConfig(width=args.width, height=args.height)
        for name in detectors:
            made[name] = make_world(
                "clutter", n=args.objects, seed=args.seed, camera=camera, detector=name
            )
    except ValueError as error:
        for world in made.values():
            world.close()
        raise CliError(str(error)) from error
    request = CameraRequest("thing")
    rounds = ROUNDS if len(detectors) > 1 else 1
    per_round = max(1, args.cycles // rounds)
    wall = dict.fromkeys(detectors, 0.0)
    cpu = dict.fromkeys(detectors, 0.0)
    seen = {}
    try:
        for name, world in made.items():
            seen[name] = len(world.sense(request))  # also warms up the renderer
        for _ in range(rounds):
            for name, world in made.items():
                start, clock = time.perf_counter(), time.process_time()
                for _ in range(per_round):
                    world.sense(request)
                wall[name] += time.perf_counter() - start
                cpu[name] += time.process_time() - clock
    finally:
        for world in made.values():
            world.close()
    cycles = per_round * rounds
    return {n: (cycles / wall[n], cycles / cpu[n], seen[n]) for n in detectors}

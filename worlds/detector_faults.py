"""A detector that errs: the id-buffer segmentation corrupted as a real one would be.

The renderer's body-id buffer gives exactly one region per object. A real detector
also fires on things of another class (confusion), on nothing (false positives),
takes two adjacent look-alikes for one, and sees an object cut by an occluder as
two. :func:`corrupt` applies these to a frame and its list of regions before the
camera measures them (:func:`worlds.camera.detect`), so every attribute of a
faulty percept is still measured from colour and depth pixels, and no percept
carries a body id. Every draw comes from the generator given, in a fixed order,
and a zero rate draws nothing.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from worlds.camera import CameraConfig, Frame, Target
from worlds.faults import Faults
from worlds.geometry import focal_px, tan_half_fovs

#: Regions whose image boxes are at most this many pixels apart are adjacent.
ADJACENT_PX = 3
#: Look-alikes: same class and colours (RGB in [0, 1]) at most this far apart.
LOOK_ALIKE_RGB = 0.2


def corrupt(
    frame: Frame,
    targets: Sequence[Target],
    others: Sequence[Target],
    faults: Faults,
    config: CameraConfig,
    rng: np.random.Generator,
) -> tuple[Frame, list[Target]]:
    """Return the frame and regions the faulty detector measures.

    Args:
        frame: The rendered frame.
        targets: The objects of the requested class.
        others: Objects of other classes (candidates for a confusion).
        faults: The fault rates.
        config: The camera (optics, smallest region).
        rng: The faults' own generator.

    Returns:
        A frame whose segmentation may hold split and spurious regions, and
        the regions to measure (some merged, some confused, some spurious).
    """
    assert frame.seg is not None, "the faulty oracle corrupts the id buffer"
    regions = list(targets)
    if faults.confusion and others:
        fired = rng.random(len(others)) < faults.confusion
        regions += [t for t, f in zip(others, fired, strict=True) if f]
    body = np.where(frame.seg >= 0, frame.seg & 0xFFFFFF, -1)
    if faults.merge:
        regions = merge_lookalikes(body, regions, faults.merge, rng)
    fresh = max([int(body.max()), *(b for t in regions for b in t.bodies)]) + 1
    if faults.split:
        body, regions, fresh = split_by_occluder(
            body, regions, faults.split, rng, fresh
        )
    rgb = frame.rgb
    if faults.false_positives and targets:
        count = int(rng.poisson(faults.false_positives))
        if count:
            rgb = rgb.copy()
            for _ in range(count):
                taken = np.isin(body, [b for t in regions for b in t.bodies])
                region = paint_spurious(
                    frame, rgb, body, taken, targets, config, rng, fresh
                )
                if region is not None:
                    regions.append(region)
                    fresh += 1
    seg = np.where(body >= 0, body, -1)
    return replace(frame, rgb=rgb, seg=seg), regions


def _boxes(body: np.ndarray, regions: Sequence[Target]) -> list[tuple | None]:
    """Return each region's pixel box (u0, v0, u1, v1), None if it shows nowhere."""
    if not regions:
        return []
    top = max([int(body.max()), *(b for t in regions for b in t.bodies)]) + 2
    lut = np.full(top, -1, dtype=np.int64)  # body id -> region, -1 for the rest
    for i, region in enumerate(regions):
        lut[list(region.bodies)] = i
    index = lut[np.where(body >= 0, body, top - 1)]
    v, u = np.nonzero(index >= 0)
    k = index[v, u]
    n = len(regions)
    lo_u, lo_v = np.full(n, body.shape[1]), np.full(n, body.shape[0])
    hi_u, hi_v = np.full(n, -1), np.full(n, -1)
    np.minimum.at(lo_u, k, u)
    np.minimum.at(lo_v, k, v)
    np.maximum.at(hi_u, k, u)
    np.maximum.at(hi_v, k, v)
    return [
        (int(lo_u[i]), int(lo_v[i]), int(hi_u[i]), int(hi_v[i]))
        if hi_u[i] >= 0
        else None
        for i in range(n)
    ]


def _adjacent(a: tuple, b: tuple) -> bool:
    """Say whether two pixel boxes touch or lie within :data:`ADJACENT_PX`."""
    gap_u = max(a[0], b[0]) - min(a[2], b[2])
    gap_v = max(a[1], b[1]) - min(a[3], b[3])
    return max(gap_u, gap_v) <= ADJACENT_PX


def _look_alike(a: Target, b: Target) -> bool:
    colour = np.subtract(a.spec.rgba[:3], b.spec.rgba[:3])
    same_class = a.spec.category == b.spec.category
    return same_class and float(np.linalg.norm(colour)) <= LOOK_ALIKE_RGB


def merge_lookalikes(
    body: np.ndarray, regions: Sequence[Target], rate: float, rng: np.random.Generator
) -> list[Target]:
    """Merge adjacent look-alike pairs into one region, each with probability ``rate``.

    One draw per adjacent look-alike pair, in list order; a region merges at most
    once. The merged region is measured over both objects' pixels.
    """
    boxes = _boxes(body, regions)
    merged: dict[int, int] = {}
    for i in range(len(regions)):
        for j in range(i + 1, len(regions)):
            a, b = boxes[i], boxes[j]
            if a is None or b is None or not _adjacent(a, b):
                continue
            if not _look_alike(regions[i], regions[j]):
                continue
            if rng.random() < rate and i not in merged and j not in merged:
                merged[i], merged[j] = j, i
    out = []
    for i, region in enumerate(regions):
        if i in merged and merged[i] < i:
            continue  # folded into its partner
        if i in merged:
            partner = regions[merged[i]]
            region = replace(region, bodies=region.bodies + partner.bodies)
        out.append(region)
    return out


def split_by_occluder(
    body: np.ndarray,
    regions: Sequence[Target],
    rate: float,
    rng: np.random.Generator,
    fresh: int,
) -> tuple[np.ndarray, list[Target], int]:
    """Cut regions in two with a vertical occluding strip, each with probability ``rate``.

    The strip (a sixth of the region's width, at least 2 px) hides its pixels;
    the part right of it becomes a region of its own (a new id ``fresh``, ...)
    of the same object. Regions narrower than 6 px are not cut.

    Returns:
        The new id image, the regions, and the next free id.
    """
    draws = rng.random(len(regions))
    columns = rng.random(len(regions))
    body = body.copy()
    out = list(regions)
    boxes = _boxes(body, regions)
    for i, region in enumerate(regions):
        box = boxes[i]
        if draws[i] >= rate or box is None or box[2] - box[0] < 5:
            continue
        u0, u1 = int(box[0]), int(box[2])
        width = u1 - u0 + 1
        strip = max(2, width // 6)
        # The strip starts in the middle third of the region.
        start = u0 + width // 3 + int(columns[i] * max(1, width // 3 - strip))
        mine = np.isin(body, region.bodies)
        cols = np.arange(body.shape[1])[None, :]
        body[mine & (cols >= start) & (cols < start + strip)] = -1
        body[mine & (cols >= start + strip)] = fresh
        out.append(replace(region, bodies=(fresh,)))
        fresh += 1
    return body, out, fresh


def paint_spurious(
    frame: Frame,
    rgb: np.ndarray,
    body: np.ndarray,
    taken: np.ndarray,
    targets: Sequence[Target],
    config: CameraConfig,
    rng: np.random.Generator,
    fresh: int,
) -> Target | None:
    """Paint one spurious region with the look of an object of the class, in place.

    A random object of the requested class lends its colour and size; the patch
    goes at a random pixel of the scenery (a rendered surface that is no
    region: floor, table, road), sized as that object would be at the depth
    seen there, over scenery pixels only, and is shaded a little. Returns the
    region, or None if there is no scenery in view or too little of it showed.

    Args:
        frame: The rendered frame (camera pose, depth).
        rgb: The colour image to paint into.
        body: The id image to paint into (-1: nothing rendered).
        taken: Pixels that already belong to a region.
        targets: The objects of the requested class.
        config: The camera.
        rng: The faults' generator.
        fresh: The id of the new region.
    """
    height, width = body.shape
    template = targets[int(rng.integers(len(targets)))]
    scenery = (body >= 0) & ~taken
    free = np.flatnonzero(scenery)
    if not free.size:
        return None
    v, u = divmod(int(free[rng.integers(free.size)]), width)
    shade = float(rng.uniform(0.85, 1.0))
    yaw = float(rng.uniform(-math.pi, math.pi))
    point, depth = _back_project(frame, config, u, v)
    hx, hy, hz = template.spec.half_extents
    downward = frame.basis[0][2] < -0.9  # seen from above: the extents are x and y
    extent = (2 * hx, 2 * hy) if downward else (2 * max(hx, hy), 2 * hz)
    f = focal_px(config.fov_deg, height)
    w_px = int(np.clip(round(extent[0] * f / depth), 3, width // 3))
    h_px = int(np.clip(round(extent[1] * f / depth), 3, height // 3))
    u0, v0 = max(0, u - w_px // 2), max(0, v - h_px // 2)
    patch = np.zeros_like(body, dtype=bool)
    patch[v0 : v0 + h_px, u0 : u0 + w_px] = True
    patch &= scenery
    if patch.sum() < config.min_pixels:
        return None
    colour = np.asarray(template.spec.rgba[:3]) * 255.0 * shade
    rgb[patch] = np.clip(colour, 0, 255).astype(rgb.dtype)
    body[patch] = fresh
    return Target(template.spec, (fresh,), point, yaw)


def _back_project(
    frame: Frame, config: CameraConfig, u: int, v: int
) -> tuple[np.ndarray, float]:
    """Return the world point seen at pixel (u, v) and its axial depth."""
    height, width = frame.depth.shape
    th, tv = tan_half_fovs(config.fov_deg, width, height)
    xn = (2.0 * (u + 0.5) / width - 1.0) * th
    yn = (1.0 - 2.0 * (v + 0.5) / height) * tv
    f, r, up = frame.basis
    ray = f + xn * r + yn * up  # P = eye + z (f + x_n r + y_n u)
    if config.monocular:
        z = -frame.eye[2] / min(float(ray[2]), -1e-9)  # on the ground plane
    else:
        z = float(frame.depth[v, u])
    z = float(np.clip(z, config.near, config.far))
    return frame.eye + z * ray, z

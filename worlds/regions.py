"""Measure regions of an image from its colour and depth pixels, all at once.

Both detectors use :func:`measure`: the oracle on the regions of the renderer's
id buffer, the pixel detector on those its segmenter found. A region is given as
an index per pixel; nothing here knows what a region is of.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from worlds.camera import CameraConfig, Frame
from worlds.geometry import tan_half_fovs


def measure(
    frame: Frame, region: np.ndarray, count: int, config: CameraConfig
) -> dict[str, np.ndarray]:
    """Measure every region at once (no per-pixel Python loops).

    Args:
        frame: The rendered frame (its id buffer is not read).
        region: Region index per pixel, flattened (H·W,), -1 for none.
        count: Number of regions.
        config: The camera that took the frame.

    Returns:
        Arrays indexed by region: ``pixels``, ``rgb`` (mean), ``centroid``
        (world, m), ``depth`` (mean), ``bbox`` (u0, v0, u1, v1), ``moments``
        (xx, yy, xy of world x, y), ``white`` (label-coloured pixel count),
        ``low`` and ``high`` (lowest and highest world z of its points, m).
    """
    h, w = frame.depth.shape
    sel = np.flatnonzero(region >= 0)
    idx = region[sel]
    pixels = np.bincount(idx, minlength=count).astype(float)
    safe = np.maximum(pixels, 1.0)
    rgb = frame.rgb.reshape(-1, 3)[sel].astype(float)
    mean_rgb = (
        np.stack(
            [np.bincount(idx, rgb[:, k], minlength=count) for k in range(3)], axis=1
        )
        / safe[:, None]
    )
    # Back-project each pixel: P = eye + z (f + x_n tan(h/2) r + y_n tan(v/2) u).
    th, tv = tan_half_fovs(config.fov_deg, w, h)
    v_px, u_px = np.divmod(sel, w)
    xn = (2.0 * (u_px + 0.5) / w - 1.0) * th
    yn = (1.0 - 2.0 * (v_px + 0.5) / h) * tv
    f, r, up = frame.basis
    rays = f + xn[:, None] * r + yn[:, None] * up  # unit forward component
    if config.monocular:
        # Flat-ground assumption: eye_z + t ray_z = 0, t is also the axial depth.
        down = np.minimum(rays[:, 2], -1e-9)
        z = -frame.eye[2] / down
    else:
        z = frame.depth.ravel()[sel]
    pts = frame.eye + z[:, None] * rays
    if config.top_surface is not None:
        # Keep each region's top face only (within the tolerance of its highest
        # point): seen from above, its centroid is the axis of an upright object.
        top = np.full(count, -np.inf)
        np.maximum.at(top, idx, pts[:, 2])
        keep = pts[:, 2] >= top[idx] - config.top_surface
        c_idx, c_pts = idx[keep], pts[keep]
    else:
        c_idx, c_pts = idx, pts
    c_safe = np.maximum(np.bincount(c_idx, minlength=count), 1.0)
    centroid = (
        np.stack(
            [np.bincount(c_idx, c_pts[:, k], minlength=count) for k in range(3)],
            axis=1,
        )
        / c_safe[:, None]
    )  # c = Σ P / n
    dx = c_pts[:, 0] - centroid[c_idx, 0]
    dy = c_pts[:, 1] - centroid[c_idx, 1]
    moments = (
        np.stack(
            [
                np.bincount(c_idx, a, minlength=count)
                for a in (dx * dx, dy * dy, dx * dy)
            ],
            axis=1,
        )
        / c_safe[:, None]
    )  # second central moments of the measured surface in x, y
    mean_depth = np.bincount(idx, z, minlength=count) / safe
    bbox = _boxes(idx, u_px, v_px, count, w, h)
    hi, lo = rgb.max(axis=1), rgb.min(axis=1)
    is_white = (hi > 150.0) & (
        hi - lo < 0.2 * hi
    )  # bright and unsaturated (V > 0.6, S < 0.2)
    white = np.bincount(idx, is_white.astype(float), minlength=count)
    low = np.full(count, np.inf)
    high = np.full(count, -np.inf)
    np.minimum.at(low, idx, pts[:, 2])
    np.maximum.at(high, idx, pts[:, 2])
    return {
        "low": low,
        "high": high,
        "pixels": pixels,
        "rgb": mean_rgb,
        "centroid": centroid,
        "depth": mean_depth,
        "bbox": bbox,
        "moments": moments,
        "white": white,
    }


def _boxes(
    idx: np.ndarray, u: np.ndarray, v: np.ndarray, count: int, w: int, h: int
) -> np.ndarray:
    """Return each region's pixel box (u0, v0, u1, v1) from its pixels' columns, rows.

    Presence counts per (region, column) and per (region, row), all at once.
    """
    cols = np.bincount(idx * w + u, minlength=count * w).reshape(count, w) > 0
    rows = np.bincount(idx * h + v, minlength=count * h).reshape(count, h) > 0
    bbox = np.zeros((count, 4), dtype=int)
    bbox[:, 0] = cols.argmax(axis=1)
    bbox[:, 2] = w - 1 - cols[:, ::-1].argmax(axis=1)
    bbox[:, 1] = rows.argmax(axis=1)
    bbox[:, 3] = h - 1 - rows[:, ::-1].argmax(axis=1)
    return bbox


def summarise(
    labels: np.ndarray,
    count: int,
    rgb: np.ndarray,
    depth: np.ndarray,
    height_z: np.ndarray,
) -> dict[str, np.ndarray]:
    """Summarise every region cheaply, for the classifier: all regions at once.

    Pixel counts and boxes are exact; the means (colour, depth), the share of
    label-white pixels and the lowest and highest point are taken over every
    ``stride``-th pixel in both directions, the stride keeping about 320×240
    samples (1 up to that size, 2 at 640×480).

    Args:
        labels: Region index per pixel (H×W), -1 for none.
        count: Number of regions.
        rgb: Colour image (H×W×3).
        depth: Axial depth (H×W, m).
        height_z: World height of each pixel's point (H×W, m).

    Returns:
        Arrays indexed by region: ``pixels``, ``rgb`` (mean), ``depth`` (mean),
        ``bbox`` (u0, v0, u1, v1), ``white`` (label-white pixels, scaled to
        the full image), ``low`` and ``high`` (m).
    """
    h, w = labels.shape
    pixels = np.bincount((labels + 1).ravel(), minlength=count + 1)[1:].astype(float)
    bbox = np.zeros((count, 4), dtype=int)
    for k, found in enumerate(ndimage.find_objects(labels + 1, max_label=count)):
        if found is not None:
            rows, cols = found
            bbox[k] = (cols.start, rows.start, cols.stop - 1, rows.stop - 1)
    stride = max(1, round(w / 320))
    sub = labels[::stride, ::stride].ravel()
    sel = np.flatnonzero(sub >= 0)
    idx = sub[sel]
    n = np.maximum(np.bincount(idx, minlength=count).astype(float), 1.0)
    colour = rgb[::stride, ::stride].reshape(-1, 3)[sel].astype(np.float32)
    mean_rgb = (
        np.stack(
            [np.bincount(idx, colour[:, k], minlength=count) for k in range(3)], axis=1
        )
        / n[:, None]
    )
    mean_depth = (
        np.bincount(idx, depth[::stride, ::stride].ravel()[sel], minlength=count) / n
    )
    hi, lo = colour.max(axis=1), colour.min(axis=1)
    is_white = (hi > 150.0) & (hi - lo < 0.2 * hi)  # bright and unsaturated
    white = np.bincount(idx, is_white, minlength=count) / n * pixels
    zs = height_z[::stride, ::stride].ravel()[sel]
    low = np.full(count, np.inf)
    high = np.full(count, -np.inf)
    np.minimum.at(low, idx, zs)
    np.maximum.at(high, idx, zs)
    return {
        "pixels": pixels,
        "rgb": mean_rgb,
        "depth": mean_depth,
        "bbox": bbox,
        "white": white,
        "low": low,
        "high": high,
    }

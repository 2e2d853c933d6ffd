"""Measure regions of an image from its colour and depth pixels, all at once.

Both detectors use :func:`measure`: the oracle on the regions of the renderer's
id buffer, the pixel detector on those its segmenter found. A region is given as
an index per pixel; nothing here knows what a region is of.
"""

from __future__ import annotations

import numpy as np

from worlds.camera import CameraConfig, Frame
from worlds.geometry import tan_half_fovs
from worlds.segmentation import Segmentation

#: The top face of a region: its points at most this far below its highest (m).
TOP_FACE = 0.02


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
        (xx, yy, xy of world x, y), ``top_moments`` (the same of the points
        within :data:`TOP_FACE` of its highest point; ``top_pixels`` their
        count), ``white`` (label-coloured pixel count),
        ``low`` and ``high`` (lowest and highest world z of its points, m).
    """
    h, w = frame.depth.shape
    sel = np.flatnonzero(region >= 0)
    idx = region[sel]
    pixels = np.bincount(idx, minlength=count).astype(float)
    safe = np.maximum(pixels, 1.0)
    picked = frame.rgb.reshape(-1, 3)[sel]
    r, g, b = (picked[:, k].astype(np.float64) for k in range(3))
    mean_rgb = (
        np.stack([np.bincount(idx, c, minlength=count) for c in (r, g, b)], axis=1)
        / safe[:, None]
    )
    # Back-project each pixel: P = eye + z (f + x_n tan(h/2) r + y_n tan(v/2) u).
    # The ray is a column term plus a row term: two table look-ups a coordinate.
    th, tv = tan_half_fovs(config.fov_deg, w, h)
    v_px, u_px = np.divmod(sel, w)
    xn = (2.0 * (np.arange(w) + 0.5) / w - 1.0) * th
    yn = (1.0 - 2.0 * (np.arange(h) + 0.5) / h) * tv
    f, right, up = frame.basis
    rays = [
        (f[k] + xn * right[k])[u_px] + (yn * up[k])[v_px] for k in range(3)
    ]  # unit forward component
    if config.monocular:
        # Flat-ground assumption: eye_z + t ray_z = 0, t is also the axial depth.
        z = -frame.eye[2] / np.minimum(rays[2], -1e-9)
    else:
        z = frame.depth.reshape(-1)[sel]
    pts = [frame.eye[k] + z * rays[k] for k in range(3)]
    top = np.full(count, -np.inf)
    np.maximum.at(top, idx, pts[2])
    on_top = pts[2] >= top[idx] - (config.top_surface or TOP_FACE)
    if config.top_surface is not None:
        # Keep each region's top face only (within the tolerance of its highest
        # point): seen from above, its centroid is the axis of an upright object.
        c_idx, c_pts = idx[on_top], [c[on_top] for c in pts]
    else:
        c_idx, c_pts = idx, pts
    c_safe = np.maximum(np.bincount(c_idx, minlength=count), 1.0)
    centroid = (
        np.stack([np.bincount(c_idx, c, minlength=count) for c in c_pts], axis=1)
        / c_safe[:, None]
    )  # c = Σ P / n
    # Second central moments of the measured surface in x, y.
    moments, _ = _moments_xy(c_idx, c_pts[0], c_pts[1], count)
    # The same of the top face: a box's top shows its footprint undistorted.
    top_moments, top_pixels = _moments_xy(
        idx[on_top], pts[0][on_top], pts[1][on_top], count
    )
    mean_depth = np.bincount(idx, z, minlength=count) / safe
    bbox = _boxes(idx, u_px, v_px, count, w, h)
    hi = np.maximum(np.maximum(r, g), b)
    lo = np.minimum(np.minimum(r, g), b)
    is_white = (hi > 150.0) & (
        hi - lo < 0.2 * hi
    )  # bright and unsaturated (V > 0.6, S < 0.2)
    white = np.bincount(idx, is_white.astype(float), minlength=count)
    low = np.full(count, np.inf)
    high = np.full(count, -np.inf)
    np.minimum.at(low, idx, pts[2])
    np.maximum.at(high, idx, pts[2])
    return {
        "low": low,
        "high": high,
        "pixels": pixels,
        "rgb": mean_rgb,
        "centroid": centroid,
        "depth": mean_depth,
        "bbox": bbox,
        "moments": moments,
        "top_moments": top_moments,
        "top_pixels": top_pixels,
        "white": white,
    }


def _moments_xy(
    idx: np.ndarray, x: np.ndarray, y: np.ndarray, count: int
) -> tuple[np.ndarray, np.ndarray]:
    """Return each region's second central moments (xx, yy, xy) and point count.

    >>> m, n = _moments_xy(np.array([0, 0]), np.array([0.0, 2.0]), np.zeros(2), 1)
    >>> m.tolist(), n.tolist()
    ([[1.0, 0.0, 0.0]], [2.0])
    """
    n = np.bincount(idx, minlength=count).astype(float)
    safe = np.maximum(n, 1.0)
    dx = x - np.bincount(idx, x, minlength=count)[idx] / safe[idx]
    dy = y - np.bincount(idx, y, minlength=count)[idx] / safe[idx]
    moments = np.stack(
        [np.bincount(idx, a, minlength=count) for a in (dx * dx, dy * dy, dx * dy)],
        axis=1,
    )
    return moments / safe[:, None], n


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


def summarise(seg: Segmentation, rgb: np.ndarray) -> dict[str, np.ndarray]:
    """Summarise every region cheaply, for the classifier: all regions at once.

    Pixel counts and boxes are the segmentation's (exact); the means (colour,
    depth), the share of label-white pixels and the lowest and highest point
    are taken over every ``stride``-th pixel in both directions, the stride
    keeping about 320×240 samples (1 up to that size, 2 at 640×480).

    Args:
        seg: The regions (labels, depth and heights per pixel, counts, boxes).
        rgb: Colour image (H×W×3).

    Returns:
        Arrays indexed by region: ``pixels``, ``rgb`` (mean), ``depth`` (mean),
        ``bbox`` (u0, v0, u1, v1), ``white`` (label-white pixels, scaled to
        the full image), ``low`` and ``high`` (m).
    """
    labels, count = seg.labels, seg.count
    h, w = labels.shape
    pixels = seg.pixels.astype(float)
    stride = max(1, round(w / 320))
    sub = labels[::stride, ::stride].ravel()
    sel = np.flatnonzero(sub >= 0)
    idx = sub[sel]
    n = np.maximum(np.bincount(idx, minlength=count).astype(float), 1.0)
    # One contiguous plane per channel: a maximum over three planes is far
    # cheaper than over an axis of length three, and bincount is given the
    # float64 weights it sums in (float32 ones take a slow conversion).
    channels = [
        rgb[::stride, ::stride, k].ravel()[sel].astype(np.float32) for k in range(3)
    ]
    mean_rgb = (
        np.stack(
            [np.bincount(idx, c.astype(np.float64), minlength=count) for c in channels],
            axis=1,
        )
        / n[:, None]
    )
    zs = seg.depth[::stride, ::stride].ravel()[sel].astype(np.float64)
    mean_depth = np.bincount(idx, zs, minlength=count) / n
    r, g, b = channels
    hi = np.maximum(np.maximum(r, g), b)
    lo = np.minimum(np.minimum(r, g), b)
    is_white = (hi > 150.0) & (hi - lo < 0.2 * hi)  # bright and unsaturated
    white = np.bincount(idx, is_white, minlength=count) / n * pixels
    heights = seg.heights[::stride, ::stride].ravel()[sel]
    low = np.full(count, np.inf)
    high = np.full(count, -np.inf)
    np.minimum.at(low, idx, heights)
    np.maximum.at(high, idx, heights)
    return {
        "pixels": pixels,
        "rgb": mean_rgb,
        "depth": mean_depth,
        "bbox": seg.bbox.astype(int),
        "white": white,
        "low": low,
        "high": high,
    }

"""Segment a rendered image into regions from its depth and colour pixels alone.

The segmenter never sees the renderer's object-id buffer. Two neighbouring
pixels are cut apart where one of three things happens between them:

- **a depth discontinuity**: their back-projected points lie farther apart than
  a surface seen at that depth can put neighbouring pixels (``depth_jump``
  times the pixel's footprint ``z / f``);
- **a concave crease**: the surface normals on either side turn toward each
  other (``(n_a − n_b) · (P_a − P_b) < 0`` by more than ``crease``), as where a
  box stands on the floor or a cup on a table. Convex creases (the edges
  between a box's faces) are not cut, so a box stays one region (the
  local-convexity criterion of LCCP segmentation, Stein et al., CVPR 2014);
- **a colour edge**: their chroma (saturation-weighted hue vector) differs by
  more than ``chroma``, or their brightness by more than a factor
  ``brightness``. Shading changes the brightness of a box's faces by less
  than that; a white label on a black case is inside one region because the
  convex crease joins them and the label is only as bright as the threshold.

A cut pixel is the farther of the two (so the nearer object keeps its whole
silhouette; a thin object in front stays whole). A region enclosed by one other
at the same depth all around is a marking on it (a label a few millimetres
proud of its face) and is merged into it. Connected components of the
uncut pixels are found with OpenCV (``cv2.connectedComponents``, C++, about a
millisecond at 640×480), then every cut pixel joins the neighbouring
region it is closest to in depth and colour (two passes), so a region keeps its
boundary pixels. A monocular camera has no depth: colour alone cuts.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import cv2
import numpy as np
from scipy import ndimage

from worlds.geometry import focal_px, tan_half_fovs


@dataclass(frozen=True, slots=True)
class SegmenterConfig:
    """Thresholds of the segmenter.

    Attributes:
        depth_jump: A depth discontinuity: neighbouring points farther apart
            than this many pixel footprints (``z / f``).
        crease: A concave crease: ``(n_a − n_b) · (P_a − P_b) / |P_a − P_b|``
            below minus this (0 = any concave turn; 0.3 ≈ a 35° turn).
        chroma: A colour edge: chroma vectors farther apart than this.
        brightness: A colour edge: brightness ratio above this.
        min_pixels: Regions smaller than this are dropped.

    Raises:
        ValueError: If a threshold is not positive and finite.
    """

    depth_jump: float = 6.0
    crease: float = 0.5
    chroma: float = 0.12
    brightness: float = 2.2
    min_pixels: int = 12

    def __post_init__(self) -> None:
        for name in ("depth_jump", "crease", "chroma", "brightness"):
            value = getattr(self, name)
            if not math.isfinite(value) or value <= 0.0:
                raise ValueError(f"segmenter {name} must be > 0, got {value}")
        if self.brightness <= 1.0:
            raise ValueError(f"segmenter brightness must be > 1, got {self.brightness}")
        if self.min_pixels < 1:
            raise ValueError(f"segmenter min_pixels must be >= 1: {self.min_pixels}")


@dataclass(frozen=True, slots=True, eq=False)
class Segmentation:
    """Regions of one image.

    Attributes:
        labels: Region index per pixel (H×W, int32), -1 for no region (sky,
            cut pixels left over, regions too small).
        count: Number of regions (indices 0 .. count - 1).
        depth: Axial depth per pixel (H×W, m): the rendered depth, or for a
            monocular camera where the pixel's ray meets the ground.
        heights: World height of each pixel's point (H×W, m; 0 on the ground
            plane of a monocular camera).
        pixels: Each region's pixel count (``count``,).
        bbox: Each region's pixel box ``(u0, v0, u1, v1)`` (``count`` × 4).
    """

    labels: np.ndarray
    count: int
    depth: np.ndarray
    heights: np.ndarray
    pixels: np.ndarray
    bbox: np.ndarray


@functools.lru_cache(maxsize=16)
def ray_grid(width: int, height: int, fov_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Return each pixel's normalised image coordinates ``(x_n, y_n)`` (H×W each).

    A pixel's ray is ``f + x_n r + y_n u`` in the camera basis (forward, right,
    up), so its point at axial depth ``z`` is ``eye + z (f + x_n r + y_n u)``.

    >>> xn, yn = ray_grid(4, 2, 90.0)
    >>> xn.shape, round(float(yn[0, 0]), 6), round(float(yn[1, 0]), 6)
    ((2, 4), 0.5, -0.5)
    """
    th, tv = tan_half_fovs(fov_deg, width, height)
    u = (2.0 * (np.arange(width) + 0.5) / width - 1.0) * th
    v = (1.0 - 2.0 * (np.arange(height) + 0.5) / height) * tv
    xn, yn = (g.astype(np.float32) for g in np.meshgrid(u, v))
    xn.setflags(write=False)
    yn.setflags(write=False)
    return xn, yn


def ground_depth(
    eye: np.ndarray, basis: np.ndarray, shape: tuple[int, int], fov_deg: float
) -> np.ndarray:
    """Return the axial depth at which each pixel's ray meets the ground (``z = 0``).

    A monocular camera's only depth: it places every pixel on the ground.
    """
    height, width = shape
    xn, yn = ray_grid(width, height, fov_deg)
    f, r, up = basis
    down = np.minimum(f[2] + xn * r[2] + yn * up[2], -1e-9)
    return (-float(eye[2]) / down).astype(np.float32)  # eye_z + t ray_z = 0


def _chroma(
    rgb: np.ndarray, brightness: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Return the two chroma planes and (if asked) the log brightness (H×W each).

    Computed in place on a few float32 planes: every image-sized temporary is
    memory the allocator must fault in again on the next frame.
    """
    r, g, b = cv2.split(np.ascontiguousarray(rgb))  # three contiguous planes
    hi = np.maximum(np.maximum(r, g), b)
    lo = np.minimum(np.minimum(r, g), b)
    hi_f = hi.astype(np.float32)
    scale = np.maximum(hi_f, 1.0)
    np.divide(1.0, scale, out=scale)
    # Opponent axes scaled by saturation: a grey of any brightness is (0, 0).
    weight = np.subtract(hi, lo, dtype=np.float32)
    weight *= scale
    weight *= 4.0
    np.minimum(weight, 1.0, out=weight)
    weight *= scale
    o1 = np.subtract(r, g, dtype=np.float32)
    o1 *= weight
    o2 = np.add(r, g, dtype=np.float32)
    o2 -= 2.0 * b.astype(np.float32)
    weight /= 1.7320508
    o2 *= weight
    log_b = None
    if brightness:
        log_b = np.log(np.maximum(hi_f, 1.0, out=hi_f), out=hi_f)
    return o1, o2, log_b


def _pair(axis: int, lo: int | None, hi: int | None) -> tuple[slice, ...]:
    """Return the slice of an H×W array shifted along an image axis."""
    s = [slice(None), slice(None)]
    s[axis] = slice(lo, hi)
    return tuple(s)


def _slope(z: np.ndarray, height_z: np.ndarray, focal: float) -> np.ndarray:
    """Return how steeply the surface rises per pixel footprint, up the image.

    ``|Z(v - 1) − Z(v + 1)| / (2 z / f)`` with ``Z`` the world height of each
    pixel's point: 0 on a horizontal surface (floor, table top), about 1 on a
    vertical one (a box's side).
    """
    rise = np.empty_like(height_z)
    np.subtract(height_z[:-2], height_z[2:], out=rise[1:-1])
    np.abs(rise, out=rise)
    rise[0], rise[-1] = rise[1], rise[-2]
    rise *= 0.5 * focal
    rise /= np.maximum(z, 1e-6)
    return rise


def _cuts(
    z: np.ndarray,
    rgb: np.ndarray,
    config: SegmenterConfig,
    focal: float,
    monocular: bool,
    height_z: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Return the cut masks between horizontal and vertical neighbours.

    ``cut_h[v, u]`` is True when pixels (v, u) and (v, u + 1) are cut apart,
    ``cut_v[v, u]`` when (v, u) and (v + 1, u) are. With depth, geometry and
    chroma cut; without (monocular), chroma and brightness.

    Geometry is read from the inverse depth ``w = 1 / z``, which is affine in
    the image coordinates on any plane: a jump in ``w`` beyond ``depth_jump``
    pixel footprints is a discontinuity, and a positive kink (second
    difference) in ``w`` is a concave crease, a negative one a convex crease.
    A crease the scan line runs along (an upright face beside the floor it
    stands on, seen side by side in one row) shows no kink: a pair of a flat
    and an upright pixel (:func:`_slope`) that is not convex is cut too.
    """
    o1, o2, log_b = _chroma(rgb, monocular)
    chroma2 = config.chroma * config.chroma
    w = np.maximum(z, 1e-6)
    np.divide(1.0, w, out=w)
    step = 1.0 / focal  # one pixel's angle
    jump = config.depth_jump * step
    crease = config.crease * step
    flat = upright = None
    if height_z is not None:
        slope = _slope(z, height_z, focal)
        flat, upright = slope < 0.3, slope > 0.6
    out = []
    for axis in (1, 0):
        a, b = _pair(axis, None, -1), _pair(axis, 1, None)
        d1 = np.subtract(o1[a], o1[b])
        d1 *= d1
        d2 = np.subtract(o2[a], o2[b])
        d2 *= d2
        d1 += d2
        cut = d1 > chroma2
        if log_b is not None:
            np.subtract(log_b[a], log_b[b], out=d1)
            cut |= np.abs(d1, out=d1) > math.log(config.brightness)
            out.append(cut)
            continue
        wa, wb = w[a], w[b]
        near = np.maximum(wa, wb, out=d2)
        np.subtract(wa, wb, out=d1)
        cut |= np.abs(d1, out=d1) > np.multiply(near, jump)  # |Δw| / w > k / f
        # Kink across the pair (k, k + 1): slope right of it minus slope left.
        n = z.shape[axis]
        inner = _pair(axis, 1, n - 2)
        kink = d1[inner]  # d1's buffer, reused
        np.subtract(w[_pair(axis, 3, n)], w[_pair(axis, 2, n - 1)], out=kink)
        kink -= np.subtract(w[_pair(axis, 1, n - 2)], w[_pair(axis, 0, n - 3)])
        bound = near[inner] * crease
        cut[inner] |= kink > bound
        if flat is not None and upright is not None:
            mixed = (flat[a] & upright[b]) | (upright[a] & flat[b])
            np.negative(bound, out=bound)
            cut[inner] |= mixed[inner] & (kink > bound)
        out.append(cut)
    return out[0], out[1]


def point_heights(
    eye: np.ndarray, basis: np.ndarray, z: np.ndarray, fov_deg: float
) -> np.ndarray:
    """Return the world height of each pixel's point at axial depth ``z`` (H×W, m).

    ``Z = eye_z + z (f_z + x_n r_z + y_n u_z)``; the ray's vertical component is
    a column term plus a row term, so it is one broadcast sum, not three
    image-sized products.
    """
    height, width = z.shape
    xn, yn = ray_grid(width, height, fov_deg)
    f, r, up = basis
    ray_z = (f[2] + xn[0] * r[2])[None, :] + (yn[:, 0] * up[2])[:, None]
    ray_z *= z
    ray_z += float(eye[2])
    return ray_z


def segment(
    rgb: np.ndarray,
    depth: np.ndarray,
    eye: np.ndarray,
    basis: np.ndarray,
    fov_deg: float,
    far: float,
    *,
    monocular: bool = False,
    config: SegmenterConfig | None = None,
) -> Segmentation:
    """Segment one image into regions (see the module docstring).

    Args:
        rgb: Colour image (H×W×3, uint8).
        depth: Axial depth per pixel (H×W, m); ignored when ``monocular``.
        eye: Camera centre (world frame).
        basis: Rows forward, right, up (world frame).
        fov_deg: Vertical field of view (degrees).
        far: Far clipping distance: pixels at it show nothing (sky).
        monocular: No depth: colour alone cuts; points lie on the ground.
        config: Thresholds (default :class:`SegmenterConfig`).

    Returns:
        The regions and the depth they were cut by.
    """
    config = config or SegmenterConfig()
    height, width = depth.shape
    height_z = None
    if monocular:
        z = ground_depth(eye, basis, depth.shape, fov_deg)
    else:
        z = depth.astype(np.float32)
        height_z = point_heights(eye, basis, z, fov_deg)
    cut_h, cut_v = _cuts(z, rgb, config, focal_px(fov_deg, height), monocular, height_z)
    edge = np.zeros((height, width), dtype=bool)
    # The farther pixel of a cut pair is the cut one.
    far_h = z[:, 1:] >= z[:, :-1]
    edge[:, 1:] |= cut_h & far_h
    edge[:, :-1] |= cut_h & ~far_h
    far_v = z[1:] >= z[:-1]
    edge[1:] |= cut_v & far_v
    edge[:-1] |= cut_v & ~far_v
    sky = depth >= 0.999 * far if not monocular else np.zeros_like(edge)
    keep = (~edge & ~sky).view(np.uint8)
    count, components = cv2.connectedComponents(keep, connectivity=4, ltype=cv2.CV_32S)
    labels = np.asarray(components, dtype=np.int32)  # no copy: already int32
    labels -= 1  # background (cut or sky) becomes -1
    labels[sky] = -2  # never filled
    _fill_cut_pixels(labels, z, rgb)
    # Components are numbered 1 .. count - 1 (the label + 1); 0 is no region.
    target = np.arange(count)
    if not monocular:  # without depth every region is at the ground's
        target = _markings(labels, z, count)
    area = np.bincount((labels + 2).ravel(), minlength=count + 1)[1:]
    area[0] = 0
    sizes = np.bincount(target, area, minlength=count)  # after the merge
    kept = np.flatnonzero(sizes >= config.min_pixels)
    kept = kept[kept > 0]
    renumber = np.full(count, -1, dtype=np.int32)
    renumber[kept] = np.arange(kept.size, dtype=np.int32)
    # Index by label + 2: sky (-2) and unlabelled (-1) are no region.
    lut = np.concatenate([np.array([-1], dtype=np.int32), renumber[target]])
    labels = lut.take(labels + 2)
    bbox = np.zeros((kept.size, 4), dtype=int)
    for k, (rows, cols) in enumerate(ndimage.find_objects(labels + 1, kept.size)):
        bbox[k] = (cols.start, rows.start, cols.stop - 1, rows.stop - 1)
    if height_z is None:
        height_z = np.zeros_like(z)
    return Segmentation(labels, int(kept.size), z, height_z, sizes[kept], bbox)


def _fill_cut_pixels(labels: np.ndarray, z: np.ndarray, rgb: np.ndarray) -> None:
    """Give each unlabelled pixel (-1) the label of its most similar 4-neighbour.

    Two passes, so a cut line two pixels wide is filled too; similarity is the
    relative depth difference plus the colour difference. Only the cut pixels
    and their neighbours are read.
    """
    h, w = labels.shape
    flat = labels.reshape(-1)  # a view: labels is C-contiguous
    zf = z.reshape(-1)
    colour = rgb.reshape(-1, 3)
    idx = np.flatnonzero(flat == -1)
    for _ in range(2):
        if not idx.size:
            return
        u = idx % w
        zi = np.maximum(zf[idx], 1e-6)
        ci = colour[idx].astype(np.int16)
        best = np.full(idx.size, np.inf, dtype=np.float32)
        choice = np.full(idx.size, -1, dtype=np.int32)
        for offset, ok in (
            (1, u < w - 1),
            (-1, u > 0),
            (w, idx < h * w - w),
            (-w, idx >= w),
        ):
            j = np.where(ok, idx + offset, idx)
            lab = flat[j]
            cost = np.abs(zf[j] - zi) / zi
            d = np.abs(colour[j].astype(np.int16) - ci)
            cost += (d[:, 0] + d[:, 1] + d[:, 2]) * (1.0 / 255.0)
            better = ok & (lab >= 0) & (cost < best)
            best[better] = cost[better]
            choice[better] = lab[better]
        flat[idx] = choice
        idx = idx[choice < 0]  # still unlabelled: the second pass's


def outline_pairs(labels: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """Return the neighbouring pixel pairs of different labels, per direction.

    Two pairs of flat-index arrays: each pixel and its right neighbour, each
    pixel and the one below, where the two labels differ (an outline). Found
    on the flattened image, so every array is contiguous.

    >>> [(a.tolist(), b.tolist()) for a, b in outline_pairs(np.array([[0, 1], [0, 0]]))]
    [([0], [1]), ([1], [3])]
    """
    h, w = labels.shape
    flat = labels.reshape(-1)
    across = flat[:-1] != flat[1:]
    across[w - 1 :: w] = False  # a row's last pixel has no right neighbour
    right = np.flatnonzero(across)
    down = np.flatnonzero(flat[:-w] != flat[w:])
    return [(right, right + 1), (down, down + w)]


#: A region enclosed by one other whose outline lies within this share of its
#: depth everywhere is a marking on that surface (a label on a case).
MARKING_DEPTH = 0.02


def _markings(labels: np.ndarray, z: np.ndarray, count: int) -> np.ndarray:
    """Return the component each component merges into (itself unless a marking).

    A marking (a label, a sticker) is a region whose whole outline borders one
    single other region at the same depth (within :data:`MARKING_DEPTH`): no
    occluding edge anywhere around it. An object in front of a surface has
    one (a depth jump along its top at least); a label does not, though a cut
    may separate it (it stands a few millimetres proud of its face).

    Args:
        labels: Component label per pixel (H×W): ``k - 1`` for component k,
            -1 unlabelled, -2 sky.
        z: Axial depth per pixel.
        count: Number of components, with the background (0).

    Returns:
        An array (``count``,): component -> the component it joins.
    """
    offset = labels + 1  # -2 (sky) -> -1, -1 -> 0, component k -> k
    lowest = np.full(count, count, dtype=np.int64)  # neighbours seen, min / max
    highest = np.full(count, -1, dtype=np.int64)
    stepped = np.zeros(count, dtype=bool)
    zf = z.reshape(-1)
    for at, other in outline_pairs(offset):
        la, lb = offset.reshape(-1)[at], offset.reshape(-1)[other]
        za, zb = zf[at], zf[other]
        step = np.abs(za - zb) > MARKING_DEPTH * np.minimum(za, zb)
        for own, nb in ((la, lb), (lb, la)):
            valid = own > 0
            own, nb, far = own[valid], nb[valid], step[valid]
            np.logical_or.at(stepped, own, far | (nb <= 0))
            np.minimum.at(lowest, own, nb)
            np.maximum.at(highest, own, nb)
    # Border regions are not enclosed: the image edge is part of their outline.
    for border in (offset[0], offset[-1], offset[:, 0], offset[:, -1]):
        stepped[border[border > 0]] = True
    marking = (highest > 0) & (lowest == highest) & ~stepped
    marking[0] = False
    target = np.arange(count)
    target[marking] = highest[marking]
    # A marking on a marking goes to the surface under both.
    for _ in range(3):
        target = target[target]
    return target

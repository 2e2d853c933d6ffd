"""Pose maths on SE(2) and SE(3) with Jacobians and first-order covariance propagation.

Conventions (radians inside; degrees only at the CLI/experiment boundary):

* **SE(2)** poses are vectors ``[x, y, theta]`` (metres, radians); their covariance
  is on that vector, with ``theta`` wrapped to ``(-pi, pi]``. Composition and
  inversion are the Smith-Self-Cheeseman operators ``a ⊕ b`` and ``⊖a``.
* **SE(3)** poses are 4x4 homogeneous matrices; their covariance is on a *left*
  perturbation ``xi = (rho, phi)`` in se(3): ``T = exp(xi^) T_mean`` (translation part
  first). With this convention composition and inversion propagate exactly linearly
  through adjoints (Barfoot & Furgale 2014), so first-order propagation is all we need.
  The SE(3) functions live in ``anchoring.poses_se3``.

Every SE(2) function broadcasts over leading axes (``(..., 3)`` poses, ``(..., 3, 3)``
Jacobians), so the Monte Carlo simulation and the benchmark run vectorised; the SE(3)
functions broadcast over leading axes of ``(..., 4, 4)`` matrices the same way.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum

import numpy as np

from anchoring.poses_se3 import (
    check_se3,
    se3_compose,
    se3_difference,
    se3_inverse,
    se3_relative,
    se3_retract,
)

#: A result with two Jacobians: ``(value, d value/d first, d value/d second)``.
Jacobians3 = tuple[np.ndarray, np.ndarray, np.ndarray]

#: Tolerance for symmetry and orthonormality checks, relative to the entries' size.
SYMMETRY_TOL = 1e-9


def wrap_angle(theta: np.ndarray | float) -> np.ndarray:
    """Wrap angles in radians to ``(-pi, pi]``.

    Args:
        theta: Angles in radians (any shape).

    Returns:
        The wrapped angles, same shape.

    >>> float(wrap_angle(3 * np.pi / 2))
    -1.5707963267948966
    """
    theta = np.asarray(theta, dtype=float)
    wrapped = np.mod(theta + np.pi, 2.0 * np.pi) - np.pi
    # mod maps +pi to -pi; keep +pi so that wrap_angle(pi) == pi.
    return np.where(wrapped == -np.pi, np.pi, wrapped)


def se2_compose(a: np.ndarray, b: np.ndarray) -> Jacobians3:
    """Compose two SE(2) poses ``c = a ⊕ b`` and return the Jacobians.

    Args:
        a: Pose(s) ``[x, y, theta]`` of frame b in the world, shape ``(..., 3)``.
        b: Pose(s) expressed in frame ``a``, shape ``(..., 3)``.

    Returns:
        ``(c, J_a, J_b)``: the composed pose ``(..., 3)`` and ``dc/da``, ``dc/db``
        ``(..., 3, 3)``.

    >>> c, ja, jb = se2_compose(np.array([1.0, 0.0, np.pi / 2]), np.array([1.0, 0, 0]))
    >>> np.round(c, 6).tolist()
    [1.0, 1.0, 1.570796]
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    cos, sin = np.cos(a[..., 2]), np.sin(a[..., 2])
    bx, by = b[..., 0], b[..., 1]
    dx = cos * bx - sin * by  # R(θa) b_xy, x component
    dy = sin * bx + cos * by  # R(θa) b_xy, y component
    theta = wrap_angle(a[..., 2] + b[..., 2])
    c = np.stack([a[..., 0] + dx, a[..., 1] + dy, theta], -1)
    shape = np.broadcast_shapes(a.shape, b.shape)[:-1] + (3, 3)
    ja = np.zeros(shape)
    ja[..., 0, 0] = 1.0
    ja[..., 1, 1] = 1.0
    ja[..., 2, 2] = 1.0
    ja[..., 0, 2] = -dy  # ∂cx/∂θa = −(sinθ bx + cosθ by): the rotation lever arm
    ja[..., 1, 2] = dx  # ∂cy/∂θa = cosθ bx − sinθ by
    jb = np.zeros(shape)
    jb[..., 0, 0] = cos  # ∂c_xy/∂b_xy = R(θa)
    jb[..., 0, 1] = -sin
    jb[..., 1, 0] = sin
    jb[..., 1, 1] = cos
    jb[..., 2, 2] = 1.0
    return c, ja, jb


def se2_inverse(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Invert an SE(2) pose ``⊖a`` and return the Jacobian.

    Args:
        a: Pose(s) ``[x, y, theta]``, shape ``(..., 3)``.

    Returns:
        ``(inv, J)`` with ``a ⊕ inv = identity`` and ``J = d inv / d a``.

    >>> inv, _ = se2_inverse(np.array([1.0, 2.0, 0.0]))
    >>> inv.tolist()
    [-1.0, -2.0, 0.0]
    """
    a = np.asarray(a, dtype=float)
    x, y = a[..., 0], a[..., 1]
    cos, sin = np.cos(a[..., 2]), np.sin(a[..., 2])
    inv = np.stack([-cos * x - sin * y, sin * x - cos * y, wrap_angle(-a[..., 2])], -1)
    jac = np.zeros(a.shape[:-1] + (3, 3))
    jac[..., 0, 0] = -cos  # x' = −cosθ x − sinθ y
    jac[..., 0, 1] = -sin
    jac[..., 0, 2] = sin * x - cos * y
    jac[..., 1, 0] = sin  # y' = sinθ x − cosθ y
    jac[..., 1, 1] = -cos
    jac[..., 1, 2] = cos * x + sin * y
    jac[..., 2, 2] = -1.0  # θ' = −θ
    return inv, jac


def se2_compose_gaussian(
    a: np.ndarray, cov_a: np.ndarray, b: np.ndarray, cov_b: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Compose independent Gaussian SE(2) poses: ``a ⊕ b`` with first-order covariance.

    The same result as :func:`se2_compose` followed by :func:`propagate`, written out
    element by element: re-anchoring calls it on batches of a thousand poses, where
    numpy's stacked 3x3 matrix products (one BLAS call per matrix) are far slower
    than a few dozen vectorised element operations.

    Args:
        a: Poses ``(k, 3)``.
        cov_a: Their covariances ``(k, 3, 3)``.
        b: Poses ``(k, 3)`` in the frames of ``a``.
        cov_b: Their covariances ``(k, 3, 3)``, independent of ``cov_a``.

    Returns:
        ``(c, cov_c)`` with ``cov_c = J_a Σ_a J_aᵀ + J_b Σ_b J_bᵀ``.

    >>> c, cov = se2_compose_gaussian(
    ...     np.array([[0.0, 0, np.pi / 2]]), np.eye(3)[None], np.array([[1.0, 0, 0]]),
    ...     np.zeros((1, 3, 3)))
    >>> (np.round(cov[0], 6) + 0.0).tolist()
    [[2.0, 0.0, -1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 1.0]]
    """
    cos, sin = np.cos(a[:, 2]), np.sin(a[:, 2])
    bx, by = b[:, 0], b[:, 1]
    dx = cos * bx - sin * by  # R(θa) b_xy
    dy = sin * bx + cos * by
    c = np.stack([a[:, 0] + dx, a[:, 1] + dy, wrap_angle(a[:, 2] + b[:, 2])], -1)
    sa, sb = cov_a.reshape(-1, 9).T, cov_b.reshape(-1, 9).T
    xx, xy, xt, yy, yt, tt = sa[0], sa[1], sa[2], sa[4], sa[5], sa[8]
    # J_a = [[1, 0, −dy], [0, 1, dx], [0, 0, 1]]: the rotation lever arm.
    a_xt = xt - dy * tt
    a_yt = yt + dx * tt
    a_xx = xx - dy * (xt + a_xt)  # σxx − 2 dy σxθ + dy² σθθ
    a_yy = yy + dx * (yt + a_yt)  # σyy + 2 dx σyθ + dx² σθθ
    a_xy = xy + dx * xt - dy * yt - dx * dy * tt
    # J_b = blockdiag(R(θa), 1): b's covariance rotated into a's parent frame.
    pxx, pxy, pxt, pyy, pyt, ptt = sb[0], sb[1], sb[2], sb[4], sb[5], sb[8]
    cc, ss, cs = cos * cos, sin * sin, cos * sin
    b_xx = cc * pxx - 2 * cs * pxy + ss * pyy  # (R Σ Rᵀ)xx
    b_yy = ss * pxx + 2 * cs * pxy + cc * pyy
    b_xy = cs * (pxx - pyy) + (cc - ss) * pxy
    b_xt = cos * pxt - sin * pyt  # (R Σ_xy,θ)
    b_yt = sin * pxt + cos * pyt
    o_xx, o_xy, o_xt = a_xx + b_xx, a_xy + b_xy, a_xt + b_xt
    o_yy, o_yt, o_tt = a_yy + b_yy, a_yt + b_yt, tt + ptt
    flat = [o_xx, o_xy, o_xt, o_xy, o_yy, o_yt, o_xt, o_yt, o_tt]
    return c, np.stack(flat, -1).reshape(-1, 3, 3)


def se2_relative(a: np.ndarray, b: np.ndarray) -> Jacobians3:
    """Return the pose of ``b`` in the frame of ``a`` (``⊖a ⊕ b``) with Jacobians.

    Args:
        a: Reference pose(s), shape ``(..., 3)``.
        b: Target pose(s) in the same frame as ``a``, shape ``(..., 3)``.

    Returns:
        ``(r, J_a, J_b)``: the relative pose and ``dr/da``, ``dr/db``.

    >>> r, _, _ = se2_relative(np.array([1.0, 0, np.pi / 2]), np.array([1.0, 1, 0]))
    >>> np.round(r, 6).tolist()
    [1.0, 0.0, -1.570796]
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    cos, sin = np.cos(a[..., 2]), np.sin(a[..., 2])
    dx, dy = b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]
    rx = cos * dx + sin * dy  # r_xy = R(θa)ᵀ (b_xy − a_xy)
    ry = -sin * dx + cos * dy
    r = np.stack([rx, ry, wrap_angle(b[..., 2] - a[..., 2])], -1)
    shape = np.broadcast_shapes(a.shape, b.shape)[:-1] + (3, 3)
    jb = np.zeros(shape)
    jb[..., 0, 0] = cos  # ∂r_xy/∂b_xy = R(θa)ᵀ
    jb[..., 0, 1] = sin
    jb[..., 1, 0] = -sin
    jb[..., 1, 1] = cos
    jb[..., 2, 2] = 1.0
    ja = -jb.copy()  # ∂r_xy/∂a_xy = −R(θa)ᵀ, ∂rθ/∂θa = −1
    ja[..., 0, 2] = ry  # ∂rx/∂θa = −sinθ dx + cosθ dy
    ja[..., 1, 2] = -rx  # ∂ry/∂θa = −cosθ dx − sinθ dy
    return r, ja, jb


def propagate(jacobians: list[np.ndarray], covs: list[np.ndarray]) -> np.ndarray:
    """Propagate independent covariances to first order: ``Σ = Σ_i J_i Σ_i J_iᵀ``.

    Args:
        jacobians: Jacobians ``(..., m, n_i)`` of the output w.r.t. each input.
        covs: Covariances ``(..., n_i, n_i)`` of the mutually independent inputs.

    Returns:
        The output covariance ``(..., m, m)``, symmetrised against round-off.

    Raises:
        ValueError: If the two lists differ in length or are empty.

    >>> propagate([np.eye(2), 2 * np.eye(2)], [np.eye(2), np.eye(2)]).tolist()
    [[5.0, 0.0], [0.0, 5.0]]
    """
    if len(jacobians) != len(covs) or not jacobians:
        raise ValueError(
            f"propagate needs one covariance per Jacobian, got {len(jacobians)} "
            f"Jacobians and {len(covs)} covariances"
        )
    pairs = zip(jacobians, covs, strict=True)
    total = sum(j @ c @ np.swapaxes(j, -1, -2) for j, c in pairs)  # Σ J_i Σ_i J_iᵀ
    return 0.5 * (total + np.swapaxes(total, -1, -2))  # Σ ← (Σ + Σᵀ)/2


def check_covariance(cov: np.ndarray, dim: int, name: str = "covariance") -> np.ndarray:
    """Validate a covariance and return it as a symmetrised float array.

    Policy: a covariance must be finite, symmetric (to ``SYMMETRY_TOL`` relative to
    its largest entry) and positive definite. Singular covariances are refused
    because they claim exact knowledge along some direction that no sensor has, and
    the information-form fusion used for refinement would divide by zero.

    Args:
        cov: The candidate matrix.
        dim: The required size.
        name: What the matrix is, for the error message.

    Returns:
        The symmetrised covariance ``(dim, dim)``.

    Raises:
        ValueError: On a wrong shape, non-finite, non-symmetric or non-positive-definite
            matrix; the message names which.
    """
    cov = np.asarray(cov, dtype=float)
    if cov.shape != (dim, dim):
        raise ValueError(f"{name} must have shape ({dim}, {dim}), got {cov.shape}")
    if not np.all(np.isfinite(cov)):
        raise ValueError(f"{name} has non-finite entries")
    scale = max(1.0, float(np.max(np.abs(cov))))
    asym = float(np.max(np.abs(cov - cov.T)))
    if asym > SYMMETRY_TOL * scale:
        raise ValueError(f"{name} is not symmetric (max |Σ − Σᵀ| = {asym:.3g})")
    sym = 0.5 * (cov + cov.T)
    try:
        np.linalg.cholesky(sym)
    except np.linalg.LinAlgError:
        eig = float(np.linalg.eigvalsh(sym).min())
        raise ValueError(
            f"{name} is not positive definite (smallest eigenvalue {eig:.3g}); "
            "singular covariances are refused"
        ) from None
    return sym


def se2_difference(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Return the tangent step ``δ`` from ``a`` to ``b`` (``b = a + δ``, angle wrapped).

    Args:
        a: Poses ``(..., 3)``.
        b: Poses ``(..., 3)``.

    Returns:
        ``δ`` of shape ``(..., 3)`` with its angle in ``(-pi, pi]``.

    >>> np.round(se2_difference(np.array([0, 0, 3.1]), np.array([1, 0, -3.1])), 4)
    array([1.    , 0.    , 0.0832])
    """
    delta = np.asarray(b, dtype=float) - np.asarray(a, dtype=float)
    delta[..., 2] = wrap_angle(delta[..., 2])
    return delta


def se2_retract(a: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """Apply a tangent step to SE(2) poses: ``a + δ`` with the angle wrapped.

    Args:
        a: Poses ``(..., 3)``.
        delta: Steps ``(..., 3)``.

    Returns:
        The moved poses ``(..., 3)``.
    """
    out = np.asarray(a, dtype=float) + np.asarray(delta, dtype=float)
    out[..., 2] = wrap_angle(out[..., 2])
    return out


def _compose_gaussian(
    compose: Callable[..., Jacobians3],
    a: np.ndarray,
    cov_a: np.ndarray,
    b: np.ndarray,
    cov_b: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Compose independent Gaussian poses with any compose-with-Jacobians function."""
    c, j_a, j_b = compose(a, b)
    return c, propagate([j_a, j_b], [cov_a, cov_b])  # J_a Σ_a J_aᵀ + J_b Σ_b J_bᵀ


class Space(str, Enum):
    """The pose space of an estimate: planar ``se2`` or spatial ``se3``."""

    SE2 = "se2"
    SE3 = "se3"


@dataclass(frozen=True, slots=True)
class Group:
    """The operations of one pose space, so the net is written once for both."""

    dim: int
    mean_shape: tuple[int, ...]
    identity: Callable[[], np.ndarray]
    compose: Callable[..., Jacobians3]
    inverse: Callable[..., tuple[np.ndarray, np.ndarray]]
    relative: Callable[..., Jacobians3]
    difference: Callable[..., np.ndarray]
    retract: Callable[..., np.ndarray]
    compose_gaussian: Callable[..., tuple[np.ndarray, np.ndarray]]


#: Explicit registry of pose spaces.
GROUPS: dict[Space, Group] = {
    Space.SE2: Group(
        dim=3,
        mean_shape=(3,),
        identity=lambda: np.zeros(3),
        compose=se2_compose,
        inverse=se2_inverse,
        relative=se2_relative,
        difference=se2_difference,
        retract=se2_retract,
        compose_gaussian=se2_compose_gaussian,
    ),
    Space.SE3: Group(
        dim=6,
        mean_shape=(4, 4),
        identity=lambda: np.eye(4),
        compose=se3_compose,
        inverse=se3_inverse,
        relative=se3_relative,
        difference=se3_difference,
        retract=se3_retract,
        compose_gaussian=lambda a, ca, b, cb: _compose_gaussian(
            se3_compose, a, ca, b, cb
        ),
    ),
}


def space_of(mean: np.ndarray) -> Space:
    """Return the pose space a mean belongs to, from its shape.

    Args:
        mean: ``(3,)`` for SE(2) or ``(4, 4)`` for SE(3).

    Returns:
        The space.

    Raises:
        ValueError: For any other shape.

    >>> space_of(np.zeros(3)).value
    'se2'
    """
    shape = np.shape(mean)
    for space, group in GROUPS.items():
        if shape == group.mean_shape:
            return space
    raise ValueError(f"a pose mean must have shape (3,) or (4, 4), got {shape}")


def check_mean(mean: np.ndarray, name: str = "pose") -> np.ndarray:
    """Validate a pose mean and return it normalised (SE(2) angle wrapped), read-only.

    Args:
        mean: ``[x, y, theta]`` (radians) or a 4x4 homogeneous matrix.
        name: What the pose is, for the error message.

    Returns:
        A read-only float copy.

    Raises:
        ValueError: On a wrong shape, non-finite entries or an invalid rotation.
    """
    arr = np.array(mean, dtype=float)
    space = space_of(arr)
    if space is Space.SE2:
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name} has non-finite entries: {arr.tolist()}")
        arr[2] = wrap_angle(arr[2])
    else:
        arr = check_se3(arr, name).copy()
    arr.setflags(write=False)
    return arr


#: Where an absolute estimate came from; derived ones carry the net's correlations.
SOURCES = ("detected", "derived", "placed")


@dataclass(frozen=True, slots=True, eq=False)
class PoseEstimate:
    """A Gaussian absolute pose of one anchor, in the robot frame of one pose epoch.

    The executor builds these from anchors: ``symbol`` names the anchor, ``epoch``
    counts robot poses (every robot move starts a new epoch), ``time`` is when the
    percept was taken. SE(2) means are ``[x, y, theta]`` in metres and radians.

    Attributes:
        symbol: The anchor's symbol.
        mean: ``(3,)`` SE(2) vector or ``(4, 4)`` SE(3) matrix.
        cov: ``(3, 3)`` or ``(6, 6)`` covariance (see the module conventions).
        epoch: Robot pose epoch at grounding time (``>= 0``).
        time: Grounding time in seconds.
        source: ``"detected"`` (a percept), ``"placed"`` (from the end effector) or
            ``"derived"`` (composed through relations).
    """

    symbol: str
    mean: np.ndarray
    cov: np.ndarray
    epoch: int
    time: float = 0.0
    source: str = "detected"

    def __post_init__(self) -> None:
        if not isinstance(self.symbol, str) or not self.symbol:
            raise ValueError(f"symbol must be a non-empty string, got {self.symbol!r}")
        mean = check_mean(self.mean, f"mean of {self.symbol}")
        group = GROUPS[space_of(mean)]
        cov = check_covariance(self.cov, group.dim, f"covariance of {self.symbol}")
        cov.setflags(write=False)
        integral = isinstance(self.epoch, (int, np.integer))
        if isinstance(self.epoch, bool) or not integral:
            raise ValueError(f"epoch must be an integer, got {self.epoch!r}")
        if self.epoch < 0:
            raise ValueError(f"epoch must be >= 0, got {self.epoch}")
        if not np.isfinite(self.time):
            raise ValueError(f"time must be finite, got {self.time}")
        if self.source not in SOURCES:
            raise ValueError(f"source must be one of {SOURCES}, got {self.source!r}")
        object.__setattr__(self, "mean", mean)
        object.__setattr__(self, "cov", cov)
        object.__setattr__(self, "epoch", int(self.epoch))
        object.__setattr__(self, "time", float(self.time))

    @property
    def space(self) -> Space:
        """Return the pose space of this estimate."""
        return space_of(self.mean)

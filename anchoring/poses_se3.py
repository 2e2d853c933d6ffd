"""SE(3) pose maths on 4x4 matrices with left-perturbation Jacobians.

A pose's covariance is on ``xi = (rho, phi)`` with ``T = exp(xi^) T_mean`` (translation
part first). Composition and inversion then propagate through adjoints exactly to first
order (Barfoot & Furgale 2014). Every function broadcasts over leading axes.
"""

from __future__ import annotations

import numpy as np

ROTATION_TOL = 1e-6

#: A result with two Jacobians: ``(value, d value/d first, d value/d second)``.
Jacobians3 = tuple[np.ndarray, np.ndarray, np.ndarray]


def hat3(v: np.ndarray) -> np.ndarray:
    """Return the skew-symmetric matrix ``v^`` with ``v^ w = v × w``.

    Args:
        v: Vector(s), shape ``(..., 3)``.

    Returns:
        Matrices, shape ``(..., 3, 3)``.

    >>> hat3(np.array([1.0, 2.0, 3.0])) @ np.array([0.0, 0.0, 1.0])
    array([ 2., -1.,  0.])
    """
    v = np.asarray(v, dtype=float)
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


#: Below this rotation angle the Rodrigues coefficients use their Taylor series, as
#: the closed forms cancel catastrophically (error ~1e-16 / angle**2).
SMALL_ANGLE = 1e-3


def _so3_terms(phi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return ``(angle, A, B)``: Rodrigues coefficients with Taylor series near zero."""
    angle = np.linalg.norm(phi, axis=-1)
    small = angle < SMALL_ANGLE
    safe = np.where(small, 1.0, angle)
    t2 = angle**2
    a = np.where(small, 1.0 - t2 / 6.0 + t2**2 / 120.0, np.sin(safe) / safe)
    b = np.where(small, 0.5 - t2 / 24.0 + t2**2 / 720.0, (1.0 - np.cos(safe)) / safe**2)
    return angle, a, b


def se3_exp(xi: np.ndarray) -> np.ndarray:
    """Map tangent vectors ``xi = (rho, phi)`` to SE(3) matrices.

    Args:
        xi: Tangent vectors, translation part first, shape ``(..., 6)``.

    Returns:
        Homogeneous matrices ``(..., 4, 4)``.

    >>> np.allclose(se3_exp(np.zeros(6)), np.eye(4))
    True
    """
    xi = np.asarray(xi, dtype=float)
    rho, phi = xi[..., :3], xi[..., 3:]
    angle, a, b = _so3_terms(phi)
    k = hat3(phi)
    k2 = k @ k
    small = angle < SMALL_ANGLE
    safe = np.where(small, 1.0, angle)
    t2 = angle**2
    c = np.where(small, 1.0 / 6.0 - t2 / 120.0 + t2**2 / 5040.0, (1.0 - a) / safe**2)
    eye = np.eye(3)
    rot = eye + a[..., None, None] * k + b[..., None, None] * k2  # Rodrigues
    left = eye + b[..., None, None] * k + c[..., None, None] * k2  # left Jacobian J(φ)
    out = np.zeros(xi.shape[:-1] + (4, 4))
    out[..., :3, :3] = rot
    out[..., :3, 3] = np.einsum("...ij,...j->...i", left, rho)  # t = J(φ) ρ
    out[..., 3, 3] = 1.0
    return out


def se3_log(t: np.ndarray) -> np.ndarray:
    """Map SE(3) matrices to tangent vectors ``(rho, phi)`` (inverse of ``se3_exp``).

    Args:
        t: Homogeneous matrices, shape ``(..., 4, 4)``, rotation angle below pi.

    Returns:
        Tangent vectors ``(..., 6)``.

    >>> xi = np.array([0.1, -0.2, 0.3, 0.2, 0.1, -0.3])
    >>> np.allclose(se3_log(se3_exp(xi)), xi)
    True
    """
    t = np.asarray(t, dtype=float)
    rot = t[..., :3, :3]
    vee = np.stack(
        [
            rot[..., 2, 1] - rot[..., 1, 2],
            rot[..., 0, 2] - rot[..., 2, 0],
            rot[..., 1, 0] - rot[..., 0, 1],
        ],
        -1,
    )
    # atan2 keeps small angles precise where arccos of the trace would not.
    cos = (np.trace(rot, axis1=-2, axis2=-1) - 1.0) / 2.0
    angle = np.arctan2(np.linalg.norm(vee, axis=-1) / 2.0, cos)
    small = angle < SMALL_ANGLE
    safe = np.where(small, 1.0, angle)
    t2 = angle**2
    scale = np.where(
        small, 0.5 + t2 / 12.0 + 7.0 * t2**2 / 720.0, safe / (2.0 * np.sin(safe))
    )
    phi = scale[..., None] * vee  # φ = θ/(2 sinθ) (R − Rᵀ)ᵛ
    _, a, b = _so3_terms(phi)
    k = hat3(phi)
    safe_b = np.where(small, 1.0, b)
    series = 1.0 / 12.0 + t2 / 720.0 + t2**2 / 30240.0
    coef = np.where(small, series, (1.0 - a / (2.0 * safe_b)) / safe**2)
    inv_left = np.eye(3) - 0.5 * k + coef[..., None, None] * (k @ k)  # J(φ)⁻¹
    rho = np.einsum("...ij,...j->...i", inv_left, t[..., :3, 3])
    return np.concatenate([rho, phi], -1)


def se3_adjoint(t: np.ndarray) -> np.ndarray:
    """Return the 6x6 adjoint ``Ad(T) = [[R, t^ R], [0, R]]`` for ``(rho, phi)`` order.

    Args:
        t: Homogeneous matrices, shape ``(..., 4, 4)``.

    Returns:
        Adjoint matrices ``(..., 6, 6)``.

    >>> np.allclose(se3_adjoint(np.eye(4)), np.eye(6))
    True
    """
    t = np.asarray(t, dtype=float)
    rot, trans = t[..., :3, :3], t[..., :3, 3]
    out = np.zeros(t.shape[:-2] + (6, 6))
    out[..., :3, :3] = rot
    out[..., :3, 3:] = hat3(trans) @ rot
    out[..., 3:, 3:] = rot
    return out


def se3_inverse(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Invert SE(3) matrices and return the Jacobian on left perturbations.

    Args:
        t: Homogeneous matrices ``(..., 4, 4)``.

    Returns:
        ``(inv, J)`` with ``J = −Ad(T⁻¹)``, because
        ``(exp(ξ) T)⁻¹ = exp(−Ad(T⁻¹) ξ) T⁻¹``.

    >>> inv, _ = se3_inverse(se3_exp(np.array([1.0, 0, 0, 0, 0, 0.5])))
    >>> np.allclose(inv @ se3_exp(np.array([1.0, 0, 0, 0, 0, 0.5])), np.eye(4))
    True
    """
    t = np.asarray(t, dtype=float)
    rot_t = np.swapaxes(t[..., :3, :3], -1, -2)
    inv = np.zeros_like(t)
    inv[..., :3, :3] = rot_t  # R⁻¹ = Rᵀ
    inv[..., :3, 3] = -np.einsum("...ij,...j->...i", rot_t, t[..., :3, 3])  # −Rᵀ t
    inv[..., 3, 3] = 1.0
    return inv, -se3_adjoint(inv)


def se3_compose(a: np.ndarray, b: np.ndarray) -> Jacobians3:
    """Compose SE(3) matrices ``C = A B`` with Jacobians on left perturbations.

    Args:
        a: Matrices ``(..., 4, 4)``.
        b: Matrices ``(..., 4, 4)`` expressed in frame ``a``.

    Returns:
        ``(C, J_a, J_b)`` with ``J_a = I`` and ``J_b = Ad(A)``, because
        ``exp(ξa) A exp(ξb) B = exp(ξa + Ad(A) ξb) A B`` to first order.

    >>> c, ja, jb = se3_compose(np.eye(4), np.eye(4))
    >>> np.allclose(c, np.eye(4)) and np.allclose(jb, np.eye(6))
    True
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    c = a @ b
    jb = se3_adjoint(a)
    ja = np.broadcast_to(np.eye(6), jb.shape).copy()
    return c, ja, jb


def se3_relative(a: np.ndarray, b: np.ndarray) -> Jacobians3:
    """Return ``A⁻¹ B`` (``b`` in the frame of ``a``) with left-perturbation Jacobians.

    Args:
        a: Reference matrices ``(..., 4, 4)``.
        b: Target matrices ``(..., 4, 4)``.

    Returns:
        ``(R, J_a, J_b)`` with ``J_b = Ad(A⁻¹)`` and ``J_a = −Ad(A⁻¹)``.

    >>> r, _, _ = se3_relative(np.eye(4), np.eye(4))
    >>> np.allclose(r, np.eye(4))
    True
    """
    inv, _ = se3_inverse(a)
    rel = inv @ np.asarray(b, dtype=float)
    jb = se3_adjoint(inv)
    return rel, -jb, jb


def check_se3(t: np.ndarray, name: str = "pose") -> np.ndarray:
    """Validate a homogeneous SE(3) matrix and return it as a float array.

    Args:
        t: The candidate 4x4 matrix.
        name: What the matrix is, for the error message.

    Returns:
        The matrix as floats.

    Raises:
        ValueError: If it is not 4x4, not finite, its rotation is not orthonormal with
            determinant +1, or its last row is not ``[0, 0, 0, 1]``.
    """
    t = np.asarray(t, dtype=float)
    if t.shape != (4, 4) or not np.all(np.isfinite(t)):
        raise ValueError(f"{name} must be a finite 4x4 matrix, got shape {t.shape}")
    rot = t[:3, :3]
    if not np.allclose(rot.T @ rot, np.eye(3), atol=ROTATION_TOL) or (
        np.linalg.det(rot) < 0
    ):
        raise ValueError(f"{name} has a rotation block that is not in SO(3)")
    if not np.allclose(t[3], [0.0, 0.0, 0.0, 1.0]):
        raise ValueError(f"{name} last row must be [0, 0, 0, 1], got {t[3].tolist()}")
    return t


def se3_difference(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Return the left-perturbation step ``δ = log(B A⁻¹)`` so that ``B = exp(δ) A``.

    Args:
        a: Matrices ``(..., 4, 4)``.
        b: Matrices ``(..., 4, 4)``.

    Returns:
        Steps ``(..., 6)``.
    """
    inv, _ = se3_inverse(a)
    return se3_log(np.asarray(b, dtype=float) @ inv)


def se3_retract(a: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """Apply a left-perturbation step: ``exp(δ) A``.

    Args:
        a: Matrices ``(..., 4, 4)``.
        delta: Steps ``(..., 6)``.

    Returns:
        The moved matrices ``(..., 4, 4)``.
    """
    return se3_exp(delta) @ np.asarray(a, dtype=float)

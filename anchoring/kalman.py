"""Kalman filtering of an anchor's spatial state: constant-velocity models, gating.

Seed 001 (Section 3.2, Section 4.2): the anchor dynamics is a predict-measure-update
cycle "relying mainly on a Kalman filter". The state is ``[position, velocity]`` in 2D
or 3D (n = 2d); only the position is measured (H = [I 0]).

Every function is pure and broadcasts over leading batch axes, so one call updates a
thousand anchors: ``x`` is (..., n), ``P`` is (..., n, n). The covariance update uses
the Joseph form and re-symmetrises, so P stays symmetric positive semi-definite.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.stats import chi2

from anchoring.percept import validate_covariance


def _t(a: np.ndarray) -> np.ndarray:
    """Transpose the last two axes."""
    return np.swapaxes(a, -1, -2)


def symmetrize(P: np.ndarray) -> np.ndarray:
    """Return (P + Pᵀ) / 2, removing the asymmetry rounding leaves behind."""
    out = P + _t(P)
    out *= 0.5  # in place: bit for bit (P + Pᵀ) / 2, one temporary fewer
    return out


def constant_velocity(
    dim: int, dt: float, accel_std: float
) -> tuple[np.ndarray, np.ndarray]:
    """Return the transition F and process noise Q of a constant-velocity model.

    The acceleration is white noise of standard deviation ``accel_std`` (m/s²) on each
    axis (the continuous white-noise-acceleration model).

    Args:
        dim: Spatial dimension, 2 or 3.
        dt: Time step in seconds, >= 0.
        accel_std: Standard deviation of the acceleration noise, >= 0.

    Returns:
        ``(F, Q)``, each (2 dim, 2 dim).

    Raises:
        ValueError: If ``dim`` is not 2 or 3, or ``dt`` or ``accel_std`` is negative
            or not finite.

    >>> F, Q = constant_velocity(2, 0.5, 1.0)
    >>> F[0].tolist(), float(Q[0, 0])
    ([1.0, 0.0, 0.5, 0.0], 0.041666666666666664)
    """
    if dim not in (2, 3):
        raise ValueError(f"spatial dimension must be 2 or 3, got {dim}")
    dt, accel_std = float(dt), float(accel_std)  # math.isfinite: no numpy scalar
    if not (math.isfinite(dt) and dt >= 0):
        raise ValueError(f"dt must be a finite time step >= 0, got {dt}")
    if not (math.isfinite(accel_std) and accel_std >= 0):
        raise ValueError(f"accel_std must be finite and >= 0, got {accel_std}")
    return _constant_velocity(dim, dt, accel_std)


@functools.lru_cache(maxsize=256)
def _constant_velocity(
    dim: int, dt: float, accel_std: float
) -> tuple[np.ndarray, np.ndarray]:
    # Cached because a tracker calls it every cycle with the same few arguments.
    F = np.kron([[1.0, dt], [0.0, 1.0]], np.eye(dim))  # x' = x + v dt
    q = accel_std**2
    Q = q * np.kron(  # Q = q [[dt³/3, dt²/2], [dt²/2, dt]] ⊗ I
        [[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]], np.eye(dim)
    )
    F.setflags(write=False)
    Q.setflags(write=False)
    return F, Q


def position_observation(dim: int) -> np.ndarray:
    """Return H = [I 0], which reads the position out of a [position, velocity] state.

    >>> position_observation(2).tolist()
    [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]
    """
    return np.hstack([np.eye(dim), np.zeros((dim, dim))])


def inverse_spd(S: np.ndarray) -> np.ndarray:
    """Return S⁻¹ for stacked symmetric positive-definite matrices.

    2x2 and 3x3 blocks use the closed-form adjugate (vectorised, far faster than a
    batched LAPACK call for thousands of tiny matrices); larger ones use LAPACK.

    >>> (inverse_spd(np.diag([2.0, 4.0])) + 0.0).tolist()
    [[0.5, 0.0], [0.0, 0.25]]
    """
    m = S.shape[-1]
    if m not in (2, 3):
        return np.linalg.inv(S)
    s = S.reshape(*S.shape[:-2], m * m)  # entries along one axis: one stack below
    if m == 2:
        a, b, d = s[..., 0], s[..., 1], s[..., 3]
        det = a * d - b * b
        inv = np.stack([d, -b, -b, a], axis=-1)
    else:
        a, b, c = s[..., 0], s[..., 1], s[..., 2]
        e, f, i = s[..., 4], s[..., 5], s[..., 8]
        A, B, C = e * i - f * f, c * f - b * i, b * f - c * e  # cofactors, row 0
        D, E, F = a * i - c * c, b * c - a * f, a * e - b * b
        det = a * A + b * B + c * C
        inv = np.stack([A, B, C, B, D, E, C, E, F], axis=-1)
    inv /= det[..., None]  # S⁻¹ = adj(S) / det S
    return inv.reshape(S.shape)


def predict(
    x: np.ndarray, P: np.ndarray, F: np.ndarray, Q: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Propagate the state and covariance by one step.

    >>> x, P = predict(np.array([0.0, 1.0]), np.eye(2), np.array([[1, 1], [0, 1.0]]),
    ...                np.zeros((2, 2)))
    >>> x.tolist(), P.tolist()
    ([1.0, 1.0], [[2.0, 1.0], [1.0, 1.0]])
    """
    if F.ndim == 2 and P.ndim == 3 and x.ndim == 2:
        # One F for a stack of states: each product is a single (A n, n) x (n, n)
        # matrix product, where a stacked matmul loops over A small products.
        a, n = P.shape[0], P.shape[-1]
        x = x @ F.T  # x⁻ = F x, row by row
        PFt = (P.reshape(a * n, n) @ F.T).reshape(a, n, n)  # P Fᵀ
        FP = np.ascontiguousarray(_t(PFt))  # (P Fᵀ)ᵀ = F Pᵀ: F P once symmetrised
        FPFt = (FP.reshape(a * n, n) @ F.T).reshape(a, n, n)  # F P Fᵀ
        return x, symmetrize(FPFt + Q)  # P⁻ = F P Fᵀ + Q
    x = np.einsum("...ij,...j->...i", F, x)  # x⁻ = F x
    P = symmetrize(F @ P @ _t(F) + Q)  # P⁻ = F P Fᵀ + Q
    return x, P


@dataclass(frozen=True, slots=True)
class Innovation:
    """The result of a measurement update.

    Attributes:
        x: Updated state (..., n).
        P: Updated covariance (..., n, n).
        y: Innovation z - H x⁻ (..., m).
        S: Innovation covariance (..., m, m).
        d2: Squared Mahalanobis distance yᵀ S⁻¹ y (...).
    """

    x: np.ndarray
    P: np.ndarray
    y: np.ndarray
    S: np.ndarray
    d2: np.ndarray


def update(
    x: np.ndarray, P: np.ndarray, z: np.ndarray, R: np.ndarray, H: np.ndarray
) -> Innovation:
    """Correct the predicted state with a measurement ``z`` of covariance ``R``.

    >>> out = update(np.zeros(2), np.eye(2), np.array([2.0]), np.eye(1),
    ...              np.array([[1.0, 0.0]]))
    >>> out.x.tolist(), out.P.tolist(), float(out.d2)
    ([1.0, 0.0], [[0.5, 0.0], [0.0, 1.0]], 2.0)
    """
    y = z - np.einsum("ij,...j->...i", H, x)  # y = z - H x⁻
    PHt = P @ H.T  # P⁻ Hᵀ
    S = symmetrize(H @ PHt + R)  # S = H P⁻ Hᵀ + R
    S_inv = inverse_spd(S)
    K = PHt @ S_inv  # K = P⁻ Hᵀ S⁻¹
    x_new = x + np.einsum("...ij,...j->...i", K, y)  # x = x⁻ + K y
    IKH = np.eye(P.shape[-1]) - K @ H  # I - K H
    P_new = symmetrize(
        IKH @ P @ _t(IKH) + K @ R @ _t(K)
    )  # Joseph: (I-KH)P(I-KH)ᵀ + KRKᵀ
    d2 = np.einsum("...i,...ij,...j->...", y, S_inv, y)  # d² = yᵀ S⁻¹ y
    return Innovation(x_new, P_new, y, S, d2)


def update_position(
    x: np.ndarray,
    P: np.ndarray,
    z: np.ndarray,
    R: np.ndarray,
    S_inv: np.ndarray | None = None,
) -> Innovation:
    """Return :func:`update` for H = [I 0] (position measured), using slices for H.

    Equal to ``update(x, P, z, R, position_observation(d))`` but without the
    matrix products by H, which dominate for thousands of small states.
    ``S_inv``, the inverse of H P Hᵀ + R, may be passed when the gate has already
    computed it.

    >>> x, P = np.zeros(4), np.eye(4)
    >>> a = update_position(x, P, np.ones(2), np.eye(2))
    >>> b = update(x, P, np.ones(2), np.eye(2), position_observation(2))
    >>> bool(np.allclose(a.x, b.x) and np.allclose(a.P, b.P))
    True
    """
    d = z.shape[-1]
    y = z - x[..., :d]  # y = z - H x⁻
    S = P[..., :d, :d] + R  # S = H P⁻ Hᵀ + R (a sum of symmetric blocks)
    if S_inv is None:
        S_inv = inverse_spd(S)
    x_new, P_new = correct_position(x, P, z, R, S_inv)
    d2 = np.einsum("...i,...ij,...j->...", y, S_inv, y)  # d² = yᵀ S⁻¹ y
    return Innovation(x_new, P_new, y, S, d2)


def correct_position(
    x: np.ndarray, P: np.ndarray, z: np.ndarray, R: np.ndarray, S_inv: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Return the updated ``(x, P)`` of :func:`update_position`, nothing else.

    The Joseph form (I - KH) P (I - KH)ᵀ + K R Kᵀ is evaluated without forming
    I - KH: with H = [I 0], (I - KH) P = P - K P[:d, :] =: M and
    M (I - KH)ᵀ = M - M[:, :d] Kᵀ, so the update is M + (K R - M[:, :d]) Kᵀ, three
    small products instead of five (n, n) ones. This is what the anchoring cycle
    calls once for all matched anchors, with the ``S_inv`` the gate computed.

    Args:
        x: (..., n) predicted states.
        P: (..., n, n) predicted covariances.
        z: (..., d) measured positions.
        R: (..., d, d) their covariances.
        S_inv: (..., d, d) inverses of P[:d, :d] + R.

    Returns:
        The updated states and covariances (symmetrised).

    >>> x, P = correct_position(np.zeros(4), np.eye(4), np.ones(2), np.eye(2),
    ...                         np.eye(2) / 2)
    >>> x.tolist(), np.diag(P).tolist()
    ([0.5, 0.5, 0.0, 0.0], [0.5, 0.5, 1.0, 1.0])
    """
    d = z.shape[-1]
    y = z - x[..., :d]  # y = z - H x⁻
    K = P[..., :, :d] @ S_inv  # K = P⁻ Hᵀ S⁻¹
    x_new = x + (K @ y[..., None])[..., 0]  # x = x⁻ + K y
    M = P - K @ P[..., :d, :]  # (I - K H) P⁻
    Kt = np.ascontiguousarray(_t(K))  # a contiguous Kᵀ makes the product faster
    P_new = M + (K @ R - M[..., :, :d]) @ Kt  # Joseph: M (I-KH)ᵀ + K R Kᵀ
    return x_new, symmetrize(P_new)


def mahalanobis2(y: np.ndarray, S: np.ndarray) -> np.ndarray:
    """Return yᵀ S⁻¹ y over batch axes (S must be positive definite).

    >>> float(mahalanobis2(np.array([2.0, 0.0]), np.diag([4.0, 1.0])))
    1.0
    """
    return np.einsum("...i,...ij,...j->...", y, inverse_spd(S), y)


@functools.lru_cache(maxsize=64)
def gate_threshold(probability: float, dim: int) -> float:
    """Return the χ² quantile that keeps a true measurement with ``probability``.

    >>> round(gate_threshold(0.99, 2), 3)
    9.21
    """
    if not 0.0 < probability < 1.0:
        raise ValueError(f"gate probability must be in (0, 1), got {probability}")
    return float(chi2.ppf(probability, dim))


def initial_state(
    position: np.ndarray, position_cov: np.ndarray, velocity_std: float
) -> tuple[np.ndarray, np.ndarray]:
    """Return a [position, 0] state with the given position covariance.

    The velocity is unknown at first sight, so it starts at 0 with standard
    deviation ``velocity_std`` on each axis.

    Raises:
        ValueError: If the position is not 2D/3D or the covariance is invalid.
    """
    position = np.asarray(position, dtype=float)
    dim = position.size
    if position.ndim != 1 or dim not in (2, 3):
        raise ValueError(
            f"position must be a 2D or 3D vector, got shape {position.shape}"
        )
    if not (np.isfinite(velocity_std) and velocity_std > 0):
        raise ValueError(f"velocity_std must be positive, got {velocity_std}")
    cov = validate_covariance(position_cov, dim, "position covariance")
    x = np.concatenate([position, np.zeros(dim)])
    P = np.zeros((2 * dim, 2 * dim))
    P[:dim, :dim] = cov
    P[dim:, dim:] = np.eye(dim) * velocity_std**2
    return x, P

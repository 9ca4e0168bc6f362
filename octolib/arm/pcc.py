"""Piecewise-constant-curvature baseline for the cable-driven arm (Webster and Jones 2010).

The arm is taken as one arc of constant curvature. A cable at angle ``beta_i`` around the
axis, ``d`` from it, shortens by ``pull_i = kappa d s cos(beta_i - phi)`` when an arc of
length ``s`` bends with curvature ``kappa`` towards direction ``phi``; three cables at 120 deg
therefore give

    kappa d s = (2/3) |sum_i pull_i exp(j beta_i)|,   phi = arg(sum_i pull_i exp(j beta_i)),

and the common part of the pulls, ``mean(pull)``, shortens the arc (the silicone compresses).
Frame: the base frame of :mod:`octolib.arm.twin`: the arm hangs along -z from the origin, x
points to cable 1. Two physical parameters are fitted on the training split: the effective
moment arm ``d_mm`` (it also absorbs cable slack and stretch: on a compliant cable only part of
the servo's pull becomes bending) and ``axial_ratio``, the share of the mean pull that shortens
the centre line. Markers that sit off the centre line (pins on the surface) are given as fixed
offsets that turn with the cross-section.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

CABLE_ANGLES_RAD = np.radians([0.0, 120.0, 240.0])


@dataclass(frozen=True)
class PCCParams:
    d_mm: float = 10.0
    axial_ratio: float = 0.0


def _rotate(v: np.ndarray, axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rodrigues: rotate vectors ``v`` (..., 3) about unit ``axis`` (..., 3) by ``angle`` (...)."""
    c, s = np.cos(angle)[..., None], np.sin(angle)[..., None]
    return v * c + np.cross(axis, v) * s + axis * (axis * v).sum(-1, keepdims=True) * (1 - c)


def markers(
    pulls_mm: np.ndarray,
    marker_s_mm: np.ndarray,
    length_mm: float,
    params: PCCParams,
    cable_angles_rad: np.ndarray = CABLE_ANGLES_RAD,
    offsets_mm: np.ndarray | None = None,
) -> np.ndarray:
    """Marker positions in mm, shape ``(n, 3 * len(marker_s_mm))``, for pulls ``(n, 3)`` in mm.

    ``marker_s_mm`` are the markers' arc lengths from the base on the unloaded arm.
    ``offsets_mm`` ``(k, 3)``: where each marker sits relative to its centre-line point on the
    straight arm (a pin on the surface, say); the offset turns with the cross-section.
    """
    pulls = np.atleast_2d(np.asarray(pulls_mm, float))
    s_k = np.asarray(marker_s_mm, float)
    z = (pulls * np.exp(1j * np.asarray(cable_angles_rad))[None, :]).sum(axis=1)
    phi = np.angle(z)
    shrink = 1.0 - params.axial_ratio * pulls.mean(axis=1) / length_mm  # (n,)
    length = length_mm * shrink
    kappa = (2.0 / 3.0) * np.abs(z) / (params.d_mm * length)  # 1/mm
    s = s_k[None, :] * shrink[:, None]  # (n, k)
    ks = kappa[:, None] * s
    small = np.abs(kappa) < 1e-9
    with np.errstate(invalid="ignore", divide="ignore"):
        radial = np.where(
            small[:, None], 0.5 * kappa[:, None] * s**2, (1 - np.cos(ks)) / kappa[:, None]
        )
        down = np.where(small[:, None], s, np.sin(ks) / kappa[:, None])
    pts = np.stack([radial * np.cos(phi)[:, None], radial * np.sin(phi)[:, None], -down], axis=2)
    if offsets_mm is not None:
        # the cross-section turns by kappa s about the axis normal to the bending plane
        axis = np.stack([-np.sin(phi), np.cos(phi), np.zeros_like(phi)], axis=1)[:, None, :]
        off = np.broadcast_to(np.asarray(offsets_mm, float), pts.shape)
        pts = pts + _rotate(off, np.broadcast_to(axis, pts.shape), -ks)
    return pts.reshape(len(pulls), -1)


def fit(
    pulls_mm: np.ndarray,
    markers_mm: np.ndarray,
    marker_s_mm: np.ndarray,
    length_mm: float,
    start: PCCParams = PCCParams(),
    cable_angles_rad: np.ndarray = CABLE_ANGLES_RAD,
    offsets_mm: np.ndarray | None = None,
) -> PCCParams:
    """Least-squares fit of ``d_mm`` and ``axial_ratio`` to measured markers ``(n, 15)``."""
    target = np.asarray(markers_mm, float)

    def residual(p: np.ndarray) -> np.ndarray:
        return (
            markers(pulls_mm, marker_s_mm, length_mm, PCCParams(*p), cable_angles_rad, offsets_mm)
            - target
        ).ravel()

    sol = least_squares(
        residual, [start.d_mm, start.axial_ratio], bounds=([0.5, -5.0], [200.0, 5.0])
    )
    return PCCParams(float(sol.x[0]), float(sol.x[1]))

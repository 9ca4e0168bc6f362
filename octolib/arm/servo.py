"""Servo pulse width -> turntable angle -> cable pull (Wu et al. 2022, eqs. 1-3).

The JX6621 servo maps a pulse width ``x`` of 0.5-2.5 ms to an angle ``theta`` (eq. 1); the
cable runs from a point on the turntable (radius ``r``) to the arm's cable hole, ``l0`` away
when not pulled, so the law of cosines gives its length ``l1`` (eq. 3) and the pull
``dL = l1 - l0`` (eq. 2). All functions are vectorised over numpy arrays.

:class:`Servos` turns a set of such servos towards commanded pulls at a finite speed.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

PULSE_MIN_MS = 0.5
PULSE_MAX_MS = 2.5
TURNTABLE_RADIUS_MM = 16.0
CABLE_L0_MM = 15.0


def check_pulse(x_ms: ArrayLike, name: str = "pulse") -> np.ndarray:
    """``x_ms`` as a float array; ``ValueError`` naming the value and range if outside it."""
    x = np.asarray(x_ms, dtype=float)
    bad = ~((x >= PULSE_MIN_MS) & (x <= PULSE_MAX_MS))  # NaN counts as bad
    if np.any(bad):
        value = x[bad].flat[0] if x.ndim else float(x)
        raise ValueError(
            f"{name} {value!r} ms is outside the servo range {PULSE_MIN_MS}-{PULSE_MAX_MS} ms"
        )
    return x


def check_geometry(r_mm: float, l0_mm: float) -> None:
    """``ValueError`` naming the value unless the turntable radius and the unpulled cable
    length are positive, finite numbers of mm."""
    for name, v in (("r_mm", r_mm), ("l0_mm", l0_mm)):
        try:
            ok = bool(np.isfinite(v) and v > 0)
        except TypeError:
            ok = False
        if not ok:
            raise ValueError(f"{name}={v!r}: expected a positive, finite length in mm")


def pulse_to_angle(x_ms: ArrayLike) -> np.ndarray:
    """Eq. 1: turntable angle in rad, ``theta = -pi/2 x + 5 pi/4`` (pi at 0.5 ms, 0 at 2.5 ms)."""
    x = check_pulse(x_ms)
    return -np.pi / 2 * x + 5 * np.pi / 4


def angle_to_pull(
    theta_rad: ArrayLike, r_mm: float = TURNTABLE_RADIUS_MM, l0_mm: float = CABLE_L0_MM
) -> np.ndarray:
    """Eqs. 2-3: cable pull in mm for a turntable angle in rad (0 at 0 rad, 2 r at pi)."""
    theta = np.asarray(theta_rad, dtype=float)
    check_geometry(r_mm, l0_mm)
    if not np.all(np.isfinite(theta)):
        raise ValueError(f"theta_rad contains NaN or inf: {theta_rad!r}")
    l1 = np.sqrt(r_mm**2 + (r_mm + l0_mm) ** 2 - 2 * r_mm * (r_mm + l0_mm) * np.cos(theta))
    return l1 - l0_mm


def pulse_to_pull(
    x_ms: ArrayLike, r_mm: float = TURNTABLE_RADIUS_MM, l0_mm: float = CABLE_L0_MM
) -> np.ndarray:
    """Cable pull in mm for a servo pulse width in ms (0 mm at 2.5 ms, 32 mm at 0.5 ms)."""
    return angle_to_pull(pulse_to_angle(x_ms), r_mm, l0_mm)


def pull_to_pulse(
    pull_mm: ArrayLike, r_mm: float = TURNTABLE_RADIUS_MM, l0_mm: float = CABLE_L0_MM
) -> np.ndarray:
    """Inverse of :func:`pulse_to_pull`: the pulse width in ms that gives ``pull_mm``."""
    check_geometry(r_mm, l0_mm)
    pull = np.asarray(pull_mm, dtype=float)
    max_pull = 2 * r_mm
    if np.any(~((pull >= 0) & (pull <= max_pull))):
        raise ValueError(f"pull {pull_mm!r} mm is outside 0-{max_pull:g} mm")
    l1 = pull + l0_mm
    cos_t = (r_mm**2 + (r_mm + l0_mm) ** 2 - l1**2) / (2 * r_mm * (r_mm + l0_mm))
    theta = np.arccos(np.clip(cos_t, -1.0, 1.0))
    return (5 * np.pi / 4 - theta) / (np.pi / 2)


# Servo speed: the paper names the servo (JX6621, 180 deg over 0.5-2.5 ms) but not its
# speed; 0.16 s per 60 deg is the datasheet figure of servos of this class at 6 V. A full
# 0-32 mm pull (180 deg) then takes 0.48 s, longer than the shortest motion period (0.3 s).
SERVO_SPEED_DEG_S = 60.0 / 0.16


def pull_to_angle_rad(pull_mm: np.ndarray) -> np.ndarray:
    """Turntable angle (rad, 0 at no pull, pi at 32 mm) giving ``pull_mm`` (eqs. 2-3)."""
    x = pull_to_pulse(np.clip(pull_mm, 0.0, 2 * TURNTABLE_RADIUS_MM))
    return pulse_to_angle(x)


def angle_to_pull_mm(angle_rad: np.ndarray) -> np.ndarray:
    return angle_to_pull(np.asarray(angle_rad, float))


def _check_pulls(name: str, pulls_mm: ArrayLike, n: int) -> np.ndarray:
    """``pulls_mm`` as ``(n,)`` finite floats; ``ValueError`` naming the argument otherwise."""
    x = np.asarray(pulls_mm, dtype=float)
    if x.shape != (n,):
        raise ValueError(f"{name} has shape {x.shape}, expected ({n},): one pull in mm per servo")
    if not np.isfinite(x).all():
        i = int(np.flatnonzero(~np.isfinite(x))[0])
        raise ValueError(
            f"{name}[{i}] = {float(x[i])} mm: expected finite pulls in mm "
            f"(0-{2 * TURNTABLE_RADIUS_MM:g} mm; finite values outside are clipped to it)"
        )
    return x


class Servos:
    """Six servos that turn towards their commanded pull at ``speed_deg_s`` (deg/s).

    The state is the turntable angle of each servo (rad; the pull follows from eqs. 2-3);
    :meth:`update` advances it by ``dt_s`` towards ``target_mm`` and returns the pulls (mm).
    ``speed_deg_s=inf`` makes them ideal (the pull jumps to the command). Commands are
    clipped to the 0-32 mm a turntable can give; NaN or infinite ones are refused
    (``ValueError`` naming the servo), as is a command of another shape than ``(6,)``.
    """

    def __init__(self, start_mm: np.ndarray, speed_deg_s: float = SERVO_SPEED_DEG_S):
        if not speed_deg_s > 0:  # NaN fails too; inf is allowed (ideal servos)
            raise ValueError(f"servo speed {speed_deg_s} deg/s must be positive")
        self.speed = np.radians(speed_deg_s)
        self.angle = pull_to_angle_rad(_check_pulls("start_mm", start_mm, 6))

    def update(self, target_mm: np.ndarray, dt_s: float) -> np.ndarray:
        if not (np.isfinite(dt_s) and dt_s >= 0):
            raise ValueError(f"dt_s={dt_s!r}: expected a finite time step >= 0 s")
        goal = pull_to_angle_rad(_check_pulls("target_mm", target_mm, 6))
        step = self.speed * dt_s
        self.angle = self.angle + np.clip(goal - self.angle, -step, step)
        return np.maximum(angle_to_pull_mm(self.angle), 0.0)

    @property
    def pull_mm(self) -> np.ndarray:
        return np.maximum(angle_to_pull_mm(self.angle), 0.0)

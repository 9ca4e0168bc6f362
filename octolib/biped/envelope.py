"""The envelope of the paper's leg: how far per cycle can it carry the robot when nothing but
the leg limits it?

Two things stop the twin from walking that are not the leg's stroke: the stance's balance
(the robot rolls and pitches) and the swing foot's clearance (cables 2 and 3 mirror cable 1,
so the swing leg shortens no more than the stance leg and its foot drags). The envelope takes
both away and keeps everything else:

- **orientation locked**: the platform's yaw, pitch and roll hinges get a damping of
  :data:`LOCK_DAMPING` N m s/rad (integrated implicitly by Euler), so the robot keeps its
  heading and stays upright while its three slides are free;
- **ideal swing clearance**: while a leg's front cable is ``F`` (its swing) its contact
  geometry meets nothing (the foot may pass below the floor's level);
- **a proper touchdown**: when its swing ends, a leg whose lowest point is above the floor
  gets its floor back at once; one still below lands on a floor of its own placed exactly
  at its lowest point (no penetration on re-entry), which then rises to the tank's floor at
  a steady rate over one action (:data:`RISE_ACTIONS` x T), lifting the leg as it rises.

Its rows: the advance per cycle against the paper's 14.5 cm and against the leg's no-slip
bound (:func:`octolib.biped.legs.leg_stroke`, under water), for both bend readings, at the
period implied by the paper (:data:`PAPER_IMPLIED_PERIOD_S`) and over its period range,
converged over three physics steps. Lengths in m unless named, times in s.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pandas as pd

from octolib.biped import float as floats
from octolib.biped import gait as gaits
from octolib.biped import legs, walk_metrics, walking
from octolib.biped import params as biped_params
from octolib.biped import twin as biped_twin
from octolib.core import cache

LOCK_DAMPING = 1e4  # N m s/rad on the platform's hinges: 0.01 N m turns it 1e-6 rad/s
RISE_ACTIONS = 1.0  # a re-entry floor returns to the tank's floor over this many actions
PARK_M = -1.0  # where an unused re-entry floor waits (m, world z)
# 14.5 cm per cycle at 7.78 cm/s is 1.86 s per cycle, four actions: T = 0.466 s
PAPER_IMPLIED_PERIOD_S = round(14.5 / 7.78 / 4, 3)
PAPER_PERIODS_S = (0.3, 1.0)  # the paper's flat period range, 0.3-1.0 s


class Envelope:
    """The hooks of :func:`octolib.biped.walking.run_walk` that lock the orientation and give
    the swing leg ideal clearance with a proper touchdown (module docstring). Counts what
    the touchdowns did: ``reentries``, the deepest landing ``max_depth_m`` and the deepest
    penetration of a leg into its own landing floor while on it (``landing_gap_m``), against
    the deepest any leg reaches into the tank's floor (``floor_gap_m``): both the contact's
    own softness under the robot's weight, none of it a landing below the surface."""

    def __init__(self, period_s: float, swing: np.ndarray):
        self.period_s = float(period_s)
        self.swing = np.asarray(swing, bool)  # (n_actions, 2)
        self.mode = ["floor", "floor"]
        self.plane_z = [PARK_M, PARK_M]
        self.rate = [0.0, 0.0]
        self.reentries = 0
        self.max_depth_m = 0.0
        self.landing_gap_m = 0.0
        self.floor_gap_m = 0.0

    # -- model ------------------------------------------------------------------------
    def prepare(self, twin: biped_twin.BipedTwin) -> None:
        """Add one mocap floor per leg, recompile, and lock the platform's hinges."""
        for i in range(biped_params.N_LEGS):
            b = twin.spec.worldbody.add_body(name=f"reentry{i + 1}", mocap=True, pos=[0, 0, PARK_M])
            b.add_geom(
                name=f"reentry{i + 1}_floor",
                type=mujoco.mjtGeom.mjGEOM_PLANE,
                size=[1.0, 1.0, 0.01],
                contype=0,
                conaffinity=2 << i,
                friction=[twin.handle.floor.friction, 0.005, 0.0001],
                solref=[twin.handle.floor.solref_s, 1.0],
                solimp=[0.9, 0.95, twin.handle.floor.solimp_width_m, 0.5, 2.0],
                rgba=[0, 0, 0, 0],
            )
        twin.model = twin.spec.compile()
        twin.data = mujoco.MjData(twin.model)
        twin.reset()
        m = twin.model
        for name in ("root_yaw", "root_pitch", "root_roll"):
            jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
            m.dof_damping[m.jnt_dofadr[jid]] = LOCK_DAMPING
        self._geoms = [np.array(sorted(g), int) for g in twin._leg_geoms]
        # MuJoCo's broadphase first filters body pairs by masks compiled from their geoms:
        # a leg's bodies must carry its re-entry bit for its own floor to meet it there
        for i, g in enumerate(self._geoms):
            m.body_contype[m.geom_bodyid[g]] |= 2 << i
        self._type = m.geom_contype.copy(), m.geom_conaffinity.copy()
        self._mocap = [
            int(m.body_mocapid[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"reentry{i + 1}")])
            for i in range(biped_params.N_LEGS)
        ]
        self._planes = [
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"reentry{i + 1}_floor")
            for i in range(biped_params.N_LEGS)
        ]

    def lowest_m(self, twin: biped_twin.BipedTwin, leg: int) -> float:
        """Lowest point of ``leg``'s contact geometry (its foot sphere and shin capsules), m."""
        m, d = twin.model, twin.data
        g = self._geoms[leg]
        r = m.geom_size[g, 0]
        half = np.where(m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE, m.geom_size[g, 1], 0.0)
        axis_z = np.abs(d.geom_xmat[g, 8])
        return float(np.min(d.geom_xpos[g, 2] - r - half * axis_z))

    def _set(
        self, twin: biped_twin.BipedTwin, leg: int, mode: str, plane_z: float = PARK_M
    ) -> None:
        m, g = twin.model, self._geoms[leg]
        if mode == "floor":
            m.geom_contype[g], m.geom_conaffinity[g] = self._type[0][g], self._type[1][g]
        else:  # swing or reentry: only its own floor (bit 2 << leg) can touch it
            m.geom_contype[g], m.geom_conaffinity[g] = 2 << leg, 0
        self.mode[leg] = mode
        self.plane_z[leg] = plane_z
        twin.data.mocap_pos[self._mocap[leg], 2] = plane_z

    def _penetration_m(self, twin: biped_twin.BipedTwin, leg: int | None) -> float:
        """Deepest contact (m, >= 0) with ``leg``'s landing floor, or (None) the tank's."""
        d = twin.data
        if d.ncon == 0:
            return 0.0
        geom = np.asarray(d.contact.geom).reshape(-1, 2)[: d.ncon]
        on = (geom == (twin._floor if leg is None else self._planes[leg])).any(axis=1)
        return float(max(0.0, -np.asarray(d.contact.dist)[: d.ncon][on].min())) if on.any() else 0.0

    def before_step(self, twin: biped_twin.BipedTwin, action: int, t_s: float) -> None:
        dt = twin.model.opt.timestep
        self.floor_gap_m = max(self.floor_gap_m, self._penetration_m(twin, None))
        for leg in range(biped_params.N_LEGS):
            swinging = bool(self.swing[action, leg])
            mode = self.mode[leg]
            if swinging and mode != "swing":
                self._set(twin, leg, "swing")
            elif not swinging and mode == "swing":
                low = self.lowest_m(twin, leg)
                if low >= 0:
                    self._set(twin, leg, "floor")
                else:
                    self.reentries += 1
                    self.max_depth_m = max(self.max_depth_m, -low)
                    self.rate[leg] = -low / (RISE_ACTIONS * self.period_s)
                    self._set(twin, leg, "reentry", low)
            elif mode == "reentry":
                self.landing_gap_m = max(self.landing_gap_m, self._penetration_m(twin, leg))
                z = self.plane_z[leg] + self.rate[leg] * dt
                if z >= 0:
                    self._set(twin, leg, "floor")
                else:
                    self._set(twin, leg, "reentry", z)


def envelope_params(reading: str) -> biped_params.BipedParams:
    """The chosen float (:data:`octolib.biped.float.HEADLINE`) with legs under ``reading``."""
    return floats.headline_params(base=biped_params.params_for_reading(reading))


def run_envelope(reading: str, period_s: float, cycles: int, timestep_s: float) -> dict:
    """One envelope walk of the paper's gait: advance per cycle after the first (cm), the
    largest tilt (deg, locked: near 0) and the touchdowns' counts (:class:`Envelope`)."""
    p = envelope_params(reading)
    cfg = floats.walk_config(p, cycles, period_s, timestep_s=timestep_s)
    env = Envelope(period_s, gaits.swing_mask(gaits.gait(cfg.gait)))
    run = walking.run_walk(cfg, prepare=env.prepare, before_step=env.before_step)
    met = walk_metrics.metrics(run.frame, run.cycle_s, run.stable)
    ss = walk_metrics.steady_state(run.frame, run.cycle_s)
    return {
        "reading": reading,
        "period_s": float(period_s),
        "timestep_s": float(timestep_s),
        "distance_per_cycle_cm": met.distance_per_cycle_cm,
        "mean_speed_cm_s": met.mean_speed_cm_s,
        "advances_cm": ", ".join(f"{a:.2f}" for a in ss.advances_cm),
        "max_tilt_deg": met.max_tilt_deg,
        "stable": bool(run.stable),
        "reentries": env.reentries,
        "max_landing_depth_mm": env.max_depth_m * 1e3,
        "landing_gap_mm": env.landing_gap_m * 1e3,
        "floor_gap_mm": env.floor_gap_m * 1e3,
    }


def envelope_table(
    readings: tuple[str, ...],
    periods_s: tuple[float, ...],
    cycles: int,
    steps_s: tuple[float, ...] = biped_params.CHECK_STEPS_S,
    step_period_s: float = PAPER_IMPLIED_PERIOD_S,
) -> pd.DataFrame:
    """Envelope walks of each reading at each period (s) at the twin's step, and at
    ``step_period_s`` also at every step of ``steps_s``: one row per walk (cached)."""
    if cycles < 2:
        raise ValueError(f"cycles={cycles}: a walk needs 2 cycles (the first is left out)")
    for r in readings:
        legs.check_reading(r)
    if any(not T > 0 for T in periods_s):
        raise ValueError(f"periods_s={periods_s} must be positive")
    cases = [(r, float(T), biped_params.DEFAULT_TIMESTEP_S) for r in readings for T in periods_s]
    cases += [
        (r, float(step_period_s), float(dt))
        for r in readings
        for dt in steps_s
        if (r, float(step_period_s), float(dt)) not in cases
    ]
    config = {
        "cases": cases,
        "cycles": cycles,
        "params": {r: envelope_params(r).as_dict() for r in readings},
        "lock": [LOCK_DAMPING, RISE_ACTIONS],
        "walk": walking.cache_config(floats.walk_config(biped_params.BipedParams(), cycles)),
    }

    def compute() -> pd.DataFrame:
        return pd.DataFrame([run_envelope(r, T, cycles, dt) for r, T, dt in cases])

    return cache.frame("biped_envelope", config, compute)


def no_slip_bounds_cm(readings: tuple[str, ...]) -> dict[str, float]:
    """Each reading's no-slip bound per cycle (cm): twice the F-to-B travel of its leg under
    water (:func:`octolib.biped.legs.leg_stroke`)."""
    out = {}
    for r in readings:
        p = envelope_params(r)
        out[r] = legs.leg_stroke(p.leg, bias_mm=p.bias_pull_mm, medium=p.medium).bound_cm_per_cycle
    return out

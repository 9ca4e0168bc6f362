"""The envelope's hooks (octolib.biped.envelope): orientation locked, the swing leg meets no
floor, and a leg that ends its swing below the floor lands on a floor at its lowest point
that rises back to the tank's floor."""

import mujoco
import numpy as np
import pytest

from octolib.biped import envelope
from octolib.biped import gait as gaits
from octolib.biped import twin as biped_twin


def _ready():
    twin = biped_twin.BipedTwin(envelope.envelope_params("tangent"))
    swing = gaits.swing_mask(gaits.gait(gaits.PAPER_GAIT))
    env = envelope.Envelope(0.5, swing)
    env.prepare(twin)
    return twin, env, swing


def _floor_contacts(twin, geoms) -> int:
    d = twin.data
    g = np.asarray(d.contact.geom).reshape(-1, 2)[: d.ncon]
    return int(sum(((g == twin._floor).any(axis=1)) & np.isin(g, list(geoms)).any(axis=1)))


def test_the_platform_s_hinges_are_locked_and_its_slides_free():
    twin, _, _ = _ready()
    m = twin.model
    for name, locked in (
        ("root_pitch", True),
        ("root_roll", True),
        ("root_yaw", True),
        ("root_x", False),
    ):
        dof = m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)]
        assert bool(m.dof_damping[dof] == envelope.LOCK_DAMPING) is locked


def test_a_swinging_leg_meets_no_floor_and_lands_without_penetration():
    twin, env, swing = _ready()
    m, d = twin.model, twin.data
    a_swing1 = int(np.flatnonzero(swing[:, 0] & ~swing[:, 1])[0])
    a_stance1 = int(np.flatnonzero(~swing[:, 0])[0])
    zq = m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "root_z")]
    d.qpos[zq] -= 0.006  # every foot 5 mm below the floor's level
    mujoco.mj_forward(m, d)
    leg1 = set(int(g) for g in env._geoms[0])
    assert _floor_contacts(twin, leg1) > 0
    env.before_step(twin, a_swing1, 0.0)
    mujoco.mj_forward(m, d)
    assert env.mode[0] == "swing" and _floor_contacts(twin, leg1) == 0
    low = env.lowest_m(twin, 0)
    assert low < -0.004
    env.before_step(twin, a_stance1, 0.5)
    mujoco.mj_forward(m, d)
    assert env.mode[0] == "reentry" and env.plane_z[0] == pytest.approx(low)
    assert env.reentries == 1 and env.max_depth_m == pytest.approx(-low)
    assert env._penetration_m(twin, 0) < 1e-9  # touching its own floor, not in it
    g = np.asarray(d.contact.geom).reshape(-1, 2)[: d.ncon]
    assert (g == env._planes[0]).any(axis=1).sum() >= 1  # and standing on it
    for _ in range(int(round(0.5 / m.opt.timestep)) + 2):  # one action: back to the floor
        env.before_step(twin, a_stance1, 0.5)
    assert env.mode[0] == "floor"
    assert m.geom_contype[env._geoms[0]].tolist() == env._type[0][env._geoms[0]].tolist()


def test_envelope_table_checks_its_inputs():
    with pytest.raises(ValueError, match="bend reading 'arc'"):
        envelope.envelope_table(("arc",), (0.5,), 2)
    with pytest.raises(ValueError, match="cycles=1"):
        envelope.envelope_table(("tangent",), (0.5,), 1)


def test_the_paper_implies_a_period_of_0_466_s():
    assert envelope.PAPER_IMPLIED_PERIOD_S == pytest.approx(14.5 / 7.78 / 4, abs=1e-3)

"""Granular resistive forces (RFT, Li, Zhang & Goldman 2013) on the biped's feet."""

import mujoco
import numpy as np
import pytest

from octolib.biped import params as biped_params
from octolib.biped import sand, sand_feet
from octolib.biped import twin as biped_twin

MED = sand.SandMedium()


def test_generic_fit_is_normalised_to_vertical_penetration():
    ax, az = sand.alpha_generic(0.0, np.pi / 2)
    assert az == pytest.approx(1.0, abs=1e-12) and ax == pytest.approx(0.0, abs=1e-12)


def test_series_without_trig_matches_the_fourier_form():
    rng = np.random.default_rng(1)
    b, g = rng.uniform(-np.pi / 2, np.pi / 2, 200), rng.uniform(-np.pi / 2, np.pi / 2, 200)
    ax, az = sand.alpha_generic(b, g)
    ax2, az2 = sand._series(np.cos(2 * b), np.sin(2 * b), np.cos(g), np.sin(g))
    assert np.allclose(ax, ax2, atol=1e-14) and np.allclose(az, az2, atol=1e-14)


def test_submerged_scale_is_buoyancy_reduced():
    assert MED.zeta_n_m3 == pytest.approx(0.8e6 * (2650 - 998) / 2650)
    assert sand.SandMedium(scale=2.0).zeta_n_m3 == pytest.approx(2 * MED.zeta_n_m3)
    with pytest.raises(ValueError, match="grain density"):
        sand.SandMedium(grain_density_kg_m3=900.0)


def test_plate_pushed_down_meets_force_proportional_to_depth():
    area = 1e-4
    depths = np.array([0.002, 0.004, 0.008])
    f = np.array(
        [
            sand.element_forces([[0, 0, -1]], [[0, 0, -0.05]], [d], [area], MED, fade=False)[0]
            for d in depths
        ]
    )
    # published slope: alpha_z(0, pi/2) = zeta (generic value 1), per unit area
    assert np.allclose(f[:, 2] / depths, MED.zeta_n_m3 * area, rtol=1e-12)
    assert np.allclose(f[:, :2], 0, atol=1e-15)
    # a plate above the surface, or a trailing face, feels nothing
    assert not sand.element_forces([[0, 0, -1]], [[0, 0, -0.05]], [-0.001], [area], MED).any()
    assert not sand.element_forces([[0, 0, 1]], [[0, 0, -0.05]], [0.004], [area], MED).any()


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_drag_opposes_horizontal_motion(sign):
    # a vertical plate (normal along the motion) dragged sideways at 5 mm depth: alpha_x 0.37
    for axis in (0, 1):
        n = np.zeros(3)
        n[axis] = sign
        f = sand.element_forces([n], [0.05 * n], [0.005], [1e-4], MED, fade=False)[0]
        assert f[axis] * sign < 0
        assert abs(f[axis]) == pytest.approx(0.37 * MED.zeta_n_m3 * 0.005 * 1e-4, rel=1e-9)
        assert abs(f[1 - axis]) < 1e-15
        assert f[2] == pytest.approx(0.037 * MED.zeta_n_m3 * 0.005 * 1e-4, rel=1e-9)


def test_pulling_up_meets_downward_resistance():
    f = sand.element_forces([[0, 0, 1]], [[0, 0, 0.05]], [0.005], [1e-4], MED, fade=False)[0]
    # alpha_z(0, -pi/2) = 0.206 + 0.169 - 0.212 - 0.358 - 0.055 = -0.25
    assert f[2] == pytest.approx(-0.25 * MED.zeta_n_m3 * 0.005 * 1e-4, rel=1e-9)


def test_fade_in_and_sphere_force():
    c = np.array([0.0, 0.0, 0.010])
    f_fast, _ = sand.sphere_force(c, 0.005, [0, 0, -0.2], np.zeros(3), 0.015, MED)
    f_slow, _ = sand.sphere_force(c, 0.005, [0, 0, -0.001], np.zeros(3), 0.015, MED)
    assert f_fast[2] > 0 and 0 < f_slow[2] < 0.25 * f_fast[2]
    f_x, _ = sand.sphere_force(c, 0.005, [0.2, 0, 0], np.zeros(3), 0.015, MED)
    assert f_x[0] < 0 and abs(f_x[1]) < 1e-9 * abs(f_x[0])
    out, _ = sand.sphere_force(np.array([0, 0, 0.03]), 0.005, [0, 0, -0.2], np.zeros(3), 0.015, MED)
    assert not out.any()


@pytest.mark.slow  # over 20 s on 2 cores
def test_standing_twin_is_carried_by_the_sand_and_deterministic():
    # at the earlier twin's 0.10 N the 1.5 cm layer carries the robot; at the paper's 0.41 N
    # its 5 mm feet sink through it onto the rigid tank bottom (a finding of notebook 04)
    light = biped_params.BipedParams(wet_weight_n=0.10)
    runs = []
    for _ in range(2):
        t = biped_twin.BipedTwin(light, "sand")
        for _ in range(round(1.2 / t.model.opt.timestep)):
            t.step()
        runs.append((t.data.qpos.copy(), t.sand.last_force_n.copy(), t.foot_clearance_m()))
    (q1, f1, c1), (q2, _, _) = runs
    assert np.array_equal(q1, q2)
    wet = biped_twin.BipedTwin(light, "flat").buoyancy_budget().wet_weight_n
    assert f1[:, 2].sum() == pytest.approx(wet, rel=0.2)
    layer = biped_params.floor_params("sand").layer_m
    assert np.all(c1 < 0) and np.all(c1 > -layer)  # sunk in, above the rigid bottom
    heavy = biped_twin.BipedTwin(biped_params.BipedParams(), "sand")
    for _ in range(round(1.2 / heavy.model.opt.timestep)):
        heavy.step()
    assert np.all(heavy.foot_clearance_m() < -layer + 1e-3)  # on the bottom
    assert heavy.sand.last_force_n[:, 2].sum() < 0.1 * heavy.buoyancy_budget().wet_weight_n


def _balls_spec(n: int, timestep_s: float | None = None) -> mujoco.MjSpec:
    """``n`` free 3 g spheres of radius 5 mm (geoms ``foot0`` ...), 5 cm apart along x at
    z = 0, no gravity and no contacts."""
    spec = mujoco.MjSpec()
    if timestep_s is not None:
        spec.option.timestep = timestep_s
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.gravity = [0, 0, 0]
    for j in range(n):
        body = spec.worldbody.add_body(name=f"ball{j}", pos=[0.05 * j, 0, 0])
        body.add_freejoint()
        body.add_geom(
            name=f"foot{j}",
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[0.005, 0, 0],
            mass=0.003,
            contype=0,
            conaffinity=0,
        )
    return spec


def _ball_in_sand(timestep_s: float, implicit: bool, vx_m_s: float = 0.02):
    """A free 3 g sphere (radius 5 mm) half buried in sand, sliding along x, no gravity."""
    m = _balls_spec(1, timestep_s).compile()
    d = mujoco.MjData(m)
    d.qvel[0] = vx_m_s
    mujoco.mj_forward(m, d)
    feet = sand_feet.SandFeet(
        m, [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "foot0")], 0.0, MED, implicit=implicit
    )
    return m, d, feet


def _step(m, d, feet):
    mujoco.mj_step1(m, d)
    feet.apply(d)
    mujoco.mj_step2(m, d)


@pytest.mark.parametrize("dt", [5e-3, 2e-2, 1e-1, 1.0])
def test_implicit_force_never_reverses_the_foot_in_one_step(dt):
    m, d, feet = _ball_in_sand(dt, implicit=True)
    _step(m, d, feet)
    assert feet.last_force_n[0, 0] < 0  # drag against the motion ...
    assert 0 <= d.qvel[0] < 0.02  # ... that slows it, never reverses it
    assert feet.last_residual_m_s <= sand_feet.NEWTON_TOL * MED.v0_m_s
    # the explicit force from the start-of-step velocity overshoots at these step sizes
    # (drag ~0.05 N on 3 g: dt F / m >> 2 cm/s), which is why it does not converge in dt
    m, d, feet = _ball_in_sand(dt, implicit=False)
    _step(m, d, feet)
    assert d.qvel[0] < 0


def test_implicit_force_tends_to_the_explicit_one_as_dt_shrinks(monkeypatch):
    # the scheme's limit, solved tightly (the default tolerance would stop before the gap)
    monkeypatch.setattr(sand_feet, "NEWTON_TOL", 1e-6)
    gap = []
    for dt in (1e-6, 1e-5, 1e-4, 1e-3):
        f = []
        for implicit in (True, False):
            m, d, feet = _ball_in_sand(dt, implicit)
            _step(m, d, feet)
            f.append(feet.last_force_n[0].copy())
        gap.append(np.linalg.norm(f[0] - f[1]) / np.linalg.norm(f[1]))
    # first order in dt: about x 10 per decade, the same force in the limit
    assert gap[0] < 2e-3 and all(5 < b / a < 20 for a, b in zip(gap[:2], gap[1:3], strict=False))
    assert gap[3] > 0.3  # at 1 ms the ball stops in one step


@pytest.mark.slow  # over 20 s on 2 cores
def test_standing_twin_sinks_to_the_same_depth_at_half_the_timestep():
    depth = {}
    for dt in (1e-3, 5e-4):
        t = biped_twin.BipedTwin(biped_params.BipedParams(), "sand", timestep_s=dt)
        for _ in range(int(round(1.2 / dt))):
            t.step()
        depth[dt] = t.foot_clearance_m()
    assert np.all(depth[1e-3] < -0.005)  # sunk several mm into the sand
    assert np.allclose(depth[1e-3], depth[5e-4], atol=2e-5)  # within 20 um


def test_leading_share_is_a_continuous_disc_fraction():
    cap = sand.element_cap_sin(48)
    assert cap == pytest.approx(np.sqrt(1 - (1 - 2 / 48) ** 2))
    share = sand.leading_share(np.array([-1.0, -cap, 0.0, cap, 1.0]), cap)
    assert np.allclose(share, [0, 0, 0.5, 1, 1], atol=1e-15)
    c = np.linspace(-cap, cap, 2001)
    s = sand.leading_share(c, cap)
    assert np.all(np.diff(s) >= 0) and np.abs(np.diff(s)).max() < 2e-3  # no jumps
    assert np.allclose(s + sand.leading_share(-c, cap), 1)  # odd about 1/2
    assert np.array_equal(sand.leading_share(c, 0.0), (c > 0).astype(float))


def test_smooth_leading_side_removes_the_jumps_but_keeps_the_force():
    c = np.array([0.0, 0.0, 0.012])
    angles = np.radians(np.linspace(0, 30, 301))  # turn a 5 cm/s velocity in the x-z plane
    f = {}
    for smooth in (True, False):
        f[smooth] = np.array(
            [
                sand.sphere_force(
                    c,
                    0.005,
                    0.05 * np.array([np.cos(a), 0, -np.sin(a)]),
                    np.zeros(3),
                    0.015,
                    MED,
                    smooth_lead=smooth,
                )[0]
                for a in angles
            ]
        )
    scale = np.abs(f[False]).max()
    assert np.abs(np.diff(f[False], axis=0)).max() > 0.02 * scale  # sharp switch: jumps
    assert np.abs(np.diff(f[True], axis=0)).max() < 0.005 * scale  # smooth share: none
    assert np.allclose(f[True], f[False], atol=0.1 * scale)  # the same force otherwise


def _two_balls():
    """Two free 5 mm spheres (no gravity, no contacts) with their SandFeet at z = 0."""
    m = _balls_spec(2).compile()
    feet = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"foot{j}") for j in range(2)]
    return m, mujoco.MjData(m), sand_feet.SandFeet(m, feet, 0.0, MED)


def test_vectorised_force_and_jacobian_match_the_element_path():
    # SandFeet's one-call RFT (both feet, u and its three probes at once) against the
    # per-element path (sphere_force -> element_forces) on random states: depth from one
    # element wet to buried, speeds 10 um/s .. 0.3 m/s (below and above v0), spins up to
    # 30 rad/s, and straight-down velocities without spin (the vertical-plane case)
    m, d, feet = _two_balls()
    rng = np.random.default_rng(7)
    r = 0.005
    worst_f = worst_t = worst_c = 0.0
    for trial in range(200):
        vertical = trial % 10 == 0
        d.qpos[[2, 9]] = rng.uniform(-0.02, 0.9 * r, 2)  # centres' heights, surface at 0
        mujoco.mj_forward(m, d)
        u = rng.normal(size=(2, 3))
        u *= (10 ** rng.uniform(-5, np.log10(0.3), (2, 1))) / np.linalg.norm(u, axis=1)[:, None]
        w = rng.normal(size=(2, 3)) * rng.uniform(0, 30, (2, 1))
        if vertical:
            u[:, :2], w[:] = 0.0, 0.0
        ws, scale_pi, spin = feet._elements(d, [0, 1], w)
        F, C, rows = feet._force_jacobian(ws, scale_pi, spin, u.ravel())
        fr = rows.reshape(3, 2, feet.n)
        torque = (ws.rel_a * fr[sand_feet._ROLL2] - ws.rel_b * fr[sand_feet._ROLL1]).sum(axis=2).T
        for j in range(2):
            c = d.geom_xpos[feet.geoms[j]]
            f_ref, t_ref = sand.sphere_force(c, r, u[j], w[j], 0.0, MED, feet.n)
            big = max(np.abs(f_ref).max(), 1e-300)
            worst_f = max(worst_f, np.abs(F[3 * j : 3 * j + 3] - f_ref).max() / big)
            worst_t = max(worst_t, np.abs(torque[j] - t_ref).max() / (r * big))
            # the old path's Jacobian: forward differences of sphere_force, same steps
            h = sand_feet.FD_STEP * min(max(np.linalg.norm(u[j]), 1e-6 * MED.v0_m_s), MED.v0_m_s)
            C_ref = np.column_stack(
                [
                    (sand.sphere_force(c, r, u[j] + h * e, w[j], 0.0, MED, feet.n)[0] - f_ref) / h
                    for e in np.eye(3)
                ]
            )
            block = C[3 * j : 3 * j + 3, 3 * j : 3 * j + 3]
            worst_c = max(worst_c, np.abs(block - C_ref).max() / max(np.abs(C_ref).max(), 1e-300))
        assert not C[:3, 3:].any() and not C[3:, :3].any()  # feet do not share elements
    assert worst_f < 1e-12 and worst_t < 1e-12 and worst_c < 1e-9, (worst_f, worst_t, worst_c)


def test_applied_sand_force_solves_the_implicit_step_with_the_element_forces():
    # the standing twin at the paper's buoyancy, both feet in the sand: the applied force
    # is the element path's force at the solved end velocity u, and u solves
    # u = v_free + A F(u) with that force to the residual the solver reports (here a step
    # where Newton stops short of NEWTON_TOL, within the documented 0.2 v0)
    t = biped_twin.BipedTwin(biped_params.BipedParams(), "sand")
    t.sand.constraint_aware = False  # the residual below is the free-mobility one
    for _ in range(round(0.3 / t.model.opt.timestep)):
        t.step()
    m, d, feet = t.model, t.data, t.sand
    mujoco.mj_step1(m, d)
    probe = mujoco.MjData(m)
    mujoco.mj_copyData(probe, m, d)
    probe.xfrc_applied[:] = 0.0
    v_free, A = feet.mobility(probe, [0, 1])
    feet.apply(d)
    u = feet._last_u[2]
    F = []
    for j, g in enumerate(feet.geoms):
        vel = np.zeros(6)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_GEOM, g, vel, 0)
        f, _ = sand.sphere_force(
            d.geom_xpos[g], feet.radii[j], u[3 * j : 3 * j + 3], vel[:3], feet.surface_z_m, MED
        )
        F.append(f)
    F = np.concatenate(F)
    assert np.abs(F).max() > 0.01  # the feet carry load
    assert np.allclose(feet.last_force_n.ravel(), F, rtol=1e-10, atol=1e-12)
    res = np.abs(u - v_free - A @ F).max()
    assert res == pytest.approx(feet.last_residual_m_s, rel=1e-6)
    assert res <= 0.2 * MED.v0_m_s


def _end_velocity_mismatch(
    constraint_aware: bool, at_s: float, params: biped_params.BipedParams | None = None
) -> tuple[float, float, int]:
    """(max |J qvel_end - u|, the solver's reported residual, constraint rows) of one sand
    step of the standing twin (``params``, default the default twin) at ``at_s``: J the feet
    centres' Jacobian at the step's start, u the end velocity the sand force was solved for,
    qvel_end what MuJoCo integrated."""
    t = biped_twin.BipedTwin(params or biped_params.BipedParams(), "sand")
    t.sand.constraint_aware = constraint_aware
    while t.data.time < at_s - 1e-12:
        t.step()
    m, d, feet = t.model, t.data, t.sand
    mujoco.mj_step1(m, d)
    J = np.vstack([_geom_jac(m, d, g) for g in feet.geoms])
    feet.apply(d)
    u, nefc = feet._last_u[2], d.nefc
    mujoco.mj_step2(m, d)
    return float(np.abs(J @ d.qvel - u).max()), feet.last_residual_m_s, nefc


def _geom_jac(m, d, g):
    jac = np.zeros((3, m.nv))
    mujoco.mj_jacGeom(m, d, jac, None, g)
    return jac


def test_sand_force_is_solved_with_the_floor_contact_responding():
    # at 0.8 s the standing twin's feet have sunk through the layer onto the rigid tank
    # bottom (contact rows active): the velocity MuJoCo integrates is the one the sand force
    # was evaluated at, to the solver's residual; holding the contact force at its sand-free
    # value (the earlier solve) misses it by far more than its own tolerance
    miss, res, nefc = _end_velocity_mismatch(True, 0.8)
    assert nefc > 0
    assert miss == pytest.approx(res, rel=1e-6, abs=1e-9)
    assert miss <= sand_feet.NEWTON_TOL * MED.v0_m_s
    # the earlier solve, on the 0.4 kg float it was found on (on the default's heavier platform
    # it does not even reach its own tolerance):
    shrunk = biped_params.BipedParams(float_resolution="balloons shrunk")
    miss, res, nefc = _end_velocity_mismatch(True, 0.8, shrunk)
    assert nefc > 0 and miss <= sand_feet.NEWTON_TOL * MED.v0_m_s
    old_miss, old_res, _ = _end_velocity_mismatch(False, 0.8, shrunk)
    assert old_res <= sand_feet.NEWTON_TOL * MED.v0_m_s  # its own residual says converged ...
    assert old_miss > 5 * sand_feet.NEWTON_TOL * MED.v0_m_s  # ... at a velocity never reached

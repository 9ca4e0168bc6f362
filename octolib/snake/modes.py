"""Bending modes of the soft snake: analytic, discrete and measured.

The soft robot is a chain of 116 slices joined by 115 elastomer hinges of stiffness k
(:meth:`octolib.snake.twin.SnakeParams.hinge_stiffness_nm_per_rad`). Seen from afar it is
a free-free Euler-Bernoulli beam of bending stiffness EI = k l (l the slice pitch) and mass
per length mu = m / L, whose first bending mode is

    omega_1 = (beta_1 L)^2 sqrt(EI / (mu L^4)),  beta_1 L = 4.7300 (free-free).

A segment (5.4 cm) has the same formula with its own length (free-free), or beta_1 L =
1.8751 clamped at one end and free at the other. In water a strip of a flat plate moving
across its 1.5 cm face carries an added mass rho pi (w / 2)^2 per length (potential flow),
which lowers the real robot's mode by sqrt(mu / (mu + m_a)); MuJoCo's inertia-based fluid
model has drag only, no added mass, so the twin's wet mode is its dry mode, damped.

Three ways to get omega_1, from the model's own matrices (:func:`discrete_modes`: the
generalised eigenproblem K v = omega^2 M v at the straight pose, a check of the beam
formula), and measured on the twin by free decay (:func:`free_decay`: the body is bent into
its first mode shape, released at rest, and the mid-body bending angle fitted by a damped
sinusoid), with the fluid off and on.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import pandas as pd
import scipy.linalg
import scipy.optimize

from octolib.core import cache
from octolib.core.fluid import SNAKE_WATER
from octolib.snake import twin

DEFAULT_PARAMS = twin.SnakeParams()

BETA1_FREE_FREE = 4.730041
BETA1_CLAMPED_FREE = 1.875104


def slice_inertia_kgm2() -> float:
    """A soft slice's own moment of inertia about its hinge (kg m^2): a uniform slice of the
    body's mass per slice, pitch l, about its end (m l^2 / 3)."""
    nbody = twin.soft_bodies()
    return twin.MASS_KG / nbody * (twin.LENGTH_M / nbody) ** 2 / 3


def bending_stiffness_nm2(params: twin.SnakeParams = DEFAULT_PARAMS) -> float:
    """EI (N m^2) of the chain seen as a beam: k l, one elastic hinge per slice pitch l, when
    the driven hinges are elastic too (our variant). On the paper's segment (``active_elastic``
    False) only the 55 passive hinges are, and EI = k L / 55 (about 2.1 k l: the driven pairs
    at the segments' joins make the passive hinges' spacing a little over two pitches) is the
    body's stiffness with its driven hinges held (at their stops): free within +-3 deg, the
    torque-driven pins add no stiffness and the body has no elastic bending mode there
    (:func:`mechanism_modes`)."""
    nbody = twin.soft_bodies()
    k = params.hinge_stiffness_nm_per_rad(nbody)
    if params.active_elastic:
        return k * twin.LENGTH_M / nbody
    return k * twin.LENGTH_M / (twin.N_SEGMENTS * twin.PASSIVE_PER_SEGMENT)


def added_mass_kg_per_m(width_m: float = twin.WIDTH_M) -> float:
    """Potential-flow added mass per length of a flat strip moving across its face
    (rho pi (w / 2)^2, kg/m)."""
    return SNAKE_WATER.density_kg_m3 * np.pi * (width_m / 2) ** 2


def beam_mode_rad_s(
    ei_nm2: float, length_m: float, mass_per_m: float, beta_l: float = BETA1_FREE_FREE
) -> float:
    """First bending mode (rad/s) of a uniform beam, (beta L)^2 sqrt(EI / (mu L^4))."""
    return beta_l**2 * np.sqrt(ei_nm2 / (mass_per_m * length_m**4))


def analytic_modes(params: twin.SnakeParams = DEFAULT_PARAMS) -> dict[str, float]:
    """First bending modes (rad/s) of the body and of one segment from the beam formula:
    ``body_dry``, ``body_water`` (with the strip added mass), ``segment_free_free``,
    ``segment_clamped_free`` (dry), and the local hinge mode ``hinge_local`` =
    sqrt(k / (armature + the slice's inertia about its hinge)) that the step must resolve."""
    ei = bending_stiffness_nm2(params)
    mu = twin.MASS_KG / twin.LENGTH_M
    seg = twin.LENGTH_M / twin.N_SEGMENTS
    nbody = twin.soft_bodies()
    slice_inertia = slice_inertia_kgm2()
    k = params.hinge_stiffness_nm_per_rad(nbody)
    return {
        "body_dry": beam_mode_rad_s(ei, twin.LENGTH_M, mu),
        "body_water": beam_mode_rad_s(ei, twin.LENGTH_M, mu + added_mass_kg_per_m()),
        "segment_free_free": beam_mode_rad_s(ei, seg, mu),
        "segment_clamped_free": beam_mode_rad_s(ei, seg, mu, BETA1_CLAMPED_FREE),
        "hinge_local": float(np.sqrt(k / (params.armature_kgm2 + slice_inertia))),
    }


def _hinge_dofs(model: mujoco.MjModel) -> np.ndarray:
    return model.jnt_dofadr[twin.hinge_joint_ids(model)]  # body order, head first


def _mass_and_stiffness(params: twin.SnakeParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The soft model's mass matrix (nv, nv) at the straight pose, its joint stiffnesses (nv,)
    and which dofs are driven hinges (nv,) bool."""
    model = twin.build_model("soft", params)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    m = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, m)
    k = np.zeros(model.nv)
    driven = np.zeros(model.nv, bool)
    for j in range(model.njnt):
        k[model.jnt_dofadr[j]] = model.jnt_stiffness[j]
    driven[model.jnt_dofadr[model.actuator_trnid[:, 0]]] = True
    return m, k, driven


def discrete_modes(
    params: twin.SnakeParams = DEFAULT_PARAMS, n: int = 3, driven_held: bool | None = None
) -> np.ndarray:
    """The ``n`` lowest bending frequencies (rad/s) of the soft model at the straight pose:
    K v = omega^2 M v with M MuJoCo's mass matrix (rotor inertia included) and K the hinge
    stiffnesses; the three rigid-body modes of the free root (zero frequency) are dropped.
    ``driven_held``: lock the driven hinges (their dofs removed), as at their stops; by
    default they are held when they carry no spring (the paper's segment, where free they are
    mechanisms of zero frequency, :func:`mechanism_modes`) and free when they are elastic."""
    m, k, driven = _mass_and_stiffness(params)
    held = (not params.active_elastic) if driven_held is None else driven_held
    keep = ~driven if held else np.ones(len(k), bool)
    w2 = scipy.linalg.eigh(np.diag(k[keep]), m[np.ix_(keep, keep)], eigvals_only=True)
    w2 = np.sort(w2[w2 > 1e-9 * w2.max()])
    return np.sqrt(w2[:n])


def mechanism_modes(params: twin.SnakeParams = DEFAULT_PARAMS) -> int:
    """How many zero-frequency modes the soft chain has besides its three rigid-body modes,
    with every hinge free: the driven hinges that carry no spring (60 on the paper's segment,
    0 with the elastomer on them too): bending the body there costs no elastic energy."""
    m, k, _ = _mass_and_stiffness(params)
    w2 = scipy.linalg.eigh(np.diag(k), m, eigvals_only=True)
    return int(np.sum(w2 <= 1e-9 * w2.max())) - 3


def mode_shape_angles(model: mujoco.MjModel, params: twin.SnakeParams) -> np.ndarray:
    """Hinge angles (rad, one per hinge dof) of the discrete first bending mode."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    m = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, m)
    k = np.zeros(model.nv)
    for j in range(model.njnt):
        k[model.jnt_dofadr[j]] = model.jnt_stiffness[j]
    w2, v = scipy.linalg.eigh(np.diag(k), m)
    first = int(np.argmax(w2 > 1e-9 * w2.max()))
    return v[_hinge_dofs(model), first]


def free_decay(
    params: twin.SnakeParams = DEFAULT_PARAMS,
    fluid: bool = True,
    peak_deg: float = 1.0,
    duration_s: float | None = None,
) -> dict:
    """Free decay of the first bending mode on the twin: the straight soft robot is bent into
    the discrete first mode (largest hinge angle ``peak_deg``, inside the +-3 deg stops),
    released at rest and simulated with ``mj_step`` (fluid on or off). The mid-body bending
    angle (sum of the middle segment's hinge angles) is fitted by
    a e^(-zeta omega_n t) cos(omega_d t + p) + c. Returns ``omega_d`` (rad/s, the measured
    damped frequency), ``zeta`` (damping ratio), ``omega_n`` = omega_d / sqrt(1 - zeta^2),
    ``t_s`` and ``signal_rad`` (the record), ``fit_rms_rad`` (residual)."""
    p = params
    model = twin.build_model("soft", p)
    if not fluid:
        model.opt.density = 0.0
        model.opt.viscosity = 0.0
    data = mujoco.MjData(model)
    shape = mode_shape_angles(model, p)
    shape = shape * np.radians(peak_deg) / np.abs(shape).max()
    hinge_q = model.jnt_qposadr[twin.hinge_joint_ids(model)]
    data.qpos[hinge_q] = shape
    mujoco.mj_forward(model, data)
    guess = discrete_modes(p, 1)[0]
    if duration_s is None:
        duration_s = float(np.clip(4 * 2 * np.pi / guess, 2.0, 60.0))
    nstep = int(round(duration_s / model.opt.timestep))
    nb = len(hinge_q)
    mid = hinge_q[2 * nb // 5 : 3 * nb // 5]
    sig = np.empty(nstep)
    for i in range(nstep):
        mujoco.mj_step(model, data)
        sig[i] = data.qpos[mid].sum()
    t = (np.arange(nstep) + 1) * model.opt.timestep

    def f(tt, a, zw, wd, ph, c):
        return a * np.exp(-zw * tt) * np.cos(wd * tt + ph) + c

    a0 = float(np.abs(sig).max())
    best = None
    for wd0 in (guess, 0.8 * guess, 1.2 * guess):
        try:
            par, _ = scipy.optimize.curve_fit(
                f, t, sig, p0=[a0, 0.1 * wd0, wd0, 0.0, 0.0], maxfev=20000
            )
        except RuntimeError:
            continue
        rms = float(np.sqrt(np.mean((f(t, *par) - sig) ** 2)))
        if best is None or rms < best[1]:
            best = (par, rms)
    if best is None:
        raise RuntimeError("free decay: the damped-sinusoid fit did not converge")
    par, rms = best
    wd, zw = abs(par[2]), par[1]
    zeta = float(zw / np.hypot(zw, wd))
    return {
        "omega_d": float(wd),
        "zeta": zeta,
        "omega_n": float(wd / np.sqrt(max(1 - zeta**2, 1e-12))),
        "t_s": t,
        "signal_rad": sig,
        "fit_rms_rad": rms,
        "amplitude_rad": a0,
    }


def mode_table(params: twin.SnakeParams, modulus_factors: tuple[float, ...]) -> pd.DataFrame:
    """For each factor on the elastomer's Young's modulus: the analytic modes, the discrete
    first mode and the free-decay frequency and damping, dry and in the twin's water (rad/s).
    Columns ``E_factor``, ``E_pa``, ``k_nm_per_rad``, the :func:`analytic_modes` keys,
    ``discrete``, ``decay_dry``, ``decay_water``, ``zeta_dry``, ``zeta_water``."""
    rows = []
    for fct in modulus_factors:
        p = params.with_(elastomer_modulus_pa=params.elastomer_modulus_pa * fct)
        dry = free_decay(p, fluid=False)
        wet = free_decay(p, fluid=True)
        rows.append(
            {
                "E_factor": fct,
                "E_pa": p.elastomer_modulus_pa,
                "k_nm_per_rad": p.hinge_stiffness_nm_per_rad(),
                **analytic_modes(p),
                "discrete": float(discrete_modes(p, 1)[0]),
                "decay_dry": dry["omega_n"],
                "decay_water": wet["omega_d"],
                "zeta_dry": dry["zeta"],
                "zeta_water": wet["zeta"],
            }
        )
    return pd.DataFrame(rows)


@dataclass(frozen=True)
class ModesStudy:
    """Notebook 06's bending-mode section: the :func:`mode_table` over the modulus factors
    (cached) and the twin's own first mode released dry and in water (:func:`free_decay`)."""

    table: pd.DataFrame
    decay_dry: dict
    decay_wet: dict


def modes_study(params: twin.SnakeParams, modulus_factors: tuple[float, ...]) -> ModesStudy:
    """The :class:`ModesStudy` of ``params``: the mode table from ``data/`` when this code
    computed it before (keyed on the snake's code), the two free decays run now."""
    table = cache.frame(
        "snake_modes",
        {"params": params.as_dict(), "factors": list(modulus_factors)},
        lambda: mode_table(params, modulus_factors),
        system="snake",
    )
    return ModesStudy(table, free_decay(params, fluid=False), free_decay(params, fluid=True))


def hinge_line(params: twin.SnakeParams) -> str:
    """One line: the elastomer hinge's stiffness k and damping c, and how far a hinge of
    stiffness k bends under the full motor torque (deg)."""
    k = params.hinge_stiffness_nm_per_rad()
    bend_deg = np.degrees(params.torque_scale_nm / k)
    return (
        f"hinge k = {k:.3g} N m/rad, c = {params.hinge_damping_nms():.3g} N m s/rad; "
        f"a hinge of stiffness k bends {bend_deg:.2f} deg"
    )

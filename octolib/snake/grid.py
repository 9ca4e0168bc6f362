"""Grid search of open-loop gaits on ``mujoco.rollout``, cached and resumable in ``data/``.

The gait equation is open loop, so a gait's whole control sequence is computed before the
simulation; :class:`Engine` hands batches of them to a persistent
:class:`mujoco.rollout.Rollout` thread pool, in time blocks so that memory stays bounded,
and reduces each block to the metrics' time series at once.

:func:`grid` runs a grid as an :mod:`octolib.core.sweep` (chunks of gaits on the local or the
Ray executor, each finished chunk saved at once, resumable after any interruption) and caches
the merged table as ``data/<name>-<hash>.parquet``. The hash covers the robot, its
parameters, the gaits and the run length, so any change recomputes.
"""

from __future__ import annotations

import os

import mujoco
import mujoco.rollout
import numpy as np
import pandas as pd

from octolib.core import cache, sweep
from octolib.snake import metrics, twin

GAIT_COLUMNS = ["omega", "amplitude", "phi_deg"]


def table1_gaits(
    omega_every: int = 1, amplitude_every: int = 1, phi_every: int = 1
) -> pd.DataFrame:
    """The Table 1 grid (18 omega x 20 A x 10 phi = 3,600 gaits), optionally sub-sampled
    by keeping every k-th value of each axis (the last value is always kept). Columns
    ``omega`` (rad/s), ``amplitude`` (paper torque units), ``phi_deg`` (deg)."""

    def every(values: np.ndarray, k: int) -> np.ndarray:
        idx = sorted(set(range(0, len(values), k)) | {len(values) - 1})
        return values[idx]

    w = every(twin.TABLE1_OMEGA, omega_every)
    a = every(twin.TABLE1_AMPLITUDE, amplitude_every)
    p = every(twin.TABLE1_PHI_DEG, phi_every)
    return gait_grid(w, a, p)


def gait_grid(omega, amplitude, phi_deg) -> pd.DataFrame:
    """Every combination of the values of ``omega`` (rad/s), ``amplitude`` (paper torque
    units) and ``phi_deg`` (deg), omega slowest: the one gait-grid builder of the snake
    (Table 1, its sub-grids and every study's gait set). Columns :data:`GAIT_COLUMNS`."""
    W, A, P = np.meshgrid(
        np.asarray(omega, float),
        np.asarray(amplitude, float),
        np.asarray(phi_deg, float),
        indexing="ij",
    )
    return pd.DataFrame({"omega": W.ravel(), "amplitude": A.ravel(), "phi_deg": P.ravel()})


def gait_controls(
    kind: twin.Kind,
    params: twin.SnakeParams,
    gaits: pd.DataFrame,
    n_control_steps: int,
    model: mujoco.MjModel,
) -> np.ndarray:
    """Per-actuator controls of every gait, (ngait, n_control_steps * substeps, nu), N m."""
    limit = params.soft_torque_limit if kind == "soft" else params.rigid_torque_limit
    tau = np.stack(
        [
            twin.gait_torques(
                g.amplitude,
                g.omega,
                np.radians(g.phi_deg),
                n_control_steps,
                limit,
                params.torque_scale_nm,
            )
            for g in gaits.itertuples()
        ]
    )
    return twin.expand_controls(tau, model, params.substeps)


class Engine:
    """A rollout thread pool bound to one compiled model (``nthread`` defaults to the cores)."""

    def __init__(
        self,
        kind: twin.Kind,
        params: twin.SnakeParams = twin.SnakeParams(),
        nthread: int | None = None,
        block_control_steps: int = 250,
    ):
        self.kind, self.params = kind, params
        self.model = twin.build_model(kind, params)
        self.nthread = nthread or os.cpu_count() or 1
        self.datas = [mujoco.MjData(self.model) for _ in range(self.nthread)]
        self.x0 = twin.initial_state(self.model)
        self.block = block_control_steps
        self._pool = mujoco.rollout.Rollout(nthread=self.nthread)

    def close(self) -> None:
        self._pool.close()

    def __enter__(self) -> "Engine":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def series(self, controls: np.ndarray) -> dict[str, np.ndarray]:
        """Roll out ``controls`` (ngait, nstep, nu) from rest; :func:`metrics.block_series`
        of the whole run, computed block by block."""
        sub = self.params.substeps
        nstep = controls.shape[1]
        x = np.repeat(self.x0[None], controls.shape[0], axis=0)
        blocks = []
        for start in range(0, nstep, self.block * sub):
            ctrl = np.ascontiguousarray(controls[:, start : start + self.block * sub])
            state, sens = self._pool.rollout(self.model, self.datas, x, ctrl)
            blocks.append(metrics.block_series(state, sens, self.model, sub))
            x = state[:, -1].copy()
        return metrics.concat_series(blocks)

    def run(self, gaits: pd.DataFrame, n_control_steps: int) -> pd.DataFrame:
        """Metrics of every gait (one row each, gait columns first)."""
        ctrl = gait_controls(self.kind, self.params, gaits, n_control_steps, self.model)
        m = metrics.summarize(self.series(ctrl))
        out = gaits[GAIT_COLUMNS].reset_index(drop=True).copy()
        for k, v in m.items():
            out[k] = v
        out["robot"] = self.kind
        return out


def grid_config(
    kind: twin.Kind, params: twin.SnakeParams, gaits: pd.DataFrame, n_control_steps: int
) -> dict:
    """Everything that changes a grid's result (used for its cache hash)."""
    return {
        "kind": kind,
        "params": params.as_dict(),
        "n_control_steps": n_control_steps,
        "gaits": gaits[GAIT_COLUMNS].to_numpy().round(6).tolist(),
        "mujoco": mujoco.__version__,
    }


def _grid_chunk(chunk: sweep.Chunk, shared: tuple, threads: int) -> pd.DataFrame:
    """Metrics of one chunk of gaits (items: gait_id, omega, amplitude, phi_deg)."""
    kind, params, n_control_steps = shared
    engine = sweep.worker_state(
        ("snake_engine", kind, cache.config_hash(params.as_dict()), threads),
        lambda: Engine(kind, params, threads),
    )
    gaits = pd.DataFrame(list(chunk.items), columns=["gait_id", *GAIT_COLUMNS])
    df = engine.run(gaits, n_control_steps)
    df.insert(0, "gait_id", gaits["gait_id"].to_numpy())
    return df


def grid_sweep(
    name: str,
    kind: twin.Kind,
    params: twin.SnakeParams,
    gaits: pd.DataFrame,
    n_control_steps: int,
    chunk_gaits: int = 16,
    label: str = "",
) -> sweep.Sweep:
    """The :class:`~octolib.core.sweep.Sweep` of one robot's grid, ``chunk_gaits`` gaits a
    chunk; ``label`` (which variant) goes into its progress bar only."""
    items = [
        (i, float(g.omega), float(g.amplitude), float(g.phi_deg))
        for i, g in enumerate(gaits[GAIT_COLUMNS].itertuples())
    ]
    return sweep.Sweep(
        name,
        grid_config(kind, params, gaits, n_control_steps),
        sweep.chunked(items, chunk_gaits),
        _grid_chunk,
        shared=(kind, params, n_control_steps),
        desc=f"{name} {kind}{', ' + label if label else ''} ({len(gaits)} gaits)",
    )


def grid(
    name: str,
    kind: twin.Kind,
    params: twin.SnakeParams,
    gaits: pd.DataFrame,
    n_control_steps: int,
    chunk_gaits: int = 16,
    executor: sweep.Executor | None = None,
    progress: bool = True,
    stop_after: int | None = None,
    label: str = "",
) -> pd.DataFrame:
    """Metrics of ``gaits`` for one robot (one row per gait, in gait order), cached and
    resumable through :func:`octolib.core.sweep.run` on ``executor`` (default: the current one).
    Columns: ``chunk``, ``gait_id``, the gait columns, the metrics of
    :func:`octolib.snake.metrics.summarize`, ``robot``."""
    return sweep.run(
        grid_sweep(name, kind, params, gaits, n_control_steps, chunk_gaits, label),
        executor,
        progress=progress,
        stop_after=stop_after,
    )


def timestep_check(
    kind: twin.Kind,
    params: twin.SnakeParams,
    gaits: pd.DataFrame,
    n_control_steps: int,
    nthread: int | None = None,
) -> pd.DataFrame:
    """V and P of ``gaits`` at the physics step of ``params`` and at half of it (control
    stays at 50 Hz). Columns: gait columns, ``speed_m_s``, ``power_w``, ``speed_half_dt``,
    ``power_half_dt``, ``speed_change_pct``, ``power_change_pct`` (relative to the
    default step)."""
    half = params.with_(physics_dt_s=params.physics_dt_s / 2)
    with Engine(kind, params, nthread) as e:
        a = e.run(gaits, n_control_steps)
    with Engine(kind, half, nthread) as e:
        b = e.run(gaits, n_control_steps)
    out = a[GAIT_COLUMNS + ["speed_m_s", "power_w"]].copy()
    out["speed_half_dt"] = b["speed_m_s"].to_numpy()
    out["power_half_dt"] = b["power_w"].to_numpy()
    out["speed_change_pct"] = 100 * (out["speed_half_dt"] / out["speed_m_s"] - 1)
    out["power_change_pct"] = 100 * (out["power_half_dt"] / out["power_w"] - 1)
    out.insert(0, "robot", kind)
    return out


def gaits_for(sizes) -> pd.DataFrame:
    """The Table 1 sub-grid of a profile's :class:`~octolib.core.profiles.SnakeSizes`."""
    return table1_gaits(sizes.omega_every, sizes.amplitude_every, sizes.phi_every)


def robot_grids(
    sizes,
    params: twin.SnakeParams = twin.SnakeParams(),
    executor: sweep.Executor | None = None,
    progress: bool = True,
) -> pd.DataFrame:
    """Grid results of both robots for one profile (cached, resumable); column ``robot``."""
    gaits = gaits_for(sizes)
    out = []
    for kind in ("soft", "rigid"):
        out.append(
            grid(
                "snake_grid",
                kind,
                params,
                gaits,
                sizes.control_steps,
                sizes.chunk_gaits,
                executor,
                progress=progress,
            )
        )
    return pd.concat(out, ignore_index=True)


def ablation_grids(
    sizes, params: twin.SnakeParams = twin.SnakeParams(), executor: sweep.Executor | None = None
) -> pd.DataFrame:
    """Fig. 7: the rigid robot's grid with other joint ranges (deg) and torque limits (paper
    units), at the profile's run length. Columns of :func:`grid` plus ``ablation``
    ("range_deg" or "torque_limit") and ``value``. Grids share the main grid's cache name,
    so the default robot (36 deg, limit 12) is computed once."""
    gaits = gaits_for(sizes)
    out = []
    for what, values, field in (
        ("range_deg", sizes.ablation_ranges_deg, "rigid_range_deg"),
        ("torque_limit", sizes.ablation_torques, "rigid_torque_limit"),
    ):
        for v in values:
            df = grid(
                "snake_grid",
                "rigid",
                params.with_(**{field: float(v)}),
                gaits,
                sizes.control_steps,
                sizes.chunk_gaits,
                executor,
                label=f"{what} = {v:g}",
            )
            out.append(df.assign(ablation=what, value=float(v)))
    return pd.concat(out, ignore_index=True)


#: The unknowns the paper does not give, each with a documented plausible range around our
#: default (one-at-a-time sensitivity; the global Morris study
#: is :mod:`octolib.twin.sensitivity`). ``robots`` says which robot a parameter changes.
#: Elastomer: Young's modulus (stiffness and, through the retardation time, damping
#: together), a quarter to four times the default; joint damping: none to four times; rotor inertia
#: (armature): a third to three times; torque scale: half to twice (the amplitude range then
#: spans slower or faster gaits); the rigid robot's joint damping and armature relative to a
#: soft hinge (``rigid_hinge_scale``): the series rule (1/12) and the capacity rule (12) of
#: :data:`octolib.twin.twin.RIGID_HINGE_RULES` beside the default (same hinge, 1).
SENSITIVITY: dict[str, tuple[tuple[str, ...], tuple[float, ...]]] = {
    "elastomer_modulus_pa": (("soft",), (0.25e6, 4.0e6)),
    "joint_damping_nms": (("soft", "rigid"), (0.0, 4.0e-6)),
    "armature_kgm2": (("soft", "rigid"), (1.0e-8, 1.0e-7)),
    "torque_scale_nm": (("soft", "rigid"), (1.5e-5, 6.0e-5)),
    "rigid_hinge_scale": (
        ("rigid",),
        (1.0 / twin.ACTIVE_PER_SEGMENT, float(twin.ACTIVE_PER_SEGMENT)),
    ),
}


def sensitivity_params(params: twin.SnakeParams, name: str, value: float) -> twin.SnakeParams:
    """``params`` with one unknown set to ``value`` (the elastomer's damping follows its
    stiffness through the retardation time)."""
    if name not in SENSITIVITY:
        raise ValueError(
            f"unknown sensitivity parameter {name!r}: expected one of {list(SENSITIVITY)}"
        )
    return params.with_(**{name: value})


def sensitivity_gaits(sizes) -> pd.DataFrame:
    """The sensitivity runs' gaits: every combination of the profile's values."""
    return gait_grid(
        sizes.sensitivity_omega, sizes.sensitivity_amplitude, sizes.sensitivity_phi_deg
    )


def sensitivity_grids(
    sizes, params: twin.SnakeParams = twin.SnakeParams(), executor: sweep.Executor | None = None
) -> pd.DataFrame:
    """Both robots on :func:`sensitivity_gaits` at the default parameters and with each
    unknown of :data:`SENSITIVITY` at the ends of its range (the other robot at its
    default when the unknown is not its own). Columns of :func:`grid` plus ``parameter``
    ("default" or a field of :class:`~octolib.twin.twin.SnakeParams`) and ``value``."""
    gaits = sensitivity_gaits(sizes)

    def run(kind, p, label):
        return grid(
            "snake_sensitivity",
            kind,
            p,
            gaits,
            sizes.control_steps,
            sizes.chunk_gaits,
            executor,
            label=label,
        )

    base = {k: run(k, params, "default") for k in ("soft", "rigid")}
    out = [pd.concat(list(base.values())).assign(parameter="default", value=np.nan)]
    for name, (robots, values) in SENSITIVITY.items():
        for v in values:
            p = sensitivity_params(params, name, float(v))
            frames = [
                run(k, p, f"{name} {v:g}") if k in robots else base[k] for k in ("soft", "rigid")
            ]
            out.append(pd.concat(frames).assign(parameter=name, value=float(v)))
    return pd.concat(out, ignore_index=True)

"""Is the biped's walk a property of the robot or of the integrator? A diagnostic, not a notebook.

Each case (bend reading x floor x floor contact time) walks the paper's gait (T = 0.5 s,
``--cycles`` cycles, default 9, the default twin at the paper's 0.41 N) at several physics
steps, once as configured and ``--perturbations`` times with every cable's pull moved by a few micrometres
(``WalkConfig.pull_offset_mm``, normal with sd ``--eps-mm``, default 1 um). If such a
perturbation moves the speed as much as the step does, the trajectory is chaotic at that
step and no single run converges; a walk that is a property of the robot gives nearly the
same speed for every perturbation and converges as the step shrinks.

Usage::

    python scripts/biped_step_sensitivity.py --out /tmp/biped_steps.csv [--workers 2]
        [--cases "tangent flat" "chord flat" "tangent sand"] [--steps-ms 1 0.5 0.25]
        [--integrator euler] [--control-ms 1] [--cycles 9] [--sand-scale 1]

Writes one row per run (case, step, perturbation, sand scale, stable, speeds measured after
the first cycle and after the steady-state test, first periodic cycle, largest tilt, lowest
foot above the rigid bottom: on sand, <= 0 means a foot went through the layer) and prints
the per-(case, step) summary. A 9-cycle walk is 19 simulated s; with the twin's Euler it costs
about 15 CPU-s on the flat floor and 140 on sand at 0.25 ms, twice that per halving of the
step (`benchmarks/biped_walk.py`).
"""

from __future__ import annotations

import argparse
import time
from multiprocessing import Pool

import numpy as np
import pandas as pd

from octolib.biped import gait as gaits
from octolib.biped import params as biped_params
from octolib.biped import walk_metrics, walking

CASES = {
    "tangent flat": ("tangent", "flat", None),
    "chord flat": ("chord", "flat", None),
    "tangent sand": ("tangent", "sand", None),
    "tangent flat, contact 20 ms": ("tangent", "flat", 0.02),
    "chord flat, contact 20 ms": ("chord", "flat", 0.02),
}


def config(
    case: str,
    step_s: float,
    k: int,
    eps_mm: float,
    integrator: str = biped_params.DEFAULT_INTEGRATOR,
    control_s: float | None = None,
    cycles: int = 9,
    sand_scale: float = 1.0,
) -> walking.WalkConfig:
    """The walk of ``case`` at ``step_s`` with ``integrator`` and servo commands every
    ``control_s`` (None: every step) and the sand's RFT scale times ``sand_scale``;
    perturbation ``k`` (0: none) moves every cable's pull by a normal draw of sd ``eps_mm``
    (seed ``k``)."""
    reading, floor, contact_s = CASES[case]
    extra = {} if contact_s is None else {"floor_contact_time_s": contact_s}
    draw = np.random.default_rng(k).standard_normal(6) * eps_mm if k else np.zeros(6)
    return walking.WalkConfig(
        gait=gaits.PAPER_GAIT,
        floor=floor,
        period_s=0.5,
        cycles=cycles,
        timestep_s=step_s,
        integrator=integrator,
        control_dt_s=control_s,
        pull_offset_mm=tuple(float(x) for x in draw),
        sand_scale=sand_scale,
        params=biped_params.params_for_reading(reading, **extra),
    )


def one(job: tuple) -> dict:
    case, step_s, k, eps_mm, integrator, control_s, cycles, sand_scale = job
    t0 = time.process_time()
    cfg = config(case, step_s, k, eps_mm, integrator, control_s, cycles, sand_scale)
    run = walking.run_walk(cfg)
    after_first = walk_metrics.metrics(run.frame, run.cycle_s, run.stable, skip_cycles=1)
    steady = walk_metrics.metrics(run.frame, run.cycle_s, run.stable, skip_cycles=None)
    ss = walk_metrics.steady_state(run.frame, run.cycle_s)
    return {
        "case": case,
        "step_ms": 1e3 * step_s,
        "integrator": integrator,
        "control_ms": None if control_s is None else 1e3 * control_s,
        "perturbation": k,
        "sand_scale": sand_scale,
        "stable": bool(run.stable),
        "speed_after_cycle1_cm_s": after_first.mean_speed_cm_s,
        "speed_steady_cm_s": steady.mean_speed_cm_s,
        "first_periodic_cycle": ss.first_cycle,
        "max_tilt_deg": float(run.frame.tilt_deg.max()),
        # on sand: <= 0 when a foot reached the rigid tank bottom under the layer
        "lowest_foot_mm": 1e3 * float(run.frame[["foot1_z_m", "foot2_z_m"]].min().min()),
        "cpu_s": time.process_time() - t0,
    }


def summary(runs: pd.DataFrame) -> pd.DataFrame:
    """Per (case, step): runs, mean / min / max speed after the first cycle, how many runs
    are periodic, the largest tilt and whether every run stayed upright."""
    g = runs.groupby(["case", "integrator", "step_ms"])
    return g.agg(
        runs=("perturbation", "size"),
        mean_cm_s=("speed_after_cycle1_cm_s", "mean"),
        min_cm_s=("speed_after_cycle1_cm_s", "min"),
        max_cm_s=("speed_after_cycle1_cm_s", "max"),
        periodic=("first_periodic_cycle", lambda s: int((s > 0).sum())),
        max_tilt_deg=("max_tilt_deg", "max"),
        all_stable=("stable", "all"),
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="CSV of every run")
    ap.add_argument("--cases", nargs="+", default=list(CASES)[:3], choices=list(CASES))
    ap.add_argument("--steps-ms", nargs="+", type=float, default=[1.0, 0.5, 0.25])
    ap.add_argument("--perturbations", type=int, default=4, help="perturbed runs per step")
    ap.add_argument("--eps-mm", type=float, default=1e-3, help="sd of each pull's offset")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument(
        "--integrator", default=biped_params.DEFAULT_INTEGRATOR, choices=biped_params.INTEGRATORS
    )
    ap.add_argument("--cycles", type=int, default=9, help="gait cycles per walk (T = 0.5 s)")
    ap.add_argument("--sand-scale", type=float, default=1.0, help="x the sand's RFT scale zeta")
    ap.add_argument(
        "--control-ms", type=float, default=None, help="servo command period (default: each step)"
    )
    args = ap.parse_args()
    control_s = None if args.control_ms is None else args.control_ms / 1e3
    jobs = [
        (c, ms / 1e3, k, args.eps_mm, args.integrator, control_s, args.cycles, args.sand_scale)
        for c in args.cases
        for ms in args.steps_ms
        for k in range(args.perturbations + 1)
    ]
    rows = []
    with Pool(args.workers) as pool:
        for i, r in enumerate(pool.imap_unordered(one, jobs), 1):
            rows.append(r)
            pd.DataFrame(rows).to_csv(args.out, index=False)  # finished runs are never lost
            print(
                f"[{i}/{len(jobs)}] {r['case']}, {r['step_ms']:g} ms, perturbation "
                f"{r['perturbation']}: {r['speed_after_cycle1_cm_s']:.3f} cm/s",
                flush=True,
            )
    print(summary(pd.DataFrame(rows)).round(3).to_string())


if __name__ == "__main__":
    main()

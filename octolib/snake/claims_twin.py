"""Notebook 06's twin rows (Li et al. 2023): the twin checks (tow drag, step, energy
budget), the elastomer as built, the body's bending mode, the stops, the resonance test and
the convergence in the numerical knobs.

Each function takes computed results and returns ``list[Row]`` of :mod:`octolib.core.report`;
``tests/test_snake_claims.py`` and ``tests/test_snake_elastic.py`` flip each verdict.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from octolib.core.report import Row, row
from octolib.snake import modes
from octolib.snake.claims_grid import PAPER_RATIO_PCT, RATIO_TOLERANCE_POINTS, finite_or


def checks(
    tow: pd.DataFrame,
    max_dt_change_pct: float,
    budgets: dict[str, dict[str, float]],
    physics_dt_s: float = 0.00125,
) -> list[Row]:
    """Twin checks: tow drag equals one continuous body's (within 5 %, translational terms),
    halving the physics step changes V and P by < 5 %, and the energy budget closes to 5 %."""
    cols = [c for c in tow.columns if c.endswith("_vs_box") and not c.startswith("yaw")]
    dev = 100 * float((tow.drop(index="box")[cols] - 1).abs().max().max())
    worst = max(b["closure"] for b in budgets.values())
    return [
        row(
            "tow test: drag along and across equals one continuous body's (soft, soft with half "
            "the slices, rigid; viscous and quadratic)",
            "< 5 (our criterion)",
            dev,
            "% largest deviation",
            kind="check",
            holds=bool(dev < 5.0),
            note="towed straight at 0.024 m/s, mj_forward",
        ),
        row(
            f"halving the {1e3 * physics_dt_s:g} ms physics step changes V and P of reference gaits",
            "< 5 (our criterion)",
            max_dt_change_pct,
            "%",
            kind="check",
            holds=bool(max_dt_change_pct < 5.0),
            note="the reference gaits of the table above, both robots; 100 Hz (paper) is not used",
        ),
        row(
            "energy budget closes (actuator work = losses + stored energy)",
            "< 5 (our criterion)",
            100 * worst,
            "% residual",
            kind="check",
            holds=bool(worst < 0.05),
            note="selected gaits, both robots: fluid, joint damping, limit constraints, "
            "elastic and kinetic energy",
        ),
    ]


def elastomer(params, modes_row: dict) -> list[Row]:
    """The elastomer as built: hinge stiffness from E I / l and the actuator's free stroke
    (inputs and their consequences read back)."""
    k = params.hinge_stiffness_nm_per_rad()
    stroke = float(np.degrees(params.soft_torque_limit * params.torque_scale_nm / k))
    where = (
        "every hinge, the driven ones included (our variant)"
        if params.active_elastic
        else "the 55 passive hinges, as the paper places the DEA's attributes; driven hinges free"
    )
    return [
        row(
            f"soft hinge stiffness k = E I / l ({where})",
            "not given",
            k,
            "N m/rad",
            kind="by-construction",
            note=f"assumed silicone E = {params.elastomer_modulus_pa / 1e6:g} MPa, bending layer "
            f"{1e3 * params.elastomer_layer_m:g} mm x 1.5 cm, slice pitch 2.33 mm; damping k x "
            f"{1e3 * params.elastomer_retardation_s:g} ms",
        ),
        row(
            "deflection of a hinge of stiffness k under the full torque (tau_max / k)",
            "+-3 deg range",
            stroke,
            "deg",
            kind="by-construction",
            note="ties our torque scale (3e-5 N m per paper unit) to the elastomer: the full "
            "torque bends one such hinge about the paper's +-3 deg"
            + (
                ""
                if params.active_elastic
                else "; on the paper's segment the driven hinges have no spring, so the full "
                "torque drives them onto their stops"
            ),
        ),
    ]


def natural_frequency(table, dry: dict, wet: dict, params=None) -> list[Row]:
    """The body's first bending mode at the default elastomer (row E_factor == 1 of
    :func:`octolib.snake.modes.mode_table`): beam formula vs the model's eigenproblem
    (check, 1 %), free decay without fluid vs eigenproblem (check, 5 %), and the wet mode
    of the twin (no paper value)."""
    base = table[np.isclose(table.E_factor, 1.0)].iloc[0]
    dev_eig = 100 * abs(base.discrete / base.body_dry - 1)
    dev_decay = 100 * float((table.decay_dry / table.discrete - 1).abs().max())
    return [
        row(
            "first bending mode: beam formula equals the model's eigenproblem",
            "< 1",
            dev_eig,
            "% deviation",
            kind="check",
            holds=bool(dev_eig < 1.0),
            note=f"free-free beam EI = k l: {base.body_dry:.3g} rad/s; eigenproblem K v = w^2 M v "
            f"{base.discrete:.3g} rad/s",
        ),
        row(
            "free decay without fluid finds the eigen-frequency (every stiffness)",
            "< 5",
            dev_decay,
            "% largest deviation",
            kind="check",
            holds=bool(dev_decay < 5.0),
            note=f"{len(table)} stiffnesses; default: {dry['omega_n']:.3g} rad/s, zeta "
            f"{dry['zeta']:.3f} (elastomer damping)",
        ),
        row(
            "first bending mode of the body in water (twin, free decay)",
            "not given (paper: 'near its natural frequency')",
            wet["omega_d"],
            "rad/s",
            kind="not-comparable",
            note=f"zeta {wet['zeta']:.2f} from the drag; MuJoCo's inertia-based fluid has no added "
            f"mass, with strip-theory added mass the real body's mode would be "
            f"{base.body_water:.2g} rad/s; segment alone {base.segment_free_free:.3g} (free-free), "
            f"{base.segment_clamped_free:.3g} rad/s (clamped-free); Table 1 spans 0.1-8.6 rad/s",
        ),
    ]


def stops_and_bending(shares: dict[str, dict[str, float]], note: str) -> list[Row]:
    """Time at the stops and the bending carried by active and passive hinges at the headline
    gaits (findings, no paper value)."""
    out = []
    for gait, s in shares.items():
        out.append(
            row(
                f"soft robot at {gait}: time at the +-3 deg stops; bending share passive / active",
                "not given",
                f"{100 * s['time_at_stops']:.0f} % at stops; passive {100 * s['passive_share']:.0f} %, "
                f"active {100 * s['active_share']:.0f} %",
                "",
                kind="not-comparable",
                note=f"rms per hinge: active {s['active_rms_deg']:.2f} deg, passive "
                f"{s['passive_rms_deg']:.2f} deg; rms segment bend {s['segment_rms_deg']:.1f} deg; "
                f"second half of the run; the paper reports no joint angles; {note}",
            )
        )
    return out


def resonance_test(verdict: dict, best: pd.DataFrame, v_m_s: float, note: str) -> list[Row]:
    """The paper's mechanism, as three measured rows over the stiffness sweep: (1) at every
    stiffness whose soft robot reaches ``v_m_s``, its cheapest gait lies near the body's
    natural frequency (0.5 <= omega / omega_n <= 2); (2) near resonance the soft robot is
    cheaper than the rigid one, and cheaper than at any gait far from resonance; (3) the best
    ratio over the sweep against 19.6 %."""
    near, far = verdict["best_near_pct"], verdict["best_far_pct"]
    reach = best[np.isfinite(best.ratio_pct)]
    at_mode = reach[(reach.omega_ratio >= 0.5) & (reach.omega_ratio <= 2.0)]
    per = "; ".join(
        f"E x {r.E_factor:g} (w_n {r.omega_n:.2g} rad/s): "
        + (
            f"{r.ratio_pct:.0f} % at w {r.omega:g}, w/w_n {r.omega_ratio:.2g}"
            if np.isfinite(r.ratio_pct)
            else "does not reach the speed"
        )
        for r in best.itertuples()
    )
    cheaper = bool(np.isfinite(near) and near < 100 and (not np.isfinite(far) or near < far))
    best_ratio = verdict["best_ratio_pct"]
    return [
        row(
            "at every stiffness the soft robot's cheapest gait is near the body's natural frequency",
            "yes (the paper's explanation)",
            f"{len(at_mode)}/{len(reach)}",
            "stiffnesses with 0.5 <= w/w_n <= 2",
            kind="measured",
            holds=bool(len(reach) and len(at_mode) == len(reach)),
            note=f"cheapest omega at {v_m_s} m/s per stiffness (iso-speed, per hinge): {per}; {note}",
        ),
        row(
            f"soft robot cheaper than rigid near its natural frequency (P_soft / P_rigid at {v_m_s} m/s)",
            "yes (the paper's explanation)",
            f"near resonance (0.5-2 w_n) best {near:.0f} %, far from it best {far:.0f} %",
            "",
            kind="measured",
            holds=cheaper,
            note=f"holds if the best near-resonant ratio is below 100 % and below every far one; "
            f"{verdict['n_near']} near and {verdict['n_far']} far (stiffness, omega) reach the speed; "
            f"cheapest overall at w/w_n = {verdict['best_omega_ratio']:.2g}; {note}",
        ),
        row(
            f"P_soft / P_rigid at {v_m_s} m/s at the best elastomer stiffness of the sweep",
            PAPER_RATIO_PCT,
            finite_or(best_ratio),
            "%",
            kind="measured",
            holds=bool(
                np.isfinite(best_ratio)
                and abs(best_ratio - PAPER_RATIO_PCT) <= RATIO_TOLERANCE_POINTS
            ),
            note=f"holds within {RATIO_TOLERANCE_POINTS:g} points; iso-speed, per hinge, best over "
            f"stiffness and omega; {note}",
        ),
    ]


def _richardson_row(table: pd.DataFrame, claim: str, note: str) -> Row:
    """A ``check`` row: the chosen value's largest error against the Richardson estimate."""
    err = float(table.err_chosen_pct.abs().max())
    orders = table.order.to_numpy(float)
    orders = orders[np.isfinite(orders)]
    n_robots = table.robot.nunique()
    return row(
        claim,
        "< 2",
        err,
        "% largest error",
        kind="check",
        holds=bool(err < 2.0),
        note=(
            f"observed order {np.median(orders):.2g} (median; range {orders.min():.2g}-{orders.max():.2g}; "
            f"{len(orders)} of {len(table)} series converge monotonically, the others are "
            "judged against their finest value)"
            if len(orders)
            else "no observed order (differences do not shrink monotonically; judged against the "
            "finest value)"
        )
        + f"; {n_robots} robots x {len(table) // (3 * n_robots)} gaits; {note}",
    )


def _integrator_row(integrators: pd.DataFrame, chosen_integrator: str, note: str) -> Row:
    """Every other integrator at its finest step within 2 % of ``chosen_integrator``'s step -> 0
    limit (a :func:`~octolib.snake.convergence.integrator_table`)."""
    fine = integrators[integrators.finest]
    worst = float(fine.err_pct.abs().max())
    per = (
        integrators.assign(abs_err=integrators.err_pct.abs())
        .groupby(["robot", "integrator", "step_s"])
        .abs_err.max()
    )
    text = "; ".join(f"{rb} {ig} at {1e3 * dt:g} ms: {e:.2g} %" for (rb, ig, dt), e in per.items())
    names = "/".join(sorted(integrators.integrator.unique()))
    return row(
        f"integrator: {names} converges to the {chosen_integrator} step -> 0 limit "
        "(within 2 % at its finest step)",
        "< 2",
        worst,
        "% largest error",
        kind="check",
        holds=bool(worst < 2.0),
        note=f"largest error of V, P per hinge or per segment against {chosen_integrator}'s "
        f"Richardson estimate: {text}; {note}",
    )


def _armature_rows(
    armatures: pd.DataFrame, reference: dict, chosen_dt_s: float, note: str
) -> list[Row]:
    """For each armature of ``armatures`` (a :func:`~octolib.snake.convergence.armature_table`),
    the chosen setting within 2 % of that armature's own step -> 0 limit."""
    rows = []
    for arm, g in armatures.groupby("armature") if len(armatures) else []:
        if np.isclose(arm, modes.slice_inertia_kgm2(), rtol=1e-6, atol=0.0):
            label = f"{arm:.3g} kg m^2, the slice's own inertia about its hinge"
        elif arm == 0:
            label = "0, MuJoCo's default (the slices' inertia alone)"
        else:
            label = f"{arm:g} kg m^2"
        unstable = int(g[g.metric == g.metric.iloc[0]].unstable.sum())  # one count per gait
        rows.append(
            _richardson_row(
                g,
                f"armature: V and P at the chosen {reference.get('armature_kgm2'):g} kg m^2 "
                f"(at the {1e3 * chosen_dt_s:g} ms step) within 2 % of the step -> 0 limit at "
                f"armature {label}",
                f"that armature at {g.steps_ms.iloc[0]} ms; unstable runs {unstable}; " + note,
            )
        )
    return rows


def convergence(
    step: pd.DataFrame,
    chosen_dt_s: float,
    armatures: pd.DataFrame,
    reference: dict,
    note: str,
    stop: pd.DataFrame | None = None,
    chosen_timeconst_s: float | None = None,
    stop_step_s: float | None = None,
    integrators: pd.DataFrame | None = None,
    chosen_integrator: str = "euler",
) -> list[Row]:
    """Convergence checks: V and P at the chosen step within 2 % of the Richardson estimate
    of the step -> 0 limit (observed order from the three finest steps); with ``stop`` (a
    :func:`~octolib.snake.convergence.stop_table`), V and P at the chosen stop time constant
    within 2 % of the hard-stop limit (Richardson over the time constant at
    ``stop_step_s``); with ``integrators`` (a
    :func:`~octolib.snake.convergence.integrator_table`), every other integrator at its
    finest step within 2 % of the chosen integrator's step -> 0 limit (the same limit,
    whatever its own step error at the chosen step); and for each other armature of
    ``armatures`` (a :func:`~octolib.snake.convergence.armature_table`) the chosen setting
    (``reference["armature_kgm2"]`` at the chosen step) within 2 % of that armature's own
    step -> 0 limit."""
    rows = [
        _richardson_row(
            step,
            f"V and P at the {1e3 * chosen_dt_s:g} ms step within 2 % of the Richardson estimate",
            (
                f"stop time constant {1e3 * chosen_timeconst_s:g} ms at every step; "
                if chosen_timeconst_s
                else ""
            )
            + note,
        )
    ]
    if stop is not None and len(stop):
        rows.append(
            _richardson_row(
                stop,
                f"stop softness: V and P at the chosen time constant "
                f"({1e3 * (chosen_timeconst_s or float('nan')):g} ms) within 2 % of the hard-stop "
                "limit (Richardson over the time constant)",
                (f"at the {1e3 * stop_step_s:g} ms step; " if stop_step_s else "") + note,
            )
        )
    if integrators is not None and len(integrators):
        rows.append(_integrator_row(integrators, chosen_integrator, note))
    rows += _armature_rows(armatures, reference, chosen_dt_s, note)
    return rows

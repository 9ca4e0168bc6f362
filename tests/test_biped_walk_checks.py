"""Notebook 04's walk sets: the headline walks (octolib.biped.headline_walks) and the checks on
them (octolib.biped.walk_checks), on crafted sizes, tiny real walks and crafted sweeps."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from octolib.arm import servo
from octolib.biped import (
    filming,
    gait,
    headline_walks,
    identify,
    legs,
    walk_checks,
    walk_metrics,
    walking,
)
from octolib.biped import params as biped_params
from octolib.biped.sizes import BipedSizes

TINY = BipedSizes(
    straight_cycles=1,
    turn_cycles=1,
    dt_check_cycles=1,
    video_cycles=1,
    video_fps=2,
    render_width=32,
    render_height=24,
    sweep_cycles=1,
    sweep_gaits=("straight", "straight_lift"),
    sweep_readings=("tangent", "chord"),
    sweep_servo_factors=(1.0, float("inf")),
    perturbations=2,
    dt_check_held_sand=False,
)


def _run(cfg: walking.WalkConfig, **cols) -> walking.WalkRun:
    """A crafted recorded run of ``cfg``: a frame with the given columns."""
    cycle_s = walking.make_sequencer(cfg).cycle_s
    return walking.WalkRun(cfg, pd.DataFrame(cols), cycle_s, True, math.nan, cycle_s)


def test_headline_configs_are_the_six_runs_of_the_notebook():
    cfgs = headline_walks.configs(replace(TINY, straight_cycles=3, turn_cycles=2), seed=5)
    assert tuple(cfgs) == headline_walks.NAMES
    assert {k: (c.gait, c.floor, c.period_s, c.cycles) for k, c in cfgs.items()} == {
        "flat": (gait.PAPER_GAIT, "flat", 0.5, 3),
        "flat_T0.3": (gait.PAPER_GAIT, "flat", 0.3, 3),
        "sand": (gait.PAPER_GAIT, "sand", 0.3, 3),
        "left": ("left", "flat", 0.5, 2),
        "right": ("right", "flat", 0.5, 2),
        "flat_ours": (gait.EXTENSION_GAIT, "flat", 0.5, 3),
    }
    assert {c.seed for c in cfgs.values()} == {5}
    assert set(headline_walks.FILMED) <= set(cfgs)


def test_metrics_frame_measures_each_run_on_its_periodic_regime():
    runs = {
        "b": walking.run_walk(walking.WalkConfig(period_s=0.3, cycles=2, settle_s=0.2)),
        "a": walking.run_walk(
            walking.WalkConfig(period_s=0.3, cycles=1, settle_s=0.2, servo_speed_deg_s=np.inf)
        ),
    }
    steady = {k: walk_metrics.steady_state(r.frame, r.cycle_s) for k, r in runs.items()}
    out = headline_walks.metrics_frame(runs, steady)
    assert list(out.index) == ["b", "a"]
    for k, r in runs.items():
        m = walk_metrics.metrics(r.frame, r.cycle_s, r.stable, skip_cycles=None)
        assert out.loc[k, "mean_speed_cm_s"] == m.mean_speed_cm_s
        assert out.loc[k, "periodic_from_cycle"] == steady[k].first_cycle == 0  # too short
        assert out.loc[k, "cycles_measured"] == walk_metrics.measured_cycles(r.frame, r.cycle_s)
    assert list(out["cycles_measured"]) == [1, 1]  # two cycles: the second; one: itself


@pytest.mark.slow
def test_headline_walk_films_flat_and_sand_and_measures_all_six(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    walks = headline_walks.walk(TINY, seed=0)
    assert list(walks.runs) == ["flat", "sand", "flat_T0.3", "left", "right", "flat_ours"]
    assert list(walks.metrics.index) == list(walks.runs) and set(walks.steady) == set(walks.runs)
    flat, sand = walks.configs["flat"], walks.configs["sand"]
    phases = filming.phase_times(sand)[0]
    assert set(walks.frames["sand"]) == set(np.round(phases, 6)) and len(phases) == 4
    video = filming.video_times(flat, TINY.video_cycles, TINY.video_fps)
    assert set(np.round(video, 6)) <= set(walks.frames["flat"])
    assert next(iter(walks.frames["flat"].values())).shape == (24, 32, 3)
    assert all(r.stable and r.config == walks.configs[k] for k, r in walks.runs.items())
    again = headline_walks.walk(TINY, seed=0)  # from the cache
    pd.testing.assert_frame_equal(again.metrics, walks.metrics)


def test_step_check_cases_are_both_readings_and_sand_and_the_held_sand_on_request():
    cases = walk_checks.step_check_cases(TINY, seed=3)
    assert list(cases) == [*legs.BEND_READINGS, "sand floor"]
    assert [c.params.reading for c in cases.values()][:2] == list(legs.BEND_READINGS)
    assert cases["sand floor"].floor == "sand" and cases["tangent"].floor == "flat"
    assert {(c.gait, c.period_s, c.cycles, c.seed) for c in cases.values()} == {
        (gait.PAPER_GAIT, 0.5, 1, 3)
    }
    held = walk_checks.step_check_cases(replace(TINY, dt_check_held_sand=True), seed=3)
    (extra,) = set(held) - set(cases)
    assert held[extra].sand_scale == identify.UNKNOWNS["sand_scale"].high > 1
    assert held[extra].floor == "sand" and extra.startswith("sand floor, sand scale x")


def test_pull_draws_are_seeded_normal_micrometres_one_column_a_cable():
    d = walk_checks.pull_draws_mm(0, 3)
    assert d.shape == (3, 6) and np.array_equal(d, walk_checks.pull_draws_mm(0, 3))
    assert np.array_equal(d, np.random.default_rng(0).standard_normal((3, 6)) * 1e-3)
    assert np.array_equal(walk_checks.pull_draws_mm(0, 3, sd_mm=2e-3), 2 * d)
    assert walk_checks.pull_draws_mm(0, 0).shape == (0, 6)


def test_step_check_walks_every_case_step_and_draw(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    tiny = walking.WalkConfig(period_s=0.3, cycles=1, settle_s=0.2)
    monkeypatch.setattr(walk_checks, "step_check_cases", lambda sizes, seed: {"flat": tiny})
    steps = (1e-3, 5e-4)
    check = walk_checks.step_check(replace(TINY, perturbations=1), seed=0, steps_s=steps)
    assert list(check.walks) == [(k, dt, i) for k in ["flat"] for dt in steps for i in (0, 1)]
    assert np.array_equal(check.draws_mm, walk_checks.pull_draws_mm(0, 1))
    assert check.walks["flat", 5e-4, 1].config.pull_offset_mm == tuple(check.draws_mm[0])
    alone = walking.run_walk(replace(tiny, timestep_s=5e-4))
    m = walk_metrics.metrics(alone.frame, alone.cycle_s, alone.stable, skip_cycles=None)
    assert check.v_dt["flat", 5e-4] == check.speeds["flat", 5e-4, 0] == m.mean_speed_cm_s
    assert check.stable and set(check.runs) == {("flat", 1e-3), ("flat", 5e-4)}
    assert check.pert_speeds["flat"][1e-3] == [check.speeds["flat", 1e-3, i] for i in (0, 1)]


def test_step_check_tables_and_lines_of_crafted_walks():
    flat = walking.WalkConfig(period_s=0.5, cycles=1)
    sand = walking.WalkConfig(period_s=0.5, cycles=1, floor="sand")
    steps = (2e-4, 1e-4)
    feet = {"foot1_z_m": [0.004, 0.002], "foot2_z_m": [0.003, -0.001]}
    walks, speeds = {}, {}
    as_configured = {"flat": (1.0, 2.0), "sand floor": (2.0, 3.0)}  # cm/s at each step
    for key, cfg in (("flat", flat), ("sand floor", sand)):
        for j, dt in enumerate(steps):
            for k in range(2):
                walks[key, dt, k] = _run(cfg, t_s=[0.0, 1.0], **feet)
                speeds[key, dt, k] = as_configured[key][j] + 0.5 * k
    walks["flat", 1e-4, 1] = replace(walks["flat", 1e-4, 1], stable=False)
    check = walk_checks.StepCheck(
        {"flat": flat, "sand floor": sand}, steps, np.zeros((1, 6)), walks, speeds
    )
    assert not check.stable
    assert check.pert_speeds == {
        "flat": {2e-4: [1.0, 1.5], 1e-4: [2.0, 2.5]},
        "sand floor": {2e-4: [2.0, 2.5], 1e-4: [3.0, 3.5]},
    }
    table = check.perturbation_table()
    assert list(table.columns) == ["as configured", "perturbed 1"]
    assert list(table.index) == [
        ("flat", "0.2 ms"),
        ("flat", "0.1 ms"),
        ("sand floor", "0.2 ms"),
        ("sand floor", "0.1 ms"),
    ]
    assert table.loc[("sand floor", "0.1 ms"), "perturbed 1"] == 3.5
    assert check.summary_lines() == [
        "flat: mean speed at 0.2 / 0.1 ms: 1.000 / 2.000 cm/s",
        "sand floor: mean speed at 0.2 / 0.1 ms: 2.000 / 3.000 cm/s",
        "sand floor: lowest foot -1.0 mm above the tank bottom",
    ]


def test_servo_grid_and_trials_label_every_gait_reading_period_and_speed():
    grid = walk_checks.servo_grid(TINY, seed=2)
    assert len(grid) == 2 * 2 * 2 * 2
    cfg = grid[f"straight_lift chord T=1.0 v={servo.SERVO_SPEED_DEG_S:g}"]
    assert (cfg.gait, cfg.period_s, cfg.cycles, cfg.seed) == ("straight_lift", 1.0, 1, 2)
    assert cfg.params.reading == "chord" and cfg.servo_speed_deg_s == servo.SERVO_SPEED_DEG_S
    assert np.isinf(grid["straight tangent T=0.5 v=inf"].servo_speed_deg_s)
    draws = walk_checks.pull_draws_mm(0, 2)
    trials = walk_checks.servo_trials(grid, "tangent", draws)
    assert len(trials) == 8 * 2 and all(" tangent " in k for k in trials)
    tr = trials["straight tangent T=0.5 v=inf draw2"]
    assert tr == replace(grid["straight tangent T=0.5 v=inf"], pull_offset_mm=tuple(draws[1]))
    assert walk_checks.servo_trials(grid, "tangent", np.zeros((0, 6))) == {}


def _fake_sweep(calls: list):
    """A stand-in for walking.sweep_runs: one row a config, its speed its period x 10."""

    def sweep_runs(name, configs, executor=None, seed=0, progress=True):
        calls.append((name, configs))
        rows = [
            {"label": k, "period_s": c.period_s, "servo_speed_deg_s": c.servo_speed_deg_s}
            | {col: 10 * c.period_s + c.pull_offset_mm[0] for col in walk_checks.SERVO_COLUMNS}
            | {"stable": True}
            for k, c in configs.items()
        ]
        return pd.DataFrame(rows)

    return sweep_runs


def test_servo_sweep_appends_the_trials_and_by_speed_averages_them(monkeypatch):
    calls: list = []
    monkeypatch.setattr(walking, "sweep_runs", _fake_sweep(calls))
    sizes = replace(TINY, sweep_gaits=("straight",), sweep_readings=("tangent", "chord"))
    draws = np.full((2, 6), 1.0)
    runs = walk_checks.servo_sweep(sizes, 0, "tangent", draws)
    assert [name for name, _ in calls] == ["biped_servo_sweep", "biped_servo_trials"]
    assert len(runs) == 8 + 4 * 2 and list(runs.columns[:3]) == ["label", "gait", "reading"]
    assert set(runs.gait) == {"straight"} and set(runs.reading) == {"tangent", "chord"}
    table = walk_checks.by_speed(runs)
    row = table.loc[("straight", "tangent", 0.5, servo.SERVO_SPEED_DEG_S)]
    assert row["runs"] == 3 and row["mean_speed_cm_s"] == pytest.approx((5 + 6 + 6) / 3, abs=0.01)
    chord = table.loc[("straight", "chord", 1.0, np.inf)]
    assert chord["runs"] == 1 and chord["max_tilt_deg"] == 10.0
    assert list(table.columns) == [*walk_checks.SERVO_COLUMNS, "runs"]


def test_sensitivity_moves_one_choice_at_a_time(monkeypatch):
    base = walking.WalkConfig(period_s=0.5, cycles=2)
    params = biped_params.BipedParams()
    variants = walk_checks.sensitivity_variants(base, params)
    first, *others = variants.values()
    assert first is base and len(others) == 7
    changed = [
        {f for f in walking.WalkConfig.__dataclass_fields__ if getattr(v, f) != getattr(base, f)}
        for v in others
    ]
    assert all(len(c) == 1 for c in changed)  # one field of the walk each ...
    assert [c.pop() for c in changed].count("params") == 4  # ... four of them the twin's
    assert variants["legs 70 mm apart"].params.leg_spacing_mm == 70.0
    assert variants["floor friction 0.6"].friction_scale * 0.8 == pytest.approx(0.6)
    calls: list = []
    monkeypatch.setattr(walking, "sweep_runs", _fake_sweep(calls))
    sens = walk_checks.sensitivity(base, params, seed=0)
    assert calls[0][0] == "biped_sensitivity" and list(sens.index) == list(variants)


def test_wet_weight_walks_both_periods_and_tabulates_by_weight(monkeypatch):
    calls: list = []
    monkeypatch.setattr(walking, "sweep_runs", _fake_sweep(calls))
    base = walking.WalkConfig(period_s=0.5, cycles=2)
    runs = walk_checks.wet_weight(base, biped_params.BipedParams(), (0.1, 0.41), seed=0)
    name, cfgs = calls[0]
    assert name == "biped_wet_weight" and list(cfgs) == [
        "T=0.3 W=0.1",
        "T=0.3 W=0.41",
        "T=0.5 W=0.1",
        "T=0.5 W=0.41",
    ]
    assert cfgs["T=0.3 W=0.41"].params.wet_weight_n == 0.41 and cfgs["T=0.3 W=0.1"].period_s == 0.3
    assert list(runs["wet_weight_n"]) == [0.1, 0.41, 0.1, 0.41]
    table = walk_checks.wet_weight_table(runs)
    assert list(table.index) == [0.1, 0.41]
    assert table.loc[0.41, ("mean_speed_cm_s", 0.3)] == 3.0
    assert table.loc[0.1, ("max_tilt_deg", 0.5)] == 5.0

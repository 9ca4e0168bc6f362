import matplotlib.pyplot as plt
import numpy as np
import pytest

from octolib.biped import plots


def test_follow_camera_scale_is_the_pinhole_scale_at_the_platform():
    # follow camera: fovy 40 deg, 0.42 m in front of the platform
    assert plots.camera_px_per_m(320) == pytest.approx(320 / (2 * 0.42 * np.tan(np.radians(20))))
    assert plots.camera_px_per_m(640) == pytest.approx(2 * plots.camera_px_per_m(320))


def test_frame_strip_draws_a_5_cm_bar_on_every_frame():
    images = [np.zeros((100, 150, 3), np.uint8) for _ in range(4)]
    fig = plots.frame_strip(images, [1.0, 1.1, 1.2, 1.3], 1.0, 0.1, "flat", px_per_m=400.0)
    for ax in fig.axes:
        (bar,) = ax.get_lines()
        assert np.ptp(bar.get_xdata()) == pytest.approx(0.05 * 400.0)
        assert any(t.get_text() == "5 cm" for t in ax.texts)
    plain = plots.frame_strip(images, [1.0, 1.1, 1.2, 1.3], 1.0, 0.1, "flat")
    assert all(not ax.get_lines() for ax in plain.axes)
    plt.close("all")


def test_frame_strip_names_each_action_by_its_legs_cable_states():
    from octolib.biped import gait

    table = gait.gait("straight")
    assert plots.action_label(table, 1) == "action 2: leg 1 FOO, leg 2 OBB"
    images = [np.zeros((100, 150, 3), np.uint8) for _ in range(4)]
    fig = plots.frame_strip(images, [1.09, 1.19, 1.29, 1.39], 1.0, 0.1, "flat", table=table)
    titles = [ax.get_title() for ax in fig.axes]
    assert [t.split("\n")[1] for t in titles] == [plots.action_label(table, k) for k in range(4)]
    assert "side camera: one gait cycle" in fig.get_suptitle()
    later = plots.frame_strip(
        images, [1.09, 1.19, 1.29, 1.39], 1.0, 0.1, "flat", table=table, cycle="cycle 7 of 9"
    )
    assert "side camera: cycle 7 of 9 (4 actions of T = 0.1 s)" in later.get_suptitle()
    turned = plots.frame_strip(
        images, [1.09, 1.19, 1.29, 1.39], 1.0, 0.1, "flat", headings_deg=[0.0, 47.2, 190.0, -5.0]
    )
    firsts = [ax.get_title().split("\n")[0] for ax in turned.axes]
    assert [t.split("heading ")[1] for t in firsts] == ["+0°", "+47°", "-170°", "-5°"]
    plt.close("all")


def test_identification_names_the_unknowns_in_words():
    for name in ("servo_speed_deg_s", "young_modulus_pa", "wet_weight_n", "foot_radius_mm"):
        assert "_" not in plots.unknown_name(name)
    assert plots.unknown_name("young_modulus_pa") == "silicone modulus"


def test_speed_frequency_plots_each_floor_s_trials_means_and_both_lines():
    import pandas as pd

    from octolib.biped import speed_trials

    periods = [0.3, 0.5, 0.7]
    trials = pd.DataFrame(
        [
            {
                "floor": fl,
                "period_s": T,
                "mean_speed_cm_s": (1.0 if fl == "flat" else 0.5) / T + 0.01 * k,
                "distance_per_cycle_cm": 4.0 + 0.1 * k,
                "stable": True,
            }
            for fl in ("flat", "sand")
            for T in periods
            for k in range(3)
        ]
    )
    summ = speed_trials.summarize(trials.assign(measured_cycles=5, periodic=True), "loo")
    fits = {
        f: tuple(
            speed_trials.fit_line(g.frequency_hz, g.mean_speed_cm_s, through_origin=o)
            for o in (True, False)
        )
        for f, g in summ.groupby("floor")
    }
    trends = {f: speed_trials.speed_trend(trials, f) for f in ("flat", "sand")}
    fig = plots.speed_frequency(summ, trials, fits, trends)
    ax, ax2 = fig.axes
    assert len(ax.collections) >= 4  # two trial scatters, two error bars
    assert len(ax.get_lines()) >= 4  # both lines per floor
    assert {t.get_text() for t in ax2.get_legend().get_texts()} == {"flat", "sand"}
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legends = [a.get_legend().get_window_extent(renderer) for a in (ax, ax2)]
    for a, legend in zip((ax, ax2), legends, strict=True):  # below its panel, clear of the data
        assert legend.y1 <= a.get_window_extent(renderer).y0
    assert legends[0].x1 <= legends[1].x0  # and clear of each other
    plt.close("all")


def test_speed_frequency_draws_a_floor_walked_at_one_period_without_lines():
    """At standard sand is walked at the paper's 0.3 s only: points and mean, no trend."""
    import pandas as pd

    from octolib.biped import speed_trials

    rows = [("flat", T) for T in (0.3, 0.5, 0.7)] + [("sand", 0.3)]
    trials = pd.DataFrame(
        [
            {
                "floor": fl,
                "period_s": T,
                "mean_speed_cm_s": 1.0 / T + 0.01 * k,
                "distance_per_cycle_cm": 4.0 + 0.1 * k,
                "stable": True,
            }
            for fl, T in rows
            for k in range(3)
        ]
    )
    summ = speed_trials.summarize(trials.assign(measured_cycles=5, periodic=True), "loo")
    g = summ[summ.floor == "flat"]
    fits = {
        "flat": tuple(
            speed_trials.fit_line(g.frequency_hz, g.mean_speed_cm_s, through_origin=o)
            for o in (True, False)
        )
    }
    fig = plots.speed_frequency(
        summ, trials, fits, {"flat": speed_trials.speed_trend(trials, "flat")}
    )
    ax, ax2 = fig.axes
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "sand: mean ± sd" in labels and not any(s.startswith("sand: through") for s in labels)
    assert {t.get_text() for t in ax2.get_legend().get_texts()} == {"flat", "sand"}
    plt.close("all")


def _walk_run(floor: str):
    import pandas as pd

    from octolib.biped import walking

    t = np.arange(201) / 100
    frame = pd.DataFrame({"t_s": t, "x_m": 0.05 * t, "y_m": 0.0, "z_m": 0.15})
    cfg = walking.WalkConfig(floor=floor, cycles=1)
    return walking.WalkRun(cfg, frame, 2.0, True, 0.0, 2.0)


def test_velocity_draws_the_paper_s_mean_speed_on_each_floor():
    import pandas as pd

    runs = {"flat": _walk_run("flat"), "sand": _walk_run("sand")}
    M = pd.DataFrame(
        {"mean_speed_cm_s": [5.0, 5.0], "max_speed_cm_s": [5.0, 5.0]}, index=["flat", "sand"]
    )
    fig = plots.velocity(runs, {"flat": 1, "sand": 1}, M)
    for ax, paper in zip(fig.axes, (7.78, 5.3), strict=True):
        flat_lines = [ln for ln in ax.get_lines() if np.ptp(ln.get_ydata()) == 0]
        assert any(np.allclose(ln.get_ydata(), paper) for ln in flat_lines)
    assert "paper's mean speed" in [t.get_text() for t in fig.legends[0].get_texts()]
    plt.close("all")


def test_identification_labels_the_fit_with_its_unit_and_shows_the_headline_value():
    import types

    import pandas as pd

    from octolib.biped import identify

    grid = np.array([0.05, 0.2, 0.41, 0.6])
    ident = types.SimpleNamespace(
        fitted={"wet_weight_n": 0.188},
        indices=pd.DataFrame(
            {
                "output": ["mean_speed_cm_s"],
                "unknown": ["wet_weight_n"],
                "mu_star": [1.0],
                "mu_star_conf": [0.1],
            }
        ),
        grids={"wet_weight_n": grid},
        grid_runs={"wet_weight_n": pd.DataFrame({"mean_speed_cm_s": [8.0, 7.8, 1.0, 0.5]})},
        target_cm_s=7.78,
    )
    fig = plots.identification(ident)
    labels = [t.get_text() for t in fig.axes[1].get_legend().get_texts()]
    assert "fit to 7.78 cm/s: 0.188 N" in labels
    default = identify.UNKNOWNS["wet_weight_n"].default
    assert f"headline twin: {default:.3g} N" in labels
    assert not any(lb.startswith("fitted") for lb in labels)
    plt.close("all")


def test_speed_frequency_keeps_flat_s_mean_visible_where_sand_shares_its_period():
    import pandas as pd

    from octolib.biped import speed_trials

    rows = [("flat", T) for T in (0.3, 0.5, 0.7)] + [("sand", 0.3)]
    trials = pd.DataFrame(
        [
            {
                "floor": fl,
                "period_s": T,
                "mean_speed_cm_s": 2.0,
                "distance_per_cycle_cm": 4.0,
                "stable": True,
            }
            for fl, T in rows
            for k in range(3)
        ]
    )
    summ = speed_trials.summarize(trials.assign(measured_cycles=5, periodic=True), "loo")
    fig = plots.speed_frequency(summ, trials, {}, {})
    ax = fig.axes[0]
    xs = {}
    for c in ax.containers:  # the two error bars: flat's and sand's means
        line = c.lines[0]
        xs[
            tuple(np.round(line.get_color(), 3))
            if not isinstance(line.get_color(), str)
            else line.get_color()
        ] = np.asarray(line.get_xdata(), float)
    flat_x, sand_x = list(xs.values())
    assert np.isclose(flat_x, 1 / 0.3).any()
    assert not np.isclose(sand_x, 1 / 0.3).any()  # drawn beside, not on top of, flat's mean
    plt.close("all")

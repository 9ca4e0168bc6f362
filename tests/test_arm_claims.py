"""octolib.arm.claims: every measured verdict flips on crafted inputs; kinds are honest."""

import numpy as np
import pandas as pd

from octolib.arm import claims, posture_claims, posture_episodes
from octolib.arm import forward_model as fm


def by_claim(rows, text):
    found = [r for r in rows if text in r.claim]
    assert len(found) == 1, f"{text!r}: {[r.claim for r in rows]}"
    return found[0]


# ---- 01 -----------------------------------------------------------------------------------
def media(water_rise=0.3, air_rise=0.2, water_bend=(10, 26), air_bend=(9, 25)):
    rows = []
    for med, rise, bends in (("water", water_rise, water_bend), ("air", air_rise, air_bend)):
        for x1, b in zip((1.5, 0.5), bends, strict=False):
            rows.append(
                {
                    "medium": med,
                    "x1_ms": x1,
                    "rise_time_s": rise,
                    "settle_time_s": rise * 2,
                    "tip_bend_deg": b,
                }
            )
    return pd.DataFrame(rows)


def bending(gaps=(120, 121, 119), mirror=(10.0, 190.0), bends=(25.0, 24.5), m=None):
    return claims.arm_bending(
        dict(zip(("1-2", "2-3", "3-1"), gaps, strict=False)),
        bends[0],
        mirror[0],
        bends[1],
        mirror[1],
        media() if m is None else m,
    )


def test_servo_rows_are_checks():
    x = np.linspace(0.5, 2.5, 11)
    rows = claims.servo(x, np.linspace(32, 0, 11), np.linspace(180, 0, 11), 0.0, 32.0, 3.0)
    assert {r.kind for r in rows} == {"check"}
    assert all(r.held in (True, None) for r in rows)
    bad = claims.servo(x, np.linspace(32, 0, 11)[::-1], np.linspace(180, 0, 11), 1.0, 30.0, 3.0)
    assert [r.held for r in bad[:3]] == [False, False, False]


def test_bending_verdicts_flip():
    assert by_claim(bending(), "120 deg apart").held is True
    assert by_claim(bending(gaps=(100, 130, 130)), "120 deg apart").held is False
    assert by_claim(bending(), "180 deg away").held is True
    assert by_claim(bending(mirror=(10.0, 100.0)), "180 deg away").held is False
    assert by_claim(bending(bends=(25.0, 15.0)), "180 deg away").held is False
    assert by_claim(bending(), "longer").held is True
    assert by_claim(bending(m=media(water_rise=0.1)), "longer").held is False
    assert by_claim(bending(), "static bend is larger").held is True
    assert by_claim(bending(m=media(water_bend=(8, 26))), "static bend is larger").held is False
    r = by_claim(bending(), "about 25 deg")
    assert r.kind == "by-construction"


def stereo(err=0.3, tip_steps=(1, 3, 3, 1)):
    tip = np.cumsum(np.r_[0, tip_steps])[:, None] * np.array([[1.0, 0, 0]])
    drops = pd.DataFrame({"reason": ["kept"], "poses": [10]})
    return claims.stereo_chain(
        0.2,
        10,
        (640, 480),
        {
            "focal_max_rel_err_pct": 0.1,
            "focal_max_abs_err_px": 0.5,
            "focal_true_px": 580.0,
            "baseline_err_mm": 0.1,
            "baseline_mm": 80.1,
        },
        80.0,
        np.full((10, 5), err),
        12,
        drops,
        tip,
    )


def test_stereo_verdicts_flip():
    assert by_claim(stereo(), "marker error").held is True
    assert by_claim(stereo(err=1.5), "marker error").held is False
    assert by_claim(stereo(), "dense at both ends").held is True
    assert by_claim(stereo(tip_steps=(3, 1, 1, 3)), "dense at both ends").held is False


# ---- 02 -----------------------------------------------------------------------------------
def table(mlp=0.5, pcc=2.0):
    rows = []
    for model, rmse in (("MLP 7x64", mlp), ("PCC", pcc)):
        for against in ("measured", "true"):
            rows.append(
                {
                    "model": model,
                    "against": against,
                    "rmse_mm": rmse,
                    "tip_mean_mm": rmse,
                    "tip_p95_mm": rmse,
                    "r2": 0.99,
                    "accuracy": 0.9,
                }
            )
    rows.append(
        {
            "model": "stereo measurement itself",
            "against": "true",
            "rmse_mm": 0.2,
            "tip_mean_mm": 0.2,
            "tip_p95_mm": 0.3,
            "r2": 1.0,
            "accuracy": 1.0,
        }
    )
    return pd.DataFrame(rows)


def arch(ref=0.5, best=0.48):
    return pd.DataFrame({"depth": [7, 9], "width": [64, 128], "test_rmse_mm": [ref, best]})


def test_data_model_verdicts_flip_and_read_backs_are_not_measured():
    cfg = fm.MLPConfig()
    rows = claims.data_model(cfg, fm.MLPConfig(), 85, 15, table(), arch())
    assert by_claim(rows, "architecture").kind == "by-construction"
    assert by_claim(rows, "split").kind == "by-construction"
    assert by_claim(rows, "lower than the analytic PCC").held is True
    assert (
        by_claim(
            claims.data_model(cfg, cfg, 85, 15, table(mlp=3.0), arch()),
            "lower than the analytic PCC",
        ).held
        is False
    )
    assert by_claim(rows, "saturates").held is True
    assert (
        by_claim(claims.data_model(cfg, cfg, 85, 15, table(), arch(ref=0.7)), "saturates").held
        is False
    )
    no_ref = claims.data_model(cfg, cfg, 85, 15, table(), arch().assign(depth=[5, 9]))
    assert by_claim(no_ref, "saturates").held is None


# ---- 03 -----------------------------------------------------------------------------------
def summary(greedy=1.0, inverse=1.0, dqn=0.9, random=0.05, inverse_err=0.2, n=100, oracle=1.0):
    names = ["random", "greedy", "inverse", "DQN", "oracle"]
    s = pd.DataFrame(
        {
            "success_rate": [random, greedy, inverse, dqn, oracle],
            "median_final_error_mm": [7.0, 0.9, inverse_err, 0.95, 0.5],
            "mean_steps": [60, 15, 1, 20, 14],
            "median_ms_per_target": [3, 4, 10, 2, 30],
            "episodes": [n] * 5,
        },
        index=pd.Index(names, name="controller"),
    )
    return s if oracle is not None else s.drop(index="oracle")


def twin(rates=(0.0, 1.0, 1.0, 0.95), truth=None, n=20):
    rows = {}
    for c, r, t in zip(["random", "greedy", "inverse", "DQN"], rates, truth or rates, strict=True):
        lo, hi = posture_episodes.wilson_interval(round(r * n), n)
        tlo, thi = posture_episodes.wilson_interval(round(t * n), n)
        rows[c] = {
            "success_rate": r,
            "ci_low": lo,
            "ci_high": hi,
            "true_success_rate": t,
            "true_ci_low": tlo,
            "true_ci_high": thi,
            "episodes": n,
        }
    return pd.DataFrame.from_dict(rows, orient="index")


def headroom(greedy=0.19, oracle=0.34, seeds=(0.10, 0.12)):
    s = summary(greedy=greedy, oracle=oracle).drop(index="DQN")
    for k, r in enumerate(seeds):
        s.loc[f"DQN seed {k}"] = [r, 1.0, 20, 2, 100]
    return posture_claims.Headroom("tight", s, posture_claims.TIGHT_WHY, 0.8)


def posture_rows(model=None, twin_s=None, twin_model=None, variants=None, head="default"):
    return posture_claims.posture(
        summary() if model is None else model,
        twin() if twin_s is None else twin_s,
        summary(n=20, dqn=0.95, random=0.0) if twin_model is None else twin_model,
        {"noise": summary()} if variants is None else variants,
        headroom() if head == "default" else head,
        0.93,
        1.05,
        3.0,
        0.35,
        60,
    )


def test_posture_verdicts_flip():
    rows = posture_rows()
    assert by_claim(rows, "greedy one-step search on the model").held is True
    assert by_claim(posture_rows(model=summary(greedy=0.5)), "on the model solves").held is False
    assert by_claim(rows, "non-zero error").held is True
    assert by_claim(posture_rows(model=summary(inverse_err=0.0)), "non-zero error").held is False
    assert by_claim(rows, "best baseline").held is False
    assert by_claim(posture_rows(model=summary(dqn=1.0)), "best baseline").held is True
    # the oracle is a ceiling, not a baseline: a DQN is not judged against it
    assert by_claim(posture_rows(model=summary(dqn=1.0, oracle=1.0)), "best baseline").held
    assert by_claim(rows, "DQN beats greedy search: noise").held is False
    assert (
        by_claim(
            posture_rows(variants={"noise": summary(greedy=0.5)}), "DQN beats greedy search: noise"
        ).held
        is True
    )
    assert by_claim(rows, "reaches the lattice-oracle ceiling: the task").held is True
    low = posture_rows(model=summary(greedy=0.9, oracle=0.95))
    assert by_claim(low, "reaches the lattice-oracle ceiling: the task").held is False
    assert by_claim(rows, "ceiling: noise").held is True
    assert by_claim(rows, "leaves headroom above greedy").held is True
    assert by_claim(posture_rows(head=headroom(oracle=0.2)), "leaves headroom").held is False
    assert by_claim(rows, "beats greedy search there (every seed)").held is False
    better = posture_rows(head=headroom(seeds=(0.25, 0.30)))
    assert by_claim(better, "beats greedy search there (every seed)").held is True
    mixed = posture_rows(head=headroom(seeds=(0.25, 0.10)))
    assert by_claim(mixed, "beats greedy search there (every seed)").held is False
    assert by_claim(rows, "carries over to the twin").held is True
    off = posture_rows(twin_s=twin(rates=(0.0, 0.6, 1.0, 0.95)))
    assert by_claim(off, "carries over").held is False
    assert by_claim(rows, "twin's truth agrees").held is True
    wrong = posture_rows(twin_s=twin(truth=(0.0, 0.5, 1.0, 0.95)))
    assert by_claim(wrong, "twin's truth agrees").held is False


def test_posture_findings_use_the_tables_numbers():
    text = posture_claims.posture_findings(
        summary(greedy=0.97, oracle=0.99),
        twin(),
        summary(n=20),
        {"noise": summary()},
        headroom(),
        "quick",
    )
    assert "97 %" in text and "ceiling" in text and "99 %" in text
    assert "10-12 % over 2 seeds" in text and "does not beat greedy search with any seed" in text
    assert "greedy 100 [84-100] / 100 %" in text


def test_posture_kinds_are_honest():
    rows = posture_rows()
    paper = by_claim(rows, "DQN success rate in simulation")
    assert paper.kind == "not-comparable" and paper.held is None and "S2-S3" in paper.note
    assert by_claim(rows, "rolling training success").kind == "not-comparable"
    assert by_claim(rows, "success threshold").kind == "by-construction"
    for text in (
        "on the model solves",
        "non-zero error",
        "best baseline",
        "carries over",
        "leaves headroom",
        "every seed",
        "twin's truth",
    ):
        assert by_claim(rows, text).kind == "measured"
    without_dqn = posture_rows(model=summary().drop(index="DQN"), variants={}, head=None)
    assert not [r for r in without_dqn if "DQN" in r.claim]


def test_each_verdict_is_a_small_function_that_flips_at_its_threshold():
    assert claims.pull_at_end(0.04, 0.0) and not claims.pull_at_end(0.06, 0.0)
    assert claims.pull_at_end(31.96, 32.0) and not claims.pull_at_end(31.9, 32.0)
    assert claims.decreasing(np.array([3.0, 2.0, 1.0])) and not claims.decreasing(
        np.array([3.0, 3.0, 1.0])
    )
    assert claims.spans_0_180(np.array([0.0, 90.0, 180.0]))
    assert not claims.spans_0_180(np.array([0.0, 170.0]))
    assert claims.directions_120_apart([118.0, 121.0, 121.0])
    assert not claims.directions_120_apart([110.0, 125.0, 125.0])
    assert claims.mirror_angle_deg(10.0, 190.0) == 180.0
    assert claims.mirror_angle_deg(350.0, 10.0) == 20.0
    assert claims.mirrors(178.0, 25.0, 24.0) and not claims.mirrors(170.0, 25.0, 24.0)
    assert not claims.mirrors(180.0, 25.0, 20.0)  # 20 % smaller: not the same bend
    assert claims.bends_about_25(27.9) and not claims.bends_about_25(28.1)
    ends, middle, dense = claims.dense_at_ends(np.array([0.5, 2.0, 2.2, 0.6]))
    assert (ends, middle, dense) == (0.55, 2.1, True)
    assert not claims.dense_at_ends(np.array([2.0, 0.5, 0.5, 2.0]))[2]
    assert claims.is_paper_split(15, 100) and not claims.is_paper_split(20, 100)
    assert claims.saturates(1.09, 1.0) and not claims.saturates(1.11, 1.0)
    assert posture_claims.at_ceiling(0.995, 1.0) and not posture_claims.at_ceiling(0.98, 1.0)
    assert posture_claims.has_headroom(0.7, 0.6) and not posture_claims.has_headroom(0.64, 0.6)
    seeds = pd.Series([0.5, 0.6])
    assert posture_claims.beats_every_seed(seeds, 0.4)
    assert not posture_claims.beats_every_seed(seeds, 0.55)
    assert posture_claims.inside(0.2, 0.3, 0.4) and not posture_claims.inside(0.2, 0.5, 0.4)

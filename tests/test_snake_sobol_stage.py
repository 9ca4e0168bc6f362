"""sensitivity.sobol_stage: Sobol on the Morris study's top unknowns, or skipped."""

from dataclasses import replace

import numpy as np
import pandas as pd

from octolib.core import profiles
from octolib.snake import sensitivity as ss

MS = replace(profiles.get("quick").snake_morris, sobol_top=2, sobol_n=64)


def _crafted_runs(design, sizes, params, v_m_s, *a, **k):
    """A response of the log modulus only (its Sobol first-order index is 1)."""
    out = design.copy()
    out["ratio_per_hinge_pct"] = 50.0 * 2 ** (2 * design["u_elastomer_modulus_pa"])
    out["v_used_m_s"] = v_m_s
    return out


def test_sobol_stage_runs_the_top_unknowns_and_finds_the_one_that_matters(monkeypatch):
    monkeypatch.setattr(ss, "morris_runs", _crafted_runs)
    idx = pd.DataFrame({"unknown": ["elastomer_modulus_pa", "rigid_hinge_scale", "armature_kgm2"],
                        "mu_star": [1.0, 0.5, 0.1]})  # fmt: skip
    morris = pd.DataFrame({"point": [0]})
    top, runs, sobol = ss.sobol_stage(idx, morris, MS, v_m_s=0.024, seed=0)
    assert top == ("elastomer_modulus_pa", "rigid_hinge_scale")
    assert len(runs) == MS.sobol_n * (len(top) + 2)  # Saltelli's N (k + 2)
    s = sobol.set_index("unknown")
    assert s.loc["elastomer_modulus_pa", "S1"] > 0.9 and abs(s.loc["rigid_hinge_scale", "S1"]) < 0.1


def test_sobol_stage_is_skipped_without_a_ranking(monkeypatch):
    def refuse(*a, **k):
        raise AssertionError("no Sobol runs expected")

    monkeypatch.setattr(ss, "morris_runs", refuse)
    morris = pd.DataFrame({"point": [0, 1]})
    nan_idx = pd.DataFrame({"unknown": ["elastomer_modulus_pa"], "mu_star": [np.nan]})
    for idx, sizes in ((nan_idx, MS), (nan_idx.fillna(1.0), replace(MS, sobol_top=0))):
        top, runs, sobol = ss.sobol_stage(idx, morris, sizes)
        assert top == () and runs.empty and list(runs.columns) == ["point"] and sobol.empty

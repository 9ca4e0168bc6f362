"""Posture controllers for the soft arm and the episodes that compare them (notebook 03).

Four controllers, each a small class with ``reset()`` and ``act(pulls_mm, observed_mm,
target_mm) -> new pulls (3,) mm or None`` (None: the controller stops):

- :class:`RandomController`: one of the 27 actions of :data:`~octolib.arm.posture.ACTIONS`
  at random every step (the floor).
- :class:`GreedyController`: one-step search on the model: of the 27 moves it takes the one
  whose *predicted change* of the markers, added to the observed markers, lands closest to the
  target; it stops when holding still is best.
- :class:`InverseController`: the bounded least-squares inverse of the model, one shot: it
  moves the pulls once to the solution and stops.
- :class:`DQNController`: the greedy action of a trained Q-network (:class:`QPolicy`) on the
  same observation as :class:`~octolib.arm.posture.PostureEnv`; it stops when it chooses to
  hold (a deterministic policy that holds in a deterministic world would hold for ever).

:func:`run_episodes` runs a controller on a *plant* (:class:`ModelPlant`: the forward model,
optionally with measurement noise; :class:`StereoPlant`: the physics twin measured by the
stereo chain, render -> markers -> act) for fixed (start, target) pairs of a
:class:`TargetPool` of stereo-measured postures, on the same episode budget, one row per
episode (success, final error, steps, wall time). Success is judged on the plant's truth
(:meth:`ModelPlant.truth`; for the twin the stereo measurement itself, as in a lab).

:func:`train_dqn` trains the stable-baselines3 DQN; the policy is cached as a ``state_dict`` of
tensors (``torch.save``) and loaded with ``torch.load(weights_only=True)`` into a freshly
built policy: nothing from ``data/`` is ever unpickled. A file that does not load is
reported in one line and the policy is trained again.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from typing import Callable, Protocol

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from octolib.arm import dataset as arm_dataset
from octolib.arm import models
from octolib.arm.pose_metrics import posture_error_mm
from octolib.arm.posture import (
    ACTIONS,
    HOLD,
    PULL_MAX_MM,
    PostureEnv,
    PostureTask,
    observation,
    pulls_to_pulses,
)
from octolib.core import cache, sweep
from octolib.core.progress import bar as progress_bar

ORACLE_RADIUS_MM = 3.0  # the lattice oracle scores settings within this of its two centres
FULL_SEARCH_MAX = 20_000  # ... unless the budget reaches no more settings than this: all of them
K_RMS = 3.0  # success: mean marker error under K_RMS x the stereo chain's RMS marker error


# ---- the posture pool ------------------------------------------------------------------------
@dataclass(frozen=True)
class TargetPool:
    """Stereo-measured poses: pulls ``(n, 3)`` mm, measured markers ``(n, 15)`` mm (what a
    target is), the twin's true markers ``(n, 15)`` mm and where each pose comes from
    (``source``: ``test`` split or ``fresh`` random pulses)."""

    pulls_mm: np.ndarray
    measured_mm: np.ndarray
    true_mm: np.ndarray
    source: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.pulls_mm)
        if self.pulls_mm.shape != (n, 3) or self.measured_mm.shape != (n, 15) or n < 2:
            raise ValueError(
                f"pool arrays have shapes {self.pulls_mm.shape} and "
                f"{self.measured_mm.shape}, expected (n >= 2, 3) and (n, 15)"
            )

    def __len__(self) -> int:
        return len(self.pulls_mm)


def target_pool(fitted: "models.Fitted", fresh: pd.DataFrame) -> "TargetPool":
    """The posture pool of notebook 03: the test split's poses and the usable fresh ones,
    all stereo-measured at pulses the network was not trained on
    (:class:`TargetPool`); ``fitted`` from :func:`octolib.arm.models.fitted_model`."""
    d, t = fitted.data, fitted.test_idx
    ok = fresh[fresh["usable"]]
    return TargetPool(
        np.vstack([d.pulls_mm[t], ok[arm_dataset.PULL_COLUMNS].to_numpy(float)]),
        np.vstack([d.measured_mm[t], ok[arm_dataset.MARKER_COLUMNS].to_numpy(float)]),
        np.vstack([d.true_mm[t], ok[arm_dataset.TRUE_COLUMNS].to_numpy(float)]),
        np.array(["test"] * len(t) + ["fresh"] * len(ok)),
    )


def episode_pairs(n_pool: int, n: int, seed: int) -> np.ndarray:
    """``n`` random (start, target) index pairs ``(n, 2)`` into a pool of ``n_pool``, start
    and target different."""
    if n_pool < 2:
        raise ValueError(f"a pool of {n_pool} poses has no two different poses")
    rng = np.random.default_rng(seed)
    return np.array([rng.choice(n_pool, 2, replace=False) for _ in range(n)], dtype=int)


def stereo_rms_mm(measured_mm: np.ndarray, true_mm: np.ndarray) -> float:
    """RMS 3-D marker error of the stereo chain (mm) over poses ``(n, 15)``: the root mean
    square of ``|measured - true|`` over every marker of every pose."""
    d = np.linalg.norm((np.asarray(measured_mm) - np.asarray(true_mm)).reshape(-1, 3), axis=1)
    if not len(d) or not np.isfinite(d).all():
        raise ValueError("stereo_rms_mm needs finite measured and true markers")
    return float(np.sqrt(np.mean(d**2)))


# ---- plants ----------------------------------------------------------------------------------
class Plant(Protocol):
    def reset(self, pulls_mm: np.ndarray, episode: int) -> np.ndarray: ...
    def observe(self, pulls_mm: np.ndarray) -> np.ndarray: ...
    def truth(self, pulls_mm: np.ndarray, observed_mm: np.ndarray) -> np.ndarray: ...


class ModelPlant:
    """The forward model as the world: markers ``predict(pulses)``, plus Gaussian noise of
    ``noise_mm`` per coordinate on what the controller observes (0: exact). The truth is the
    noise-free prediction."""

    def __init__(
        self, predict: Callable[[np.ndarray], np.ndarray], noise_mm: float = 0.0, seed: int = 0
    ):
        if not noise_mm >= 0:
            raise ValueError(f"noise_mm={noise_mm}: expected >= 0")
        self.predict, self.noise_mm, self.seed = predict, float(noise_mm), seed
        self.rng = np.random.default_rng(seed)

    def _exact(self, pulls_mm: np.ndarray) -> np.ndarray:
        return np.asarray(self.predict(pulls_to_pulses(pulls_mm)), float).reshape(15)

    def reset(self, pulls_mm: np.ndarray, episode: int) -> np.ndarray:
        self.rng = np.random.default_rng([self.seed, episode])
        return self.observe(pulls_mm)

    def observe(self, pulls_mm: np.ndarray) -> np.ndarray:
        y = self._exact(pulls_mm)
        return y + self.rng.normal(0, self.noise_mm, 15) if self.noise_mm else y

    def truth(self, pulls_mm: np.ndarray, observed_mm: np.ndarray) -> np.ndarray:
        return self._exact(pulls_mm) if self.noise_mm else observed_mm


class StereoPlant:
    """The physics twin in front of the stereo rig: every observation settles the twin from
    where it is at the new pulls, renders the pair with sensor noise and measures the markers
    (:func:`octolib.arm.stereo.measure_pair`: colour blobs, rectification, triangulation, the
    epipolar and in-front-of-both-cameras checks, and the chain check against the arm's marker
    spacing, so a swapped pair is refused and a pair of two poses is not measured as one).
    The SGBM depth cross-check, a screening step of the dataset, is left out of the loop (it
    costs more than the rest of the measurement and changes no marker). A marker that is not
    measured ``ok`` keeps its last ``ok`` value (a measurement with any such marker is counted
    in ``failed``). The truth is the measurement itself; :attr:`true_mm` keeps the twin's own
    marker positions."""

    def __init__(self, station, seed: int = 0):
        self.w, self.seed = station, seed
        self.failed = 0
        self.last = np.full(15, np.nan)
        self.true_mm = np.full(15, np.nan)

    def reset(self, pulls_mm: np.ndarray, episode: int) -> np.ndarray:
        self.rng = np.random.default_rng([self.seed, 31, episode])
        self.failed = 0
        self.last = np.full(15, np.nan)
        self.w.twin.settle_pull(np.clip(pulls_mm, 0, PULL_MAX_MM), from_rest=True)
        return self._measure()

    def observe(self, pulls_mm: np.ndarray) -> np.ndarray:
        self.w.twin.settle_pull(np.clip(pulls_mm, 0, PULL_MAX_MM), from_rest=False)
        return self._measure()

    def _measure(self) -> np.ndarray:
        from octolib.arm import dataset as arm_dataset
        from octolib.arm import stereo, stereo_rig
        from octolib.arm import twin as arm_twin

        w = self.w
        left, right = w.scene.render_pair()
        sigma = w.setup.noise_sigma
        left = stereo_rig.add_noise(left, sigma, self.rng)
        right = stereo_rig.add_noise(right, sigma, self.rng)
        meas = stereo.measure_pair(
            left,
            right,
            w.calib,
            None,
            w.rectifier,
            max_row_diff_px=arm_dataset.MAX_ROW_DIFF_PX,
            spacing_mm=w.setup.arm.length_mm / arm_twin.N_MARKERS,
            max_spacing_diff_mm=arm_dataset.SPACING_TOL_MM,
        )
        y = meas.markers_mm.reshape(15).astype(float)
        bad = np.repeat([s != "ok" for s in meas.status], 3) | ~np.isfinite(y)
        if bad.any():
            self.failed += 1
            y[bad] = self.last[bad]
        self.last = y
        self.true_mm = w.twin.markers_mm().reshape(15)
        return y

    def truth(self, pulls_mm: np.ndarray, observed_mm: np.ndarray) -> np.ndarray:
        return observed_mm


# ---- controllers -----------------------------------------------------------------------------
def _error(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return posture_error_mm(np.asarray(a).reshape(-1, 15), np.asarray(b).reshape(-1, 15))


class RandomController:
    """A random one of the 27 actions every step (never stops by itself)."""

    name = "random"

    def __init__(self, step_mm: float = 1.0, seed: int = 0):
        self.step_mm, self.seed = step_mm, seed
        self.rng = np.random.default_rng(seed)

    def reset(self, episode: int = 0) -> None:
        self.rng = np.random.default_rng([self.seed, episode])

    def act(self, pulls_mm, observed_mm, target_mm):
        return pulls_mm + ACTIONS[self.rng.integers(len(ACTIONS))] * self.step_mm


class GreedyController:
    """One-step search on the model: the move (of the 27) whose predicted marker change,
    added to the observation, comes closest to the target; None when holding is best."""

    name = "greedy"

    def __init__(self, predict: Callable[[np.ndarray], np.ndarray], step_mm: float = 1.0):
        self.predict, self.step_mm = predict, step_mm

    def reset(self, episode: int = 0) -> None:
        pass

    def act(self, pulls_mm, observed_mm, target_mm):
        cands = np.clip(pulls_mm + ACTIONS * self.step_mm, 0, PULL_MAX_MM)
        pred = np.asarray(self.predict(pulls_to_pulses(cands)), float).reshape(len(cands), 15)
        est = observed_mm + pred - pred[HOLD]
        best = int(np.argmin(_error(target_mm, est)))
        return None if best == HOLD or np.allclose(cands[best], pulls_mm) else cands[best]


def inverse_solve(
    predict: Callable[[np.ndarray], np.ndarray], target_mm: np.ndarray, start_pulls_mm: np.ndarray
) -> tuple[np.ndarray, float]:
    """Pulls (mm, ``(3,)``) that best reproduce ``target_mm`` ``(15,)`` through ``predict``.

    Bounded least squares from ``start_pulls_mm``; returns the pulls and the model's posture
    error there (mm)."""
    target_mm = np.asarray(target_mm, float).reshape(15)

    def residual(pulls: np.ndarray) -> np.ndarray:
        return np.asarray(predict(pulls_to_pulses(pulls)), float).reshape(15) - target_mm

    sol = least_squares(
        residual, np.clip(start_pulls_mm, 0, PULL_MAX_MM), bounds=(0.0, PULL_MAX_MM), diff_step=1e-3
    )
    return sol.x, float(_error(target_mm, predict(pulls_to_pulses(sol.x)))[0])


class InverseController:
    """The least-squares inverse of the model, one shot: the first call returns the solution,
    the next ones None."""

    name = "inverse"

    def __init__(self, predict: Callable[[np.ndarray], np.ndarray]):
        self.predict = predict
        self.done = False

    def reset(self, episode: int = 0) -> None:
        self.done = False

    def act(self, pulls_mm, observed_mm, target_mm):
        if self.done:
            return None
        self.done = True
        return inverse_solve(self.predict, target_mm, pulls_mm)[0]


@dataclass
class QPolicy:
    """The Q-network of an SB3 ``DQNPolicy`` as numpy layers (ReLU MLP): ``action(obs)`` is
    the arg-max of the Q-values. Built from the policy's ``state_dict``; picklable."""

    layers: list[tuple[np.ndarray, np.ndarray]]

    @classmethod
    def from_state_dict(cls, state: dict) -> "QPolicy":
        keys = sorted(
            {k.rsplit(".", 1)[0] for k in state if k.startswith("q_net.q_net.")},
            key=lambda k: int(k.rsplit(".", 1)[1]),
        )
        if not keys:
            raise ValueError("state_dict has no q_net.q_net.* layers: not an SB3 DQN policy")
        return cls(
            [
                (
                    state[f"{k}.weight"].detach().cpu().numpy().T.astype(np.float64),
                    state[f"{k}.bias"].detach().cpu().numpy().astype(np.float64),
                )
                for k in keys
            ]
        )

    def q_values(self, obs: np.ndarray) -> np.ndarray:
        h = np.asarray(obs, np.float64)
        for w, b in self.layers[:-1]:
            h = np.maximum(h @ w + b, 0.0)
        w, b = self.layers[-1]
        return h @ w + b

    def action(self, obs: np.ndarray) -> int:
        return int(np.argmax(self.q_values(obs)))


class DQNController:
    """The greedy action of a trained :class:`QPolicy` on the env's observation; None when it
    chooses to hold."""

    name = "DQN"

    def __init__(
        self, policy: QPolicy, y_mean: np.ndarray, y_std: np.ndarray, step_mm: float = 1.0
    ):
        self.policy, self.y_mean, self.y_std, self.step_mm = policy, y_mean, y_std, step_mm
        self.name = "DQN"

    def reset(self, episode: int = 0) -> None:
        pass

    def act(self, pulls_mm, observed_mm, target_mm):
        a = self.policy.action(
            observation(observed_mm, target_mm, pulls_mm, self.y_mean, self.y_std)
        )
        return None if a == HOLD else pulls_mm + ACTIONS[a] * self.step_mm


# ---- episodes --------------------------------------------------------------------------------
def run_episode(
    controller,
    plant: Plant,
    start_pulls_mm: np.ndarray,
    target_mm: np.ndarray,
    success_mm: float,
    max_steps: int,
    episode: int = 0,
    record: bool = False,
) -> dict:
    """One episode: from ``start_pulls_mm`` the controller acts until it stops, succeeds (the
    observed error under ``success_mm``) or spends ``max_steps``; returns success (on the
    plant's truth), final true and observed error (mm), steps, wall seconds."""
    t0 = time.perf_counter()
    controller.reset(episode)
    pulls = np.clip(np.asarray(start_pulls_mm, float), 0, PULL_MAX_MM)
    obs = plant.reset(pulls, episode)
    start_error = float(_error(target_mm, plant.truth(pulls, obs))[0])
    trace = [obs.copy()]
    steps = 0
    while steps < max_steps and _error(target_mm, obs)[0] >= success_mm:
        new = controller.act(pulls, obs, target_mm)
        if new is None:
            break
        pulls = np.clip(np.asarray(new, float), 0, PULL_MAX_MM)
        obs = plant.observe(pulls)
        steps += 1
        if record:
            trace.append(obs.copy())
    final = float(_error(target_mm, plant.truth(pulls, obs))[0])
    row = {
        "episode": episode,
        "success": bool(final < success_mm),
        "start_error_mm": start_error,
        "final_error_mm": final,
        "observed_error_mm": float(_error(target_mm, obs)[0]),
        "steps": steps,
        "seconds": time.perf_counter() - t0,
    }
    if record:
        row["trace"], row["target"] = np.array(trace), np.asarray(target_mm).copy()
    return row


def run_episodes(
    controller,
    plant: Plant,
    pool: TargetPool,
    episodes: np.ndarray,
    success_mm: float,
    max_steps: int,
    record: bool = False,
    progress: bool = False,
) -> pd.DataFrame:
    """:func:`run_episode` for every (start, target) pair of ``episodes`` ``(m, 2)``;
    one row each, with column ``controller``."""
    rows = []
    bar = progress_bar(len(episodes), unit="episode", desc=controller.name, disable=not progress)
    for k, (i, j) in enumerate(episodes):
        rows.append(
            run_episode(
                controller,
                plant,
                pool.pulls_mm[i],
                pool.measured_mm[j],
                success_mm,
                max_steps,
                episode=k,
                record=record,
            )
        )
        bar.update(1)
    bar.close()
    df = pd.DataFrame(rows)
    df.insert(0, "controller", controller.name)
    return df


def summary(results: pd.DataFrame) -> pd.DataFrame:
    """Per controller: success rate, median final error (mm), mean steps, median wall time
    per target (ms), episodes."""
    g = results.groupby("controller", sort=False)
    return pd.DataFrame(
        {
            "success_rate": g["success"].mean(),
            "median_final_error_mm": g["final_error_mm"].median(),
            "mean_steps": g["steps"].mean(),
            "median_ms_per_target": g["seconds"].median() * 1e3,
            "episodes": g.size(),
        }
    )


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of a success rate (95 % at ``z=1.96``): ``(low, high)``;
    it stays inside 0-1 and is not empty at 0 or n successes, unlike the normal one."""
    if n < 1 or not 0 <= successes <= n:
        raise ValueError(f"{successes} successes of {n} episodes: need 0 <= successes <= n >= 1")
    p = successes / n
    centre = (p + z**2 / (2 * n)) / (1 + z**2 / n)
    half = z * np.sqrt(p * (1 - p) / n + z**2 / (4 * n**2)) / (1 + z**2 / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def twin_summary(results: pd.DataFrame, success_mm: float) -> pd.DataFrame:
    """Per controller of a :func:`closed_loop` table: success judged on the stereo measurement
    (what a lab sees) and on the twin's truth (its true markers against the target pose's
    true markers, under the same ``success_mm``), each with its 95 % Wilson interval; median
    final errors (mm), mean steps, measurements with a marker not ``ok``, episodes."""
    out = {}
    for name, g in results.groupby("controller", sort=False):
        n = len(g)
        meas = int(g["success"].sum())
        true = int((g["true_final_error_mm"] < success_mm).sum())
        lo, hi = wilson_interval(meas, n)
        tlo, thi = wilson_interval(true, n)
        out[name] = {
            "success_rate": meas / n,
            "ci_low": lo,
            "ci_high": hi,
            "true_success_rate": true / n,
            "true_ci_low": tlo,
            "true_ci_high": thi,
            "median_final_error_mm": float(g["final_error_mm"].median()),
            "median_true_error_mm": float(g["true_final_error_mm"].median()),
            "mean_steps": float(g["steps"].mean()),
            "failed_measurements": int(g["failed_measurements"].sum()),
            "episodes": n,
        }
    return pd.DataFrame.from_dict(out, orient="index").rename_axis("controller")


def stuck_share(results: pd.DataFrame, controller: str, max_steps: int) -> float:
    """Share of ``controller``'s episodes that stopped by themselves before the budget without
    success: one-step search held at a local minimum of the posture error on the lattice."""
    g = results[results["controller"] == controller]
    return float(((~g["success"]) & (g["steps"] < max_steps)).mean())


def success_vs_threshold(final_error_mm: np.ndarray, thresholds_mm: np.ndarray) -> np.ndarray:
    """Share of episodes whose final posture error is below each threshold."""
    e = np.asarray(final_error_mm)[:, None]
    return (e < np.asarray(thresholds_mm)[None, :]).mean(axis=0)


# ---- the lattice oracle: the ceiling of any controller with these moves -------------------
def _cable_reach(
    start_pulls_mm: np.ndarray, step_mm: float, max_steps: int
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per cable: the values (mm) it reaches in at most ``max_steps`` steps and the fewest
    steps to each (breadth-first, clipped to 0-32 mm)."""
    per_cable = []
    for p0 in np.clip(np.asarray(start_pulls_mm, float).reshape(3), 0, PULL_MAX_MM):
        dist = {round(float(p0), 9): 0}
        frontier = [float(p0)]
        for t in range(1, max_steps + 1):
            new = []
            for v in frontier:
                for w in (v - step_mm, v + step_mm):
                    w = round(min(max(w, 0.0), PULL_MAX_MM), 9)
                    if w not in dist:
                        dist[w] = t
                        new.append(w)
            if not new:
                break
            frontier = new
        per_cable.append((np.array(list(dist)), np.array(list(dist.values()))))
    return per_cable


def reachable_pulls(
    start_pulls_mm: np.ndarray,
    step_mm: float,
    max_steps: int,
    near_mm: np.ndarray | None = None,
    radius_mm: float = 3.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Every pull setting ``(m, 3)`` mm that the 27 moves of ``step_mm`` reach from
    ``start_pulls_mm`` in at most ``max_steps`` steps (pulls clipped to 0-32 mm, as the
    environment does), and the fewest steps each needs ``(m,)``.

    A move changes each cable by -1, 0 or +1 step independently, so the reachable set is the
    product of each cable's own reachable values (found breadth-first; clipping at 0 or 32 mm
    shifts a cable onto a second lattice, which this includes) and a setting needs as many
    steps as its slowest cable. With ``near_mm`` ``(c, 3)``, only the settings within
    ``radius_mm`` (per cable) of the start, of one of those centres or of its nearest point
    inside the budget's reach are returned."""
    per_cable = _cable_reach(start_pulls_mm, step_mm, max_steps)
    p0 = np.clip(np.asarray(start_pulls_mm, float).reshape(3), 0, PULL_MAX_MM)
    centres: list = [None]
    if near_mm is not None:  # each centre, its nearest point of the reachable box, the start
        near = np.atleast_2d(np.asarray(near_mm, float))
        reach = max_steps * step_mm
        centres = [*near, *np.clip(near, p0 - reach, p0 + reach), p0]
    pulls, steps = [], []
    for c in centres:
        keep = [
            np.ones(len(v), bool) if c is None else np.abs(v - c[i]) <= radius_mm
            for i, (v, _) in enumerate(per_cable)
        ]
        grids = np.meshgrid(
            *[v[k] for (v, _), k in zip(per_cable, keep, strict=True)], indexing="ij"
        )
        dists = np.meshgrid(
            *[d[k] for (_, d), k in zip(per_cable, keep, strict=True)], indexing="ij"
        )
        pulls.append(np.stack([g.ravel() for g in grids], axis=1))
        steps.append(np.max(np.stack([d.ravel() for d in dists], axis=1), axis=1))
    pulls, idx = np.unique(np.vstack(pulls), axis=0, return_index=True)
    return pulls, np.concatenate(steps)[idx]


def lattice_oracle(
    predict: Callable[[np.ndarray], np.ndarray],
    pool: TargetPool,
    episodes: np.ndarray,
    task: PostureTask,
    max_steps: int | None = None,
    radius_mm: float | None = ORACLE_RADIUS_MM,
) -> pd.DataFrame:
    """The best any controller with the 27 moves can do, episode by episode: the pull settings
    reachable within the budget (:func:`reachable_pulls`) scored through the model against the
    measured target; rows as :func:`run_episodes` for controller ``oracle`` (success if the
    best setting's model error is under ``task.success_mm``; ``final_error_mm`` that error,
    whatever the threshold; ``steps`` the fewest steps to it). The model is the world here, as
    in :func:`compare_on_model` without noise.

    ``radius_mm=None``, or a budget that reaches at most :data:`FULL_SEARCH_MAX` settings
    (17^3 at 8 steps of 1 mm), scores every reachable setting. A longer budget reaches about
    275k (60 steps of 1 mm: seconds per episode); then only those within ``radius_mm`` of two
    centres are scored: the pulls
    at which the target was measured and the model's least-squares optimum from the start
    (:func:`inverse_solve`), each also moved to its nearest point within the budget's reach,
    and the start: a few thousand settings. The best reachable setting lies there unless the
    model has another, distant minimum as good, so this is a lower bound of the ceiling,
    checked against the full search in ``tests/test_posture_control.py``."""
    budget = max_steps or task.max_steps
    rows: list[dict] = []
    for k, (i, j) in enumerate(np.asarray(episodes, int)):
        t0 = time.perf_counter()
        target = pool.measured_mm[j]
        near = None
        n_full = np.prod([len(v) for v, _ in _cable_reach(pool.pulls_mm[i], task.step_mm, budget)])
        if radius_mm is not None and n_full > FULL_SEARCH_MAX:
            near = np.vstack(
                [pool.pulls_mm[j], inverse_solve(predict, target, pool.pulls_mm[i])[0]]
            )
        pulls, steps = reachable_pulls(
            pool.pulls_mm[i], task.step_mm, budget, near, radius_mm or 0.0
        )
        pred = np.asarray(predict(pulls_to_pulses(pulls)), float).reshape(-1, 15)
        err = _error(target, pred)
        best = int(np.argmin(err))
        start = np.asarray(predict(pulls_to_pulses(pool.pulls_mm[i])), float)
        rows.append(
            {
                "episode": k,
                "success": bool(err[best] < task.success_mm),
                "start_error_mm": float(_error(target, start)[0]),
                "final_error_mm": float(err[best]),
                "observed_error_mm": float(err[best]),
                "steps": int(steps[best]),
                "seconds": time.perf_counter() - t0,
            }
        )
    df = pd.DataFrame(rows)
    df.insert(0, "controller", "oracle")
    return df


# ---- closed loop on the twin through the stereo chain ---------------------------------------
def _closed_loop_chunk(chunk: sweep.Chunk, shared: tuple, threads: int) -> pd.DataFrame:
    """Items ``(controller name, episode k)``: run each on the twin + stereo chain."""
    from octolib.arm import dataset as arm_dataset

    setup, calib, predict, qpolicy, y_mean, y_std, pool, episodes, task, seed = shared
    w = sweep.worker_state(
        ("arm_station", cache.config_hash({"setup": asdict(setup), "calib": calib})),
        lambda: arm_dataset._station(setup, calib),
    )
    plant = StereoPlant(w, seed)
    rows = []
    for name, k in chunk.items:
        ctrl = make_controllers(predict, qpolicy, y_mean, y_std, task.step_mm, seed)[name]
        i, j = episodes[k]
        row = run_episode(
            ctrl,
            plant,
            pool.pulls_mm[i],
            pool.measured_mm[j],
            task.success_mm,
            task.max_steps,
            episode=int(k),
        )
        rows.append(
            {
                "controller": name,
                **row,
                "failed_measurements": plant.failed,
                "true_final_error_mm": float(_error(pool.true_mm[j], plant.true_mm)[0]),
            }
        )
    return pd.DataFrame(rows)


def closed_loop(
    setup,
    calib_arrays: dict,
    model,
    qpolicy: QPolicy,
    pool: TargetPool,
    episodes: np.ndarray,
    task: PostureTask,
    seed: int,
    key: dict,
    executor=None,
    progress: bool = True,
) -> pd.DataFrame:
    """Every controller on the twin with the stereo chain in the loop, for each pair of
    ``episodes``; a resumable :class:`~octolib.core.sweep.Sweep` (one episode of one
    controller per item), cached under ``key`` (which must name the model, policy and pool).
    Rows as :func:`run_episodes`, plus ``failed_measurements`` and ``true_final_error_mm``
    (the twin's true markers against the target's true markers)."""
    names = list(
        make_controllers(model.predict, qpolicy, model.y_mean, model.y_std, task.step_mm, seed)
    )
    items = [(n, k) for k in range(len(episodes)) for n in names]
    shared = (
        setup,
        calib_arrays,
        model.predict,
        qpolicy,
        model.y_mean,
        model.y_std,
        pool,
        np.asarray(episodes),
        task,
        seed,
    )
    sw = sweep.Sweep(
        "posture_closed_loop",
        {
            **key,
            "episodes": np.asarray(episodes).tolist(),
            "task": asdict(task),
            "seed": seed,
            "calib": calib_arrays,
        },
        sweep.chunked(items, 1, seed),
        _closed_loop_chunk,
        shared=shared,
        desc=f"closed loop on the twin ({len(items)} episodes)",
    )
    df = sweep.run(sw, executor, progress=progress).drop(columns="chunk")
    order = {n: i for i, n in enumerate(names)}
    return df.sort_values(
        ["controller", "episode"], key=lambda s: s.map(order) if s.name == "controller" else s
    ).reset_index(drop=True)


def make_controllers(
    predict, qpolicy: QPolicy | None, y_mean, y_std, step_mm: float = 1.0, seed: int = 0
) -> dict:
    """The four controllers (random, greedy, inverse, DQN) by name; DQN only with a policy."""
    out = {
        "random": RandomController(step_mm, seed),
        "greedy": GreedyController(predict, step_mm),
        "inverse": InverseController(predict),
    }
    if qpolicy is not None:
        out["DQN"] = DQNController(qpolicy, y_mean, y_std, step_mm)
    return out


# ---- DQN -------------------------------------------------------------------------------------
@dataclass(frozen=True)
class DQNConfig:
    timesteps: int = 50_000
    net_width: int = 256
    net_depth: int = 2
    learning_rate: float = 5e-4
    buffer_size: int = 100_000
    batch_size: int = 128
    gamma: float = 0.95
    train_freq: int = 4
    target_update_interval: int = 1_000
    exploration_fraction: float = 0.5
    final_eps: float = 0.05
    learning_starts: int = 1_000
    seed: int = 0


def _episode_log() -> "object":
    from stable_baselines3.common.callbacks import BaseCallback

    class EpisodeLog(BaseCallback):
        """Records every finished training episode: timestep, success, final error, steps."""

        def __init__(self, bar=None):
            """``bar``: a :func:`octolib.core.progress.bar` advanced to the timestep, or None."""
            super().__init__()
            self.rows: list[dict] = []
            self.bar = bar

        def _on_step(self) -> bool:
            for done, info in zip(self.locals["dones"], self.locals["infos"], strict=False):
                if done:
                    self.rows.append(
                        {
                            "timestep": self.num_timesteps,
                            "success": bool(info["is_success"]),
                            "error_mm": float(info["error_mm"]),
                            "steps": int(info["steps"]),
                        }
                    )
            if self.bar is not None:
                self.bar.update(self.num_timesteps - self.bar.n)
            return True

    return EpisodeLog


def rolling_success(log: pd.DataFrame, window: int = 100) -> pd.DataFrame:
    """Success rate over the last ``window`` training episodes, against timestep."""
    out = log.copy()
    out["success_rate"] = out["success"].astype(float).rolling(window, min_periods=1).mean()
    return out


def fresh_policy(env: PostureEnv, config: DQNConfig):
    """An untrained SB3 ``DQNPolicy`` shaped like the one :func:`train_dqn` trains."""
    from stable_baselines3.dqn.policies import DQNPolicy

    return DQNPolicy(
        env.observation_space,
        env.action_space,
        lambda _: config.learning_rate,
        net_arch=[config.net_width] * config.net_depth,
    )


def load_policy(path, env: PostureEnv, config: DQNConfig) -> QPolicy:
    """A saved policy: ``torch.load(weights_only=True)`` (tensors only, no code can run) into
    a freshly built policy (``load_state_dict``, strict: every tensor must fit)."""
    import torch

    state = torch.load(path, weights_only=True, map_location="cpu")
    if not isinstance(state, dict):
        raise ValueError(f"{path} holds a {type(state).__name__}, expected a state_dict")
    policy = fresh_policy(env, config)
    policy.load_state_dict(state)
    return QPolicy.from_state_dict(policy.state_dict())


def train_dqn(
    make_env: Callable[[], PostureEnv], config: DQNConfig, cache_config: dict, progress: bool = True
) -> tuple[QPolicy, pd.DataFrame]:
    """Train (or load from ``data/``) a DQN agent; returns ``(policy, episode_log)``.

    ``cache_config`` names everything the environment depends on (forward-model hash, task,
    pool); it is hashed together with ``config`` so an agent is reused only for the same
    setup. The cached policy is a ``state_dict`` (see :func:`load_policy`); one that does not
    load is reported and trained again.
    """

    key = {"dqn": asdict(config), **cache_config}
    entry = cache.entry("dqn_posture", key, "pt", "arm")
    log_entry = cache.entry("dqn_posture_log", key, "parquet", "arm")
    env = make_env()
    with entry.lock():  # a second run on this data folder waits, then loads this one's agent
        return _load_or_learn(entry, log_entry, env, config, progress)


def _load_or_learn(entry, log_entry, env, config: DQNConfig, progress: bool):
    import torch
    from stable_baselines3 import DQN

    if entry.exists() and log_entry.exists():
        try:
            return load_policy(entry.path, env, config), pd.read_parquet(log_entry.path)
        except Exception as err:  # a damaged or foreign file: never trusted, trained again
            print(
                f"dqn_posture: {entry.path.name} does not load as a policy "
                f"({type(err).__name__}: {str(err).splitlines()[0][:120]}); training again"
            )
    torch.manual_seed(config.seed)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # a 2 x 256 MLP on batches of 128 runs fastest on one thread
    model = DQN(
        "MlpPolicy",
        env,
        learning_rate=config.learning_rate,
        buffer_size=config.buffer_size,
        batch_size=config.batch_size,
        gamma=config.gamma,
        train_freq=config.train_freq,
        target_update_interval=config.target_update_interval,
        exploration_fraction=config.exploration_fraction,
        exploration_initial_eps=1.0,
        exploration_final_eps=config.final_eps,
        learning_starts=config.learning_starts,
        policy_kwargs={"net_arch": [config.net_width] * config.net_depth},
        seed=config.seed,
        device="cpu",
        verbose=0,
    )
    # plain text in an executed notebook (SB3's own progress_bar is a rich bar, not ours)
    bar = progress_bar(config.timesteps, unit="step", desc="DQN training", disable=not progress)
    callback = _episode_log()(bar if progress else None)
    try:
        model.learn(total_timesteps=config.timesteps, callback=callback)
    finally:
        torch.set_num_threads(threads)
        bar.close()
    log = pd.DataFrame(callback.rows, columns=["timestep", "success", "error_mm", "steps"])
    state = {k: v.detach().cpu().clone() for k, v in model.policy.state_dict().items()}
    entry.commit(lambda p: torch.save(state, p))
    log_entry.commit(lambda p: log.to_parquet(p, index=False))
    return QPolicy.from_state_dict(state), log


def _dqn_seed_chunk(chunk: sweep.Chunk, shared: tuple, threads: int) -> pd.DataFrame:
    """Items: seeds; trains (or loads) each seed's DQN, which caches itself; its log back."""
    env_args, config, cache_config = shared
    logs = []
    for seed in chunk.items:
        _, log = train_dqn(
            lambda: PostureEnv(*env_args),
            DQNConfig(**{**asdict(config), "seed": int(seed)}),
            cache_config,
            progress=False,
        )
        logs.append(log.assign(seed=int(seed)))
    return pd.concat(logs, ignore_index=True)


def train_dqn_seeds(
    env_args: tuple,
    config: DQNConfig,
    seeds: list[int],
    cache_config: dict,
    executor=None,
    progress: bool = True,
) -> tuple[dict[int, QPolicy], pd.DataFrame]:
    """One DQN per seed of ``seeds`` (``config`` with its seed replaced), trained in parallel
    on the sweep executor, one seed per chunk; each agent is cached as :func:`train_dqn` caches
    it. ``env_args``: the arguments of :class:`~octolib.arm.posture.PostureEnv` (picklable).
    Returns ``({seed: policy}, training log with column seed)``."""
    sw = sweep.Sweep(
        "dqn_posture_seeds",
        {"dqn": asdict(config), "seeds": [int(s) for s in seeds], **cache_config},
        sweep.chunked([int(s) for s in seeds], 1, config.seed),
        _dqn_seed_chunk,
        shared=(env_args, config, cache_config),
        desc=f"DQN training, {len(seeds)} seeds of {config.timesteps} steps",
    )
    log = sweep.run(sw, executor, progress=progress).drop(columns="chunk")
    policies = {
        int(s): train_dqn(
            lambda: PostureEnv(*env_args),
            DQNConfig(**{**asdict(config), "seed": int(s)}),
            cache_config,
            progress=False,
        )[0]
        for s in seeds
    }
    return policies, log


def compare_on_model(
    predict,
    qpolicy: QPolicy | None,
    y_mean,
    y_std,
    pool: TargetPool,
    episodes: np.ndarray,
    task: PostureTask,
    noise_mm: float = 0.0,
    max_steps: int | None = None,
    seed: int = 0,
    record: bool = False,
    oracle: "bool | pd.DataFrame" = True,
    extra_policies: dict[str, QPolicy] | None = None,
) -> pd.DataFrame:
    """Every controller of :func:`make_controllers` on the same ``episodes`` of ``pool`` inside
    the model (:class:`ModelPlant`, observation noise ``noise_mm`` per coordinate), budget
    ``max_steps`` (default the task's); rows of :func:`run_episodes` for all of them, then
    (``oracle``) the :func:`lattice_oracle` ceiling of the same episodes and budget (noise-free:
    the best a controller with these moves could reach). ``oracle`` may be the oracle rows of
    an earlier call on the same episodes and budget: its errors do not depend on the threshold
    or the noise, so they are judged again at this ``task.success_mm``. ``extra_policies``:
    more trained Q-networks, run as DQN controllers under their names (a variant's seeds)."""
    plant = ModelPlant(predict, noise_mm, seed)
    ctrls = make_controllers(predict, qpolicy, y_mean, y_std, task.step_mm, seed)
    for name, q in (extra_policies or {}).items():
        ctrls[name] = DQNController(q, y_mean, y_std, task.step_mm)
        ctrls[name].name = name
    runs = [
        run_episodes(
            c,
            plant,
            pool,
            episodes,
            task.success_mm,
            max_steps or task.max_steps,
            record=record,
        )
        for c in ctrls.values()
    ]
    if isinstance(oracle, pd.DataFrame):  # the same episodes and budget: judged again
        runs.append(oracle.assign(success=oracle["final_error_mm"] < task.success_mm))
    elif oracle:
        runs.append(lattice_oracle(predict, pool, episodes, task, max_steps))
    return pd.concat(runs, ignore_index=True)

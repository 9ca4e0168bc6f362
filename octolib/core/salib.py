"""Global sensitivity of a twin's result to the parameters its paper leaves unstated (SALib).

One module for every robot: an :class:`Unknown` is a documented range, a design puts all of
them on the unit cube at once (Morris trajectories, :func:`morris_design`, or Saltelli's
sampling for Sobol, :func:`sobol_design`), the robot's code runs its twin at every point, and
:func:`morris_indices` / :func:`sobol_indices` say which unknowns move an output over their
whole ranges; :func:`region` answers the inverse question (which points reproduce a target).

The robot's code keeps only what is its own: the unknowns' ranges and sources, how a point's
values set its twin, and what the twin runs at each point (``octolib.snake.sensitivity``,
``octolib.biped.identify``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np
import pandas as pd


@dataclass(frozen=True)
class Unknown:
    """One unstated parameter: its range [``low``, ``high``] in ``unit``, sampled uniformly or,
    when ``log``, log-uniformly; ``default`` is the twin's value (None where the twin has
    none), ``display`` a label for tables and figures (the name when empty), ``source`` where
    the range comes from."""

    name: str
    low: float
    high: float
    log: bool
    unit: str = ""
    source: str = ""
    default: float | None = None
    display: str = ""

    def __post_init__(self) -> None:
        if not (np.isfinite(self.low) and np.isfinite(self.high) and self.low < self.high):
            raise ValueError(f"unknown {self.name!r}: range [{self.low}, {self.high}] is empty")
        if self.log and self.low <= 0:
            raise ValueError(f"unknown {self.name!r}: a log range needs low > 0, not {self.low}")
        if self.default is not None and not self.low <= self.default <= self.high:
            raise ValueError(
                f"unknown {self.name!r}: default {self.default} outside [{self.low}, {self.high}]"
            )

    @property
    def label(self) -> str:
        return self.display or self.name

    def from_unit(self, u: np.ndarray | float) -> np.ndarray:
        """Map u in [0, 1] onto the range (log-uniformly when ``log``)."""
        u = np.asarray(u, float)
        if self.log:
            return np.exp(np.log(self.low) + u * (np.log(self.high) - np.log(self.low)))
        return self.low + u * (self.high - self.low)

    def to_unit(self, value: np.ndarray | float) -> np.ndarray:
        """The inverse of :meth:`from_unit`."""
        v = np.asarray(value, float)
        if self.log:
            return (np.log(v) - np.log(self.low)) / (np.log(self.high) - np.log(self.low))
        return (v - self.low) / (self.high - self.low)


def problem(names: Sequence[str]) -> dict:
    """SALib's problem over ``names``, each on [0, 1] (mapped by :meth:`Unknown.from_unit`)."""
    if len(set(names)) != len(names) or not names:
        raise ValueError(f"names must be distinct and not empty, not {list(names)}")
    return {"num_vars": len(names), "names": list(names), "bounds": [[0.0, 1.0]] * len(names)}


def _known(unknowns: Mapping[str, Unknown], names: Sequence[str]) -> None:
    missing = [n for n in names if n not in unknowns]
    if missing:
        raise ValueError(f"unknown name(s) {missing}: expected some of {list(unknowns)}")


def _frame(unknowns: Mapping[str, Unknown], names: Sequence[str], X: np.ndarray) -> pd.DataFrame:
    df = pd.DataFrame({f"u_{n}": X[:, i] for i, n in enumerate(names)})
    for i, n in enumerate(names):
        df[n] = unknowns[n].from_unit(X[:, i])
    df.insert(0, "point", np.arange(len(df)))
    return df


def morris_design(
    unknowns: Mapping[str, Unknown],
    r: int,
    seed: int,
    names: Sequence[str] | None = None,
    levels: int = 4,
) -> pd.DataFrame:
    """Morris design of ``r`` trajectories (``r (k + 1)`` points, k = len(names)): one row per
    point with ``point``, ``trajectory``, the unit coordinates ``u_<name>`` and the values
    ``<name>``."""
    from SALib.sample import morris

    names = list(names or unknowns)
    _known(unknowns, names)
    if r < 2:
        raise ValueError(f"r={r}: Morris needs at least 2 trajectories")
    X = morris.sample(problem(names), N=r, num_levels=levels, seed=seed)
    df = _frame(unknowns, names, X)
    df.insert(1, "trajectory", np.arange(len(df)) // (len(names) + 1))
    return df


def unit_columns(design: pd.DataFrame) -> list[str]:
    """The unknowns of a design, in its column order."""
    return [c[2:] for c in design.columns if c.startswith("u_")]


def morris_indices(
    design: pd.DataFrame,
    y: np.ndarray,
    seed: int,
    levels: int = 4,
    unknowns: Mapping[str, Unknown] | None = None,
) -> pd.DataFrame:
    """Morris statistics of the output ``y`` (one value per design point), one row per unknown,
    most influential first: ``mu_star`` (mean absolute elementary effect, in y's unit per
    whole range), ``mu``, ``sigma``, the 95 % bootstrap half-width ``mu_star_conf``, ``rank``
    (1 = largest mu_star), ``display`` and ``trajectories_used``. A trajectory with a point
    whose output is not finite is left out (its effects are undefined); with fewer than 2 left,
    every statistic is NaN."""
    from SALib.analyze import morris

    names = unit_columns(design)
    y = np.asarray(y, float)
    if y.shape != (len(design),):
        raise ValueError(f"y has shape {y.shape}; the design has {len(design)} points")
    k1 = len(names) + 1
    if len(design) % k1:
        raise ValueError(f"{len(design)} points is not a whole number of {k1}-point trajectories")
    keep = np.zeros(len(design), bool)
    for t in range(len(design) // k1):
        sl = slice(t * k1, (t + 1) * k1)
        keep[sl] = np.isfinite(y[sl]).all()
    used = int(keep.sum() // k1)
    display = [unknowns[n].label if unknowns and n in unknowns else n for n in names]
    out = pd.DataFrame({"unknown": names, "display": display})
    if used < 2:
        for c in ("mu_star", "mu", "sigma", "mu_star_conf"):
            out[c] = np.nan
        out["rank"] = 0
        out["trajectories_used"] = used
        return out
    X = design.loc[keep, [f"u_{n}" for n in names]].to_numpy()
    Si = morris.analyze(
        problem(names), X, y[keep], num_levels=levels, seed=seed, print_to_console=False
    )
    for c in ("mu_star", "mu", "sigma", "mu_star_conf"):
        out[c] = np.asarray(Si[c], float)
    out["rank"] = out["mu_star"].rank(ascending=False, method="first").astype(int)
    out["trajectories_used"] = used
    return out.sort_values("rank").reset_index(drop=True)


def sobol_design(
    unknowns: Mapping[str, Unknown],
    n: int,
    seed: int,
    names: Sequence[str] | None = None,
    fixed: Mapping[str, float] | None = None,
) -> pd.DataFrame:
    """Saltelli's design for Sobol indices over ``names`` (``n (k + 2)`` points; ``n`` a power
    of 2), with the other unknowns of ``fixed`` held at the given values (columns without a
    ``u_`` twin). Rows: ``point``, ``u_<name>``, ``<name>``."""
    from SALib.sample import sobol

    names = list(names or unknowns)
    _known(unknowns, names)
    if n < 2 or n & (n - 1):
        raise ValueError(f"n={n}: Saltelli's sampling needs a power of 2 >= 2")
    X = sobol.sample(problem(names), n, calc_second_order=False, seed=seed)
    df = _frame(unknowns, names, X)
    for k, v in (fixed or {}).items():
        if k in names:
            raise ValueError(f"{k!r} is both sampled and fixed")
        df[k] = float(v)
    return df


def sobol_indices(
    design: pd.DataFrame,
    y: np.ndarray,
    seed: int,
    unknowns: Mapping[str, Unknown] | None = None,
) -> pd.DataFrame:
    """First-order ``S1`` and total ``ST`` Sobol indices of ``y`` (one value per point of a
    :func:`sobol_design`), with their 95 % confidence half-widths, one row per unknown, largest
    ``ST`` first. Every output must be finite (a NaN has no variance share)."""
    from SALib.analyze import sobol

    names = unit_columns(design)
    y = np.asarray(y, float)
    if y.shape != (len(design),):
        raise ValueError(f"y has shape {y.shape}; the design has {len(design)} points")
    bad = int((~np.isfinite(y)).sum())
    if bad:
        raise ValueError(f"{bad} of {len(y)} Sobol points gave no value; Sobol needs them all")
    Si = sobol.analyze(
        problem(names), y, calc_second_order=False, seed=seed, print_to_console=False
    )
    display = [unknowns[n].label if unknowns and n in unknowns else n for n in names]
    out = pd.DataFrame(
        {
            "unknown": names,
            "display": display,
            "S1": Si["S1"],
            "S1_conf": Si["S1_conf"],
            "ST": Si["ST"],
            "ST_conf": Si["ST_conf"],
        }
    )
    return out.sort_values("ST", ascending=False).reset_index(drop=True)


def region(
    points: pd.DataFrame, column: str, target: float, factor: float = 1.5, log: bool = True
) -> tuple[pd.DataFrame, pd.Series]:
    """The points whose ``column`` lies within ``factor`` of ``target`` (within
    [target / factor, target x factor]; or within +-(factor - 1) x |target| when not ``log``),
    and the single closest point (log distance when ``log``; an empty Series when no point has
    a finite value)."""
    if factor <= 1:
        raise ValueError(f"factor must be > 1, not {factor}")
    v = points[column].to_numpy(float)
    ok = np.isfinite(v) & ((v > 0) if log else True)
    r = points[ok]
    v = v[ok]
    if log:
        near = r[(v <= factor * target) & (v >= target / factor)]
        dist = np.abs(np.log(v / target))
    else:
        near = r[np.abs(v - target) <= (factor - 1) * abs(target)]
        dist = np.abs(v - target)
    closest = r.iloc[int(np.argmin(dist))] if len(r) else pd.Series(dtype=float)
    return near, closest

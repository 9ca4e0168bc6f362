"""Outlier rules for repeated trials (Wu et al. 2022 remove outliers "by the 3-sigma law").

:func:`three_sigma` returns a keep-mask and, per value, the reason it was kept or dropped.

- ``rule="classic"``: drop values farther than ``k`` sample standard deviations (ddof=1) from
  the mean of all values. With ``n`` values no single one can lie farther than
  ``(n - 1) / sqrt(n)`` deviations from the mean (Samuelson's inequality), 2.85 for n = 10:
  so the classic rule with k = 3 can never remove a value from ten trials, however wild it is.
- ``rule="loo"`` (leave one out): judge each value against the mean and deviation of the
  *other* values, so one wild trial cannot hide by inflating the deviation it is judged by.

Both compute the deviation in two passes (mean first, then squares about it), so a large
common offset (1e8 + noise of 0.1) gives the same result as the noise alone.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

Rule = Literal["classic", "loo"]


@dataclass(frozen=True)
class OutlierResult:
    keep: np.ndarray  # (n,) bool
    z: np.ndarray  # (n,) distance from the reference mean, in reference deviations
    reasons: list[str]

    @property
    def removed(self) -> int:
        return int((~self.keep).sum())


def max_classic_z(n: int) -> float:
    """The largest z any one of ``n`` values can have under the classic rule: (n-1)/sqrt(n)."""
    return (n - 1) / np.sqrt(n)


def three_sigma(values: np.ndarray, rule: Rule = "classic", k: float = 3.0) -> OutlierResult:
    """Keep-mask of ``values`` ``(n,)`` under the k-sigma ``rule``; n >= 3 finite values."""
    x = np.asarray(values, dtype=float)
    if x.ndim != 1:
        raise ValueError(f"values must be one-dimensional, got shape {x.shape}")
    if len(x) < 3:
        raise ValueError(f"the 3-sigma rule needs at least 3 values, got {len(x)}")
    if not np.all(np.isfinite(x)):
        raise ValueError(
            f"values contain NaN or inf at positions {np.flatnonzero(~np.isfinite(x)).tolist()}"
        )
    if rule == "classic":
        mean = np.full_like(x, x.mean())
        std = np.full_like(x, x.std(ddof=1))
    elif rule == "loo":
        # two passes over the other values of each one (O(n^2), n is a count of trials): a
        # one-pass sum of squares loses every digit of the spread to a large offset
        others = [np.delete(x, i) for i in range(len(x))]
        mean = np.array([o.mean() for o in others])
        std = np.array(
            [
                np.sqrt(np.sum((o - m) ** 2) / (len(o) - 1))
                for o, m in zip(others, mean, strict=False)
            ]
        )
    else:
        raise ValueError(f"rule {rule!r} is not one of 'classic', 'loo'")
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.abs(x - mean) / std
    z = np.where(std > 0, z, np.where(x == mean, 0.0, np.inf))
    keep = z <= k
    ref = "the mean of all values" if rule == "classic" else "the other values"
    reasons = [
        f"{'kept' if kp else 'dropped'}: {zi:.2f} sd from {ref} (limit {k:g})"
        for kp, zi in zip(keep, z, strict=False)
    ]
    return OutlierResult(keep, z, reasons)

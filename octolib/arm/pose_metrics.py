"""Errors between two sets of arm postures, each ``(n, 15)`` = five markers x (x, y, z) in mm.

Shared by the forward model, the PCC baseline and the posture controller so that every
"error" in the workbook means the same thing: Euclidean distance per marker, in mm.
"""

from __future__ import annotations

import numpy as np

N_MARKERS = 5


def marker_distances(y_true_mm: np.ndarray, y_pred_mm: np.ndarray) -> np.ndarray:
    """Euclidean error per pose and marker in mm, shape ``(n, 5)``."""
    d = np.asarray(y_pred_mm, float).reshape(-1, N_MARKERS, 3) - np.asarray(
        y_true_mm, float
    ).reshape(-1, N_MARKERS, 3)
    return np.linalg.norm(d, axis=2)


def pose_accuracy(y_true_mm: np.ndarray, y_pred_mm: np.ndarray, tol_mm: float) -> float:
    """Share of poses whose every marker lies within ``tol_mm`` of the truth."""
    return float(np.mean(np.all(marker_distances(y_true_mm, y_pred_mm) <= tol_mm, axis=1)))


def posture_error_mm(y_true_mm: np.ndarray, y_pred_mm: np.ndarray) -> np.ndarray:
    """Mean marker distance per pose in mm, shape ``(n,)``: the posture error used for control."""
    return marker_distances(y_true_mm, y_pred_mm).mean(axis=1)


def error_summary(y_true_mm: np.ndarray, y_pred_mm: np.ndarray, tol_mm: float = 2.0) -> dict:
    """RMSE per marker (mm), tip error mean/p95/max (mm), R^2 over all 15 coordinates, accuracy."""
    yt, yp = np.asarray(y_true_mm, float), np.asarray(y_pred_mm, float)
    dist = marker_distances(yt, yp)
    out = {f"rmse_m{k + 1}_mm": float(np.sqrt(np.mean(dist[:, k] ** 2))) for k in range(N_MARKERS)}
    tip = dist[:, -1]
    ss_res = np.sum((yt - yp) ** 2)
    ss_tot = np.sum((yt - yt.mean(axis=0)) ** 2)
    out.update(
        {
            "rmse_mm": float(np.sqrt(np.mean(dist**2))),
            "tip_mean_mm": float(tip.mean()),
            "tip_p95_mm": float(np.percentile(tip, 95)),
            "tip_max_mm": float(tip.max()),
            "r2": float(1 - ss_res / ss_tot),
            "accuracy": pose_accuracy(yt, yp, tol_mm),
        }
    )
    return out

"""Data-driven forward model of the soft arm (Wu et al. 2022, Fig. 4).

A multilayer perceptron maps the three servo inputs (pulse widths x1..x3 in ms, shape
``(n, 3)``) to the 15 coordinates of the five feature points (mm, shape ``(n, 15)``, ordered
``px1, py1, pz1, ..., px5, py5, pz5``). The paper's network: 7 hidden layers of 64 tanh units,
MSE loss, Adam, an 85/15 random train/test split. Inputs and outputs are standardised with
statistics of the training split only.

Training is deterministic: the same data, configuration and seed give the same weights.
Saved models are plain dicts of tensors and numbers, loaded with ``weights_only=True``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
import pandas as pd
import torch
from torch import nn

from octolib.arm.pose_metrics import N_MARKERS, pose_accuracy
from octolib.arm.servo import PULSE_MAX_MS, PULSE_MIN_MS
from octolib.core.progress import bar as progress_bar

N_INPUTS = 3
N_OUTPUTS = 3 * N_MARKERS
TORCH_BATCH = 64  # above this many poses, predict() runs the torch module


@dataclass(frozen=True)
class MLPConfig:
    """Architecture and training settings; everything that changes the trained weights."""

    depth: int = 7  # hidden layers
    width: int = 64  # units per hidden layer
    epochs: int = 300
    batch_size: int = 64
    lr: float = 2e-3
    lr_final: float = 1e-4  # cosine decay from lr to lr_final over the epochs
    test_fraction: float = 0.15
    seed: int = 0
    accuracy_tol_mm: float = 2.0  # a pose is "accurate" when every marker is within this

    def __post_init__(self) -> None:
        if self.depth < 1 or self.width < 1:
            raise ValueError(f"depth={self.depth} and width={self.width} must be >= 1")
        if not 0 < self.test_fraction < 1:
            raise ValueError(f"test_fraction={self.test_fraction} must be in (0, 1)")


class MLP(nn.Module):
    """``depth`` x ``width`` tanh hidden layers, linear output."""

    def __init__(self, depth: int, width: int, n_in: int = N_INPUTS, n_out: int = N_OUTPUTS):
        super().__init__()
        layers: list[nn.Module] = []
        size = n_in
        for _ in range(depth):
            layers += [nn.Linear(size, width), nn.Tanh()]
            size = width
        layers.append(nn.Linear(size, n_out))
        self.net = nn.Sequential(*layers)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x)


def split_indices(n: int, test_fraction: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Random (train, test) index arrays; ``ValueError`` when ``n`` is too small to split."""
    n_test = int(round(n * test_fraction))
    if n < 10 or n_test < 2 or n - n_test < 5:
        raise ValueError(
            f"{n} samples are too few to split {1 - test_fraction:.0%}/"
            f"{test_fraction:.0%} (need at least 10)"
        )
    order = np.random.default_rng(seed).permutation(n)
    return np.sort(order[n_test:]), np.sort(order[:n_test])


def check_arrays(inputs: np.ndarray, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Float arrays of shapes (n, 3) and (n, 15); clear errors otherwise (NaNs included)."""
    x = np.asarray(inputs, dtype=float)
    y = np.asarray(targets, dtype=float)
    if x.ndim != 2 or x.shape[1] != N_INPUTS:
        raise ValueError(f"inputs have shape {x.shape}, expected (n, {N_INPUTS})")
    if y.ndim != 2 or y.shape[1] != N_OUTPUTS:
        raise ValueError(f"targets have shape {y.shape}, expected (n, {N_OUTPUTS})")
    if len(x) != len(y):
        raise ValueError(f"{len(x)} inputs but {len(y)} targets")
    bad = ~np.isfinite(x).all(axis=1) | ~np.isfinite(y).all(axis=1)
    if bad.any():
        raise ValueError(
            f"{int(bad.sum())} rows contain NaN or inf (first: row {int(np.argmax(bad))});"
            " drop them first"
        )
    return x, y


PULSE_TOL_MS = 1e-9  # rounding of pulses computed from pulls (servo.pull_to_pulse)


def check_pulses(pulses_ms, extrapolate: bool = False) -> np.ndarray:
    """Pulses (3,) or (n, 3) as float64; ``ValueError`` for another shape, NaN/inf, or (unless
    ``extrapolate``) a pulse outside the servo range."""
    x = np.asarray(pulses_ms, dtype=np.float64)
    if x.shape[-1:] != (N_INPUTS,) or x.ndim > 2 or x.size == 0:
        raise ValueError(
            f"pulses_ms has shape {x.shape}, expected ({N_INPUTS},) or (n, {N_INPUTS}) "
            "with n >= 1 poses"
        )
    lo, hi = float(x.min()), float(x.max())  # NaN and inf show in the extremes
    if (
        math.isfinite(lo)
        and math.isfinite(hi)
        and (
            extrapolate or (lo >= PULSE_MIN_MS - PULSE_TOL_MS and hi <= PULSE_MAX_MS + PULSE_TOL_MS)
        )
    ):
        return x
    xs = np.atleast_2d(x)
    bad = ~np.isfinite(xs)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise ValueError(f"pulses_ms[{i}, {j}] = {xs[i, j]}: expected finite pulses in ms")
    i, j = np.argwhere((xs < PULSE_MIN_MS - PULSE_TOL_MS) | (xs > PULSE_MAX_MS + PULSE_TOL_MS))[0]
    raise ValueError(
        f"pulses_ms[{i}, {j}] = {xs[i, j]:g} ms is outside the servo range "
        f"{PULSE_MIN_MS}-{PULSE_MAX_MS} ms the model was trained on "
        "(extrapolate=True to predict there anyway)"
    )


@dataclass
class ForwardModel:
    """A trained network with its normalisation, configuration and training curves."""

    config: MLPConfig
    x_mean: np.ndarray
    x_std: np.ndarray
    y_mean: np.ndarray
    y_std: np.ndarray
    state: dict[str, torch.Tensor]
    data_hash: str = ""
    history: pd.DataFrame = field(default_factory=pd.DataFrame)
    _numpy_layers: list[tuple[np.ndarray, np.ndarray]] | None = field(default=None, repr=False)

    def module(self) -> MLP:
        net = MLP(self.config.depth, self.config.width)
        net.load_state_dict(self.state)
        return net.eval()

    def _layers(self) -> list[tuple[np.ndarray, np.ndarray]]:
        if self._numpy_layers is None:
            keys = sorted(
                {k.rsplit(".", 1)[0] for k in self.state}, key=lambda k: int(k.split(".")[1])
            )
            self._numpy_layers = [
                (
                    self.state[f"{k}.weight"].numpy().T.astype(np.float64),
                    self.state[f"{k}.bias"].numpy().astype(np.float64),
                )
                for k in keys
            ]
        return self._numpy_layers

    def predict(self, pulses_ms: np.ndarray, extrapolate: bool = False) -> np.ndarray:
        """Marker coordinates in mm, shape ``(n, 15)``, for pulses of shape ``(n, 3)`` or ``(3,)``.

        Pulses must be finite and inside the servo range 0.5-2.5 ms, which every dataset of
        this workbook covers (:func:`octolib.arm.dataset.pulse_grid`): ``ValueError`` naming
        the first bad one otherwise. ``extrapolate=True`` lets finite pulses outside the
        range through (the network then extrapolates; no servo can give such pulses).

        Small inputs go through pure numpy (no autograd, no torch dispatch: a single pose costs
        tens of microseconds, the path the posture environment calls every step); batches of
        more than :data:`TORCH_BATCH` poses go through torch, which is faster there
        (``benchmarks/forward_model_inference.py``).
        """
        x = check_pulses(pulses_ms, extrapolate)
        single = x.ndim == 1
        h = (np.atleast_2d(x) - self.x_mean) / self.x_std
        if len(h) > TORCH_BATCH:
            with torch.no_grad():
                out = self.module()(torch.as_tensor(h, dtype=torch.float32)).numpy()
            return out.astype(np.float64) * self.y_std + self.y_mean
        layers = self._layers()
        for w, b in layers[:-1]:
            h = np.tanh(h @ w + b)
        w, b = layers[-1]
        y = (h @ w + b) * self.y_std + self.y_mean
        return y[0] if single else y

    def save(self, path: Path) -> Path:
        payload = {
            "config": asdict(self.config),
            "x_mean": torch.tensor(self.x_mean),
            "x_std": torch.tensor(self.x_std),
            "y_mean": torch.tensor(self.y_mean),
            "y_std": torch.tensor(self.y_std),
            "state": self.state,
            "data_hash": self.data_hash,
            "history": {
                c: torch.tensor(self.history[c].to_numpy(dtype=float)) for c in self.history.columns
            },
        }
        tmp = Path(str(path) + ".tmp")
        torch.save(payload, tmp)
        tmp.replace(path)
        return path

    @classmethod
    def load(
        cls, path: Path, expect_config: MLPConfig | None = None, expect_data_hash: str | None = None
    ) -> "ForwardModel":
        """Load a saved model; ``ValueError`` if it was trained with another config or data."""
        raw = torch.load(path, weights_only=True)
        config = MLPConfig(**raw["config"])
        if expect_config is not None and config != expect_config:
            raise ValueError(f"{path}: saved with {config}, expected {expect_config}")
        if expect_data_hash is not None and raw["data_hash"] != expect_data_hash:
            raise ValueError(
                f"{path}: trained on dataset {raw['data_hash']!r}, expected {expect_data_hash!r}"
            )
        history = pd.DataFrame({c: v.numpy() for c, v in raw["history"].items()})
        if "epoch" in history:
            history["epoch"] = history["epoch"].astype(int)
        return cls(
            config,
            raw["x_mean"].numpy(),
            raw["x_std"].numpy(),
            raw["y_mean"].numpy(),
            raw["y_std"].numpy(),
            raw["state"],
            raw["data_hash"],
            history,
        )


def train(
    pulses_ms: np.ndarray,
    markers_mm: np.ndarray,
    config: MLPConfig = MLPConfig(),
    data_hash: str = "",
    progress: bool = True,
) -> ForwardModel:
    """Train the MLP on an 85/15 split (``config.test_fraction``); returns the model with curves.

    ``history`` has one row per epoch: train/test MSE (normalised units), train/test RMSE of
    marker coordinates (mm) and train/test pose accuracy (share within ``accuracy_tol_mm``).
    """
    x, y = check_arrays(pulses_ms, markers_mm)
    train_idx, test_idx = split_indices(len(x), config.test_fraction, config.seed)
    x_mean, x_std = x[train_idx].mean(0), x[train_idx].std(0) + 1e-9
    y_mean, y_std = y[train_idx].mean(0), y[train_idx].std(0) + 1e-9
    xs = torch.tensor((x - x_mean) / x_std, dtype=torch.float32)
    ys = torch.tensor((y - y_mean) / y_std, dtype=torch.float32)

    torch.manual_seed(config.seed)
    net = MLP(config.depth, config.width)
    opt = torch.optim.Adam(net.parameters(), lr=config.lr)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(
        opt, T_max=config.epochs, eta_min=config.lr_final
    )
    gen = torch.Generator().manual_seed(config.seed)
    loss_fn = nn.MSELoss()
    rows = []
    tr = torch.as_tensor(train_idx)
    bar = progress_bar(
        config.epochs,
        unit="epoch",
        desc=f"MLP {config.depth}x{config.width}",
        disable=not progress,
        leave=False,
    )  # plain text in an executed notebook
    for epoch in range(config.epochs):
        net.train()
        perm = tr[torch.randperm(len(tr), generator=gen)]
        for start in range(0, len(perm), config.batch_size):
            batch = perm[start : start + config.batch_size]
            opt.zero_grad()
            loss = loss_fn(net(xs[batch]), ys[batch])
            loss.backward()
            opt.step()
        sched.step()
        net.eval()
        with torch.no_grad():
            pred = net(xs).numpy() * y_std + y_mean
        row = {"epoch": epoch + 1}
        for name, idx in (("train", train_idx), ("test", test_idx)):
            diff = pred[idx] - y[idx]
            row[f"{name}_mse"] = float(np.mean((diff / y_std) ** 2))
            row[f"{name}_rmse_mm"] = float(np.sqrt(np.mean(diff**2)))
            row[f"{name}_accuracy"] = pose_accuracy(y[idx], pred[idx], config.accuracy_tol_mm)
        rows.append(row)
        bar.update(1)
        bar.set_postfix_str(f"test RMSE {row['test_rmse_mm']:.2f} mm")
    bar.close()
    state = {k: v.detach().clone() for k, v in net.state_dict().items()}
    return ForwardModel(config, x_mean, x_std, y_mean, y_std, state, data_hash, pd.DataFrame(rows))


def train_test_indices(n: int, config: MLPConfig) -> tuple[np.ndarray, np.ndarray]:
    """The (train, test) indices :func:`train` used for ``n`` samples under ``config``."""
    return split_indices(n, config.test_fraction, config.seed)


def with_architecture(config: MLPConfig, depth: int, width: int) -> MLPConfig:
    return replace(config, depth=depth, width=width)


def load_or_train(
    pulses_ms: np.ndarray,
    markers_mm: np.ndarray,
    config: MLPConfig,
    data_hash: str,
    progress: bool = True,
) -> ForwardModel:
    """The model for this dataset and configuration from ``data/``, or trained now and saved.

    The cache key is the dataset hash plus the configuration, so a model is never reused for
    other data; :meth:`ForwardModel.load` re-checks both on loading.
    """
    from octolib.core import cache

    entry = cache.entry("forward_model", {"data": data_hash, "mlp": asdict(config)}, "pt", "arm")
    with entry.lock():  # a second run on this data folder waits, then loads this one's model
        cached = entry.load(
            lambda p: ForwardModel.load(p, expect_config=config, expect_data_hash=data_hash)
        )
        if cached is not None:  # a damaged or unreadable file is reported and retrained
            return cached
        model = train(pulses_ms, markers_mm, config, data_hash=data_hash, progress=progress)
        entry.commit(model.save)
        return model


def _architecture_chunk(chunk, shared: tuple, threads: int) -> pd.DataFrame:
    """Train the (depth, width) items of one chunk; one row each with final test metrics.
    One torch thread whatever ``threads`` says, so results do not depend on the executor."""
    x, y, config, data_hash = shared
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        return pd.DataFrame(
            [_architecture_row(x, y, config, data_hash, d, w) for d, w in chunk.items]
        )
    finally:
        torch.set_num_threads(before)


def _architecture_row(x, y, config: MLPConfig, data_hash: str, d: int, w: int) -> dict:
    from octolib.arm.pose_metrics import error_summary

    _, test = split_indices(len(x), config.test_fraction, config.seed)
    m = train(x, y, with_architecture(config, d, w), data_hash, progress=False)
    s = error_summary(y[test], m.predict(x[test]), config.accuracy_tol_mm)
    n_par = sum(int(v.numel()) for v in m.state.values())
    return {
        "depth": d,
        "width": w,
        "parameters": n_par,
        "test_rmse_mm": s["rmse_mm"],
        "test_tip_mean_mm": s["tip_mean_mm"],
        "test_accuracy": s["accuracy"],
        "best_test_accuracy": float(m.history["test_accuracy"].max()),
    }


def architecture_sweep(
    pulses_ms: np.ndarray,
    markers_mm: np.ndarray,
    depths: list[int],
    widths: list[int],
    config: MLPConfig,
    data_hash: str,
    progress: bool = True,
    executor=None,
) -> pd.DataFrame:
    """Train every depth x width on the same split, one network a chunk of an
    :mod:`octolib.core.sweep` on ``executor`` (default: the current one); one row each with final
    test metrics.

    Rows: depth, width, parameters, test RMSE (mm), test accuracy, best test accuracy over
    epochs. Cached in ``data/`` by dataset hash, grid and configuration.
    """
    from octolib.core import sweep

    x, y = check_arrays(pulses_ms, markers_mm)
    grid = [(int(d), int(w)) for d in depths for w in widths]
    key = {"data": data_hash, "depths": list(depths), "widths": list(widths), "mlp": asdict(config)}
    sw = sweep.Sweep(
        "architecture_sweep",
        key,
        sweep.chunked(grid, 1, config.seed),
        _architecture_chunk,
        shared=(x, y, config, data_hash),
        desc=f"architectures ({len(grid)})",
    )
    return sweep.run(sw, executor, progress=progress).drop(columns="chunk")

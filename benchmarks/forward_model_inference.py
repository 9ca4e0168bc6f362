"""Forward-model inference: single-pose latency and batch throughput of the 7x64 MLP.

Compares the numpy path the posture environment uses (``ForwardModel.predict``) with the
obvious alternative, the torch module under ``torch.no_grad``.
Run: python benchmarks/forward_model_inference.py
"""

from __future__ import annotations

import numpy as np
import torch
from _timing import median_seconds

from octolib.arm import forward_model as fm


def main() -> None:
    torch.manual_seed(0)
    torch.set_num_threads(1)
    net = fm.MLP(7, 64)
    model = fm.ForwardModel(
        fm.MLPConfig(),
        np.full(3, 1.5),
        np.full(3, 0.5),
        np.zeros(15),
        np.ones(15),
        {k: v.detach() for k, v in net.state_dict().items()},
    )
    module = model.module()
    one = np.array([1.0, 1.5, 2.0])
    batch = np.random.default_rng(0).uniform(0.5, 2.5, (4096, 3))

    def torch_predict(x: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            t = torch.as_tensor(
                (np.atleast_2d(x) - model.x_mean) / model.x_std, dtype=torch.float32
            )
            return module(t).numpy() * model.y_std + model.y_mean

    t_np = median_seconds(lambda: model.predict(one), number=2000)
    t_th = median_seconds(lambda: torch_predict(one), number=2000)
    fm.TORCH_BATCH = 10**9  # force the numpy path for the comparison
    b_np = median_seconds(lambda: model.predict(batch), number=20)
    b_th = median_seconds(lambda: torch_predict(batch), number=20)
    print(
        f"single pose: numpy {t_np * 1e6:.1f} us, torch.no_grad {t_th * 1e6:.1f} us "
        f"-> numpy {t_th / t_np:.1f}x faster"
    )
    print(
        f"batch of 4096: numpy {len(batch) / b_np:,.0f} poses/s, torch {len(batch) / b_th:,.0f} "
        f"poses/s (ratio torch/numpy {b_np / b_th:.2f})"
    )


if __name__ == "__main__":
    main()

import numpy as np
import pandas as pd
import pytest

from octolib.arm import forward_model as fm
from octolib.arm import pose_metrics


def synthetic(n=240, seed=0):
    """A smooth, arm-like map from three pulses to five markers (mm), plus 0.2 mm noise."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.5, 2.5, size=(n, 3))
    s = np.linspace(0.2, 1.0, 5)
    bend = np.stack([np.cos(a) * (2.5 - x[:, i]) for i, a in enumerate((0, 2.09, 4.19))]).sum(0)
    side = np.stack([np.sin(a) * (2.5 - x[:, i]) for i, a in enumerate((0, 2.09, 4.19))]).sum(0)
    px = 30 * np.outer(bend, s**2)
    py = 30 * np.outer(side, s**2)
    pz = -200 * s[None, :] + 5 * np.outer(bend**2 + side**2, s)
    y = np.stack([px, py, pz], axis=2).reshape(n, 15) + rng.normal(0, 0.2, (n, 15))
    return x, y


SMALL = fm.MLPConfig(depth=2, width=32, epochs=60, batch_size=32, lr=5e-3)


def test_architecture_is_the_papers():
    net = fm.MLP(7, 64)
    linears = [m for m in net.net if isinstance(m, fm.nn.Linear)]
    assert len(linears) == 8
    assert linears[0].in_features == 3 and linears[-1].out_features == 15
    assert all(layer.out_features == 64 for layer in linears[:-1])
    assert sum(isinstance(m, fm.nn.Tanh) for m in net.net) == 7


def test_training_learns_and_is_deterministic():
    x, y = synthetic()
    a = fm.train(x, y, SMALL, progress=False)
    b = fm.train(x, y, SMALL, progress=False)
    for k in a.state:
        assert fm.torch.equal(a.state[k], b.state[k])
    h = a.history
    assert len(h) == SMALL.epochs
    assert h["test_rmse_mm"].iloc[-1] < 0.3 * h["test_rmse_mm"].iloc[0]
    _, test = fm.train_test_indices(len(x), SMALL)
    summary = pose_metrics.error_summary(y[test], a.predict(x[test]))
    assert summary["r2"] > 0.98


def test_normalisation_uses_training_split_only():
    x, y = synthetic()
    model = fm.train(x, y, fm.MLPConfig(depth=1, width=4, epochs=1), progress=False)
    train, test = fm.train_test_indices(len(x), model.config)
    np.testing.assert_allclose(model.x_mean, x[train].mean(0))
    assert not np.allclose(model.x_mean, x.mean(0))
    assert len(test) == round(0.15 * len(x))


def test_numpy_predict_matches_torch_and_accepts_single_pose():
    x, y = synthetic(60)
    model = fm.train(x, y, fm.MLPConfig(depth=3, width=8, epochs=2), progress=False)
    xs = fm.torch.tensor((x - model.x_mean) / model.x_std, dtype=fm.torch.float32)
    with fm.torch.no_grad():
        ref = model.module()(xs).numpy() * model.y_std + model.y_mean
    np.testing.assert_allclose(model.predict(x), ref, atol=1e-3)
    assert model.predict(x[0]).shape == (15,)


def test_save_load_round_trip_and_mismatch(tmp_path):
    x, y = synthetic(60)
    cfg = fm.MLPConfig(depth=2, width=8, epochs=3)
    model = fm.train(x, y, cfg, data_hash="abc", progress=False)
    path = model.save(tmp_path / "m.pt")
    again = fm.ForwardModel.load(path, expect_config=cfg, expect_data_hash="abc")
    np.testing.assert_allclose(again.predict(x), model.predict(x))
    assert list(again.history["epoch"]) == [1, 2, 3]
    with pytest.raises(ValueError, match="expected MLPConfig"):
        fm.ForwardModel.load(path, expect_config=fm.MLPConfig(depth=3, width=8, epochs=3))
    with pytest.raises(ValueError, match="trained on dataset 'abc'"):
        fm.ForwardModel.load(path, expect_data_hash="other")


def test_bad_input_is_named():
    x, y = synthetic(40)
    with pytest.raises(ValueError, match=r"expected \(n, 3\)"):
        fm.train(x[:, :2], y, progress=False)
    y_nan = y.copy()
    y_nan[7, 3] = np.nan
    with pytest.raises(ValueError, match="row 7"):
        fm.train(x, y_nan, progress=False)
    with pytest.raises(ValueError, match="too few"):
        fm.train(x[:8], y[:8], progress=False)


def test_error_summary_on_known_offsets():
    y = np.random.default_rng(0).normal(size=(4, 15))
    pred = y.copy()
    pred[:, 12] += 3.0  # tip x off by 3 mm
    s = pose_metrics.error_summary(y, pred, tol_mm=2.0)
    assert s["tip_mean_mm"] == pytest.approx(3.0) and s["rmse_m1_mm"] == 0
    assert s["accuracy"] == 0.0


def test_load_or_train_reuses_only_matching(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    x, y = synthetic(60)
    cfg = fm.MLPConfig(depth=1, width=8, epochs=2)
    a = fm.load_or_train(x, y, cfg, "h1", progress=False)
    assert len(list(tmp_path.glob("forward_model-*.pt"))) == 1
    b = fm.load_or_train(x, y, cfg, "h1", progress=False)
    np.testing.assert_allclose(a.predict(x), b.predict(x))
    fm.load_or_train(x, y, cfg, "h2", progress=False)  # other data: trained anew
    assert len(list(tmp_path.glob("forward_model-*.pt"))) == 2


def test_two_concurrent_callers_train_the_model_once(tmp_path, monkeypatch):
    """The entry's lock covers the training: the second caller waits and loads the first's."""
    import threading
    import time

    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    x, y = synthetic(60)
    cfg = fm.MLPConfig(depth=1, width=8, epochs=2)
    real_train, calls = fm.train, []

    def slow_train(*args, **kwargs):
        calls.append(threading.get_ident())
        time.sleep(0.5)  # long enough that both callers overlap
        return real_train(*args, **kwargs)

    monkeypatch.setattr(fm, "train", slow_train)
    out = []
    threads = [
        threading.Thread(target=lambda: out.append(fm.load_or_train(x, y, cfg, "h", False)))
        for _ in range(2)
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(calls) == 1 and len(out) == 2
    np.testing.assert_allclose(out[0].predict(x), out[1].predict(x))


@pytest.mark.slow  # over 20 s on 2 cores
def test_architecture_sweep_rows(tmp_path, monkeypatch):
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    x, y = synthetic(60)
    df = fm.architecture_sweep(x, y, [1, 2], [4, 8], fm.MLPConfig(epochs=2), "h", progress=False)
    assert len(df) == 4 and set(df["depth"]) == {1, 2}
    assert df.loc[(df.depth == 1) & (df.width == 4), "parameters"].item() == 3 * 4 + 4 + 4 * 15 + 15


@pytest.mark.slow  # over 20 s on 2 cores
def test_architecture_sweep_is_the_same_in_process_and_on_two_workers(tmp_path, monkeypatch):
    from octolib.core import sweep

    x, y = synthetic(60)
    tables = []
    for name, ex in (("inline", sweep.LocalExecutor(1)), ("two", sweep.LocalExecutor(2))):
        monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path / name))
        tables.append(
            fm.architecture_sweep(
                x, y, [1, 2], [4, 8], fm.MLPConfig(epochs=3), "h", progress=False, executor=ex
            )
        )
        ex.close()
    pd.testing.assert_frame_equal(*tables)

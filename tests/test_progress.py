"""Progress bars: a labelled bar per sweep that saves as readable text in executed notebooks."""

from __future__ import annotations

import io

import pandas as pd

from octolib.core import progress, sweep
from octolib.snake import grid as snake_grid
from octolib.snake import twin


def _double(chunk: sweep.Chunk, shared, threads: int) -> pd.DataFrame:
    return pd.DataFrame({"x": list(chunk.items), "y": [2 * x for x in chunk.items]})


def test_status_line_prints_a_start_and_an_end_line_with_its_label(monkeypatch):
    clock = iter([0.0, 17.5])  # 5 chunks done in 17.5 s
    monkeypatch.setattr(progress.time, "perf_counter", lambda: next(clock))
    out = io.StringIO()
    bar = progress.StatusLine(
        7, initial=2, unit="chunk", desc="snake_ablation rigid, range_deg = 90", file=out
    )
    for _ in range(5):
        bar.update(1)
    bar.set_postfix_str("running 0, left 0")
    bar.close()
    bar.close()  # once only
    lines = out.getvalue().splitlines()
    assert lines[0] == "snake_ablation rigid, range_deg = 90: 7 chunks, 2 saved before, running"
    assert lines[1].startswith("snake_ablation rigid, range_deg = 90: done, 7/7 chunks in ")
    assert lines[1].endswith(" in 17.5 s, 3.5 s/chunk") and len(lines) == 2


def test_fast_work_reads_as_a_rate_not_as_zero_seconds():
    assert progress._rate(12.0, 3000, "step") == "250 steps/s"
    assert progress._rate(0.5, 6, "epoch") == "12 epochs/s"
    assert progress._rate(0.6, 2, "epoch") == "0.3 s/epoch"
    assert progress._rate(0.1, 1, "chunk") == "0.1 s/chunk"  # from 0.1 s per unit
    assert progress._rate(0.05, 1, "chunk") == "20 chunks/s"  # below it, never "0.1"
    assert progress._rate(2.0, 3, "chunk") == "0.7 s/chunk"
    assert progress._rate(0.01, 2, "epoch") == "200 epochs/s"


def test_a_stopped_status_line_says_so():
    out = io.StringIO()
    bar = progress.StatusLine(4, desc="toy", unit="chunk", file=out)
    bar.update(1)
    bar.set_postfix_str("running 2, left 1, failed 1")
    bar.close()
    assert "toy: stopped, 1/4 chunks" in out.getvalue()
    assert out.getvalue().rstrip().endswith("(running 2, left 1, failed 1)")


def test_a_sweep_in_an_executed_notebook_prints_plain_lines(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("OCTOLIB_DATA", str(tmp_path))
    monkeypatch.setattr(progress, "papermill_run", lambda: True)
    sw = sweep.Sweep(
        "toy_progress",
        {"n": 5},
        sweep.chunked(range(5), 2, seed=1),
        _double,
        desc="toy sweep, value = 3",
    )
    df = sweep.run(sw, sweep.LocalExecutor(1))
    assert df["y"].tolist() == [0, 2, 4, 6, 8]
    out = capsys.readouterr()
    assert "toy sweep, value = 3: 3 chunks, running" in out.out
    assert "toy sweep, value = 3: done, 3/3 chunks in" in out.out
    assert "%|" not in out.out + out.err  # no tqdm bar frozen at its first state


def test_mlp_training_in_an_executed_notebook_prints_plain_lines(monkeypatch, capsys):
    """Notebook 02's epoch bar: two text lines, no widget (as the sweeps' bars)."""
    import numpy as np

    from octolib.arm import forward_model as fm

    monkeypatch.setattr(progress, "papermill_run", lambda: True)
    rng = np.random.default_rng(0)
    x, y = rng.uniform(0.5, 2.5, (40, 3)), rng.normal(size=(40, 15))
    fm.train(x, y, fm.MLPConfig(depth=1, width=4, epochs=3), progress=True)
    out = capsys.readouterr()
    assert out.out.splitlines()[0] == "MLP 1x4: 3 epochs, running"
    assert "MLP 1x4: done, 3/3 epochs in " in out.out
    assert "%|" not in out.out + out.err


def test_outside_a_notebook_the_bar_is_tqdm():
    from tqdm.auto import tqdm

    bar = progress.bar(3, desc="x", disable=True)
    assert isinstance(bar, tqdm)
    bar.close()


def test_each_ablation_grid_names_its_value():
    gaits = snake_grid.table1_gaits(6, 7, 4).head(3)
    a = snake_grid.grid_sweep(
        "snake_ablation", "rigid", twin.SnakeParams(), gaits, 10, label="range_deg = 90"
    )
    b = snake_grid.grid_sweep(
        "snake_ablation", "rigid", twin.SnakeParams(), gaits, 10, label="torque_limit = 2"
    )
    assert a.desc == "snake_ablation rigid, range_deg = 90 (3 gaits)"
    assert a.desc != b.desc

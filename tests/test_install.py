"""The install works on plain PyPI and with a local wheel folder: environment.txt pins
torch==2.13.0, and scripts/torch_source.py adds PyTorch's CPU wheel index only where pip's
configured sources lack the CPU build."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("torch_source", ROOT / "scripts" / "torch_source.py")
torch_source = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(torch_source)


def test_the_cpu_index_is_added_only_where_the_sources_lack_the_cpu_build():
    assert torch_source.pip_args(True, "linux") == []
    assert torch_source.pip_args(False, "linux") == ["--extra-index-url", torch_source.CPU_INDEX]
    assert torch_source.CPU_INDEX.endswith("/whl/cpu")  # the CPU wheels, never a CUDA index
    assert torch_source.pip_args(False, "darwin") == []  # PyPI's torch is a CPU build there


def test_the_pin_is_one_that_plain_pypi_and_the_cpu_build_both_satisfy():
    from packaging.specifiers import SpecifierSet
    from packaging.version import Version

    pin = torch_source.pinned_torch()
    assert "+" not in pin, "a +cpu pin cannot be found on plain PyPI"
    spec = SpecifierSet(f"=={pin}")
    cpu = torch_source.cpu_build(pin)
    assert cpu == f"{pin}+cpu" and spec.contains(cpu)
    assert Version(cpu) > Version(pin)  # where both are offered pip takes the CPU build


def test_a_missing_pin_is_a_clear_error(tmp_path):
    req = tmp_path / "req.txt"
    req.write_text("numpy==2.0\n")
    with pytest.raises(ValueError, match=r"req.txt: no `torch==VERSION` line"):
        torch_source.pinned_torch(req)


def _fake_wheel(folder: Path, version: str) -> None:
    import zipfile

    name = f"torch-{version}-py3-none-any.whl"
    info = f"torch-{version}.dist-info"
    with zipfile.ZipFile(folder / name, "w") as whl:
        whl.writestr("torch_fake/__init__.py", "")
        whl.writestr(
            f"{info}/METADATA", f"Metadata-Version: 2.1\nName: torch\nVersion: {version}\n"
        )
        whl.writestr(
            f"{info}/WHEEL",
            "Wheel-Version: 1.0\nGenerator: test\nRoot-Is-Purelib: true\nTag: py3-none-any\n",
        )
        whl.writestr(f"{info}/RECORD", "")


def test_the_probe_asks_pip_about_the_configured_sources(tmp_path, monkeypatch):
    """pip, restricted to a wheel folder, finds the CPU build there and not elsewhere."""
    wheels = tmp_path / "wheels"
    wheels.mkdir()
    _fake_wheel(wheels, "2.13.0+cpu")
    monkeypatch.setenv("PIP_NO_INDEX", "1")
    monkeypatch.setenv("PIP_FIND_LINKS", str(wheels))
    monkeypatch.setenv("PIP_CONSTRAINT", "")
    monkeypatch.setenv("PIP_CONFIG_FILE", "/dev/null")
    assert torch_source.configured_sources_have("torch==2.13.0+cpu", sys.executable)
    monkeypatch.setenv("PIP_FIND_LINKS", str(tmp_path / "none"))
    assert not torch_source.configured_sources_have("torch==2.13.0+cpu", sys.executable)


def test_make_venv_checks_for_a_cpu_build_and_uses_the_script():
    make = (ROOT / "Makefile").read_text()
    assert "scripts/torch_source.py" in make and "torch.version.cuda is None" in make
    assert "torch==2.13.0+cpu" not in (ROOT / "environment.txt").read_text()

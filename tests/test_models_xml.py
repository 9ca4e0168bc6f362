"""`make models`: each twin's MJCF loads back in MuJoCo as the same model (counts, masses,
inertias, stiffness, actuator gains)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import mujoco
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("write_models", ROOT / "scripts" / "write_models.py")
write_models = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(write_models)


@pytest.mark.parametrize("name", list(write_models.SPECS))
def test_written_model_loads_back_as_the_same_model(tmp_path, name):
    (path,) = write_models.write_models(tmp_path, [name])
    loaded = mujoco.MjModel.from_xml_path(str(path))
    direct = write_models.SPECS[name]().compile()
    for count in ("nq", "nv", "nu", "nbody", "njnt", "ngeom", "ntendon", "ncam"):
        assert getattr(loaded, count) == getattr(direct, count), count
    # MJCF keeps about 6 significant digits
    for field in ("body_mass", "body_inertia", "jnt_stiffness", "dof_damping", "actuator_gainprm"):
        np.testing.assert_allclose(
            getattr(loaded, field), getattr(direct, field), rtol=1e-5, atol=1e-12, err_msg=field
        )
    assert loaded.opt.timestep == direct.opt.timestep


def test_unknown_model_is_named(tmp_path):
    with pytest.raises(ValueError, match="octopus"):
        write_models.write_models(tmp_path, ["octopus"])

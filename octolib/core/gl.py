"""Headless OpenGL for MuJoCo rendering: EGL (Mesa) first, OSMesa as the fallback.

MuJoCo reads ``MUJOCO_GL`` once, when it is first imported, so the choice has to be made
before that: :func:`select_backend` runs when a robot subpackage is imported (``octolib.arm``
and the others, whose modules import MuJoCo), not on ``import octolib`` or ``octolib.core``;
:func:`require_backend` checks it when a renderer is made. A value the user already set is
respected.
"""

from __future__ import annotations

import ctypes
import os

_LIBS = {
    "egl": ("libEGL.so.1",),
    "osmesa": ("libOSMesa.so.8", "libOSMesa.so"),
}
# Debian packages that provide each backend, named in the error so it can be installed.
PACKAGES = {"egl": "libegl1 libegl-mesa0 libgl1-mesa-dri", "osmesa": "libosmesa6"}


def _loadable(names: tuple[str, ...]) -> bool:
    for name in names:
        try:
            ctypes.CDLL(name)
            return True
        except OSError:
            continue
    return False


def available_backends() -> list[str]:
    """Headless backends whose shared libraries load on this machine, best first."""
    return [b for b, libs in _LIBS.items() if _loadable(libs)]


def select_backend() -> str | None:
    """Set ``MUJOCO_GL``/``PYOPENGL_PLATFORM`` to a working headless backend.

    Returns the backend chosen, or ``None`` when none is available (rendering will then
    fail with :func:`require_backend`'s message; simulation without rendering still works).
    """
    if os.environ.get("MUJOCO_GL"):
        os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])
        return os.environ["MUJOCO_GL"]
    found = available_backends()
    if not found:
        return None
    os.environ["MUJOCO_GL"] = found[0]
    os.environ.setdefault("PYOPENGL_PLATFORM", found[0])
    return found[0]


def require_backend() -> str:
    """The backend in use; raises ``RuntimeError`` naming the packages to install if none."""
    backend = os.environ.get("MUJOCO_GL") or select_backend()
    if backend is None:
        raise RuntimeError(
            "no headless OpenGL backend found for MuJoCo rendering: install the Debian packages "
            f"'{PACKAGES['egl']}' (EGL) or '{PACKAGES['osmesa']}' (OSMesa fallback)"
        )
    return backend

"""octolib: the shared library behind the octopus-biped and soft-snake workbook.

Importing the package picks a headless OpenGL backend for MuJoCo (see :mod:`octolib.core.gl`)
before any submodule imports ``mujoco``.
"""
from octolib.core import gl as _gl

_gl.select_backend()

__version__ = "0.1.0"

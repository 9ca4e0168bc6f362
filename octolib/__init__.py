"""octolib: the shared library behind the octopus-biped and soft-snake workbook.

Subpackages: :mod:`octolib.core` (shared machinery, no robot) and one per robot, each declared
by its ``manifest`` (:mod:`octolib.core.robots`): :mod:`octolib.arm`, :mod:`octolib.biped`,
:mod:`octolib.snake`.

Importing the package or anything in ``octolib.core`` imports neither MuJoCo nor Gymnasium
and changes no setting: a robot subpackage picks a headless OpenGL backend when it is
imported (its modules import MuJoCo, which reads ``MUJOCO_GL`` then), a robot's plots module
sets the figure style, and ``import octolib.envs`` registers the Gymnasium ids
``octolib/Posture-v0``, ``octolib/SnakeSwim-v2`` (and v1, E over physics steps, and v0, its old rewards).

After ``import octolib`` those ids are registered whichever is imported first: if Gymnasium
is already loaded, this import registers them at once; if not, a one-shot import hook
(:class:`_RegisterAfterGymnasium`) registers them right after Gymnasium's own import
finishes, so ``import octolib; import gymnasium as gym; gym.make("octolib/Posture-v0")``
works without ``import octolib.envs`` and without this package loading Gymnasium (0.75 s)
when nobody uses it.
"""

import importlib.abc as _abc
import importlib.util as _util
import sys as _sys

__version__ = "0.1.0"


class _RegisterAfterGymnasium(_abc.MetaPathFinder):
    """A one-shot finder: when ``gymnasium`` is first imported it lets the normal finders
    find it, then wraps its loader's ``exec_module`` so that ``octolib.envs`` is imported
    (registering the ids) once Gymnasium's ``__init__`` has run. The loader object stays
    Gymnasium's own, so its resources and metadata are untouched."""

    def find_spec(self, name, path, target=None):
        if name != "gymnasium":
            return None
        if self in _sys.meta_path:  # one shot, and no recursion through find_spec below
            _sys.meta_path.remove(self)
        spec = _util.find_spec(name)
        if spec is None or spec.loader is None or not hasattr(spec.loader, "exec_module"):
            return spec
        exec_module = spec.loader.exec_module

        def exec_then_register(module):
            exec_module(module)
            import octolib.envs  # noqa: F401

        spec.loader.exec_module = exec_then_register
        return spec


if "gymnasium" in _sys.modules:  # registering costs nothing once Gymnasium is loaded
    import octolib.envs  # noqa: F401
elif not any(isinstance(f, _RegisterAfterGymnasium) for f in _sys.meta_path):
    _sys.meta_path.insert(0, _RegisterAfterGymnasium())

"""The robots of the workbook, found rather than listed: every subpackage of ``octolib`` (other
than ``core``) with a ``manifest`` module is a robot, and its :data:`ROBOT` says what core needs
(the way dm_control's suite finds its domains).

A manifest declares the robot's sizes per profile (read by :mod:`octolib.core.profiles`), the
other robots whose code its results are computed from, its presentation-only modules (left
out of its cache keys, :mod:`octolib.core.codehash`), its Gymnasium ids (registered by
:mod:`octolib.envs`) and its notebooks with their expected minutes. Adding a robot is one new
folder with a manifest, plus its notebook; nothing in core names it.

Discovery imports only the manifests (and their sizes modules): no MuJoCo, no Gymnasium.
"""

from __future__ import annotations

import importlib
import pkgutil
from dataclasses import dataclass, field
from typing import Any, Mapping

PROFILE_NAMES = ("quick", "standard", "paper")


@dataclass(frozen=True)
class GymEnv:
    """A Gymnasium id: ``entry_point`` is ``module:Class`` (imported when the env is made);
    ``max_episode_steps`` becomes gymnasium's TimeLimit (None where the env truncates by
    itself at a length its arguments set)."""

    id: str
    entry_point: str
    max_episode_steps: int | None = None


@dataclass(frozen=True)
class Robot:
    """What a robot subpackage declares in its ``manifest`` module.

    ``sizes``: profile name -> {field of :class:`~octolib.core.profiles.Profile`: a frozen
    sizes dataclass}; ``depends``: other robots whose whole code its results are computed
    from (modules it imports are followed anyway); ``presentation``: its modules (names
    relative to the package) that only present results or whose values reach every key
    through the configuration, left out of the code hash; ``notebooks``: stem ->
    {profile: expected minutes on 2 cores with nothing cached}; ``scopes``: module (relative
    to the package) -> the modules (relative, with everything they import) whose code decides
    the cached results computed by that module's functions: a narrower key than the whole
    package, so that editing an analysis module keeps, say, a simulation grid's cache."""

    name: str
    title: str
    sizes: Mapping[str, Mapping[str, Any]]
    depends: tuple[str, ...] = ()
    presentation: tuple[str, ...] = ()
    envs: tuple[GymEnv, ...] = ()
    notebooks: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    scopes: Mapping[str, tuple[str, ...]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        missing = [p for p in PROFILE_NAMES if p not in self.sizes]
        if missing:
            raise ValueError(f"robot {self.name!r}: no sizes for profile(s) {', '.join(missing)}")

    @property
    def package(self) -> str:
        return f"octolib.{self.name}"


_FOUND: dict[str, Robot] | None = None


def discover(refresh: bool = False) -> dict[str, Robot]:
    """``{name: Robot}`` of every ``octolib.<name>.manifest`` on ``octolib.__path__``, by
    name (found once per process unless ``refresh``)."""
    global _FOUND
    if _FOUND is not None and not refresh:
        return _FOUND
    import octolib

    found: dict[str, Robot] = {}
    for info in sorted(pkgutil.iter_modules(octolib.__path__), key=lambda i: i.name):
        if not info.ispkg or info.name == "core":
            continue
        name = f"octolib.{info.name}.manifest"
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as err:
            if err.name == name:  # a package without a manifest is not a robot
                continue
            raise
        robot = getattr(module, "ROBOT", None)
        if not isinstance(robot, Robot) or robot.name != info.name:
            raise TypeError(f"{name}.ROBOT must be a core.robots.Robot named {info.name!r}")
        found[robot.name] = robot
    for robot in found.values():
        unknown = [d for d in robot.depends if d not in found]
        if unknown:
            raise ValueError(f"robot {robot.name!r} depends on unknown robot(s) {unknown}")
    _FOUND = found
    return found


def names() -> tuple[str, ...]:
    """The robots' names, sorted."""
    return tuple(discover())


def get(name: str) -> Robot:
    """The robot called ``name``; ``ValueError`` naming the known ones otherwise."""
    robots = discover()
    if name not in robots:
        raise ValueError(f"unknown robot {name!r}: expected one of {', '.join(robots)}")
    return robots[name]


def notebook_minutes() -> dict[str, dict[str, float]]:
    """``{profile: {notebook number: expected minutes}}`` over every robot's notebooks."""
    out: dict[str, dict[str, float]] = {}
    for robot in discover().values():
        for stem, minutes in robot.notebooks.items():
            for profile, value in minutes.items():
                out.setdefault(profile, {})[stem[:2]] = value
    return {p: dict(sorted(v.items())) for p, v in out.items()}


def register_envs() -> list[str]:
    """Register every robot's Gymnasium ids not registered yet (with their
    ``max_episode_steps``); returns them all. Imports Gymnasium, not the envs' modules."""
    from gymnasium.envs.registration import register, registry

    ids = []
    for robot in discover().values():
        for env in robot.envs:
            if env.id not in registry:
                register(
                    id=env.id, entry_point=env.entry_point, max_episode_steps=env.max_episode_steps
                )
            ids.append(env.id)
    return ids

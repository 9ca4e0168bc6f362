"""Run-size profiles: the one place that says how big every experiment is.

``quick`` is for tests and CI (target: the whole workbook in under 10 minutes on 2 cores);
``standard`` (the default of ``make reproduce``) makes every claim testable (target: under 45
minutes, not met); ``paper`` uses the papers' full sizes. What each took when measured is in
``docs/timings.json`` (:mod:`octolib.core.timings`). Notebooks take a profile name as a papermill parameter and read
their sizes from here, never from ``if quick:`` literals.

The sizes themselves belong to the robots: each robot's manifest
(:mod:`octolib.core.robots`) gives, per profile, one frozen dataclass per notebook part (the
arm's in :mod:`octolib.arm.sizes`), and a :class:`Profile` gathers them as attributes
(``profiles.get("quick").snake.control_steps``). To give a new notebook its sizes: add a
frozen dataclass and its three values to its robot's sizes module and manifest.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

from octolib.core import robots

DESCRIPTIONS = {
    "quick": "tests and CI: the whole workbook small (measured times: docs/timings.json)",
    "standard": "default of `make reproduce`: every claim testable (measured: docs/timings.json)",
    "paper": "the papers' full sizes (hours; meant for a cluster)",
}


@dataclass(frozen=True)
class Profile:
    """A profile's name, description and sizes (field -> sizes dataclass), the sizes read
    as attributes: ``profile.arm``, ``profile.snake``."""

    name: str
    description: str
    sizes: Mapping[str, Any] = field(default_factory=dict)

    def __getattr__(self, part: str) -> Any:
        sizes = self.__dict__.get("sizes") or {}
        if part in sizes:
            return sizes[part]
        raise AttributeError(
            f"profile {self.__dict__.get('name')!r} has no sizes {part!r}; "
            f"the robots give {', '.join(sorted(sizes))}"
        )

    def as_dict(self) -> dict:
        return {
            "name": self.name,
            "description": self.description,
            **{k: asdict(v) for k, v in self.sizes.items()},
        }


def build(name: str) -> Profile:
    """The profile ``name`` gathered from every robot's manifest."""
    sizes: dict[str, Any] = {}
    for robot in robots.discover().values():
        for part, value in robot.sizes[name].items():
            if part in sizes:
                raise ValueError(f"profile part {part!r} is given by two robots")
            sizes[part] = value
    return Profile(name, DESCRIPTIONS[name], sizes)


class _Profiles(Mapping):
    """``{name: Profile}``, gathered from the robots on first use."""

    def __init__(self) -> None:
        self._built: dict[str, Profile] = {}

    def __getitem__(self, name: str) -> Profile:
        if name not in DESCRIPTIONS:
            raise KeyError(name)
        if name not in self._built:
            self._built[name] = build(name)
        return self._built[name]

    def __iter__(self) -> Iterator[str]:
        return iter(DESCRIPTIONS)

    def __len__(self) -> int:
        return len(DESCRIPTIONS)


PROFILES: Mapping[str, Profile] = _Profiles()


def __getattr__(name: str) -> Any:
    """The sizes dataclasses by name (``profiles.SnakeSizes``), from the robots' sizes."""
    if name.endswith("Sizes"):
        for part in PROFILES["quick"].sizes.values():
            if type(part).__name__ == name:
                return type(part)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def get(name: str) -> Profile:
    """The profile called ``name``; ``ValueError`` naming the known ones otherwise."""
    try:
        return PROFILES[name]
    except KeyError:
        raise ValueError(
            f"unknown profile {name!r}: expected one of {', '.join(PROFILES)}"
        ) from None

"""The fluids the robots move in, with one set of constants, and the shared fluid helpers.

Each medium is a :class:`Fluid` (density in kg/m^3, dynamic viscosity in Pa s). The octopus arm
and biped (Wu et al. 2022) work in fresh water at about 20 C; the snake twin (Li et al. 2023)
keeps the values its MuJoCo model was built with, which are a separate, named medium so that the
difference is visible rather than hidden in two modules.

Drag and added-mass helpers shared by the arm, the biped and the snake live here too; a module of
a robot imports its medium from here instead of defining its own.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Fluid:
    """A fluid: ``density_kg_m3`` (kg/m^3) and dynamic ``viscosity_pa_s`` (Pa s)."""

    name: str
    density_kg_m3: float
    viscosity_pa_s: float

    @property
    def density(self) -> float:  # MuJoCo's name (``spec.option.density``)
        return self.density_kg_m3

    @property
    def viscosity(self) -> float:  # MuJoCo's name (``spec.option.viscosity``)
        return self.viscosity_pa_s


AIR = Fluid("air", density_kg_m3=1.204, viscosity_pa_s=1.81e-5)  # 20 C, 1 atm
WATER = Fluid("water", density_kg_m3=998.0, viscosity_pa_s=1.0e-3)  # fresh water, 20 C
# The snake twin's water (its model's original values, kept so its results do not move).
SNAKE_WATER = Fluid("snake_water", density_kg_m3=1000.0, viscosity_pa_s=0.0009)

FLUIDS: dict[str, Fluid] = {f.name: f for f in (AIR, WATER, SNAKE_WATER)}


def fluid(name: str) -> Fluid:
    """The fluid called ``name``; ``ValueError`` naming the choices otherwise."""
    try:
        return FLUIDS[name]
    except KeyError:
        raise ValueError(f"unknown fluid {name!r}: expected one of {', '.join(FLUIDS)}") from None

"""One hashing scheme for "the code behind a result": the sha256 of the sources of a set of
modules and of every ``octolib`` module they import, followed through the import graph
(read from the sources, at any depth of a file, so nothing is imported to hash it).

A system's code (:func:`system_modules`) is every module of its robot subpackage and of the
robots its manifest ``depends`` on, plus what they import; a cache key carries its
:func:`code_version`. Left out by declaration, never by file name: each robot's manifest
lists its presentation-only modules, :data:`CORE_PRESENTATION` lists core's, and manifests are
declarations, not computation. Editing a physics module therefore changes the key of every
result whose system imports it, and editing a plot changes none. A robot may declare
``scopes`` (module -> the modules its results depend on): results computed by that module's
functions are then keyed on the system ``"<robot>:<module>"``, the code of those modules only
(:func:`module_system`). The paper-grid record (:func:`octolib.snake.paper_grid.twin_version`)
hashes the snake grid's scope with :func:`modules_version`.
"""

from __future__ import annotations

import ast
import hashlib
from functools import lru_cache
from pathlib import Path

from octolib.core import robots

# core modules that only present, run or describe results: editing them keeps every key
CORE_PRESENTATION = frozenset(
    f"octolib.core.{m}"
    for m in (
        "plots",
        "explorer",
        "report",
        "cli",
        "notebooks",
        "workbook",
        "media",
        "site",
        "progress",
        "readme",
        "timings",
        "profiles",  # the sizes reach every key through the configuration
        "robots",
        "codehash",  # what is hashed, not what computes
    )
)
# core modules that store, schedule or describe a computation but never change its numbers:
# where a result ran (in-process, local workers, Ray) and how it is written and signed. The
# byte-identical local / Ray tests (tests/test_sweep.py) show that results do not depend on
# them, so editing them keeps every key. sweep_model stays in: it cuts the work into chunks
# and derives each chunk's seed (sweep only picks the executor and runs the chunks).
CORE_MACHINERY = frozenset(
    f"octolib.core.{m}"
    for m in (
        "cache",
        "executor",
        "executor_local",
        "executor_ray",
        "provenance",
        "paths",
        "sweep",
    )
)
ALL = "all"  # the system of a test or a script: the code of every module of octolib


def _package_dirs() -> list[Path]:
    import octolib

    return [Path(p) for p in octolib.__path__]


def module_file(module: str) -> Path | None:
    """The source file of an ``octolib`` module (``octolib.arm.twin`` -> ``.../arm/twin.py``),
    found on ``octolib.__path__`` without importing it; None when there is none."""
    parts = module.split(".")
    if parts[0] != "octolib" or len(parts) < 2:
        return None
    for base in _package_dirs():
        stem = base.joinpath(*parts[1:])
        for path in (stem.with_suffix(".py"), stem / "__init__.py"):
            if path.is_file():
                return path
    return None


def package_modules(package: str) -> list[str]:
    """Every module of an ``octolib`` subpackage (``octolib.snake``), its ``__init__`` too."""
    init = module_file(package)
    if init is None or init.name != "__init__.py":
        raise ValueError(f"{package!r} is not a package of octolib")
    root = init.parent
    out = []
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root).with_suffix("").parts
        out.append(".".join((package, *rel)).removesuffix(".__init__"))
    return out


@lru_cache(maxsize=None)
def imports_of(module: str) -> frozenset[str]:
    """The ``octolib`` modules (or packages) ``module`` imports, anywhere in its source."""
    path = module_file(module)
    if path is None:
        return frozenset()
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_bytes(), filename=str(path))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # relative: from . import x, from .twin import y
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([base] if base else []))
            for a in node.names:
                full = f"{base}.{a.name}"
                found.add(full if module_file(full) is not None else base)
    return frozenset(m for m in found if m.startswith("octolib.") and module_file(m) is not None)


def all_modules() -> list[str]:
    """Every module of ``octolib``: its top-level modules and every module of every
    subpackage, robot or not (found on ``octolib.__path__``, nothing imported)."""
    import pkgutil

    out = []
    for info in pkgutil.iter_modules([str(p) for p in _package_dirs()]):
        name = f"octolib.{info.name}"
        out += package_modules(name) if info.ispkg else [name]
    return sorted(set(out))


def presentation() -> frozenset[str]:
    """Modules declared presentation-only (core's and every robot's), and the manifests:
    neither hashed nor followed."""
    out = set(CORE_PRESENTATION)
    for robot in robots.discover().values():
        out |= {f"{robot.package}.{m}" for m in robot.presentation}
        out.add(f"{robot.package}.manifest")
    return frozenset(out)


def closure(modules: list[str] | tuple[str, ...], skip: frozenset[str] = frozenset()) -> list[str]:
    """``modules`` and every ``octolib`` module they import, transitively, sorted, without
    ``skip`` (neither hashed nor followed)."""
    return [m for m in _reach(modules, skip) if m not in CORE_MACHINERY]


def _reach(modules: list[str] | tuple[str, ...], skip: frozenset[str]) -> list[str]:
    """What :func:`closure` follows: core's machinery is followed (what it imports, such as
    the chunking of :mod:`octolib.core.sweep_model`, can decide numbers) but not hashed."""
    seen: set[str] = set()
    todo = [m for m in modules if m not in skip]
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        seen.add(m)
        todo += [i for i in imports_of(m) if i not in seen and i not in skip]
    return sorted(seen)


def robot_of(module: str) -> str | None:
    """The robot subpackage of a module name (``octolib.snake.grid`` -> ``snake``), or None
    for a module outside the robots (core, a notebook, a test, the standard library)."""
    parts = module.split(".")
    if parts[0] == "octolib" and len(parts) > 2 and parts[1] in robots.discover():
        return parts[1]
    return None


def module_system(module: str) -> str | None:
    """The system that keys results computed by ``module``'s functions
    (:func:`octolib.core.cache.system_of`): ``"<robot>:<name>"`` when the robot's manifest
    declares a scope for it (``octolib.snake.grid`` -> ``snake:grid``), else its robot
    (``octolib.biped.walking`` -> ``biped``), else None (core, a notebook, a test, the
    standard library)."""
    robot = robot_of(module)
    if robot is None:
        return None
    name = module.split(".", 2)[2]
    return f"{robot}:{name}" if name in robots.discover()[robot].scopes else robot


def systems() -> list[str]:
    """Every system a cache key can name: each robot, each declared scope, and ``all``."""
    out = []
    for name, robot in robots.discover().items():
        out += [name, *(f"{name}:{m}" for m in robot.scopes)]
    return [*out, ALL]


def system_modules(system: str) -> list[str]:
    """The modules whose code a result of ``system`` (a robot's name, a scope
    ``"<robot>:<module>"``, or ``all``) depends on: its package, the packages its manifest
    depends on, and what they import (a scope: the scope's modules and what they import),
    without the presentation-only modules."""
    found = robots.discover()
    if ":" in system:
        robot, module = system.split(":", 1)
        scope = found[robot].scopes.get(module) if robot in found else None
        if scope is None:
            known = [s for s in systems() if ":" in s]
            raise ValueError(f"unknown scope {system!r}, expected one of {known}")
        return closure([f"octolib.{robot}.{m}" for m in scope], presentation())
    if system == ALL:  # every subpackage, with a manifest or not, and the top-level modules
        start = [*all_modules()]
        return closure(start, presentation())
    elif system in found:
        packages = [system, *found[system].depends]
    else:
        raise ValueError(f"unknown system {system!r}, expected one of {sorted([*found, ALL])}")
    skip = presentation()
    start = [m for p in packages for m in package_modules(f"octolib.{p}")]
    return closure(start, skip)


def modules_version(modules: list[str] | tuple[str, ...], salt: str = "") -> str:
    """12-hex-digit sha256 of ``salt`` and the sources of ``modules`` (names, then bytes, in
    name order): the one function behind every code version of the project."""
    h = hashlib.sha256(salt.encode())
    for m in sorted(set(modules)):
        path = module_file(m)
        if path is None:
            raise ValueError(f"no source file for module {m!r}")
        h.update(f"{m}\0".encode() + path.read_bytes())
    return h.hexdigest()[:12]


def code_version(system: str) -> str:
    """12-hex-digit sha256 of the code behind ``system`` (:func:`system_modules`)."""
    return modules_version(system_modules(system))

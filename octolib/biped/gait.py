"""Gaits as data: F / B / O states of the biped's six cables over the actions of one cycle.

The paper's Supplementary Table S4 (the straight-walking states) is not in its text; the
table here is derived from the four actions it describes (Wu et al. 2022, "The gait design of
straight walking"):

1. leg 1 (cables 1-3) bends forward and lifts; leg 2 (cables 4-6) relaxes on the ground;
2. leg 1 keeps its forward bend; leg 2 bends backwards, pushing the robot half a step;
3. leg 1 relaxes back onto the ground; leg 2 bends forward and lifts;
4. leg 1 bends backwards, pushing the robot the other half step; leg 2 keeps its bend.

Letters: ``F`` pull a front cable (1 or 4) to bend its leg forward; ``B`` pull a back cable
(2, 3, 5 or 6) to bend its leg backwards; ``O`` the cable at its original setting (the
robot's original pose has its legs slightly bent forward: a front cable in ``O`` keeps a
small bias pull, a back cable is slack). Lower-case ``f`` and ``b`` are the same cables at
half the pull (a pull level between O and F/B). "Keep the last state" is written out as the
letter the cable already had, so each row is a complete command.

A leg's three cables give it four useful poses (the twin's leg, notebook 04): straight
(``OOO``, the longest), bent forward (``FOO``) or back (``OBB``), both about 4-6 mm shorter,
and lifted in place (``FBB``: all three pull, the tip about 4 mm up and hardly moved fore-aft).
:func:`straight_lift` is built from those poses so that a swinging leg is always the shorter
one, our extension; :func:`straight` is the paper's actions read literally, and it is
:data:`DEFAULT_GAIT`, the gait of every headline number of the notebooks.

A gait is played by :class:`Sequencer`: each action lasts the motion period ``T``
(0.3-1.0 s, the paper's range), a cycle is ``len(table) * T``; the servos
(:class:`octolib.arm.servo.Servos`) follow each new command at a finite speed, so no cable jumps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

CABLES = [f"cable {i}" for i in range(1, 7)]
FRONT = (0, 3)  # cable 1 and 4 (0-based)
BACK = (1, 2, 4, 5)  # cables 2, 3, 5, 6
STATES = ("F", "B", "O", "f", "b")
FRONT_STATES = {"F", "f", "O"}
BACK_STATES = {"B", "b", "O"}
PERIOD_RANGE_S = (0.3, 1.0)


def _table(rows: list[str], names: list[str]) -> pd.DataFrame:
    df = pd.DataFrame([list(r) for r in rows], columns=CABLES, index=pd.Index(names, name="action"))
    check_table(df)
    return df


def straight() -> pd.DataFrame:
    """The paper's straight-walking actions read literally, shape (4 actions, 6 cables): a
    leg swings by bending forward (F) and pushes by bending back (B)."""
    #        cables 123 456
    return _table(
        [
            "FOO" + "OOO",  # 1: leg 1 forward (lifts), leg 2 relaxed
            "FOO" + "OBB",  # 2: leg 1 holds, leg 2 pushes back
            "OOO" + "FOO",  # 3: leg 1 relaxes to the ground, leg 2 forward
            "OBB" + "FOO",
        ],  # 4: leg 1 pushes back, leg 2 holds
        [f"action {i}" for i in range(1, 5)],
    )


def straight_keep() -> pd.DataFrame:
    """The straight table with the paper's other meaning of ``O``, "the last state", on the
    back cables of a leg that starts its swing: in actions 1 and 3 the swinging leg pulls its
    front cable while its back cables keep their B pull, so all three cables pull and the
    leg shortens (lifts) before it bends forward in the next action. The paper's single-arm
    sequence keeps cables 2 and 3 "as last action" in the same way (its action 2)."""
    #        cables 123 456
    return _table(
        [
            "FBB" + "OOO",  # 1: leg 1 lifts (all three pull), leg 2 relaxed
            "FOO" + "OBB",  # 2: leg 1 forward, leg 2 pushes back
            "OOO" + "FBB",  # 3: leg 1 relaxes to the ground, leg 2 lifts
            "OBB" + "FOO",
        ],  # 4: leg 1 pushes back, leg 2 forward
        [f"action {i}" for i in range(1, 5)],
    )


def straight_lift() -> pd.DataFrame:
    """Our extension gait (not the paper's: it adds a half pull ``f`` and an all-cables lift
    ``FBB`` and never pushes into B), shape
    (4 actions, 6 cables). Each leg plays, half a cycle apart:

    1. **lift** (``FBB``): all three cables pull, so the leg shortens in place;
    2. **swing** (``FOO``): the back cables let go and the lifted leg bends forward;
    3. **push, first half** (``fOO``): the front cable lets go halfway and the foot, back on
       the floor, moves backwards under the body;
    4. **push, second half** (``OOO``): the leg straightens, its longest pose.

    The paper's push by a backward bend (B) is left out: in the twin a back-bent leg is
    about 5 mm shorter than a straight one, so a leg pushing into B unloads its own foot
    and the swinging leg lands and drags (notebook 04 measures both tables). Here the
    pushing leg lengthens while the other one lifts and swings, and the push is spread over
    two actions, so its foot grips even with ideal (instant) servos.
    """
    #        cables 123 456
    return _table(
        [
            "FBB" + "fOO",  # 1: leg 1 lifts, leg 2 pushes (half)
            "FOO" + "OOO",  # 2: leg 1 swings forward, leg 2 straightens
            "fOO" + "FBB",  # 3: leg 1 pushes (half), leg 2 lifts
            "OOO" + "FOO",
        ],  # 4: leg 1 straightens, leg 2 swings forward
        [f"action {i}" for i in range(1, 5)],
    )


def turn(direction: str) -> pd.DataFrame:
    """A turning gait of our design (the paper shows turns but not their commands).

    The leg on the outside of the turn walks :func:`straight_lift`'s cycle (lift, swing,
    push in two halves); the inside leg only lifts in place and sets down again (``FBB``
    for one action, then ``OOO``), so it steps without pushing. A push of one leg drives that
    side of the robot forward, so the robot yaws towards the other leg: ``left`` pushes with
    leg 1 (the right leg), ``right`` with leg 2 (the left leg). Raises ``ValueError`` for
    another direction.
    """
    if direction == "left":  # right leg (cables 1-3) walks, left leg steps in place
        rows = ["FBB" + "OOO", "FOO" + "OOO", "fOO" + "FBB", "OOO" + "OOO"]
    elif direction == "right":  # left leg (cables 4-6) walks, right leg steps in place
        rows = ["FBB" + "fOO", "OOO" + "OOO", "OOO" + "FBB", "OOO" + "FOO"]
    else:
        raise ValueError(f"turn direction {direction!r}: expected 'left' or 'right'")
    return _table(rows, [f"action {i}" for i in range(1, 5)])


GAITS = {
    "straight_lift": straight_lift,
    "straight": straight,
    "straight_keep": straight_keep,
    "left": lambda: turn("left"),
    "right": lambda: turn("right"),
}
PAPER_GAIT = "straight"  # the paper's actions read literally
DEFAULT_GAIT = PAPER_GAIT  # the gait of the headline numbers
EXTENSION_GAIT = "straight_lift"  # our labelled extension, with its own rows


def gait(name: str) -> pd.DataFrame:
    """The gait table called ``name`` (one of :data:`GAITS`)."""
    try:
        return GAITS[name]()
    except KeyError:
        raise ValueError(f"unknown gait {name!r}: expected one of {', '.join(GAITS)}") from None


def check_table(df: pd.DataFrame) -> None:
    """Raise ``ValueError`` unless ``df`` has the six cable columns, at least one action, and
    only letters a cable can take (front cables F/f/O, back cables B/b/O)."""
    if list(df.columns) != CABLES:
        raise ValueError(f"gait table columns {list(df.columns)}, expected {CABLES}")
    if len(df) < 1:
        raise ValueError("gait table has no actions")
    for j, col in enumerate(CABLES):
        allowed = FRONT_STATES if j in FRONT else BACK_STATES
        bad = set(df[col]) - allowed
        if bad:
            raise ValueError(f"{col} has state(s) {sorted(bad)}; it can take {sorted(allowed)}")


def check_period(period_s: float) -> float:
    """``period_s`` as a float if inside the paper's 0.3-1.0 s range, else ``ValueError``."""
    T = float(period_s)
    lo, hi = PERIOD_RANGE_S
    if not (np.isfinite(T) and lo - 1e-9 <= T <= hi + 1e-9):
        raise ValueError(f"motion period T={period_s!r} s is outside {lo}-{hi} s")
    return T


def swing_mask(df: pd.DataFrame) -> np.ndarray:
    """Which leg swings in each action, shape (n_actions, 2) bool: a leg swings while its
    front cable (1 or 4) is ``F`` (bent forward, off the ground in the paper's actions)."""
    check_table(df)
    vals = df.to_numpy()
    return np.stack([vals[:, j] == "F" for j in FRONT], axis=1)


def pulls_mm(
    df: pd.DataFrame, pull_mm: float = 32.0, bias_mm: float = 0.0, back_pull_mm: float | None = None
) -> np.ndarray:
    """Cable pulls (mm) commanded by each action, shape (n_actions, 6).

    ``F`` and ``B`` pull ``pull_mm`` (32 mm, the servo's full travel); ``O`` pulls
    ``bias_mm`` on a front cable (the slight forward bend of the original pose), 0 on a back
    cable. ``back_pull_mm`` (default ``pull_mm``) sets the pull of a ``B`` cable alone.
    ``f`` and ``b`` pull half of their upper-case letter's pull.
    """
    check_table(df)
    out = np.zeros(df.shape)
    vals = df.to_numpy()
    back = pull_mm if back_pull_mm is None else back_pull_mm
    out[vals == "F"] = pull_mm
    out[vals == "B"] = back
    out[vals == "f"] = pull_mm / 2
    out[vals == "b"] = back / 2
    for j in FRONT:
        out[vals[:, j] == "O", j] = bias_mm
    return out


@dataclass(frozen=True)
class Sequencer:
    """Plays a gait table: action ``k`` is commanded from ``k T`` to ``(k+1) T`` seconds
    after the start, cycling through the table.

    ``pulls`` (n_actions, 6) mm from :func:`pulls_mm`; ``period_s`` the motion period T per
    action (0.3-1.0 s); ``start_mm`` (6,) the pose before the first action. The sequencer
    gives the *commanded* pulls (a step per action); the servos follow them at their own
    speed (:class:`octolib.arm.servo.Servos`).
    """

    pulls: np.ndarray
    period_s: float
    start_mm: np.ndarray | None = None

    def __post_init__(self) -> None:
        check_period(self.period_s)
        p = np.asarray(self.pulls, float)
        if p.ndim != 2 or p.shape[1] != 6:
            raise ValueError(f"pulls must have shape (n_actions, 6), got {p.shape}")

    @property
    def n_actions(self) -> int:
        return int(np.asarray(self.pulls).shape[0])

    @property
    def cycle_s(self) -> float:
        """One cycle: every action once, ``n_actions * T`` seconds."""
        return self.n_actions * self.period_s

    def action_at(self, t_s: float) -> int:
        """Index (0-based) of the action commanded at ``t_s`` (s since the start)."""
        return int(np.floor(max(t_s, 0.0) / self.period_s + 1e-9)) % self.n_actions

    def target_mm(self, t_s: float) -> np.ndarray:
        """Commanded pulls (6,) mm at ``t_s`` seconds after the gait started."""
        return np.asarray(self.pulls, float)[self.action_at(t_s)].copy()

    def start(self) -> np.ndarray:
        return np.zeros(6) if self.start_mm is None else np.asarray(self.start_mm, float)

"""Keeping two hands apart: the merged reference of both, checked for the hands' geometry.

Every CHECK_PERIOD along the reference (and at its every pose change no coarser), both
hands are placed where the reference puts them and every pair of their collision geoms —
one of each hand, forearms included — must stand HAND_CLEARANCE apart (exact distances,
``mujoco.mj_geomDistance``, for the pairs whose bounding spheres come that near). A
reference that brings them nearer is refused with the place, the parts and the distance
(the two-hand planner first gives up notes there: :mod:`pianohand.plan.two_hands`, each
conflict's note chosen by :func:`culprits`).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from pianohand.errors import PianohandError
from pianohand.keyboard.notes import note_name
from pianohand.plan.lazy import Resampled
from pianohand.plan.types import Plan
from pianohand.scene import Scene

HAND_CLEARANCE = 0.015  # m the two hands' geoms keep from each other in the reference (the servos lag it)
CHECK_PERIOD = 0.02  # s between the instants checked


class HandsCollide(PianohandError):
    """The plan would bring the two hands into contact."""


def hand_geoms(scene: Scene, prefix: str) -> np.ndarray:
    """The collision geoms of the hand whose names start with ``prefix``."""
    m = scene.model
    return np.array(
        [
            g
            for g in range(m.ngeom)
            if (m.geom_contype[g] or m.geom_conaffinity[g])
            and mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, int(m.geom_bodyid[g])).startswith(prefix)
        ]
    )


def nearest(scene: Scene, data: mujoco.MjData, a: np.ndarray, b: np.ndarray) -> tuple[float, int, int]:
    """The least distance between a geom of ``a`` and one of ``b`` (kinematics done), where
    it is below HAND_CLEARANCE (else HAND_CLEARANCE), and the two geoms."""
    m = scene.model
    pa, pb = data.geom_xpos[a], data.geom_xpos[b]
    bound = (
        np.linalg.norm(pa[:, None, :] - pb[None, :, :], axis=2) - m.geom_rbound[a][:, None] - m.geom_rbound[b][None, :]
    )
    best = (HAND_CLEARANCE, -1, -1)
    fromto = np.zeros(6)
    for i, j in zip(*np.nonzero(bound < HAND_CLEARANCE)):
        d = mujoco.mj_geomDistance(m, data, int(a[i]), int(b[j]), HAND_CLEARANCE, fromto)
        if d < best[0]:
            best = (float(d), int(a[i]), int(b[j]))
    return best


@dataclass(frozen=True)
class Conflict:
    """An instant the hands come nearer than HAND_CLEARANCE: how near, and which parts."""

    time: float
    distance: float
    parts: tuple[str, str]


def conflicts(scene: Scene, plan: Plan) -> list[Conflict]:
    """The first instant of every stretch in which ``plan`` brings the scene's two hands
    nearer than HAND_CLEARANCE (none for a scene of one hand)."""
    if len(scene.hands) < 2:
        return []
    m = scene.model
    data = mujoco.MjData(m)
    adr = np.array([scene.qpos_adr(n) for n in plan.joint_names])
    right, left = (hand_geoms(scene, h.prefix) for h in scene.hands[:2])
    at = np.arange(0.0, plan.duration + CHECK_PERIOD, CHECK_PERIOD)
    rows = (row for _, block in Resampled(plan.q, plan.times, at).blocks() for row in block)  # a block at a time
    out, inside = [], False
    for t, row in zip(at, rows):
        data.qpos[adr] = row
        mujoco.mj_kinematics(m, data)
        d, ga, gb = nearest(scene, data, right, left)
        if ga >= 0 and not inside:
            names = tuple(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom {g}" for g in (ga, gb))
            out.append(Conflict(float(t), max(d, 0.0), names))  # type: ignore[arg-type]
        inside = ga >= 0
    return out


def describe(conflict: Conflict, plan: Plan) -> str:
    """A one-line account of ``conflict`` and what to do about it."""
    near = [p for p in plan.notes if p.press_start - 0.2 <= conflict.time <= p.offset + 0.2]
    notes = ", ".join(f"{note_name(p.note.pitch)} ({p.note.hand})" for p in near[:4]) or "no note"
    return (
        f"the hands would come within {conflict.distance * 1e3:.0f} mm of each other at {conflict.time:.2f} s "
        f"({conflict.parts[0]} and {conflict.parts[1]}; {HAND_CLEARANCE * 1e3:.0f} mm needed), playing {notes}: "
        "give those notes to one hand (a fingering file's channel) or play one hand (--hands right or left)"
    )


def check_apart(scene: Scene, plan: Plan) -> None:
    """A :class:`HandsCollide` error at the first instant ``plan`` brings the scene's two
    hands nearer than HAND_CLEARANCE."""
    found = conflicts(scene, plan)
    if found:
        raise HandsCollide(describe(found[0], plan))


@dataclass(frozen=True)
class Handoff:
    """What becomes of a note where the hands would collide: played by the other hand
    (``to``), or skipped (``why``)."""

    to: str | None = None
    why: str = ""


def culprits(plan: Plan, conflict: Conflict, widest: int) -> dict[tuple[float, int], Handoff]:
    """The note to hand over where the hands collide: among the notes sounding then (or the
    next chord of each hand), the innermost of the hand that plays more of them — the
    melody and the bass, the outer voices, stay — to the other hand where it can hold it
    with its own notes then (five at most, within ``widest`` semitones; -1: never), else
    skipped."""
    t = conflict.time
    near = [p for p in plan.notes if p.press_start - 0.1 <= t <= p.offset + 0.1]
    if not near:
        later = [p for p in plan.notes if p.press_start > t]
        near = [p for p in later if p.onset <= min(q.onset for q in later) + 1e-6] if later else []
    by_hand = {side: [p.note for p in near if p.note.hand == side] for side in ("right", "left")}
    side = max(by_hand, key=lambda h: (len(by_hand[h]), h == "left"))
    if not by_hand[side]:
        return {}
    inner = min(by_hand[side], key=lambda n: n.pitch) if side == "right" else max(by_hand[side], key=lambda n: n.pitch)
    other = "left" if side == "right" else "right"
    held = {
        p.note.pitch
        for p in plan.notes
        if p.note.hand == other and p.note.onset < inner.offset - 1e-9 and p.note.offset > inner.onset + 1e-9
    } | {inner.pitch}
    why = f"{note_name(inner.pitch)}: the hands would collide there ({conflict.parts[0]} and {conflict.parts[1]})"
    if len(held) <= 5 and max(held) - min(held) <= widest:
        return {(inner.onset, inner.pitch): Handoff(to=other, why=why)}
    return {(inner.onset, inner.pitch): Handoff(why=why)}

"""Rehearsing a chord: its presses simulated alone, from its hover pose at rest.

The press model learned each finger's presses from that finger's own press pose. A chord
that needs another pose — fingers spread, a finger reaching — presses differently: a key
may sound late, softly or not at all, or a spread finger may catch its neighbour. The
planner rehearses such chords: the chord is played once in simulation from its pose at
rest, as the performance presses it (each press started its delay before the onset,
stopped at the note-on, eased to the gentle hold), and the keyboard's events and contacts
tell which notes sounded (once), when and how loud, which other keys sounded or were
touched, and where the press joints were at each note-on. A press that sounded later than
its model said is rehearsed once more with the delay it showed. A chord the hand presses
(:mod:`pianohand.press.hand`) is rehearsed the same way, held and lifted too, so that its
release is measured as well (:func:`rehearse_hand_press`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from pianohand.keyboard.mjcf import key_body_name
from pianohand.press.hand import HandPress
from pianohand.press.model import PressParams
from pianohand.score.score import Note

LEAD = 0.05  # s at rest at the pose before the earliest press starts
LISTEN = 0.08  # s after the planned onset that a note may still sound (later is a miss)
LATE = 0.003  # s a note may sound after its planned onset before it is rehearsed again
HAND_LEAD = 0.25  # s at rest before a hand press: the fingers settle where their servos hold them
HAND_HOLD = 0.12  # s a hand-pressed chord is held before its lift when rehearsed
TOUCH = 0.005  # rad another key may dip under a chord's fingers before it counts as touched


@dataclass(frozen=True)
class Rehearsal:
    """Per note: the velocity played (0: silent) and the delay from the press command to
    its note-on (NaN: silent); the other keys that sounded, and those the fingers pushed
    down more than TOUCH without sounding them (a finger lying on its neighbour, which
    may slip off its own key while it holds)."""

    velocity: tuple[int, ...]
    delay: tuple[float, ...]
    strays: tuple[int, ...]
    touched: tuple[int, ...] = ()
    doubled: tuple[int, ...] = ()  # chord notes that sounded twice (the key bounced)
    #: Per note, the press-actuator positions (J3, J0 or J4) at its note-on in this pose
    #: (empty: silent) — where a gentle hold of the key starts.
    at_note_on: tuple[tuple[float, ...], ...] = ()

    @property
    def clean(self) -> bool:
        """Every note sounded once, and no other key sounded or was touched."""
        return all(v > 0 for v in self.velocity) and not (self.strays or self.touched or self.doubled)


def rehearse(planner, pose: np.ndarray, notes: Sequence[Note], params: Sequence[PressParams],
             delays: Sequence[float], ignore: Sequence[int] = ()) -> Rehearsal:
    """Simulate ``notes`` pressed together from ``pose`` (at rest) with ``params``, each
    press starting ``delays`` before the common onset; keys in ``ignore`` (held notes)
    are not strays. Rehearsed again with the measured delays when a note sounded more
    than LATE after the onset."""
    first = _once(planner, pose, notes, params, delays, ignore)
    if all(v == 0 or d <= want + LATE for v, d, want in zip(first.velocity, first.delay, delays)):
        return first
    again = [d if v > 0 else want for v, d, want in zip(first.velocity, first.delay, delays)]
    return _once(planner, pose, notes, params, again, ignore)


def _once(planner, pose, notes, params, delays, ignore) -> Rehearsal:
    from pianohand.plan import PlannedNote, _Chord

    onset = LEAD + max(delays)
    planned = [PlannedNote(n, onset, onset + LISTEN, onset - d, onset + LISTEN, p, 0)
               for n, p, d in zip(notes, params, delays)]
    sim, rec = _simulated(planner, _Chord(list(notes), 0.0, pose=pose), planned, onset + LISTEN, frames=True)
    r = _heard(rec, notes, [pn.press_start for pn in planned], ignore, _touching(planner.scene, sim.data))
    dt = planner.scene.timestep
    qpos = rec.info["qpos"]  # after every physics step
    at_note_on = []
    for n, pn, d in zip(notes, planned, r.delay):
        if math.isfinite(d):
            q = qpos[min(len(qpos) - 1, max(0, int(round((pn.press_start + d) / dt)) - 1))]
            adr = [planner.scene.qpos_adr(planner.ik.joint_names[i]) for i in planner._press_joints(n.finger)[0]]
            at_note_on.append((float(q[adr[0]]),) if len(adr) == 1 else (float(q[adr[0]]), float(q[adr[1]] + q[adr[2]])))
        else:
            at_note_on.append(())
    return replace(r, at_note_on=tuple(at_note_on))


def rehearse_hand_press(planner, pose: np.ndarray, notes: Sequence[Note], params: Sequence[PressParams],
                        press: HandPress, ignore: Sequence[int] = ()) -> tuple[Rehearsal, float]:
    """Simulate ``notes`` pressed by the hand (:mod:`pianohand.press.hand`) from ``pose``
    after HAND_LEAD s at rest there, held HAND_HOLD s and lifted: the rehearsal (delays
    from the descent's start) and the seconds from the lift to the last note-off (NaN if
    a note never sounded, or its key came up before the lift)."""
    from pianohand.plan import PlannedNote, _Chord

    start = HAND_LEAD
    lift = start + press.time + HAND_HOLD
    planned = [PlannedNote(n, lift, lift, start, lift, p, 0) for n, p in zip(notes, params)]
    chord = _Chord(list(notes), 0.0, pose=pose, hand_press=press)
    _, rec = _simulated(planner, chord, planned, lift + press.lift + LISTEN, frames=False)
    r = _heard(rec, notes, [start] * len(notes), ignore)
    off = []
    for n, d in zip(notes, r.delay):
        last = next((e for e in reversed(rec.events) if not e.on and e.note == n.pitch), None)
        off.append(float(last.time - lift) if math.isfinite(d) and last is not None and last.time >= lift else math.nan)
    return r, (max(off) if all(math.isfinite(x) for x in off) else math.nan)


def _simulated(planner, chord, planned, end: float, frames: bool):
    """``chord`` played alone as ``planned`` until ``end`` (s), from rest in its pose:
    the simulator and its recording (with the joints after every physics step when
    ``frames``)."""
    from pianohand.plan import Plan
    from pianohand.sim import Simulator, initial_data

    times, q = planner._sample([chord], planned)
    keep = times <= end + 1e-9
    plan = Plan(planner.ik.joint_names, times[keep], q[keep], q[keep] @ planner.A.T + planner.c, tuple(planned), (),
                1.0, 120.0, "rehearsal", 1.0)
    sim = Simulator(planner.scene, initial_data(plan, planner.scene))
    rec = sim.track(plan.times, plan.ctrl, duration=float(plan.times[-1]),
                    frame_rate=1.0 / planner.scene.timestep if frames else None)
    return sim, rec


def _heard(rec, notes: Sequence[Note], starts: Sequence[float], ignore: Sequence[int],
           contacts: set[int] = frozenset()) -> Rehearsal:
    """What a rehearsal's recording says of ``notes`` (each press started at ``starts``):
    each note's first velocity and delay, the other keys that sounded, those pushed down
    more than TOUCH or in ``contacts`` without sounding, and the notes that sounded twice."""
    ons = [e for e in rec.events if e.on]
    velocity, delay = [], []
    for n, start in zip(notes, starts):
        on = next((e for e in ons if e.note == n.pitch), None)
        velocity.append(int(on.velocity) if on else 0)
        delay.append(float(on.time - start) if on else math.nan)
    mine = {n.pitch for n in notes} | set(ignore)
    strays = sorted({e.note for e in ons if e.note not in mine})
    dipped = {k for k, down in zip(rec.notes, rec.key_angles.max(axis=0) > TOUCH) if down}
    touched = sorted((dipped | set(contacts)) - mine - set(strays))
    doubled = sorted({n.pitch for n in notes if sum(e.note == n.pitch for e in ons) > 1})
    return Rehearsal(tuple(velocity), tuple(delay), tuple(strays), tuple(touched), tuple(doubled),
                     tuple(() for _ in notes))


def _touching(scene, data) -> set[int]:
    """Keys a hand geom is in contact with now."""
    m = scene.model
    keys = {m.body(key_body_name(k)).id: k for k in scene.keyboard.notes}
    hand = scene.hand.prefix
    out = set()
    for c in data.contact[:data.ncon]:
        b1, b2 = int(m.geom_bodyid[c.geom1]), int(m.geom_bodyid[c.geom2])
        for a, b in ((b1, b2), (b2, b1)):
            if a in keys and m.body(b).name.startswith(hand):
                out.add(keys[a])
    return out

"""Why the hand moves between notes: what a finger reaches from another's press pose, and
what presses sound from the hand positions inverse kinematics finds.

1. The thumb from the fingers' white press pose (the four fingers over D4-G4, the pose
   their presses were collected from): the nearest its fingertip comes to its hover point
   over C4, B3 and A3, at 50, 30 and 10 mm behind the key's front edge, moving only the
   thumb's five joints (best of 8 seeded starts).
2. A finger over a black key from its white press pose over the white key beside it, only
   its own joints moving: the deepest point of the black key (mm behind its front edge)
   its fingertip reaches at hover height, and what presses from there sound.
3. Presses from five-finger hand positions (IK with every finger over its key, as the
   planner solves a position): per finger, the share of presses drawn as `pianohand
   collect` draws them that sounded, and sounded cleanly (no other key).

Usage: python scripts/position_limits.py [--presses 100]
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy.optimize import least_squares

from pianohand.hand.fingers import parse_finger
from pianohand.ik import HandIK
from pianohand.ik.poses import PressPoses
from pianohand.keyboard.notes import note_name, parse_note
from pianohand.press.collect import CollectSettings, PressAttempt, Presser, draw
from pianohand.scene import build_scene

SETTINGS = CollectSettings(time_range=(0.08, 1.75))  # the shipped model's collection
BLACK_FROM_WHITE = {2: ("D4", "C#4"), 3: ("E4", "D#4"), 4: ("F4", "F#4"), 5: ("G4", "G#4")}
POSITIONS = (
    ("C4,D4,E4,F4,G4", "the thesis' hand position"),
    ("D4,E4,F#4,G4,A4", "D major"),
    ("-,D4,E4,F4,G4", "the fingers' press position, no thumb"),
    ("-,E4,F#4,G4,A4", "D major, no thumb"),
)


def _indices(ik: HandIK, finger: int) -> list[int]:
    return [ik.joint_names.index(j) for j in ik.scene.hand.finger(finger).joints]


def nearest(ik: HandIK, q0: np.ndarray, finger: int, point: np.ndarray, starts: int = 8) -> tuple[float, np.ndarray]:
    """The least distance (m) of ``finger``'s tip to ``point`` moving only its own joints
    from ``q0`` (J1 following J2 on the long fingers), and the pose there."""
    idx = _indices(ik, finger)
    ranges = np.array([ik.model.jnt_range[ik.model.joint(ik.joint_names[i]).id] for i in idx])
    coupled = not parse_finger(finger).is_thumb  # J1 = J2: the last joint follows the one before

    def pose(x: np.ndarray) -> np.ndarray:
        q = q0.copy()
        q[idx] = np.append(x, x[-1]) if coupled else x
        return q

    free = ranges[:-1] if coupled else ranges
    best = (np.inf, q0)
    for s in range(starts):
        x0 = q0[idx][: len(free)] if s == 0 else np.random.default_rng(s).uniform(free[:, 0], free[:, 1])
        sol = least_squares(lambda x: ik.fingertip(pose(x), finger) - point, x0, bounds=(free[:, 0], free[:, 1]))
        q = pose(sol.x)
        err = float(np.linalg.norm(ik.fingertip(q, finger) - point))
        if err < best[0]:
            best = (err, q)
    return best


def presses(scene, pose: np.ndarray, finger: int, key: int, count: int) -> tuple[int, int]:
    """Of ``count`` presses of ``finger`` on ``key`` from ``pose``: how many sounded, and how
    many cleanly (no other key)."""
    presser = Presser(scene, SETTINGS, pose=pose)
    code = parse_finger(finger).code
    sounded = clean = 0
    for i in range(count):
        a = draw(SETTINGS, i)
        out = presser.press(PressAttempt(i, code, key, a.j2, a.j3, a.j4, a.time_from_start))
        sounded += out.velocity > 0
        clean += out.velocity > 0 and out.others == 0
    return sounded, clean


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--presses", type=int, default=100, help="presses per finger and pose")
    args = ap.parse_args()
    if args.presses < 1:
        ap.error(f"--presses must be at least 1, got {args.presses}")
    scene = build_scene(keyboard="48-84")
    ik = HandIK(scene, SETTINGS.hover_spec())
    poses = PressPoses(ik)
    along_key = scene.keyboard_pose.rotation()[:, 1]  # away from the player

    print("1. The thumb from the fingers' white press pose (index finger over D4)")
    fingers = poses.pose(2, 62)
    for key in ("C4", "B3", "A3"):
        n = parse_note(key)
        for depth in (0.05, 0.03, 0.01):
            point = ik.target(1, n).point - (SETTINGS.white_depth - depth) * along_key
            err, _ = nearest(ik, fingers, 1, point)
            print(f"   {key} at {depth * 1e3:.0f} mm: misses its hover point by {err * 1e3:.1f} mm")

    print("2. A black key from the white press pose beside it (the finger's own joints only)")
    for finger, (white, black) in BLACK_FROM_WHITE.items():
        w, b = parse_note(white), parse_note(black)
        start = poses.pose(finger, w)
        deepest, reached = None, None
        for depth in np.arange(0.0, SETTINGS.black_depth + 1e-9, 0.005):
            point = ik.target(finger, b).point - (SETTINGS.black_depth - depth) * along_key
            err, q = nearest(ik, start, finger, point, starts=3)
            if err < 0.001:
                deepest, reached = depth, q
        if reached is None:
            print(f"   finger {finger} on {black} from {white}: reaches no point of the key at hover height")
            continue
        s, c = presses(scene, reached, finger, b, args.presses)
        print(
            f"   finger {finger} on {black} from {white}: reaches {deepest * 1e3:.0f} mm behind its front edge "
            f"(presses are made {SETTINGS.black_depth * 1e3:.0f} mm behind it); from there {s} of {args.presses} "
            f"presses sounded, {c} cleanly"
        )

    print("3. Presses from five-finger hand positions (IK, every finger over its key)")
    for keys, what in POSITIONS:
        targets = {f: parse_note(k) for f, k in zip((1, 2, 3, 4, 5), keys.split(",")) if k != "-"}
        r = ik.solve(targets, postures={f: poses.posture(f) for f in targets})
        if not r.success:
            print(f"   {keys} ({what}): no pose ({r.reason})")
            continue
        cells = []
        for f, n in targets.items():
            s, c = presses(scene, r.q, f, n, args.presses)
            cells.append(f"{f} on {note_name(n)} {s}/{c}")
        j3 = [r.q[ik.joint_names.index(ik.scene.hand.finger(f).press_joints[0])] for f in targets if f != 1]
        print(
            f"   {keys} ({what}): sounded/clean of {args.presses}: {'; '.join(cells)} (J3 of the fingers {np.round(j3, 2)})"
        )


if __name__ == "__main__":
    main()

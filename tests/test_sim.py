from pathlib import Path

import mido
import mujoco
import numpy as np
import pytest

from pianohand.errors import ConfigError, SimulationError
from pianohand.evaluation import evaluate
from pianohand.plan import Planner
from pianohand.scene import build_scene
from pianohand.score import load_score
from pianohand.scripted import scripted_press
from pianohand.sim import Simulator, simulate


def test_index_finger_press_of_c4_gives_one_note(scene):
    result = scripted_press(scene, 2, 60, ramp=0.05)
    events = result.recording.events
    assert [(e.note, e.on) for e in events] == [(60, True), (60, False)]
    on, off = events
    assert 1 <= on.velocity <= 127 and on.time > result.press_start and off.time > on.time
    # No neighbour moved past its first switch.
    th1 = scene.sensing.switch_angles(scene.keyboard)[0]
    rec = result.recording
    for note in (59, 61, 62):
        assert rec.key_angles[:, scene.keyboard.key(note).index].max() < th1


def test_faster_presses_are_louder(scene):
    vels = [scripted_press(scene, "ff", 60, ramp=r).recording.note_ons()[0].velocity for r in (0.6, 0.2, 0.03)]
    assert vels[0] < vels[1] < vels[2]


def _driven_key_velocity(scene, speed: float) -> int:
    """Drive C4 down at a controlled front-edge ``speed`` (m/s) with a velocity
    servo on its hinge (a test actuator acting on the key itself, no hand involved)."""
    sim = Simulator(scene)
    key = scene.keyboard.key(60)
    adr = scene.model.jnt_dofadr[scene.key_joint_ids[key.index]]
    omega = speed / key.length

    def controller(t, data):
        data.qfrc_applied[adr] = 0.3 * (omega - data.qvel[adr]) + 0.12
        return None

    rec = sim.run(controller, key.max_angle / omega + 0.02)
    ons = rec.note_ons()
    assert [e.note for e in ons] == [60]
    return ons[0].velocity


def test_driven_key_velocity_is_monotone_and_spans_the_range(scene):
    speeds = np.geomspace(0.03, 3.0, 12)
    vels = [_driven_key_velocity(scene, s) for s in speeds]
    assert all(a <= b for a, b in zip(vels, vels[1:])), vels
    assert vels[0] == 1 and vels[-1] == 127
    # Close to the ideal curve where the servo holds the speed (it overshoots a little at low speed).
    ideal = scene.sensing.curve.velocity(speeds)
    assert np.max(np.abs(np.array(vels) - ideal)[2:-2]) <= 6, (vels, ideal)


def test_recording_writes_midi(tmp_path, scene):
    rec = scripted_press(scene, "mf", 62, ramp=0.05).recording
    path = tmp_path / "out" / "played.mid"
    rec.save_midi(path)
    msgs = [m for m in mido.MidiFile(path) if m.type in ("note_on", "note_off")]
    assert [(m.type, m.note) for m in msgs] == [("note_on", 62), ("note_off", 62)]
    on_time = msgs[0].time
    assert abs(on_time - rec.note_ons()[0].time) < 1e-3
    assert not list(tmp_path.glob("out/.*tmp"))


def test_bad_reference_is_refused(scene):
    sim = Simulator(scene)
    u = scene.hold_ctrl(sim.data)
    with pytest.raises(ConfigError):
        sim.track(np.array([0.0, 0.0]), np.tile(u, (2, 1)))
    with pytest.raises(ConfigError):
        sim.track(np.array([0.0, 1.0]), np.full((2, scene.model.nu), np.nan))
    with pytest.raises(ConfigError):
        sim.track(np.array([0.0, 1.0]), np.zeros((2, 3)))


def test_instability_is_reported_with_its_time():
    scene = build_scene(keyboard="pc-200")
    scene.model.opt.timestep = 0.05  # far too coarse for the stiff key stops and servos
    sim = Simulator(scene)
    adr = scene.model.jnt_dofadr[scene.key_joint_ids[0]]

    def kick(t, data):
        data.qfrc_applied[adr] = 1e9
        return None

    with pytest.raises(SimulationError, match=r"t=\d"):
        sim.run(kick, 2.0)


@pytest.mark.menagerie
@pytest.mark.parametrize("side", ["right", "left"])
def test_builtin_and_menagerie_fingertips_agree(menagerie, side):
    """The built-in hands (the left one generated as the right one's mirror image) put
    every fingertip where the Menagerie's right_hand.xml and left_hand.xml do."""
    a = build_scene(keyboard="pc-200", hand="builtin", side=side)
    b = build_scene(keyboard="pc-200", hand="menagerie", menagerie_root=menagerie, side=side)
    da, db = mujoco.MjData(a.model), mujoco.MjData(b.model)
    rng = np.random.default_rng(0)
    prefix = a.hand.prefix
    hand_joints = [n for n in a.joint_names if n.startswith(prefix) and "mount" not in n]
    assert sorted(hand_joints) == sorted(n for n in b.joint_names if n.startswith(prefix) and "mount" not in n)
    worst = 0.0
    for _ in range(50):
        for name in hand_joints + list(a.hand.mount_joints):
            lo, hi = a.model.jnt_range[a.joint_id(name)]
            q = rng.uniform(lo, hi)
            da.qpos[a.qpos_adr(name)] = q
            db.qpos[b.qpos_adr(name)] = q
        mujoco.mj_kinematics(a.model, da)
        mujoco.mj_kinematics(b.model, db)
        for f in a.hand.fingers:
            worst = max(worst, float(np.linalg.norm(a.fingertip(da, f) - b.fingertip(db, f))))
    assert worst <= 1e-3


@pytest.mark.menagerie
def test_both_menagerie_hands_fit_in_one_scene(menagerie):
    """The left and right files name their meshes and materials alike: each hand's own."""
    both = build_scene(keyboard="full", hand="menagerie", menagerie_root=menagerie, side="both")
    right = build_scene(keyboard="full", hand="menagerie", menagerie_root=menagerie, side="right")
    m = both.model
    assert m.nmesh == 2 * right.model.nmesh
    for g in range(m.ngeom):
        body = m.body(m.geom_bodyid[g]).name
        if m.geom_dataid[g] >= 0 and body.startswith(("rh_", "lh_")):
            assert m.mesh(m.geom_dataid[g]).name.startswith(body[:3])
            assert m.geom_matid[g] < 0 or m.mat(m.geom_matid[g]).name.startswith(body[:3])


def test_released_keys_come_back_and_resting_keys_sleep():
    """Resting keys sleep (speed); a key a finger let go of wakes at once, rises and ends
    its note (with MuJoCo's default sleep tolerance a key held down and let go fell asleep
    at the bottom and its note stuck on: 'Alle meine Entchen' lost notes by seconds)."""
    scene = build_scene(keyboard="48-84")
    planner = Planner(scene)
    plan = planner.plan(load_score(Path(__file__).resolve().parents[1] / "assets" / "songs" / "alle_meine_entchen.mid"))
    rec = simulate(plan, scene)
    report = evaluate(plan, rec)
    assert report.note_f1_50ms.f1 == 1.0
    played = rec.notes_played()
    for ri, ei, _, _ in report.matches:
        assert abs(played[ei][1] - plan.notes[ri].offset) < 0.03  # every note-off on time
    full = build_scene(keyboard="full")
    d = full.make_data()
    for _ in range(300):
        mujoco.mj_step(full.model, d)
    assert d.ntree_awake <= 2  # only the actuated hand and the pedal

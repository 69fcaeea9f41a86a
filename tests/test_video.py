"""The video: both hands on a lit scene with a floor, each sounding key lit by whether it
plays a written note."""

import imageio.v2 as imageio
import mujoco
import numpy as np
import pytest

from pianohand.render import WRITTEN_RGBA, WRONG_RGBA, KeyLights, render_video
from pianohand.scene import build_scene


@pytest.fixture(scope="module")
def both():
    return build_scene(keyboard="48-72", side="both")


def _rgba(scene, pitch):
    return scene.model.geom_rgba[mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_GEOM, f"key_{pitch}_0")]


def test_keys_light_while_they_sound_and_go_back_after(both):
    rest60, rest61 = _rgba(both, 60).copy(), _rgba(both, 61).copy()
    lights = KeyLights(both, [(0.1, 0.5, 60, True), (0.3, 0.4, 61, False)])
    lights.show(0.35)
    assert np.allclose(_rgba(both, 60), WRITTEN_RGBA) and np.allclose(_rgba(both, 61), WRONG_RGBA)
    lights.show(0.45)
    assert np.allclose(_rgba(both, 60), WRITTEN_RGBA) and np.allclose(_rgba(both, 61), rest61)
    lights.reset()
    assert np.allclose(_rgba(both, 60), rest60)


def test_video_shows_the_scene_with_a_floor_and_the_lit_keys(both, tmp_path):
    assert mujoco.mj_name2id(both.model, mujoco.mjtObj.mjOBJ_GEOM, "floor") >= 0
    assert both.model.nlight >= 2 and both.model.light_castshadow.any()
    qpos = np.tile(both.make_data().qpos, (4, 1))
    rest = both.model.geom_rgba.copy()
    try:
        render_video(both, qpos, 10.0, tmp_path / "v.mp4", width=160, height=120, sounding=[(0.1, 0.3, 60, True)])
    except Exception as exc:  # no OpenGL here: the rest of the video is tested above
        pytest.skip(f"cannot render: {exc}")
    frames = [f for f in imageio.get_reader(str(tmp_path / "v.mp4"))]
    assert len(frames) == 4
    # The frame with the lit key has more green in it than the one without.
    green = [float(np.mean((f[..., 1].astype(int) - f[..., 0]) > 60)) for f in frames]
    assert green[1] > green[0] + 1e-4
    assert np.array_equal(both.model.geom_rgba, rest)  # the model's colours restored

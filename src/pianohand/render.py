"""Hearing and watching a performance: WAV audio from the played MIDI, MP4 video of the hand.

Audio uses FluidSynth with a General MIDI soundfont when both are installed
(``pip install pyfluidsynth``; Debian's ``fluid-soundfont-gm``), and otherwise a small
built-in additive synthesizer (decaying harmonics, louder and brighter with velocity), so
``--audio`` always works. Video renders the simulation offscreen with ``mujoco.Renderer``
(set ``MUJOCO_GL=egl`` on a headless machine) and encodes it with imageio-ffmpeg.
"""

from __future__ import annotations

import os
import wave
from pathlib import Path
from typing import Callable, Sequence

import mujoco
import numpy as np
import pretty_midi

from pianohand.errors import ConfigError, ModelNotFoundError
from pianohand.fileio import atomic_open
from pianohand.keyboard.mjcf import key_body_name

SAMPLE_RATE = 44_100
WRITTEN_RGBA = (0.25, 0.80, 0.35, 1.0)  # a sounding key that plays a written note
WRONG_RGBA = (0.90, 0.25, 0.20, 1.0)  # one that does not
SOUNDFONTS = (
    "/usr/share/sounds/sf2/FluidR3_GM.sf2",
    "/usr/share/sounds/sf2/default-GM.sf2",
    "/usr/share/soundfonts/FluidR3_GM.sf2",
    "/usr/share/soundfonts/default.sf2",
)


def find_soundfont() -> str | None:
    """``$PIANOHAND_SOUNDFONT`` or a General MIDI soundfont where Debian and others put one."""
    env = os.environ.get("PIANOHAND_SOUNDFONT")
    for cand in ([env] if env else []) + list(SOUNDFONTS):
        if cand and Path(cand).is_file():
            return cand
    return None


def synthesize(notes: Sequence[tuple[float, float, int, int]], duration: float, rate: int = SAMPLE_RATE) -> np.ndarray:
    """Mono float samples in [-1, 1] of piano-like tones for (onset, offset, pitch, velocity)."""
    n = int(np.ceil((duration + 1.0) * rate))
    out = np.zeros(n)
    for on, off, pitch, vel in notes:
        f0 = 440.0 * 2.0 ** ((pitch - 69) / 12.0)
        length = min(n - int(on * rate), int((off - on + 0.6) * rate))
        if length <= 0:
            continue
        t = np.arange(length) / rate
        amp = (vel / 127.0) ** 1.5
        tone = np.zeros(length)
        for h in range(1, 7):
            if f0 * h > rate / 2:
                break
            # Higher partials decay faster and are stronger in loud notes.
            tone += (
                (0.6 ** (h - 1))
                * (0.4 + 0.6 * vel / 127.0) ** (h - 1)
                * np.sin(2 * np.pi * f0 * h * t)
                * np.exp(-t * (1.2 + 0.8 * h) * (1.0 + pitch / 88.0))
            )
        env = np.minimum(1.0, t / 0.004)  # 4 ms attack
        held = t <= (off - on)
        env = env * np.where(held, 1.0, np.exp(-(t - (off - on)) / 0.08))  # damper after the note-off
        start = int(on * rate)
        out[start : start + length] += amp * tone * env
    return _normalized(out)


def _normalized(samples: np.ndarray, level: float = 0.8) -> np.ndarray:
    """``samples`` scaled so their peak is ``level`` (silence stays silent)."""
    peak = np.max(np.abs(samples)) if samples.size else 0.0
    return samples / peak * level if peak > 0 else samples


def write_wav(samples: np.ndarray, path: str | Path, rate: int = SAMPLE_RATE) -> None:
    """16-bit mono (1-D) or stereo ((n, 2)) WAV, written atomically."""
    data = np.clip(np.asarray(samples), -1.0, 1.0)
    channels = 1 if data.ndim == 1 else data.shape[1]
    pcm = (data * 32767).astype("<i2").tobytes()
    with atomic_open(path, "wb") as fh:
        with wave.open(fh, "wb") as w:
            w.setnchannels(channels)
            w.setsampwidth(2)
            w.setframerate(rate)
            w.writeframes(pcm)


def render_audio(recording, path: str | Path, soundfont: str | None = None, rate: int = SAMPLE_RATE) -> str:
    """Write the recording's notes as a WAV file, as they sound under its pedal; returns
    which synthesizer made it."""
    notes = recording.sounding()
    sf2 = soundfont or find_soundfont()
    if sf2 is not None:
        try:
            import fluidsynth  # noqa: F401, PLC0415  (optional: pyfluidsynth, pretty_midi's synthesizer)

            pm = pretty_midi.PrettyMIDI()
            inst = pretty_midi.Instrument(program=0)
            inst.notes = [pretty_midi.Note(velocity=v, pitch=p, start=a, end=b) for a, b, p, v in notes]
            pm.instruments.append(inst)
            write_wav(_normalized(pm.fluidsynth(fs=rate, sf2_path=sf2)), path, rate)
            return f"fluidsynth ({Path(sf2).name})"
        except (ImportError, OSError):
            pass
    write_wav(synthesize(notes, recording.duration, rate), path, rate)
    return "built-in synthesizer"


def render_video(
    scene,
    qpos: np.ndarray,
    fps: float,
    path: str | Path,
    width: int = 640,
    height: int = 480,
    progress: Callable[[], None] | None = None,
    sounding: Sequence[tuple[float, float, int, bool]] = (),
) -> None:
    """Encode an MP4 of the scene at each row of ``qpos`` (the recording's frames), the
    camera following the hands; each key lights while it sounds (``sounding``: onset, offset,
    pitch and whether it is a written note): WRITTEN_RGBA for a written note, WRONG_RGBA not."""
    try:
        import imageio.v2 as imageio  # noqa: PLC0415  (optional: pianohand[video])
    except ImportError:
        raise ModelNotFoundError("video needs imageio and imageio-ffmpeg: pip install 'pianohand[video]'") from None
    if qpos.ndim != 2 or qpos.shape[0] == 0:
        raise ConfigError("no frames to render: simulate with frames (simulate(..., frame_rate=30))")
    model = scene.model
    data = mujoco.MjData(model)
    try:
        renderer = mujoco.Renderer(model, height=height, width=width)
    except Exception as exc:  # no OpenGL context
        raise ModelNotFoundError(
            f"cannot render ({str(exc).splitlines()[0][:80]}): set MUJOCO_GL=egl on a machine without a display"
        ) from None
    cam = mujoco.MjvCamera()  # from the front right, looking down at the fingers (follows the mounts)
    cam.lookat[:] = [0.0, 0.06, 0.03]
    cam.azimuth, cam.elevation = 150.0, -35.0
    slides = [(scene.qpos_adr(h.mount_joints[0]), h.home[0]) for h in scene.hands]
    lights = KeyLights(scene, sounding)
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(f".{target.name}.tmp.mp4")
    try:
        with imageio.get_writer(str(tmp), fps=fps, codec="libx264", quality=7, macro_block_size=8) as writer:
            for k, q in enumerate(qpos):
                data.qpos[:] = q
                mujoco.mj_forward(model, data)
                xs = [data.qpos[adr] + home for adr, home in slides]
                cam.lookat[0] = (min(xs) + max(xs)) / 2 + 0.03
                cam.distance = 0.45 + 0.6 * (max(xs) - min(xs))
                lights.show(k / fps)
                renderer.update_scene(data, camera=cam)
                writer.append_data(renderer.render())
                if progress:
                    progress()
        os.replace(tmp, target)
    finally:
        lights.reset()
        renderer.close()
        if tmp.exists():
            tmp.unlink()


class KeyLights:
    """Colours the keys of a scene's model while they sound (and restores them); shown at
    times that only increase, it keeps only the keys sounding, so a frame costs as many
    steps as keys sound then, not as the piece has notes."""

    def __init__(self, scene, sounding: Sequence[tuple[float, float, int, bool]]):
        self.model = m = scene.model
        body = {n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, key_body_name(n)) for n in scene.keyboard.notes}
        self.geoms = {n: np.flatnonzero(m.geom_bodyid == b) for n, b in body.items()}
        self.rest = m.geom_rgba.copy()
        self.sounding = sorted(sounding)
        self._next = 0  # the first note not yet begun
        self._now: list[tuple[float, float, int, bool]] = []  # begun and not yet ended

    def show(self, t: float) -> None:
        """The keys sounding at ``t`` lit, the others as they are (``t`` no earlier than before)."""
        while self._next < len(self.sounding) and self.sounding[self._next][0] <= t:
            self._now.append(self.sounding[self._next])
            self._next += 1
        self._now = [s for s in self._now if t < s[1]]
        self.model.geom_rgba[:] = self.rest
        for _, _, pitch, written in self._now:
            self.model.geom_rgba[self.geoms.get(pitch, [])] = WRITTEN_RGBA if written else WRONG_RGBA

    def reset(self) -> None:
        self.model.geom_rgba[:] = self.rest

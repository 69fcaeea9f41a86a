"""The built wheel carries what pianohand needs at run time: installed outside the checkout,
it plays its default song from the files inside the package (importlib.resources)."""

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_an_installed_wheel_plays_the_default_song_from_its_own_files(tmp_path):
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps", "-q", "-w", str(tmp_path / "dist")],
        check=True,
    )
    [wheel] = (tmp_path / "dist").glob("pianohand-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    for hand in ("builtin", "menagerie"):
        assert f"pianohand/_assets/models/press_{hand}.pt" in names and f"pianohand/_assets/reach/{hand}.csv" in names
    assert "pianohand/_assets/songs/alle_meine_entchen.mid" in names
    # Installed beside this environment's dependencies, but not in it: nothing of the checkout is used.
    site = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(site), str(wheel)], check=True
    )
    env = {**os.environ, "PYTHONPATH": str(site), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    env.pop("PIANOHAND_MODELS", None)
    run = tmp_path / "run"
    run.mkdir()
    where = subprocess.run(
        [sys.executable, "-c", "import pianohand, pianohand.assets as a; print(pianohand.__file__); print(a.assets())"],
        cwd=run,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    assert all(Path(p).is_relative_to(site) for p in where)
    play = "import sys; from pianohand.cli import app; sys.argv = ['pianohand', 'play', '--practice', '1', '--out', 'o']; app()"
    subprocess.run([sys.executable, "-c", play], cwd=run, env=env, check=True, capture_output=True)
    report = json.loads((run / "o" / "report.json").read_text())
    assert report["metrics"]["note_f1_50ms"]["f1"] == 1.0
    assert Path(report["song"]).is_relative_to(site)

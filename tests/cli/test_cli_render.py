"""``lamarckctl render``: stills and videos of an individual of the store.

Rendering runs in a subprocess with ``MUJOCO_GL=egl`` (MuJoCo picks its GL back end once per
process), and is skipped where no EGL context can be made. The replay it draws is tested in
tests/sim/test_sim_playback.py.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from lamarckctl.cli.main import app

runner = CliRunner()

_PROBE = (
    "import mujoco; m = mujoco.MjModel.from_xml_string('<mujoco/>'); "
    "r = mujoco.Renderer(m, 16, 16); r.render(); r.close()"
)


@pytest.fixture(scope="module")
def egl_env():
    env = {**os.environ, "MUJOCO_GL": "egl"}
    probe = subprocess.run(
        [sys.executable, "-c", _PROBE], env=env, capture_output=True, timeout=120
    )
    if probe.returncode != 0:
        pytest.skip("no offscreen EGL context on this machine")
    return env


def _render(store_truth, env, *args):
    return subprocess.run(
        [sys.executable, "-m", "lamarckctl", "--db", str(store_truth.path), "render", *args],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_render_a_still_of_the_settled_body(store_truth, egl_env, tmp_path):
    out = tmp_path / "new" / "dir" / "robot.png"  # the directories are created
    res = _render(store_truth, egl_env, str(store_truth.viable_id), "-o", str(out),
                  "--width", "160", "--height", "120")  # fmt: skip
    assert res.returncode == 0, res.stderr
    from PIL import Image

    img = np.asarray(Image.open(out))
    assert img.shape == (120, 160, 3)
    assert img.std() > 5  # a scene, not a blank image
    # Again: the still exists, and is written over only with --force (refused before rendering).
    args = ["--db", str(store_truth.path), "render", str(store_truth.viable_id), "-o", str(out)]
    again = runner.invoke(app, args)
    assert again.exit_code == 2 and "exists; give --force" in again.stderr
    assert np.array_equal(np.asarray(Image.open(out)), img)


@pytest.mark.slow
def test_render_a_gif_of_the_best_controller(store_truth, egl_env, tmp_path):
    out = tmp_path / "walk.gif"
    res = _render(store_truth, egl_env, str(store_truth.viable_id), "--video", str(out),
                  "--width", "96", "--height", "64", "--fps", "50", "--seconds", "0.2")  # fmt: skip
    assert res.returncode == 0, res.stderr
    from PIL import Image

    gif = Image.open(out)
    assert gif.n_frames == 11  # the settled state and every 10 steps of 100
    assert "wrote 11 frames at 50 fps" in res.stderr


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["-o", "robot.bmp"], "use a .png or .jpg file name"),
        (["--video", "robot.avi"], "use a .mp4 or .gif file name"),
        (["--fps", "0", "--video", "a.gif"], "--fps: must be above 0 and at most 500"),
        (["--width", "5"], "--width: must be 16..4096 pixels, got 5"),
    ],
)
def test_render_rejects_bad_options(store_truth, args, message):
    res = runner.invoke(app, ["--db", str(store_truth.path), "render", "1", *args])
    assert res.exit_code == 2 and message in res.stderr


def test_render_video_of_an_individual_that_never_learned(store_truth):
    from lamarckctl.store.api import Store

    with Store.open(store_truth.path, readonly=True) as store:
        res = store.query("SELECT id FROM individual WHERE NOT viable LIMIT 1")
    (nonviable,) = res.rows[0]
    out = runner.invoke(
        app, ["--db", str(store_truth.path), "render", str(nonviable), "--video", "x.gif"]
    )
    assert out.exit_code == 2
    assert f"individual {nonviable} has no learned controller" in out.stderr


def test_render_unknown_individual_is_a_store_error(store_truth):
    res = runner.invoke(app, ["--db", str(store_truth.path), "render", "999999"])
    assert res.exit_code == 2 and "no individual with id 999999" in res.stderr
    assert not Path("individual-999999.png").exists()

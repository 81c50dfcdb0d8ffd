"""Replaying episodes (lamarckctl.sim.playback) and ``lamarckctl render``.

Replays are checked against the reference episode without any OpenGL. Rendering runs in a
subprocess with ``MUJOCO_GL=egl`` (MuJoCo picks its GL back end once per process), and is skipped
where no EGL context can be made.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from lamarckctl.body import example
from lamarckctl.brain.layout import n_params
from lamarckctl.cli.main import app
from lamarckctl.config import EpisodeSettings
from lamarckctl.sim.model import build_model
from lamarckctl.sim.playback import frame_every, play
from lamarckctl.sim.reference import reference_episode

runner = CliRunner()
SHORT = EpisodeSettings(settle_steps=60, active_steps=250, control_every=50)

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


def test_replay_ends_where_the_reference_episode_ends():
    body = example("spider")
    compiled = build_model(body)
    params = np.random.default_rng(4).normal(0, 0.5, n_params(body.n_hinges))
    ref = reference_episode(body, params, SHORT, compiled=compiled)
    frames = [f for f, _ in play(compiled, params, SHORT, every=100)]
    assert [f.step for f in frames] == [0, 100, 200, 250]
    assert frames[-1].displacement_m == ref.displacement[0]  # bit for bit: the same episode
    assert frames[0].displacement_m == 0.0


def test_replay_without_a_controller_holds_still():
    compiled = build_model(example("gecko"))
    frames = [f for f, _ in play(compiled, None, SHORT, every=250)]
    assert abs(frames[-1].displacement_m) < 1e-3


def test_frame_spacing():
    assert frame_every(20) == 25 and frame_every(1000) == 1
    with pytest.raises(ValueError, match="fps"):
        frame_every(0)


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


def test_body_mjcf_exports_an_individual_of_the_store(store_truth, tmp_path):
    import mujoco

    from lamarckctl.body import Body
    from lamarckctl.store.api import Store

    out = tmp_path / "robot.xml"
    res = runner.invoke(
        app,
        ["--db", str(store_truth.path), "body", "mjcf", "--individual",
         str(store_truth.viable_id), "-o", str(out)],
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    with Store.open(store_truth.path, readonly=True) as store:
        body = Body.from_json(store.get_individual(store_truth.viable_id).genotype)
    loaded = mujoco.MjModel.from_xml_path(str(out))
    assert loaded.nbody == build_model(body).model.nbody
    assert loaded.nu == body.n_hinges


def test_body_mjcf_needs_a_file_or_an_individual(store_truth):
    res = runner.invoke(app, ["--db", str(store_truth.path), "body", "mjcf"])
    assert res.exit_code == 2 and "give a body FILE or --individual ID" in res.stderr

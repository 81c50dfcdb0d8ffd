"""``lamarckctl render``: look at an evolved robot, as a still image or a video.

The still shows the body after the settle phase; the video replays the individual's best
controller for the active phase of its experiment's episode, exactly as it was scored. Rendering
is offscreen: on Linux ``MUJOCO_GL`` defaults to ``egl`` here (Mesa's software EGL works without
a GPU). GIFs are written with Pillow; MP4 needs the optional extra ``render`` (imageio-ffmpeg).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from lamarckctl.cli import checks
from lamarckctl.cli.options import FORCE
from lamarckctl.errors import ConfigError

if TYPE_CHECKING:
    import numpy as np

    from lamarckctl.body import Body
    from lamarckctl.config import EpisodeSettings

VIDEO_SUFFIXES = (".gif", ".mp4")
STILL_SUFFIXES = (".png", ".jpg", ".jpeg")
#: The most frames of one video (a GIF is held in memory while it is written: about 0.9 MB a
#: frame at 640x480).
MAX_FRAMES = 3000
#: The most video frames per simulated second: one per physics step (0.002 s).
MAX_FPS = 500.0
#: The longest video, in simulated seconds.
MAX_SECONDS = 3600.0


def _load(
    ctx: typer.Context, individual_id: int
) -> tuple[Body, np.ndarray | None, EpisodeSettings]:
    """The individual's body, best parameters and its experiment's episode settings."""
    from lamarckctl.body import Body
    from lamarckctl.cli.data import read_config
    from lamarckctl.cli.options import db_path
    from lamarckctl.store.api import Store

    with Store.open(db_path(ctx), readonly=True) as store:
        ind = store.get_individual(individual_id)
        run = store.get_run(ind.run_id)
        # A read: an experiment whose config today's rules refuse still shows its bodies.
        config = read_config(ctx, store.get_experiment(run.experiment_id))
        params = store.best_params(individual_id)
    return Body.from_json(ind.genotype), params, config.episode


def individual_body(ctx: typer.Context, individual_id: int) -> tuple[Body, float]:
    """An individual's body and its experiment's spawn clearance (for ``body mjcf``)."""
    body, _, settings = _load(ctx, individual_id)
    return body, settings.clearance_m


def _write_gif(frames: Iterator[np.ndarray], path: Path, fps: float) -> int:
    from PIL import Image

    images = [Image.fromarray(f) for f in frames]
    if not images:
        raise ConfigError("no frames to write; give a positive --seconds")
    images[0].save(
        path,
        save_all=True,
        append_images=images[1:],
        duration=round(1000 / fps),
        loop=0,
        optimize=False,
    )
    return len(images)


def _write_mp4(frames: Iterator[np.ndarray], path: Path, fps: float, size: tuple[int, int]) -> int:
    try:
        import imageio_ffmpeg
    except ImportError:
        raise ConfigError(
            "writing MP4 needs imageio-ffmpeg: pip install 'lamarckctl[render]', or write a .gif"
        ) from None
    writer = imageio_ffmpeg.write_frames(
        str(path), size, fps=fps, codec="libx264", pix_fmt_out="yuv420p", quality=7
    )
    writer.send(None)  # start the encoder
    n = 0
    try:
        for frame in frames:
            writer.send(frame)
            n += 1
    finally:
        writer.close()
    return n


def render(
    ctx: typer.Context,
    individual_id: int = typer.Argument(
        ..., metavar="ID", help="The individual's id in the store.", callback=checks.store_id
    ),
    output: Path | None = typer.Option(
        None,
        "--output",
        "-o",
        help="Still image (.png or .jpg) of the settled body; default without --video: "
        "individual-ID.png.",
        show_default=False,
    ),
    video: Path | None = typer.Option(
        None,
        "--video",
        help="Video of the best controller walking (.mp4 or .gif).",
        show_default=False,
    ),
    fps: float = typer.Option(
        20.0,
        "--fps",
        help=f"Video frames per simulated second (at most {MAX_FPS:g}).",
        callback=checks.bounded_float(0, MAX_FPS, "frames a second"),
    ),
    seconds: float | None = typer.Option(
        None,
        "--seconds",
        help="Video length in simulated seconds; default: the active phase.",
        callback=checks.bounded_float(0, MAX_SECONDS, "seconds"),
        show_default=False,
    ),
    width: int = typer.Option(
        640, "--width", help="Image width in pixels.", callback=checks.bounded(16, 4096, "pixels")
    ),
    height: int = typer.Option(
        480, "--height", help="Image height in pixels.", callback=checks.bounded(16, 4096, "pixels")
    ),
    force: bool = FORCE,
) -> None:
    """Render an individual: a still of its settled body, or a video of it walking."""
    if output is None and video is None:
        output = Path(f"individual-{individual_id}.png")
    if output is not None and output.suffix.lower() not in STILL_SUFFIXES:
        raise ConfigError(f"--output {output}: use a .png or .jpg file name")
    if video is not None and video.suffix.lower() not in VIDEO_SUFFIXES:
        raise ConfigError(f"--video {video}: use a .mp4 or .gif file name")
    if sys.platform.startswith("linux"):
        # Before mujoco is imported: a headless Linux machine has no display for GLFW. (MuJoCo
        # accepts egl only on Linux; elsewhere its default back end renders offscreen.)
        os.environ.setdefault("MUJOCO_GL", "egl")
    from PIL import Image

    from lamarckctl.cli.console import err, out
    from lamarckctl.sim.model import TIMESTEP_S, build_model
    from lamarckctl.sim.playback import Camera, frame_every, play, render_frames

    body, params, settings = _load(ctx, individual_id)
    if video is not None and params is None:
        raise ConfigError(
            f"individual {individual_id} has no learned controller in this store (non-viable, "
            "failed, or imported from an export); render a still with -o instead"
        )
    if video is not None:
        n_steps = settings.active_steps if seconds is None else round(seconds / TIMESTEP_S)
        n_frames = min(n_steps, settings.active_steps) // frame_every(fps) + 1
        if n_frames > MAX_FRAMES:
            raise ConfigError(
                f"--fps/--seconds: the video would have {n_frames} frames; at most {MAX_FRAMES} "
                "(lower --fps or --seconds)"
            )
    for path, option in ((output, "--output"), (video, "--video")):
        if path is not None:
            checks.output_file(path, option, force)
    compiled = build_model(body, settings.clearance_m)
    camera = Camera(width=width, height=height)
    if output is not None:
        stills = render_frames(compiled, play(compiled, None, settings, max_steps=0), camera)
        _, image = next(stills)
        stills.close()  # frees the GL context now
        Image.fromarray(image).save(output)
        out.print(str(output), markup=False)
    if video is not None:
        every = frame_every(fps)
        steps = None if seconds is None else max(1, round(seconds / TIMESTEP_S))
        states = play(compiled, params, settings, every=every, max_steps=steps)
        frames = (img for _, img in render_frames(compiled, states, camera))
        real_fps = 1.0 / (every * TIMESTEP_S)
        if video.suffix.lower() == ".gif":
            n = _write_gif(frames, video, real_fps)
        else:
            n = _write_mp4(frames, video, real_fps, (width, height))
        err.print(f"wrote {n} frames at {real_fps:g} fps", markup=False)
        out.print(str(video), markup=False)

"""Recording, saving and showing episodes.

>>> import fastgym
>>> from fastgym import video
>>> env = fastgym.make("Blackjack-v1", render_mode="rgb_array")
>>> frames = video.record_episode(env, seed=0)            # a list of RGB frames
>>> video.save_episode(frames, "blackjack.gif")          # doctest: +SKIP
>>> video.show_episode(frames)                           # in a notebook  # doctest: +SKIP

Files need ``imageio`` and ``imageio-ffmpeg`` (``pip install "fastgym[video]"``); the
notebook objects need IPython (``pip install "fastgym[notebook]"``). Gymnasium's own
``RecordVideo`` and ``HumanRendering`` wrappers work on fastgym's envs too.
"""

from __future__ import annotations

import base64
import os
import struct
import tempfile
import zlib
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["Frames", "record_episode", "save_episode", "show_frame", "show_episode"]

#: The frame rate used when neither the caller nor the frames say one.
DEFAULT_FPS = 30

_VIDEO_EXTRA = 'pip install "fastgym[video]"'
_NOTEBOOK_EXTRA = 'pip install "fastgym[notebook]"'


class Frames(list):
    """A list of ``(height, width, 3)`` uint8 frames, with the frame rate they were recorded
    for (``fps``: the env's ``render_fps``, or None). ``save_episode`` and ``show_episode``
    play them at that rate unless told another."""

    def __init__(self, frames: Iterable[np.ndarray] = (), fps: float | None = None):
        super().__init__(frames)
        self.fps = fps


# ----------------------------------------------------------------------------- recording
def _fps_of(env: Any) -> float | None:
    metadata = getattr(env, "metadata", None) or {}
    return metadata.get("render_fps") or metadata.get("video.frames_per_second")


def _chooser(env: Any, policy: Any) -> Callable[[Any], Any]:
    if policy is None:
        return lambda obs: env.action_space.sample()
    if isinstance(policy, Mapping):
        return lambda obs: policy[obs]
    if callable(policy):
        return policy
    raise TypeError(f"policy must be None (random actions), a callable obs -> action or a dict; got {policy!r}")


def record_episode(
    env: Any,
    policy: Callable[[Any], Any] | Mapping | None = None,
    seed: int | None = None,
    max_steps: int | None = None,
) -> Frames:
    """Plays one episode and returns its frames: the first after ``reset``, then one per step.

    Args:
        env: an env made with ``render_mode="rgb_array"`` (``fastgym.make(id,
            render_mode="rgb_array")``), or a ``fastgym.legacy`` env (rendered with
            ``mode="rgb_array"``).
        policy: the action for each observation: a callable ``obs -> action``, a dict, or
            None for random actions (``env.action_space.sample()``).
        seed: seeds the episode (``env.reset(seed=seed)``) and, with random actions, the
            action space, so the same seed records the same episode.
        max_steps: stop after this many steps even if the episode goes on.

    Returns:
        :class:`Frames`, a list of ``(height, width, 3)`` uint8 arrays with ``fps`` set to
        the env's ``render_fps``.
    """
    if max_steps is not None and (isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 0):
        raise ValueError(f"max_steps must be a non-negative int or None, got {max_steps!r}")
    legacy = getattr(env, "_legacy_api", False)
    if legacy:

        def render():
            return env.render(mode="rgb_array")

        if seed is not None:
            env.seed(seed)
        obs = env.reset()
    else:
        mode = getattr(env, "render_mode", None)
        if mode != "rgb_array":
            name = getattr(getattr(env, "spec", None), "id", None) or "<id>"
            raise ValueError(
                f'record_episode needs an env made with render_mode="rgb_array", got render_mode={mode!r}: '
                f'use fastgym.make({name!r}, render_mode="rgb_array")'
            )
        render = env.render
        obs, _ = env.reset(seed=seed)
    if policy is None and seed is not None:
        env.action_space.seed(seed)
    choose = _chooser(env, policy)
    frames = Frames([_check_frame(render(), 0)], fps=_fps_of(env))
    steps = 0
    while max_steps is None or steps < max_steps:
        if legacy:
            obs, _reward, done, _info = env.step(choose(obs))
        else:
            obs, _reward, terminated, truncated, _info = env.step(choose(obs))
            done = terminated or truncated
        steps += 1
        frames.append(_check_frame(render(), steps))
        if done:
            break
    return frames


# ----------------------------------------------------------------------------- frames
def _check_frame(frame: Any, index: int) -> np.ndarray:
    if frame is None:
        raise ValueError(f"frame {index} is None: the env did not render an RGB array")
    array = np.asarray(frame)
    if array.ndim != 3 or array.shape[2] not in (3, 4) or array.dtype != np.uint8:
        raise ValueError(
            f"frame {index} must be a (height, width, 3) uint8 RGB array, got shape {array.shape} "
            f"and dtype {array.dtype}"
        )
    return array[:, :, :3]


def _as_frames(frames_or_env: Any, fps: float | None, record: dict) -> tuple[np.ndarray, float]:
    """The frames as one ``(n, height, width, 3)`` array, and the frame rate to play them at."""
    if hasattr(frames_or_env, "step") and hasattr(frames_or_env, "reset"):
        frames = record_episode(frames_or_env, **record)
    else:
        if record:
            raise TypeError(f"{sorted(record)} are for recording an env, not for frames")
        if isinstance(frames_or_env, np.ndarray) and frames_or_env.ndim == 3:
            raise ValueError("got one frame: pass a list of frames (show_frame shows one)")
        frames = frames_or_env
    checked = [_check_frame(f, i) for i, f in enumerate(frames)]
    if not checked:
        raise ValueError("no frames to save")
    shapes = {f.shape for f in checked}
    if len(shapes) > 1:
        raise ValueError(f"all frames must have the same size, got {sorted(shapes)}")
    rate = fps if fps is not None else (getattr(frames, "fps", None) or DEFAULT_FPS)
    if not rate > 0:
        raise ValueError(f"fps must be positive, got {rate!r}")
    return np.stack(checked), float(rate)


def _even(stack: np.ndarray) -> np.ndarray:
    """Pads an odd height or width by repeating the last row or column: H.264 in yuv420p
    needs even sizes."""
    _, h, w, _ = stack.shape
    if h % 2 or w % 2:
        stack = np.pad(stack, ((0, 0), (0, h % 2), (0, w % 2), (0, 0)), mode="edge")
    return stack


# ----------------------------------------------------------------------------- encoding
def _imageio():
    try:
        import imageio.v3 as iio
    except ImportError as e:
        raise ImportError(f"saving episodes needs imageio: {_VIDEO_EXTRA}") from e
    return iio


def _gif_bytes(stack: np.ndarray, fps: float) -> bytes:
    iio = _imageio()
    return iio.imwrite("<bytes>", stack, extension=".gif", duration=1000.0 / fps, loop=0)


def _write_mp4(stack: np.ndarray, path: Path, fps: float) -> None:
    try:
        import imageio_ffmpeg
    except ImportError as e:
        raise ImportError(f"saving MP4 needs imageio-ffmpeg: {_VIDEO_EXTRA}") from e
    stack = _even(stack)
    _, h, w, _ = stack.shape
    writer = imageio_ffmpeg.write_frames(
        str(path),
        (w, h),
        fps=fps,
        codec="libx264",
        pix_fmt_out="yuv420p",
        macro_block_size=1,
        quality=8,
        ffmpeg_log_level="error",
    )
    writer.send(None)  # start ffmpeg
    try:
        for frame in stack:
            writer.send(np.ascontiguousarray(frame))
    finally:
        writer.close()


def _mp4_bytes(stack: np.ndarray, fps: float) -> bytes:
    handle, name = tempfile.mkstemp(suffix=".mp4")
    os.close(handle)
    try:
        _write_mp4(stack, Path(name), fps)
        return Path(name).read_bytes()
    finally:
        os.unlink(name)


def _png_bytes(frame: np.ndarray) -> bytes:
    """A PNG of one RGB frame (no dependency: zlib and the PNG layout)."""
    h, w, c = frame.shape
    rows = np.concatenate([np.zeros((h, 1), np.uint8), np.ascontiguousarray(frame).reshape(h, w * c)], axis=1)

    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)  # 8-bit RGB, no interlace
    pixels = zlib.compress(rows.tobytes(), 6)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", pixels) + chunk(b"IEND", b"")


# ----------------------------------------------------------------------------- files
def save_episode(
    frames_or_env: Any,
    path: str | os.PathLike,
    fps: float | None = None,
    *,
    policy: Callable[[Any], Any] | Mapping | None = None,
    seed: int | None = None,
    max_steps: int | None = None,
) -> Path:
    """Saves an episode as a GIF or an MP4 (H.264), chosen by the extension of ``path``.

    Args:
        frames_or_env: frames (a list of ``(height, width, 3)`` uint8 arrays, e.g. from
            :func:`record_episode`), or an env to record one episode of first
            (``policy``, ``seed`` and ``max_steps`` are :func:`record_episode`'s).
        path: where to write; ``.gif`` or ``.mp4``.
        fps: frames per second; by default the frames' own ``fps`` (the env's
            ``render_fps``), else 30.

    Returns:
        The path written.

    Notes:
        A GIF stores times in hundredths of a second, and Pillow merges identical
        consecutive frames into one longer frame. An MP4 of odd height or width is padded
        by one row or column (H.264 needs even sizes).
    """
    record = {k: v for k, v in (("policy", policy), ("seed", seed), ("max_steps", max_steps)) if v is not None}
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"save_episode writes .gif or .mp4 files, not {path.name!r}")
    stack, rate = _as_frames(frames_or_env, fps, record)
    if suffix == ".gif":
        path.write_bytes(_gif_bytes(stack, rate))
    else:
        _imageio()  # the same error message when imageio itself is missing
        _write_mp4(stack, path, rate)
    return path


# ----------------------------------------------------------------------------- notebooks
def _ipython_display():
    try:
        import IPython.display as display
    except ImportError as e:
        raise ImportError(f"showing frames in a notebook needs IPython: {_NOTEBOOK_EXTRA}") from e
    return display


def show_frame(frame: np.ndarray):
    """One frame as an inline PNG image (an ``IPython.display.Image``, MIME ``image/png``).

    >>> show_frame(env.render())  # the last expression of a notebook cell  # doctest: +SKIP
    """
    display = _ipython_display()
    return display.Image(data=_png_bytes(_check_frame(frame, 0)), format="png")


def show_episode(
    frames_or_env: Any,
    fps: float | None = None,
    *,
    format: str = "mp4",
    policy: Callable[[Any], Any] | Mapping | None = None,
    seed: int | None = None,
    max_steps: int | None = None,
):
    """An episode as an inline animation for a notebook.

    Args:
        frames_or_env: frames, or an env to record one episode of (see :func:`save_episode`).
        fps: frames per second (by default the frames' own, else 30).
        format: ``"mp4"``: an HTML5 ``<video>`` with controls, looping (an
            ``IPython.display.HTML``, MIME ``text/html``); ``"gif"``: an animated image
            (an ``IPython.display.Image``, MIME ``image/gif``), which also shows where HTML
            video does not, such as rendered notebooks on GitHub.
    """
    if format not in ("mp4", "gif"):
        raise ValueError(f'format must be "mp4" or "gif", got {format!r}')
    display = _ipython_display()
    record = {k: v for k, v in (("policy", policy), ("seed", seed), ("max_steps", max_steps)) if v is not None}
    stack, rate = _as_frames(frames_or_env, fps, record)
    if format == "gif":
        return display.Image(data=_gif_bytes(stack, rate), format="gif")
    _imageio()
    data = base64.b64encode(_mp4_bytes(stack, rate)).decode("ascii")
    _, h, w, _ = stack.shape
    return display.HTML(
        f'<video width="{w}" height="{h}" controls autoplay loop muted playsinline>'
        f'<source src="data:video/mp4;base64,{data}" type="video/mp4">'
        "Your browser does not play HTML5 video.</video>"
    )

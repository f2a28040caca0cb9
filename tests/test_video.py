"""fastgym.video: recording, GIF/MP4 files, notebook display objects, and Gymnasium's own
video and window wrappers on fastgym's envs."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import base64
import re
import sys

import numpy as np
import pytest

import fastgym
import fastgym.legacy
from fastgym import video

iio = pytest.importorskip("imageio.v3")
iio_v2 = pytest.importorskip("imageio.v2")
pytest.importorskip("imageio_ffmpeg")

BLACKJACK_FRAME = (376, 384, 3)


def blackjack():
    return fastgym.make("Blackjack-v1", render_mode="rgb_array")


def synthetic_frames(n=6, height=40, width=50):
    """``n`` frames, each different from the one before, in a few flat colours (which a GIF
    palette keeps exactly)."""
    frames = []
    for i in range(n):
        frame = np.zeros((height, width, 3), np.uint8)
        frame[:, : (i + 1) * width // n] = (255, 0, 0) if i % 2 else (0, 0, 255)
        frame[height // 2 :, :, 1] = 255
        frames.append(frame)
    return frames


def mp4_frames(path):
    reader = iio_v2.get_reader(path, format="FFMPEG")
    try:
        return [np.asarray(f) for f in reader], reader.get_meta_data()
    finally:
        reader.close()


def mime(display_object, kind: str) -> bytes:
    """The bytes a notebook gets for ``kind`` from an IPython display object (IPython sends
    binary data base64-encoded)."""
    data, _ = display_object._repr_mimebundle_(None, None)
    assert list(data) == [kind]
    value = data[kind]
    return base64.b64decode(value) if isinstance(value, str) else value


def runs(frames) -> int:
    """How many runs of identical consecutive frames: the frames a GIF keeps."""
    return 1 + sum(not np.array_equal(a, b) for a, b in zip(frames, frames[1:]))


# ----------------------------------------------------------------------------- recording
def test_record_episode_is_one_seeded_episode():
    env = blackjack()
    frames = video.record_episode(env, seed=3)
    assert isinstance(frames, list) and isinstance(frames, video.Frames)
    assert frames.fps == 4 and len(frames) >= 2
    assert all(f.shape == BLACKJACK_FRAME and f.dtype == np.uint8 for f in frames)
    again = video.record_episode(blackjack(), seed=3)
    assert len(again) == len(frames) and all(np.array_equal(a, b) for a, b in zip(frames, again))
    # The first frame is the dealt table.
    ref = blackjack()
    ref.reset(seed=3)
    np.testing.assert_array_equal(frames[0], ref.render())


def test_record_episode_follows_the_policy_and_max_steps():
    env = blackjack()
    stick = video.record_episode(env, policy=lambda obs: 0, seed=0)
    assert len(stick) == 2  # reset, stick
    by_dict = video.record_episode(env, policy={obs: 0 for obs in [env.reset(seed=0)[0]]}, seed=0)
    assert len(by_dict) == 2
    always_hit = video.record_episode(env, policy=lambda obs: 1, seed=0, max_steps=1)
    assert len(always_hit) == 2
    assert len(video.record_episode(env, seed=0, max_steps=0)) == 1


def test_record_episode_on_a_legacy_env():
    env = fastgym.legacy.make("Blackjack-v0")
    frames = video.record_episode(env, policy=lambda obs: 0, seed=5)
    ref = blackjack()
    ref.reset(seed=5)
    np.testing.assert_array_equal(frames[0], ref.render())
    assert len(frames) == 2 and frames.fps == 4


def test_record_episode_needs_rgb_array():
    with pytest.raises(ValueError, match='render_mode="rgb_array"'):
        video.record_episode(fastgym.make("Blackjack-v1"))
    with pytest.raises(TypeError, match="policy"):
        video.record_episode(blackjack(), policy=3)


# ----------------------------------------------------------------------------- files
def test_gif_reads_back(tmp_path):
    frames = synthetic_frames()
    path = video.save_episode(frames, tmp_path / "episode.gif", fps=5)
    assert path == tmp_path / "episode.gif"
    back = iio.imread(path, index=None)
    assert back.shape == (6, 40, 50, 3)
    np.testing.assert_array_equal(back, np.stack(frames))
    assert [iio.immeta(path, index=i)["duration"] for i in range(6)] == [200] * 6
    assert iio.immeta(path, index=0)["loop"] == 0


def test_gif_of_an_episode_keeps_its_length(tmp_path):
    frames = video.record_episode(blackjack(), seed=0)
    path = video.save_episode(frames, tmp_path / "blackjack.gif")
    back = iio.imread(path, index=None)
    # Identical consecutive frames (a stick shows the same table) merge into a longer one.
    assert back.shape == (runs(frames), *BLACKJACK_FRAME)
    durations = [iio.immeta(path, index=i)["duration"] for i in range(back.shape[0])]
    assert sum(durations) == len(frames) * 250  # 4 fps, the env's render_fps


def test_mp4_reads_back(tmp_path):
    frames = video.record_episode(blackjack(), seed=1)
    path = video.save_episode(frames, tmp_path / "blackjack.mp4")
    back, meta = mp4_frames(path)
    assert len(back) == len(frames)
    assert meta["size"] == (BLACKJACK_FRAME[1], BLACKJACK_FRAME[0]) and meta["fps"] == 4.0
    assert all(b.shape == BLACKJACK_FRAME for b in back)
    for a, b in zip(frames, back):  # lossy, but close
        assert np.abs(a.astype(int) - b.astype(int)).mean() < 4


def test_mp4_of_odd_size_is_padded(tmp_path):
    frames = synthetic_frames(n=3, height=31, width=45)
    back, meta = mp4_frames(video.save_episode(frames, tmp_path / "odd.mp4", fps=10))
    assert len(back) == 3 and meta["size"] == (46, 32) and meta["fps"] == 10.0


def test_save_episode_records_an_env(tmp_path):
    path = video.save_episode(blackjack(), tmp_path / "from_env.gif", seed=2, policy=lambda obs: 0)
    assert iio.imread(path, index=None).shape[0] in (1, 2)  # reset + stick, perhaps merged
    expected = video.record_episode(blackjack(), seed=2, policy=lambda obs: 0)
    np.testing.assert_array_equal(iio.imread(path, index=0)[..., :3], expected[0])


def test_save_episode_checks_its_arguments(tmp_path):
    with pytest.raises(ValueError, match=r"\.gif or \.mp4"):
        video.save_episode(synthetic_frames(), tmp_path / "episode.avi")
    with pytest.raises(ValueError, match="same size"):
        video.save_episode([np.zeros((4, 4, 3), np.uint8), np.zeros((4, 6, 3), np.uint8)], tmp_path / "x.gif")
    with pytest.raises(ValueError, match="uint8"):
        video.save_episode([np.zeros((4, 4, 3))], tmp_path / "x.gif")
    with pytest.raises(ValueError, match="no frames"):
        video.save_episode([], tmp_path / "x.gif")
    with pytest.raises(ValueError, match="one frame"):
        video.save_episode(np.zeros((4, 4, 3), np.uint8), tmp_path / "x.gif")
    with pytest.raises(TypeError, match="recording an env"):
        video.save_episode(synthetic_frames(), tmp_path / "x.gif", seed=0)


def test_missing_imageio_names_the_extra(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "imageio", None)
    monkeypatch.setitem(sys.modules, "imageio.v3", None)
    with pytest.raises(ImportError, match=re.escape('pip install "fastgym[video]"')):
        video.save_episode(synthetic_frames(), tmp_path / "x.gif")
    with pytest.raises(ImportError, match=re.escape('pip install "fastgym[video]"')):
        video.save_episode(synthetic_frames(), tmp_path / "x.mp4")


# ----------------------------------------------------------------------------- notebooks
def test_show_frame_is_an_inline_png():
    env = blackjack()
    env.reset(seed=0)
    frame = env.render()
    image = video.show_frame(frame)
    png = mime(image, "image/png")
    assert png.startswith(b"\x89PNG\r\n\x1a\n")
    np.testing.assert_array_equal(iio.imread(png, extension=".png"), frame)  # lossless


def test_show_episode_mp4_is_an_html_video(tmp_path):
    frames = video.record_episode(blackjack(), seed=4)
    html = video.show_episode(frames)
    markup = html._repr_html_()  # MIME text/html
    assert markup.startswith("<video") and "controls" in markup and "loop" in markup
    encoded = re.search(r'src="data:video/mp4;base64,([A-Za-z0-9+/=]+)"', markup).group(1)
    path = tmp_path / "shown.mp4"
    path.write_bytes(base64.b64decode(encoded))
    back, meta = mp4_frames(path)
    assert len(back) == len(frames) and meta["fps"] == 4.0


def test_show_episode_gif_is_an_inline_image():
    frames = synthetic_frames()
    image = video.show_episode(frames, fps=10, format="gif")
    back = iio.imread(mime(image, "image/gif"), extension=".gif", index=None)
    np.testing.assert_array_equal(back, np.stack(frames))
    with pytest.raises(ValueError, match="format"):
        video.show_episode(frames, format="webm")


def test_show_episode_records_an_env():
    image = video.show_episode(blackjack(), format="gif", seed=0, policy=lambda obs: 0)
    assert mime(image, "image/gif").startswith(b"GIF89a")


def test_missing_ipython_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "IPython", None)
    monkeypatch.setitem(sys.modules, "IPython.display", None)
    with pytest.raises(ImportError, match=re.escape('pip install "fastgym[notebook]"')):
        video.show_frame(np.zeros((2, 2, 3), np.uint8))


# ----------------------------------------------------------------------------- Gymnasium's wrappers
def test_gymnasium_record_video_on_blackjack(tmp_path):
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    folder = tmp_path / "videos"
    env = RecordVideo(blackjack(), video_folder=str(folder), episode_trigger=lambda e: True, disable_logger=True)
    lengths = []
    for seed in (0, 1):
        env.reset(seed=seed)
        steps, done = 0, False
        while not done:
            _, _, terminated, truncated, _ = env.step(1 if steps == 0 else 0)
            steps += 1
            done = terminated or truncated
        lengths.append(steps + 1)
    env.close()
    files = sorted(folder.glob("*.mp4"))
    assert len(files) == 2
    for path, n in zip(files, lengths):
        back, meta = mp4_frames(path)
        assert len(back) == n and back[0].shape == BLACKJACK_FRAME and meta["fps"] == 4.0


def test_gymnasium_human_rendering_on_blackjack():
    pygame = pytest.importorskip("pygame")
    from gymnasium.wrappers import HumanRendering

    env = HumanRendering(blackjack())
    assert env.render_mode == "human"
    env.reset(seed=0)
    env.step(0)
    assert env.window is not None
    env.close()
    assert not pygame.display.get_init()


def test_classic_control_episode_to_mp4(tmp_path):
    try:
        env = fastgym.make("CartPole-v1", render_mode="rgb_array")
        env.reset(seed=0)
    except Exception as e:  # noqa: BLE001
        pytest.skip(f"fastgym's CartPole-v1 is not available yet ({type(e).__name__}: {e})")
    frames = video.record_episode(env, seed=0, max_steps=20)
    assert frames.fps == 50 and 2 <= len(frames) <= 21 and frames[0].shape == (400, 600, 3)
    back, meta = mp4_frames(video.save_episode(frames, tmp_path / "cartpole.mp4"))
    assert len(back) == len(frames) and meta["size"] == (600, 400) and meta["fps"] == 50.0


@pytest.mark.parametrize("env_id", ["CartPole-v1", "Pendulum-v1"])
def test_gymnasium_record_video_and_human_rendering_on_classic_control(env_id, tmp_path):
    pytest.importorskip("pygame")
    from gymnasium.wrappers import HumanRendering, RecordVideo

    import fastgym

    folder = tmp_path / "videos"
    env = RecordVideo(
        fastgym.make(env_id, render_mode="rgb_array"),
        video_folder=str(folder),
        episode_trigger=lambda e: True,
        disable_logger=True,
    )
    env.reset(seed=0)
    env.action_space.seed(0)
    steps = 0
    while steps < 10:
        steps += 1
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            break
    assert len(env.recorded_frames) == steps + 1
    assert env.recorded_frames[0].shape == env.render().shape
    env.close()
    files = list(folder.glob("*.mp4"))
    assert len(files) == 1
    frames, _ = mp4_frames(files[0])
    assert len(frames) >= steps  # the encoder may merge the last frame at high frame rates
    shown = HumanRendering(fastgym.make(env_id, render_mode="rgb_array"))
    shown.reset(seed=0)
    shown.step(shown.action_space.sample())
    shown.close()

"""fastgym.atari: ale-py's Atari games behind fastgym.make, exactly as gymnasium.make plays them."""

from __future__ import annotations

import functools
import importlib.util
import pickle
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import fastgym
import fastgym.legacy
from fastgym import atari, registration
from fastgym.error import BadKeyword, InvalidAction, UnknownEnv

HAVE_ALE = importlib.util.find_spec("ale_py") is not None
needs_ale = pytest.mark.skipif(not HAVE_ALE, reason='ale-py is not installed (pip install "fastgym[atari]")')
needs_cv2 = pytest.mark.skipif(
    importlib.util.find_spec("cv2") is None, reason='AtariPreprocessing needs opencv (pip install "fastgym[atari]")'
)
if HAVE_ALE:
    import ale_py  # noqa: F401  (registers ale-py's ids with Gymnasium)

STEPS = 300


def play(env, seed: int, steps: int = STEPS):
    """A seeded episode with seeded random actions: frames, rewards, flags and infos."""
    obs, info = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    frames, rewards, flags, infos = [obs], [], [], [info]
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(int(rng.integers(env.action_space.n)))
        frames.append(obs)
        rewards.append(reward)
        flags.append((terminated, truncated))
        infos.append(info)
        if terminated or truncated:
            obs, info = env.reset()
            frames.append(obs)
    return np.stack(frames), rewards, flags, infos


def assert_same_episode(a, b):
    np.testing.assert_array_equal(a[0], b[0])
    assert a[1:] == b[1:]


# ----------------------------------------------------------------------------- parity
@needs_ale
@pytest.mark.filterwarnings("ignore:.*is out of date")
@pytest.mark.parametrize(
    "id, kwargs",
    [
        ("ALE/Pong-v5", {}),
        ("ALE/Breakout-v5", {"obs_type": "grayscale"}),
        ("Breakout-v4", {}),  # stochastic frameskip (2, 5)
        ("PongNoFrameskip-v0", {"obs_type": "ram"}),
    ],
)
def test_seeded_episode_equals_ale_py_through_gymnasium(id, kwargs):
    ours = fastgym.make(id, **kwargs)
    if not id.startswith("ALE/"):
        # The Gym-era ids keep Gym 0.21's limits, where ale-py now has its own.
        kwargs = {**kwargs, "max_num_frames_per_episode": None, "max_episode_steps": ours.spec.max_episode_steps}
    theirs = gym.make(id, **kwargs)
    assert isinstance(ours.unwrapped, ale_py.env.AtariEnv)
    assert_same_episode(play(ours, seed=7), play(theirs, seed=7))
    ours.close()
    theirs.close()


@needs_ale
def test_every_ale_py_id_and_setting_is_registered():
    ale_specs = {k: s for k, s in gym.registry.items() if s.entry_point == "ale_py.env:AtariEnv"}
    assert len(ale_specs) > 300
    for key, theirs in ale_specs.items():
        ours = fastgym.spec(key)
        if key.startswith("ALE/"):
            assert ours.kwargs == theirs.kwargs, key
            assert ours.max_episode_steps == theirs.max_episode_steps, key
        else:  # a Gym-era id: the same game and keywords, with Gym 0.21's limits
            expected = {
                "obs_type": "rgb",
                **{k: v for k, v in theirs.kwargs.items() if k != "max_num_frames_per_episode"},
            }
            assert ours.kwargs == expected, key
            assert ours.max_episode_steps in (10_000, 100_000, 300_000, 400_000), key
    assert fastgym.spec("ALE/Pong-v5").vector_entry_point == "ale_py.vector_env:AtariVectorEnv"


@needs_ale
@pytest.mark.slow
def test_registering_the_atari_ids_overrides_none_twice():
    """ale-py registers the Gym-era ids too; fastgym registers each of its own once (in a
    fresh process, since registering happens once per process)."""
    script = (
        "import warnings\n"
        "with warnings.catch_warnings(record=True) as caught:\n"
        "    warnings.simplefilter('always')\n"
        "    import fastgym\n"
        "    fastgym.atari.register_envs()\n"
        "print(sum('Overriding environment' in str(w.message) for w in caught), 'Pong-v4' in fastgym.registry)\n"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True).stdout.split()
    assert out[-2:] == ["0", "True"]


@needs_ale
def test_keywords_pass_through_and_typos_are_suggested():
    env = fastgym.make(
        "ALE/Breakout-v5",
        obs_type="ram",
        frameskip=2,
        repeat_action_probability=0.0,
        full_action_space=True,
        mode=4,
        difficulty=1,
        max_num_frames_per_episode=100,
        render_mode="rgb_array",
    )
    base = env.unwrapped
    assert env.observation_space.shape == (128,)
    assert env.action_space.n == 18
    assert base._frameskip == 2 and base._game_mode == 4 and base._game_difficulty == 1
    assert base.ale.getFloat("repeat_action_probability") == 0.0
    env.reset(seed=0)
    assert env.render().shape == (210, 160, 3)
    with pytest.raises(BadKeyword, match="Did you mean 'frameskip'"):
        fastgym.make("ALE/Pong-v5", frame_skip=4)
    with pytest.raises(UnknownEnv, match="ALE/Pong-v5"):
        fastgym.make("ALE/Pongg-v5")


# ----------------------------------------------------------------------------- old ids
HISTORICAL = [
    # id, frameskip, repeat_action_probability, max_episode_steps, max_num_frames_per_episode, obs_type
    # Gym 0.21's settings, also for the ids ale-py 0.12 registers with newer limits
    ("Pong-v0", (2, 5), 0.25, 10_000, None, "rgb"),
    ("Pong-v4", (2, 5), 0.0, 100_000, None, "rgb"),
    ("PongNoFrameskip-v0", 1, 0.25, 400_000, None, "rgb"),
    ("PongNoFrameskip-v4", 1, 0.0, 400_000, None, "rgb"),
    ("SpaceInvadersNoFrameskip-v4", 1, 0.0, 300_000, None, "rgb"),
    ("PongDeterministic-v4", 4, 0.0, 100_000, None, "rgb"),
    ("PongDeterministic-v0", 4, 0.25, 100_000, None, "rgb"),
    ("SpaceInvadersDeterministic-v4", 3, 0.0, 100_000, None, "rgb"),
    ("Pong-ram-v0", (2, 5), 0.25, 10_000, None, "ram"),
    ("Breakout-ram-v4", (2, 5), 0.0, 100_000, None, "ram"),
    ("Pong-ramNoFrameskip-v4", 1, 0.0, 400_000, None, "ram"),
    ("SpaceInvaders-ramNoFrameskip-v0", 1, 0.25, 300_000, None, "ram"),
    ("ALE/Pong-ram-v5", 4, 0.25, None, 108_000, "ram"),  # ale-py's settings
    ("ALE/Pong-v5", 4, 0.25, None, 108_000, "rgb"),
]


@needs_ale
@pytest.mark.parametrize("id, frameskip, sticky, max_steps, max_frames, obs_type", HISTORICAL)
def test_old_ids_keep_their_settings(id, frameskip, sticky, max_steps, max_frames, obs_type):
    env = fastgym.make(id)
    base = env.unwrapped
    assert base._frameskip == frameskip
    assert base.ale.getFloat("repeat_action_probability") == pytest.approx(sticky)
    assert env.spec.max_episode_steps == max_steps
    assert base.ale.getInt("max_num_frames_per_episode") == (max_frames or 0)
    assert base._obs_type == obs_type
    assert env.action_space.n == base.ale.getMinimalActionSet().__len__()
    env.close()


@needs_ale
def test_legacy_make_plays_atari_with_the_old_api():
    env = fastgym.legacy.make("PongDeterministic-v4")
    assert env.seed(5) == [5]
    obs = env.reset()
    modern = fastgym.make("PongDeterministic-v4")
    expected, _ = modern.reset(seed=5)
    np.testing.assert_array_equal(obs, expected)
    for action in [1, 2, 3, 0, 4, 5] * 10:
        obs, reward, done, info = env.step(action)
        expected, r, terminated, truncated, _ = modern.step(action)
        np.testing.assert_array_equal(obs, expected)
        assert (reward, done) == (r, terminated or truncated)
    assert env.render(mode="rgb_array").shape == (210, 160, 3)
    assert env.spec.max_episode_steps == 100_000
    env.close()


# ----------------------------------------------------------------------------- actions
@functools.cache
def _pong():
    """One ``ALE/Pong-v5`` for the action tests and the sync make_vec one, which reset it with
    a seed before use (each one made loads the ROM, a second)."""
    return fastgym.make("ALE/Pong-v5")


@needs_ale
@pytest.mark.parametrize("action", [6, -1, 1.5, "FIRE", None])
def test_bad_actions_name_the_valid_range(action):
    env = _pong()
    env.reset(seed=0)
    with pytest.raises(InvalidAction, match=r"0\.\.5 \(0 NOOP, 1 FIRE"):
        env.step(action)
    obs, *_ = env.step(np.int64(1))  # numpy integers are fine
    assert obs.shape == (210, 160, 3)


@needs_ale
def test_pickle_round_trip():
    env = fastgym.make("Breakout-v4").unwrapped
    clone = pickle.loads(pickle.dumps(env))
    assert type(clone) is type(env) and clone._frameskip == (2, 5)


# ----------------------------------------------------------------------------- preprocessing
@needs_ale
@needs_cv2
@pytest.mark.parametrize("id", ["PongNoFrameskip-v4", "ALE/Breakout-v5"])
def test_make_preprocessed_equals_the_wrappers_composed_by_hand(id):
    from gymnasium.wrappers import AtariPreprocessing, ClipReward, FrameStackObservation

    ours = fastgym.atari.make_preprocessed(id, seed=3, terminal_on_life_loss=True)
    hand = gym.make(id, frameskip=1)
    hand = AtariPreprocessing(hand, noop_max=30, frame_skip=4, screen_size=84, terminal_on_life_loss=True)
    hand = FrameStackObservation(ClipReward(hand, -1.0, 1.0), 4)
    hand.action_space.seed(3)
    assert ours.observation_space == hand.observation_space == gym.spaces.Box(0, 255, (4, 84, 84), np.uint8)

    a, _ = ours.reset()
    b, _ = hand.reset(seed=3)
    np.testing.assert_array_equal(a, b)
    for _ in range(150):
        action = ours.action_space.sample()
        assert action == hand.action_space.sample()
        a, ra, ta, tra, _ = ours.step(action)
        b, rb, tb, trb, _ = hand.step(action)
        np.testing.assert_array_equal(a, b)
        assert (ra, ta, tra) == (rb, tb, trb) and ra in (-1.0, 0.0, 1.0)
        if ta or tra:
            ours.reset()
            hand.reset()


@needs_ale
def test_make_preprocessed_refuses_a_double_frameskip():
    with pytest.raises(ValueError, match="frameskip must be 1"):
        fastgym.atari.make_preprocessed("ALE/Pong-v5", frameskip=4)


# ----------------------------------------------------------------------------- registry
@needs_ale
def test_pprint_registry_shows_the_games_in_one_section(capsys):
    text = fastgym.pprint_registry(disable_print=True)
    assert "===== atari =====" in text and "SpaceInvaders" in text and "Blackjack-v1" in text
    assert "ALE/Pong-v5" not in text  # summarised, not hundreds of ids
    assert len(text.splitlines()) < 40
    from fastgym import cli

    assert cli.main(["envs"]) == 0
    assert "===== atari =====" in capsys.readouterr().out


@pytest.mark.slow
def test_import_fastgym_does_not_import_ale_py():
    code = "import sys, fastgym; fastgym.spec('CartPole-v1'); assert 'ale_py' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_missing_extra_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "ale_py", None)  # import ale_py raises ImportError
    monkeypatch.setitem(sys.modules, "ale_py.env", None)
    monkeypatch.setattr(atari, "_registered", False)
    monkeypatch.setattr(atari, "_env_class", None)
    own = {k: s for k, s in registration.registry.items() if not atari._is_atari_spec(s)}
    monkeypatch.setattr(registration, "registry", own)
    for make in (fastgym.make, fastgym.legacy.make):
        with pytest.raises(atari.AtariNotInstalled, match=r'pip install "fastgym\[atari\]"') as info:
            make("ALE/Pong-v5")
        assert "'ALE/Pong-v5' is an Atari game" in str(info.value)
        assert isinstance(info.value, gym.error.DependencyNotInstalled)
    with pytest.raises(atari.AtariNotInstalled):
        fastgym.make("PongNoFrameskip-v4")
    assert 'not installed: pip install "fastgym[atari]"' in fastgym.pprint_registry(disable_print=True)
    with pytest.raises(UnknownEnv):  # other ids are unaffected
        fastgym.make("Pongish-v1")


@needs_ale
@pytest.mark.parametrize("mode", [None, "NEXT_STEP", "SAME_STEP"])
def test_make_vec_runs_ale_pys_vector_engine(mode):
    from gymnasium.vector import AutoresetMode, VectorEnv

    vector_kwargs = {} if mode is None else {"autoreset_mode": AutoresetMode[mode]}
    envs = fastgym.make_vec("ALE/Pong-v5", 2, vector_kwargs=vector_kwargs, num_threads=1)
    assert isinstance(envs, VectorEnv)
    assert envs.metadata["autoreset_mode"] == AutoresetMode[mode or "NEXT_STEP"]
    first, _ = envs.reset(seed=0)
    assert first.shape == (2, 4, 84, 84)
    obs, reward, terminated, truncated, _ = envs.step(np.array([0, 1]))
    assert reward.shape == terminated.shape == truncated.shape == (2,)
    envs.close()
    # The same seed gives the same batch (in another engine, of the default mode: each engine
    # made costs a second or more, so the first reset above is the one compared, with one
    # engine's made once for the three modes).
    assert np.array_equal(first, _default_engines_first_batch())


@functools.cache
def _default_engines_first_batch():
    """The first batch (seed 0) of an engine of ``ALE/Pong-v5``'s in the default mode."""
    other = fastgym.make_vec("ALE/Pong-v5", 2, num_threads=1)
    try:
        return np.array(other.reset(seed=0)[0])
    finally:
        other.close()


@needs_ale
def test_make_vec_disabled_autoreset_points_to_sync():
    from gymnasium.vector import AutoresetMode

    with pytest.raises(ValueError, match="no DISABLED autoreset mode.*sync"):
        fastgym.make_vec("ALE/Pong-v5", 2, vector_kwargs={"autoreset_mode": AutoresetMode.DISABLED})


@needs_ale
def test_make_vec_with_sub_env_wrappers_gives_the_sync_env():
    from gymnasium.wrappers import RecordEpisodeStatistics

    envs = fastgym.make_vec("ALE/Pong-v5", 2, wrappers=[RecordEpisodeStatistics])
    assert isinstance(envs, gym.vector.SyncVectorEnv)
    assert all(isinstance(e, RecordEpisodeStatistics) for e in envs.envs)
    envs.close()


@needs_ale
@pytest.mark.slow
def test_benchmark_smoke(tmp_path):
    import importlib.util as iu
    from pathlib import Path

    path = Path(__file__).parent.parent / "benchmarks" / "bench_atari.py"
    spec = iu.spec_from_file_location("bench_atari", path)
    bench = iu.module_from_spec(spec)
    sys.modules["bench_atari"] = bench  # dataclasses look their module up
    try:
        spec.loader.exec_module(bench)
    finally:
        del sys.modules["bench_atari"]
    result = bench.main(["--quick", "--num-envs", "2", "--out", str(tmp_path / "atari.json")])
    assert (tmp_path / "atari.json").exists()
    assert result["rows"][0]["fps_median"] > 0


@needs_ale
def test_make_vec_sync_mode_works_for_namespaced_atari_ids():
    envs = fastgym.make_vec("ALE/Pong-v5", 2, vectorization_mode="sync")
    ref = _pong()  # a seeded reset reloads the game: as a fresh env's
    obs, _ = envs.reset(seed=4)
    assert isinstance(envs, gym.vector.SyncVectorEnv)
    np.testing.assert_array_equal(obs[0], ref.reset(seed=4)[0])
    envs.close()

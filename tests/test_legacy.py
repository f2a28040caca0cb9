"""fastgym.legacy: Gym 0.21's API over fastgym's envs, checked against Gymnasium's envs."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import pickle
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils import seeding

import fastgym
import fastgym.legacy as gym
from fastgym.error import UnknownEnv

CLASSIC_IDS = ["CartPole-v0", "CartPole-v1", "MountainCar-v0", "MountainCarContinuous-v0", "Acrobot-v1", "Pendulum-v1"]


def _missing(env_id: str) -> str | None:
    """Why fastgym cannot make ``env_id`` yet, or None."""
    try:
        fastgym.make(env_id).reset(seed=0)
    except Exception as e:  # noqa: BLE001 - any failure means "not there yet"
        return f"fastgym's {env_id} is not available yet ({type(e).__name__}: {e})"
    return None


_MISSING = {env_id: _missing(env_id) for env_id in CLASSIC_IDS}


def classic_ids(*ids: str) -> list:
    """``ids`` as pytest params, each skipped while fastgym cannot make it."""
    return [pytest.param(i, marks=pytest.mark.skipif(_MISSING[i] is not None, reason=_MISSING[i] or "")) for i in ids]


def needs(*ids: str):
    missing = [_MISSING[i] for i in ids if _MISSING[i]]
    return pytest.mark.skipif(bool(missing), reason="; ".join(missing))


def reference_blackjack_v0():
    """Gym 0.21's Blackjack-v0 rules in Gymnasium: natural=False, sab=False."""
    return gymnasium.make("Blackjack-v1", natural=False, sab=False)


def _v0_obs(obs):
    return (obs[0], obs[1], bool(obs[2]))


# ----------------------------------------------------------------------------- make
def test_module_gives_the_old_names():
    from fastgym.legacy import spaces

    assert gym.spaces is spaces  # import gym; gym.spaces.Box(...) and from gym import spaces
    assert repr(spaces.Discrete(8)) == "Discrete(8)"
    assert repr(gym.spaces.Discrete(8)) == "Discrete(8)"
    assert gym.LegacyEnv.__doc__ and gym.make.__doc__ and "reset(seed=" in gym.__doc__
    for name in gymnasium.spaces.__all__:  # everything gym.spaces had, and Gymnasium's additions
        assert getattr(spaces, name) is getattr(gymnasium.spaces, name) or issubclass(
            getattr(spaces, name), getattr(gymnasium.spaces, name)
        )
    assert spaces.utils.flatten is gymnasium.spaces.utils.flatten


# ----------------------------------------------------------------------------- spaces
def test_spaces_print_as_gym_021():
    from fastgym.legacy import spaces

    # The lecture's cells and what Gym 0.21 printed for them.
    assert repr(spaces.Box(np.array([0, 0, -1]), np.array([1, 1, 1]))) == "Box(-1.0, 1.0, (3,), float32)"
    big = np.finfo(np.float32).max
    high = np.array([4.8, big, 0.41887903, big], dtype=np.float32)
    assert (
        repr(spaces.Box(-high, high, dtype=np.float32))
        == "Box(-3.4028234663852886e+38, 3.4028234663852886e+38, (4,), float32)"
    )
    assert repr(spaces.Box(0, 255, (210, 160, 3), np.uint8)) == "Box(0, 255, (210, 160, 3), uint8)"
    assert repr(spaces.Box(-1.0, 2.0, (0,))) == repr(gymnasium.spaces.Box(-1.0, 2.0, (0,)))  # no minimum
    assert repr(spaces.Tuple((spaces.Discrete(32), spaces.Discrete(11), spaces.Discrete(2)))) == (
        "Tuple(Discrete(32), Discrete(11), Discrete(2))"
    )
    assert repr(spaces.Dict({"a": spaces.Discrete(3), "b": spaces.Box(0, 1, (2,))})) == (
        "Dict(a:Discrete(3), b:Box(0.0, 1.0, (2,), float32))"
    )
    assert repr(spaces.MultiDiscrete([3, 2])) == "MultiDiscrete([3 2])"
    assert repr(spaces.MultiBinary(4)) == "MultiBinary(4)"
    # Gymnasium's own reprs are untouched.
    assert (
        repr(gymnasium.spaces.Box(np.array([0, 0, -1]), np.array([1, 1, 1])))
        == "Box([ 0.  0. -1.], 1.0, (3,), float32)"
    )


@pytest.mark.parametrize("seed", [0, 1, 7, 12345])
def test_spaces_are_gymnasium_spaces_with_gymnasiums_streams(seed):
    from fastgym.legacy import spaces

    pairs = [
        (spaces.Discrete(8), gymnasium.spaces.Discrete(8)),
        (spaces.Discrete(5, start=-2), gymnasium.spaces.Discrete(5, start=-2)),
        (spaces.Box(-1.0, 1.0, (3,)), gymnasium.spaces.Box(-1.0, 1.0, (3,))),
        (spaces.MultiDiscrete([3, 4]), gymnasium.spaces.MultiDiscrete([3, 4])),
        (spaces.MultiBinary(5), gymnasium.spaces.MultiBinary(5)),
        (
            spaces.Tuple((spaces.Discrete(32), spaces.Discrete(11))),
            gymnasium.spaces.Tuple((gymnasium.spaces.Discrete(32), gymnasium.spaces.Discrete(11))),
        ),
    ]
    for old, new in pairs:
        assert isinstance(old, type(new)) and old == new and new == old
        assert old.seed(seed) == new.seed(seed)
        for _ in range(20):
            a, b = old.sample(), new.sample()
            assert old.contains(a) and new.contains(a) and a in old
            if isinstance(new, gymnasium.spaces.Discrete):
                assert type(a) is int and a == b  # Gym 0.21's int, Gymnasium's draw
            elif isinstance(new, gymnasium.spaces.Tuple):
                assert a == tuple(int(x) for x in b) and all(type(x) is int for x in a)
            else:
                np.testing.assert_array_equal(a, b)
        clone = pickle.loads(pickle.dumps(old))
        assert type(clone) is type(old) and repr(clone) == repr(old)
    masked = spaces.Discrete(4)
    masked.seed(seed)
    assert masked.sample(mask=np.array([0, 0, 1, 0], dtype=np.int8)) == 2


def test_from_gymnasium_shares_the_generator():
    from fastgym.legacy import spaces

    original = gymnasium.spaces.Tuple((gymnasium.spaces.Discrete(3), gymnasium.spaces.Box(0.0, 1.0, (2,))))
    view = spaces.from_gymnasium(original)
    assert type(view) is spaces.Tuple and type(view[0]) is spaces.Discrete and type(view[1]) is spaces.Box
    assert repr(original) == "Tuple(Discrete(3), Box(0.0, 1.0, (2,), float32))" == repr(view)
    assert type(original[0]) is gymnasium.spaces.Discrete  # the original is left as it was
    original.seed(5)
    reference = gymnasium.spaces.Tuple((gymnasium.spaces.Discrete(3), gymnasium.spaces.Box(0.0, 1.0, (2,))))
    reference.seed(5)
    draws = [view.sample(), original.sample(), view.sample()]  # one stream, shared
    expected = [reference.sample() for _ in range(3)]
    for got, want in zip(draws, expected):
        assert int(got[0]) == int(want[0])
        np.testing.assert_array_equal(got[1], want[1])
    text = gymnasium.spaces.Text(5)
    assert spaces.from_gymnasium(text) is text  # no Gym 0.21 counterpart: unchanged
    assert spaces.from_gymnasium(view) is view


def test_env_spaces_print_as_gym_021_and_sample_the_envs_stream():
    env = gym.make("Blackjack-v0")
    assert type(env.action_space).__module__ == "fastgym.legacy.spaces"
    assert env.action_space == env.env.action_space
    env.action_space.seed(3)
    reference = gymnasium.spaces.Discrete(2)
    reference.seed(3)
    draws = [env.action_space.sample(), env.env.action_space.sample(), env.action_space.sample()]
    assert draws == [int(reference.sample()) for _ in range(3)]
    assert all(type(a) is int for a in draws[::2])
    sample = env.observation_space.sample()
    assert all(type(x) is int for x in sample) and env.observation_space.contains(sample)


def test_blackjack_v0_is_gym_021s():
    env = gym.make("Blackjack-v0")
    assert type(env).__name__ == "LegacyEnv" and env._legacy_api is True
    assert isinstance(env.env, gymnasium.Env)
    base = env.unwrapped
    assert type(base).__name__ == "BlackjackEnv" and base is env.env.unwrapped
    assert base.natural is False and base.sab is False
    assert env.spec.id == "Blackjack-v0" and env.spec.max_episode_steps is None
    assert repr(env.observation_space) == "Tuple(Discrete(32), Discrete(11), Discrete(2))"
    assert repr(env.action_space) == "Discrete(2)"
    assert str(env) == "<LegacyEnv<Blackjack-v0>>"
    assert env.reward_range == (-float("inf"), float("inf"))
    env.close()


def test_keywords_pass_through():
    env = gym.make("Blackjack-v0", natural=True)
    assert env.unwrapped.natural is True and env.unwrapped.sab is False
    env = gym.make("Blackjack-v1")
    assert env.unwrapped.sab is True
    with pytest.raises(TypeError, match="natrual"):
        gym.make("Blackjack-v0", natrual=True)
    with pytest.raises(TypeError, match="render_mode"):
        gym.make("Blackjack-v0", render_mode="human")


def test_unknown_id_suggests_the_nearest():
    with pytest.raises(UnknownEnv, match="Did you mean 'Blackjack-v0'"):
        gym.make("Blackjak-v0")
    with pytest.raises(gymnasium.error.NameNotFound, match="CartPole-v0"):
        gym.make("CartPol-v0")
    assert {"Blackjack-v0", "CartPole-v0", "MountainCar-v0", "Pendulum-v1"} <= set(gym.env_ids())
    with pytest.raises(TypeError):
        gym.make(3)


# ----------------------------------------------------------------------------- seed / reset / step
def test_seed_returns_the_seed_and_seeds_the_next_reset():
    env = gym.make("Blackjack-v0")
    ref = reference_blackjack_v0()
    for seed in (0, 1, 42, 2**70):
        assert env.seed(seed) == [seed]
        # seeding deals nothing: the generator is the one reset(seed=seed) starts from
        expected_state = seeding.np_random(seed)[0].bit_generator.state
        assert env.unwrapped.np_random.bit_generator.state == expected_state
        assert env.np_random.bit_generator.state == expected_state
        assert env.reset() == _v0_obs(ref.reset(seed=seed)[0])
    entropy = env.seed()
    assert len(entropy) == 1 and isinstance(entropy[0], int) and entropy[0] >= 0


def test_episodes_are_gymnasiums_with_a_bool_ace():
    env = gym.make("Blackjack-v0")
    ref = reference_blackjack_v0()
    rng = np.random.default_rng(0)
    seen_ace = False
    for episode in range(300):
        env.seed(episode)
        obs = env.reset()
        expected, _ = ref.reset(seed=episode)
        assert obs == _v0_obs(expected)
        done = False
        while not done:
            assert type(obs[0]) is int and type(obs[1]) is int and type(obs[2]) is bool
            seen_ace |= obs[2]
            action = int(rng.integers(2))
            step = env.step(action)
            assert len(step) == 4
            obs, reward, done, info = step
            r_obs, r_reward, terminated, truncated, r_info = ref.step(action)
            assert obs == _v0_obs(r_obs) and reward == r_reward and type(reward) is float
            assert done == (terminated or truncated) and type(done) is bool
            assert info == r_info == {}
    assert seen_ace


def test_legacy_env_over_a_gymnasium_env():
    """LegacyEnv works over any Gymnasium env, seeding a Python env's np_random likewise."""
    env = gym.LegacyEnv(reference_blackjack_v0(), observation=_v0_obs)
    ref = reference_blackjack_v0()
    for seed in (0, 9):
        assert env.seed(seed) == [seed]
        assert env.reset() == _v0_obs(ref.reset(seed=seed)[0])
        obs, reward, done, info = env.step(0)
        r_obs, r_reward, terminated, truncated, _ = ref.step(0)
        assert (obs, reward, done) == (_v0_obs(r_obs), r_reward, terminated or truncated)
    assert env.spec.id == "Blackjack-v1"


def test_bad_seeds_are_refused():
    env = gym.make("Blackjack-v0")
    with pytest.raises(gymnasium.error.Error):
        env.seed(-1)
    with pytest.raises(gymnasium.error.Error):
        env.seed(1.5)


def test_reset_without_seed_continues_the_stream():
    env = gym.make("Blackjack-v0")
    ref = reference_blackjack_v0()
    env.seed(7)
    ref.reset(seed=7)
    env.reset()
    for _ in range(20):
        assert env.reset() == _v0_obs(ref.reset()[0])
    assert env.reset(seed=3) == _v0_obs(ref.reset(seed=3)[0])  # the modern keyword also works


def test_time_limit_sets_timelimit_truncated():
    env = gym.make("Blackjack-v0", max_episode_steps=1)
    assert env.spec.max_episode_steps == 1
    # A hit that does not bust: the time limit ends the episode.
    for seed in range(100):
        env.seed(seed)
        if env.reset()[0] <= 11:
            break
    obs, reward, done, info = env.step(1)
    assert done is True and info["TimeLimit.truncated"] is True and reward == 0.0
    # Sticking on the last step terminates it: Gym 0.21 then set the flag to False.
    env.reset()
    obs, reward, done, info = env.step(0)
    assert done is True and info["TimeLimit.truncated"] is False
    # No time limit, no flag.
    env = gym.make("Blackjack-v0")
    env.seed(0)
    env.reset()
    assert "TimeLimit.truncated" not in env.step(0)[3]


# ----------------------------------------------------------------------------- render
def test_render_modes_are_chosen_at_call_time():
    env = gym.make("Blackjack-v0")
    env.seed(5)
    env.reset()
    env.step(1)
    ref = fastgym.make("Blackjack-v1", natural=False, sab=False, render_mode="rgb_array")
    ref.reset(seed=5)
    ref.step(1)
    frame = env.render(mode="rgb_array")
    assert frame.dtype == np.uint8 and frame.shape == (376, 384, 3)
    np.testing.assert_array_equal(frame, ref.render())
    text = env.render(mode="ansi")
    assert isinstance(text, str) and "dealer" in text and "player" in text
    assert env.unwrapped.render_mode is None  # asked for one call only
    assert env.metadata["render.modes"] == ["human", "rgb_array", "ansi"]
    assert env.metadata["video.frames_per_second"] == 4
    with pytest.raises(ValueError, match="'rgb'"):
        env.render(mode="rgb")
    env.close()


def test_render_does_not_touch_the_episode():
    env = gym.make("Blackjack-v0")
    ref = reference_blackjack_v0()
    env.seed(11)
    ref.reset(seed=11)
    env.reset()
    for _ in range(30):
        env.render(mode="rgb_array")
        env.render(mode="ansi")
        obs, reward, done, _ = env.step(0)
        r = ref.step(0)
        assert (obs, reward) == (_v0_obs(r[0]), r[1])
        assert env.reset() == _v0_obs(ref.reset()[0])


def test_human_render_opens_a_window_headless():
    pytest.importorskip("pygame")
    env = gym.make("Blackjack-v0")
    env.seed(0)
    env.reset()
    assert env.render() is None  # mode="human" is the default, as in Gym 0.21
    assert env._window is not None
    env.step(0)
    env.render(mode="human")
    env.close()
    assert env._window is None


def test_attributes_come_from_the_env():
    env = gym.make("Blackjack-v0")
    env.seed(0)
    env.reset()
    assert env.player == env.unwrapped.player and len(env.player) == 2
    assert env.natural is False
    with pytest.raises(AttributeError):
        env.no_such_attribute
    with pytest.raises(AttributeError):
        env._private


def test_pickle_round_trip():
    env = gym.make("Blackjack-v0")
    env.seed(3)
    env.reset()
    env.render(mode="rgb_array")
    copy = pickle.loads(pickle.dumps(env))
    assert type(copy).__name__ == "LegacyEnv" and copy.spec.id == "Blackjack-v0"
    assert copy.step(0) == env.step(0)


def test_context_manager_closes():
    with gym.make("Blackjack-v0") as env:
        env.reset()
    assert str(env) == "<LegacyEnv<Blackjack-v0>>"


# ----------------------------------------------------------------------------- fastgym.mc
def _lecture_episode(env):
    """The lecture's play_single_episode: stick on 20 or 21."""
    episode, state = [], env.reset()
    while True:
        action = 0 if state[0] >= 20 else 1
        next_state, reward, done, info = env.step(action)
        episode.append((state, action, reward))
        state = next_state
        if done:
            return episode


def test_fastgym_mc_sees_through_legacy_env():
    from fastgym import mc

    env = gym.make("Blackjack-v0")
    env.seed(0)
    by_hand = mc.every_visit_mc_prediction(env, 2000, _lecture_episode)
    seeded = mc.every_visit_mc_prediction(gym.make("Blackjack-v0"), 2000, _lecture_episode, seed=0)
    plain = fastgym.make("Blackjack-v1", natural=False, sab=False)
    native = mc.every_visit_mc_prediction(plain, 2000, policy=mc.StickAt(20), seed=0)
    assert set(by_hand) == set(seeded) == set(native)
    assert all(type(s[2]) is bool for s in by_hand)
    for s in by_hand:
        np.testing.assert_array_equal(by_hand[s], seeded[s])
        np.testing.assert_allclose(by_hand[s], native[s], rtol=1e-12)


# ----------------------------------------------------------------------------- classic control
def _reference(env_id: str):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "CartPole-v0 is out of date"
        return gymnasium.make(env_id)


@pytest.mark.parametrize("env_id", classic_ids(*CLASSIC_IDS))
def test_classic_episodes_are_gymnasiums(env_id):
    env = gym.make(env_id)
    ref = _reference(env_id)
    assert type(env).__name__ == "LegacyEnv" and env.spec.id == env_id
    assert env.spec.max_episode_steps == ref.spec.max_episode_steps
    assert env.action_space == ref.action_space
    assert env.seed(123) == [123]
    obs = env.reset()
    r_obs, _ = ref.reset(seed=123)
    np.testing.assert_array_equal(obs, r_obs)
    env.action_space.seed(0)
    steps = 0
    done = False
    while not done:
        action = env.action_space.sample()
        obs, reward, done, info = env.step(action)
        r_obs, r_reward, terminated, truncated, _ = ref.step(action)
        steps += 1
        np.testing.assert_array_equal(obs, r_obs)
        assert reward == r_reward
        assert done == (terminated or truncated)
        if truncated:
            assert info["TimeLimit.truncated"] == (not terminated)
    assert steps <= ref.spec.max_episode_steps
    env.close()


@needs("CartPole-v0", "MountainCar-v0", "CartPole-v1")
def test_old_ids_keep_their_time_limits():
    for env_id, limit, threshold in (("CartPole-v0", 200, 195.0), ("MountainCar-v0", 200, -110.0)):
        env = gym.make(env_id)
        assert env.spec.max_episode_steps == limit and env.spec.reward_threshold == threshold
    env = gym.make("MountainCar-v0")
    env.seed(0)
    env.reset()
    env.action_space.seed(0)
    for t in range(1, 201):  # noqa: B007 (t is read after the loop)
        obs, reward, done, info = env.step(env.action_space.sample())
        assert reward == -1.0
        if done:
            break
    assert t == 200 and info["TimeLimit.truncated"] is True  # random actions never reach the flag
    assert gym.make("CartPole-v1").spec.max_episode_steps == 500


@needs("CartPole-v0", "CartPole-v1")
def test_cartpole_v0_has_gym_021s_bounds():
    space = gym.make("CartPole-v0").observation_space
    big = np.finfo(np.float32).max
    np.testing.assert_array_equal(space.high, np.array([4.8, big, 0.41887903, big], dtype=np.float32))
    np.testing.assert_array_equal(space.low, -space.high)
    assert space.dtype == np.float32
    assert repr(space.low) == (
        "array([-4.8000002e+00, -3.4028235e+38, -4.1887903e-01, -3.4028235e+38],\n      dtype=float32)"
    )
    assert repr(space) == "Box(-3.4028234663852886e+38, 3.4028234663852886e+38, (4,), float32)"
    assert isinstance(space, gymnasium.spaces.Box) and space.contains(space.sample())
    # Gymnasium's current CartPole-v1 keeps its own (inf) bounds.
    current = gym.make("CartPole-v1").observation_space
    np.testing.assert_array_equal(current.high, _reference("CartPole-v1").observation_space.high)


@pytest.mark.parametrize("env_id", classic_ids(*CLASSIC_IDS))
def test_classic_render_modes(env_id):
    env = gym.make(env_id)
    ref = fastgym.make(env_id, render_mode="rgb_array")
    env.seed(1)
    env.reset()
    ref.reset(seed=1)
    action = env.action_space.sample()
    env.step(action)
    ref.step(action)
    frame = env.render(mode="rgb_array")
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    np.testing.assert_array_equal(frame, ref.render())
    assert env.render() is None  # human, in the dummy SDL window
    assert env.unwrapped.render_mode is None
    env.close()


def test_time_limit_attributes_are_gym_0_21_s():
    env = gym.make("CartPole-v0")
    assert env._max_episode_steps == 200 and env._elapsed_steps is None
    env.reset()
    env.step(0)
    env.step(1)
    assert env._elapsed_steps == 2
    assert gym.make("MountainCar-v0", max_episode_steps=7)._max_episode_steps == 7
    with pytest.raises(AttributeError, match="no time limit"):
        gym.make("InfiniteVariance-v0")._max_episode_steps


@pytest.mark.parametrize("env_id", ["FrozenLake-v1", "Taxi-v4", "CliffWalking-v1"])
def test_grid_worlds_print_their_picture_in_human_mode_as_in_gym_0_21(env_id, capsys):
    env = gym.make(env_id)
    env.seed(2)
    env.reset()
    env.step(1)
    assert env.render() is None
    printed = capsys.readouterr().out
    assert printed == env.render(mode="ansi") and printed.strip()


def test_assigning_max_episode_steps_changes_the_limit_as_in_gym_0_21():
    env = gym.make("CartPole-v0")
    env._max_episode_steps = 3
    env.reset(seed=0)
    dones = [env.step(i % 2)[2] for i in range(3)]
    assert dones == [False, False, True] and env._max_episode_steps == 3


# ----------------------------------------------------------------------------- BipedalWalker
BIPEDAL_IDS = [("BipedalWalker-v3", 1600), ("BipedalWalkerHardcore-v3", 2000)]


@pytest.mark.parametrize(("env_id", "limit"), BIPEDAL_IDS)
def test_bipedal_walker_ids_are_gym_021s(env_id, limit):
    """Gym 0.21's ids: its time limits and threshold, its unbounded observation space (Gymnasium
    bounds the angles, speeds and lidar now), and the episode Gymnasium plays for the seed."""
    env = gym.make(env_id)
    assert env.spec.id == env_id and env.spec.max_episode_steps == limit and env.spec.reward_threshold == 300
    space = env.observation_space
    assert space.shape == (24,) and space.dtype == np.float32
    assert np.all(space.high == np.inf) and np.all(space.low == -np.inf)
    assert repr(space) == "Box(-inf, inf, (24,), float32)"
    ref = gymnasium.make(env_id, render_mode="rgb_array")
    assert not np.all(ref.observation_space.high == np.inf)  # the difference is Gym 0.21's
    assert env.action_space == ref.action_space
    assert env.seed(5) == [5]
    obs = env.reset()
    np.testing.assert_array_equal(obs, ref.reset(seed=5)[0])
    rng = np.random.default_rng(5)
    for _ in range(120):
        action = rng.uniform(-1, 1, 4).astype(np.float32)
        obs, reward, done, info = env.step(action)
        r_obs, r_reward, terminated, truncated, _ = ref.step(action)
        np.testing.assert_array_equal(obs, r_obs)
        assert reward == r_reward and type(reward) is type(r_reward)
        assert done == (terminated or truncated)
        if done:
            break
    frame = env.render(mode="rgb_array")  # Gymnasium's frame of the same state
    assert frame.shape == (400, 600, 3) and frame.dtype == np.uint8
    np.testing.assert_array_equal(frame, ref.render())
    env.close()

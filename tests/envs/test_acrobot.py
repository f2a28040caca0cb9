"""Acrobot-v1: fastgym's env against Gymnasium's, bit for bit, and its Python face."""

import copy
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import fastgym
from fastgym import _core
from fastgym.envs.classic_control import AcrobotEnv
from fastgym.error import InvalidAction, ResetNeeded

GymAcrobot = type(gym.make("Acrobot-v1").unwrapped)


def _rng_state(env):
    return env.unwrapped.np_random.bit_generator.state


def assert_same_obs(o1, o2):
    assert isinstance(o1, np.ndarray) and o1.dtype == o2.dtype == np.float32
    assert o1.shape == o2.shape == (6,)
    assert o1.tobytes() == o2.tobytes(), (o1, o2)


def assert_same_step(r1, r2):
    assert len(r1) == len(r2) == 5
    assert_same_obs(r1[0], r2[0])
    assert type(r1[1]) is type(r2[1]) is float and r1[1] == r2[1]
    assert type(r1[2]) is type(r2[2]) is bool and r1[2] == r2[2]
    assert type(r1[3]) is type(r2[3]) is bool and r1[3] == r2[3]
    assert r1[4] == r2[4] == {}


def pump(obs):
    """Pushes the second joint the way it turns: reaches the target in about 100 steps."""
    return 2 if obs[5] >= 0 else 0


def play(ours, theirs, seed, episodes, action_rng, policy=None, options=None):
    """Plays whole episodes (to termination or the time limit) on both envs, reseeding only
    the first, asserting every step is identical. Returns how many episodes terminated."""
    ended = 0
    for ep in range(episodes):
        s = seed if ep == 0 else None
        o1, i1 = ours.reset(seed=s, options=options)
        o2, i2 = theirs.reset(seed=s, options=options)
        assert_same_obs(o1, o2)
        assert i1 == i2 == {}
        while True:
            action = policy(o1) if policy else int(action_rng.integers(0, 3))
            r1, r2 = ours.step(action), theirs.step(action)
            assert_same_step(r1, r2)
            o1 = r1[0]
            if r1[2] or r1[3]:
                ended += r1[2]
                break
    assert _rng_state(ours) == _rng_state(theirs)
    return ended


def test_trajectories_equal_gymnasiums_over_many_seeds():
    action_rng = np.random.default_rng(0)
    ours, theirs = fastgym.make("Acrobot-v1"), gym.make("Acrobot-v1")
    terminated = 0
    for seed in range(60):
        # Random actions run into the 500-step limit; pumping reaches the target.
        policy = pump if seed % 2 else None
        terminated += play(ours, theirs, seed * 7919, 2 if seed % 2 else 1, action_rng, policy)
    assert terminated >= 25


def test_big_seeds_and_the_registration():
    for seed in (2**32, 2**64 + 1, 2**127):
        play(fastgym.make("Acrobot-v1"), gym.make("Acrobot-v1"), seed, 2, np.random.default_rng(1), pump)
    ours, theirs = fastgym.spec("Acrobot-v1"), gym.spec("Acrobot-v1")
    assert (
        (ours.max_episode_steps, ours.reward_threshold)
        == (theirs.max_episode_steps, theirs.reward_threshold)
        == (500, -100.0)
    )
    env = gym.make("fastgym/Acrobot-v1")
    assert isinstance(env.unwrapped, AcrobotEnv)
    play(env, gym.make("Acrobot-v1"), 3, 1, np.random.default_rng(2), pump)


def test_spaces_and_metadata_are_gymnasiums():
    ours, theirs = AcrobotEnv(), GymAcrobot()
    assert ours.observation_space == theirs.observation_space
    assert ours.observation_space.dtype == np.float32
    assert ours.action_space == theirs.action_space == gym.spaces.Discrete(3)
    assert ours.metadata == theirs.metadata
    for name in (
        "dt",
        "LINK_LENGTH_1",
        "LINK_LENGTH_2",
        "LINK_MASS_1",
        "LINK_MASS_2",
        "LINK_COM_POS_1",
        "LINK_COM_POS_2",
        "LINK_MOI",
        "MAX_VEL_1",
        "MAX_VEL_2",
        "AVAIL_TORQUE",
        "torque_noise_max",
        "SCREEN_DIM",
        "book_or_nips",
        "action_arrow",
        "domain_fig",
        "actions_num",
    ):
        assert getattr(AcrobotEnv, name) == getattr(GymAcrobot, name), name
        assert type(getattr(AcrobotEnv, name)) is type(getattr(GymAcrobot, name)), name
    assert ours.state is None


def test_reset_observations_use_numpys_float32_trig():
    """Straight after reset the state is float32, and Gymnasium's observation takes NumPy's
    own float32 cos/sin of it (not the C library's): wide bounds reach every quadrant and
    the C-library fallback beyond |x| = 71476."""
    ours, theirs = AcrobotEnv(), GymAcrobot()
    for i, bound in enumerate([0.1, 1.0, 10.0, 1000.0, 3e5]):
        for k in range(300):
            seed = None if k else i
            o1, _ = ours.reset(seed=seed, options={"low": -bound, "high": bound})
            o2, _ = theirs.reset(seed=seed, options={"low": -bound, "high": bound})
            assert_same_obs(o1, o2)
            assert ours.state.dtype == theirs.state.dtype == np.float32
            assert ours.state.tobytes() == theirs.state.tobytes()
        if bound <= 1.0:
            # (From wider starts one RK4 step overflows the angles into values that
            # Gymnasium's `wrap` loops on forever.)
            assert_same_step(ours.step(2), theirs.step(2))
            assert ours.state.dtype == theirs.state.dtype == np.float64
            assert ours.state.tobytes() == theirs.state.tobytes()
    assert _rng_state(ours) == _rng_state(theirs)


@pytest.mark.parametrize(
    "options",
    [
        None,
        {},
        {"low": -0.2, "high": 0.2},
        {"low": -1},
        {"high": 0.5},
        {"low": 0, "high": 0},
        {"low": "-0.3", "high": np.float32(0.3)},
    ],
)
def test_reset_options(options):
    play(fastgym.make("Acrobot-v1"), gym.make("Acrobot-v1"), 5, 3, np.random.default_rng(3), pump, options)


@pytest.mark.parametrize(
    "options",
    [
        {"low": 1.0, "high": 0.0},
        {"low": "x"},
        {"high": None},
        {"low": -np.inf},
        {"low": np.nan},
        {"low": 0.0, "high": -0.0},
        {"low": -1e308, "high": 1e308},
    ],
)
def test_bad_reset_options_raise_what_gymnasium_raises(options):
    ours, theirs = AcrobotEnv(), GymAcrobot()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        with pytest.raises(Exception) as expected:
            theirs.reset(seed=1, options=options)
        with pytest.raises(type(expected.value)) as got:
            ours.reset(seed=1, options=options)
    assert type(got.value) is type(expected.value)
    assert str(expected.value).split(" (")[0] in str(got.value)
    # Nothing was drawn: the next reset is the same on both.
    assert_same_obs(ours.reset()[0], theirs.reset()[0])


@pytest.mark.parametrize(
    "changes",
    [
        {"book_or_nips": "nips"},
        {"dt": 0.05},
        {"torque_noise_max": 0.3},
        {"AVAIL_TORQUE": [-2.0, 0.5, 2]},
        {"LINK_MASS_2": 2.0, "LINK_COM_POS_1": 0.4, "LINK_LENGTH_1": 1.3, "LINK_MOI": 0.7},
        {"MAX_VEL_1": 2.0, "MAX_VEL_2": 3.0, "LINK_COM_POS_2": 0.3, "LINK_MASS_1": 1.7},
    ],
)
def test_changed_dynamics_attributes(changes):
    ours, theirs = fastgym.make("Acrobot-v1"), gym.make("Acrobot-v1")
    for name, value in changes.items():
        setattr(ours.unwrapped, name, value)
        setattr(theirs.unwrapped, name, value)
    play(ours, theirs, 11, 3, np.random.default_rng(4))
    play(ours, theirs, 12, 2, np.random.default_rng(5), pump)


def test_class_attributes_are_seen_from_the_next_reset(monkeypatch):
    ours, theirs = AcrobotEnv(), GymAcrobot()
    monkeypatch.setattr(AcrobotEnv, "book_or_nips", "nips")
    monkeypatch.setattr(GymAcrobot, "book_or_nips", "nips")
    monkeypatch.setattr(AcrobotEnv, "torque_noise_max", 0.2)
    monkeypatch.setattr(GymAcrobot, "torque_noise_max", 0.2)
    play(ours, theirs, 21, 2, np.random.default_rng(6))
    assert ours._core.params()["nips"] and ours._core.params()["torque_noise_max"] == 0.2


def test_bad_attributes_are_refused_clearly():
    env = AcrobotEnv()
    with pytest.raises(ValueError, match=r"AcrobotEnv\.dt='fast': expected a number"):
        env.dt = "fast"
    assert env.dt == 0.2  # the bad value was not kept
    with pytest.raises(ValueError, match="AVAIL_TORQUE.*3 torques"):
        env.AVAIL_TORQUE = [1.0, 2.0]
    assert env.AVAIL_TORQUE == [-1.0, 0.0, +1]


def test_setting_the_state_then_stepping():
    ours, theirs = AcrobotEnv(), GymAcrobot()
    ours.reset(seed=0)
    theirs.reset(seed=0)
    rng = np.random.default_rng(7)
    for dtype in (np.float64, np.float32, np.float64):
        for _ in range(50):
            state = (rng.uniform(-1, 1, 4) * [np.pi, np.pi, 4 * np.pi, 9 * np.pi]).astype(dtype)
            ours.state, theirs.state = state, state.copy()
            assert_same_obs(ours._get_ob(), theirs._get_ob())
            assert ours._terminal() == theirs._terminal()
            a = int(rng.integers(3))
            assert_same_step(ours.step(a), theirs.step(a))


def test_check_env_passes_without_warnings():
    for render_mode in (None, "rgb_array"):
        env = fastgym.make("Acrobot-v1", render_mode=render_mode)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(env.unwrapped)
        assert [str(w.message) for w in caught] == []


def test_np_random_is_a_shared_numpy_generator():
    ours, theirs = fastgym.make("Acrobot-v1"), gym.make("Acrobot-v1")
    ours.unwrapped.torque_noise_max = theirs.unwrapped.torque_noise_max = 0.5  # steps draw
    ours.reset(seed=5)
    theirs.reset(seed=5)
    g1, g2 = ours.unwrapped.np_random, theirs.unwrapped.np_random
    assert isinstance(g1, np.random.Generator)
    for _ in range(30):
        assert g1.random() == g2.random()
        assert_same_step(ours.step(2), theirs.step(2))
    assert g1.bit_generator.state == g2.bit_generator.state
    ours.unwrapped.np_random = np.random.default_rng(99)
    theirs.unwrapped.np_random = np.random.default_rng(99)
    assert_same_obs(ours.reset()[0], theirs.reset()[0])
    assert ours.unwrapped.np_random_seed == theirs.unwrapped.np_random_seed == -1


def test_unseeded_reset_draws_os_entropy_and_reports_it():
    env = AcrobotEnv()
    o1, _ = env.reset()
    seed = env.np_random_seed
    assert isinstance(seed, int) and 0 <= seed < 2**128
    o2, _ = GymAcrobot().reset(seed=seed)
    assert_same_obs(o1, o2)


@pytest.mark.parametrize("clone", [lambda e: pickle.loads(pickle.dumps(e)), copy.deepcopy])
@pytest.mark.parametrize("where", ["after_reset", "mid_episode"])
def test_pickle_and_deepcopy_continue_the_same_trajectory(clone, where):
    env = fastgym.make("Acrobot-v1")
    env.unwrapped.torque_noise_max = 0.1
    env.unwrapped.book_or_nips = "nips"
    env.reset(seed=11)
    if where == "mid_episode":
        for _ in range(37):
            env.step(2)
    twin = clone(env)
    assert twin.unwrapped.state.dtype == env.unwrapped.state.dtype
    rng = np.random.default_rng(8)
    for _ in range(200):
        a = int(rng.integers(3))
        r1, r2 = env.step(a), twin.step(a)
        assert_same_step(r1, r2)
        if r1[2] or r1[3]:
            assert_same_obs(env.reset()[0], twin.reset()[0])
    assert _rng_state(env) == _rng_state(twin)
    assert twin.unwrapped._core.params() == env.unwrapped._core.params()


@pytest.mark.parametrize("bad", [3, -1, 0.5, "hit", None, 1.0, np.float64(1.0), np.array([1]), [0], 2**70])
def test_invalid_actions_are_refused_clearly(bad):
    env = AcrobotEnv()
    env.reset(seed=0)
    with pytest.raises(InvalidAction, match=r"invalid action .*Discrete\(3\)"):
        env.step(bad)


@pytest.mark.parametrize("good", [0, 1, 2, True, np.int64(2), np.int8(0), np.uint8(1), np.array(1)])
def test_actions_the_space_accepts_work(good):
    ours, theirs = AcrobotEnv(), GymAcrobot()
    ours.reset(seed=0)
    theirs.reset(seed=0)
    assert good in ours.action_space
    assert_same_step(ours.step(good), theirs.step(good))


def test_step_before_reset_and_after_termination():
    env = AcrobotEnv()
    with pytest.raises(ResetNeeded, match="before reset"):
        env.step(0)
    ours, theirs = AcrobotEnv(), GymAcrobot()
    o, _ = ours.reset(seed=2)
    theirs.reset(seed=2)
    while True:
        r1, r2 = ours.step(pump(o)), theirs.step(pump(o))
        assert_same_step(r1, r2)
        o = r1[0]
        if r1[2]:
            break
    # Gymnasium lets the episode go on after termination; so does fastgym.
    for a in (0, 2, 1, 2):
        assert_same_step(ours.step(a), theirs.step(a))


def test_bad_seeds_are_refused_like_gymnasium():
    for bad in (-1, 1.5, "3"):
        with pytest.raises(gym.error.Error, match="Seed must be"):
            AcrobotEnv().reset(seed=bad)


# -- the picture ---------------------------------------------------------------------------

#: Share of the pixels Gymnasium draws (non-white) at which the two frames differ by more
#: than 64 levels in some channel. The drawings agree but for anti-aliasing at the edges:
#: 4-7% on the states below; a blank frame is 100% away, a mirrored one 100% or more, an
#: upside-down one 150% or more. `test_the_threshold_rejects_broken_frames` checks them.
MAX_MISMATCH = 0.15
#: (theta1, theta2) of the states compared, none of them symmetric.
STATES = [(0.3, 0.5), (2.0, -1.0), (-2.8, 2.5), (1.2, 1.9), (-0.7, -2.2), (np.pi, 0.4)]


def mismatch(theirs, ours):
    drawn = (theirs != 255).any(-1).mean()
    return float((np.abs(theirs.astype(int) - ours.astype(int)).max(-1) > 64).mean() / drawn)


def frames(state):
    theirs = gym.make("Acrobot-v1", render_mode="rgb_array").unwrapped
    ours = AcrobotEnv(render_mode="rgb_array")
    theirs.reset(seed=0)
    ours.reset(seed=0)
    full = np.array([state[0], state[1], 0.0, 0.0])
    theirs.state, ours.state = full, full
    out = theirs.render(), ours.render()
    theirs.close()
    return out


@pytest.fixture(scope="module")
def pairs():
    return [frames(s) for s in STATES]


def test_frames_look_like_gymnasiums(pairs):
    for (theirs, ours), state in zip(pairs, STATES):
        assert ours.shape == theirs.shape == (500, 500, 3) and ours.dtype == np.uint8
        assert mismatch(theirs, ours) < MAX_MISMATCH, state
        assert np.array_equal(ours, _core.render_acrobot(*state))


def test_the_threshold_rejects_broken_frames(pairs):
    for theirs, ours in pairs:
        assert mismatch(theirs, np.full_like(ours, 255)) > MAX_MISMATCH
        assert mismatch(theirs, ours[:, ::-1]) > MAX_MISMATCH
        assert mismatch(theirs, ours[::-1]) > MAX_MISMATCH
    # The links drawn with the angles of another state.
    assert mismatch(pairs[0][0], pairs[1][1]) > MAX_MISMATCH


def test_reset_state_frame_and_render_modes():
    theirs = gym.make("Acrobot-v1", render_mode="rgb_array")
    ours = fastgym.make("Acrobot-v1", render_mode="rgb_array")
    theirs.reset(seed=4)
    ours.reset(seed=4)
    assert mismatch(theirs.render(), ours.render()) < MAX_MISMATCH
    for _ in range(20):
        theirs.step(2)
        ours.step(2)
    assert mismatch(theirs.render(), ours.render()) < MAX_MISMATCH
    theirs.close()
    assert AcrobotEnv(render_mode="rgb_array").render() is None  # nothing to draw yet
    with pytest.warns(UserWarning, match="without specifying any render mode"):
        assert fastgym.make("Acrobot-v1").unwrapped.render() is None
    with pytest.raises(ValueError, match="render_mode='video'"):
        AcrobotEnv(render_mode="video")


def test_screen_dim_attribute_sizes_the_frame():
    env = AcrobotEnv(render_mode="rgb_array")
    env.reset(seed=0)
    env.SCREEN_DIM = 200
    assert env.render().shape == (200, 200, 3)
    env.SCREEN_DIM = 0
    with pytest.raises(ValueError, match="screen_dim=0"):
        env.render()


def test_human_render_with_the_dummy_driver():
    env = fastgym.make("Acrobot-v1", render_mode="human")
    env.reset(seed=0)
    for _ in range(3):
        env.step(2)
    env.close()
    assert env.unwrapped.isopen is False

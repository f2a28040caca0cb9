"""Acrobot-v1: what is particular to fastgym's Acrobot against Gymnasium's (the checks every
env gets are in test_every_env.py)."""

import re

import gymnasium as gym
import harness as h
import numpy as np
import pytest

import fastgym
from fastgym.envs.classic_control import AcrobotEnv
from fastgym.error import InvalidAction

GymAcrobot = type(gym.make("Acrobot-v1").unwrapped)


def pump(obs):
    """Pushes the second joint the way it turns: reaches the target in about 100 steps."""
    return 2 if obs[5] >= 0 else 0


def test_trajectories_equal_gymnasiums_over_many_seeds():
    action_rng = np.random.default_rng(0)
    ours, theirs = h.pair("Acrobot-v1")
    terminated = 0
    for seed in range(60):
        # Random actions run into the 500-step limit; pumping reaches the target.
        policy = h.by_obs(pump) if seed % 2 else None
        terminated += h.play(ours, theirs, seed * 7919, 2 if seed % 2 else 1, policy, rng=action_rng).count(
            "terminated"
        )
    assert terminated >= 25


def test_big_seeds_with_the_pump_and_the_registration():
    for seed in (2**32, 2**64 + 1, 2**127):
        h.play(*h.pair("Acrobot-v1"), seed, 2, h.by_obs(pump))
    ours = fastgym.spec("Acrobot-v1")
    assert (ours.max_episode_steps, ours.reward_threshold) == (500, -100.0)
    h.play(gym.make("fastgym/Acrobot-v1"), gym.make("Acrobot-v1"), 3, 1, h.by_obs(pump))


def test_attributes_are_gymnasiums():
    ours = AcrobotEnv()
    assert ours.observation_space.dtype == np.float32
    assert ours.action_space == gym.spaces.Discrete(3)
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
            h.assert_same_value(o1, o2)
            assert ours.state.dtype == theirs.state.dtype == np.float32
            assert ours.state.tobytes() == theirs.state.tobytes()
        if bound <= 1.0:
            # (From wider starts one RK4 step overflows the angles into values that
            # Gymnasium's `wrap` loops on forever.)
            h.assert_same_step(ours.step(2), theirs.step(2))
            assert ours.state.dtype == theirs.state.dtype == np.float64
            assert ours.state.tobytes() == theirs.state.tobytes()
    assert h.rng_state(ours) == h.rng_state(theirs)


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
    h.play(*h.pair("Acrobot-v1"), 5, 3, h.by_obs(pump), options=options)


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
    h.assert_raises_as_gymnasium(
        lambda: ours.reset(seed=1, options=options), lambda: theirs.reset(seed=1, options=options), prefix_only=True
    )
    # Nothing was drawn: the next reset is the same on both.
    h.assert_same_reset(ours.reset(), theirs.reset())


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
    h.play(ours, theirs, 11, 3, rng=np.random.default_rng(4))
    h.play(ours, theirs, 12, 2, h.by_obs(pump))


def test_class_attributes_are_seen_from_the_next_reset(monkeypatch):
    ours, theirs = AcrobotEnv(), GymAcrobot()
    monkeypatch.setattr(AcrobotEnv, "book_or_nips", "nips")
    monkeypatch.setattr(GymAcrobot, "book_or_nips", "nips")
    monkeypatch.setattr(AcrobotEnv, "torque_noise_max", 0.2)
    monkeypatch.setattr(GymAcrobot, "torque_noise_max", 0.2)
    h.play(ours, theirs, 21, 2, rng=np.random.default_rng(6))
    assert ours._core.params()["book_or_nips"] == "nips" and ours._core.params()["torque_noise_max"] == 0.2
    # A torque list changed in place is seen from the next reset too.
    for env in (ours, theirs):
        env.AVAIL_TORQUE = [-1.0, 0.0, 1.0]
        env.reset(seed=3)
        env.AVAIL_TORQUE[0] = -3.0
    h.play(ours, theirs, 22, 2, rng=np.random.default_rng(7))
    assert ours._core.params()["AVAIL_TORQUE"] == (-3.0, 0.0, 1.0)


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
            h.assert_same_value(ours._get_ob(), theirs._get_ob())
            assert ours._terminal() == theirs._terminal()
            a = int(rng.integers(3))
            h.assert_same_step(ours.step(a), theirs.step(a))


def test_np_random_is_shared_with_the_noisy_torque():
    ours, theirs = h.pair("Acrobot-v1")
    ours.unwrapped.torque_noise_max = theirs.unwrapped.torque_noise_max = 0.5  # steps draw
    h.assert_np_random_shared(ours, theirs, lambda: 2, rounds=30)


@pytest.mark.parametrize("clone", h.CLONES)
@pytest.mark.parametrize("where", ["after_reset", "mid_episode"])
def test_pickles_and_copies_keep_the_dynamics(clone, where):
    env = fastgym.make("Acrobot-v1")
    env.unwrapped.torque_noise_max = 0.1
    env.unwrapped.book_or_nips = "nips"
    env.reset(seed=11)
    if where == "mid_episode":
        for _ in range(37):
            env.step(2)
    twin = h.assert_clone_continues(env, clone, 200, h.random_policy(env.action_space, np.random.default_rng(8)))
    assert twin.unwrapped.state.dtype == env.unwrapped.state.dtype
    assert twin.unwrapped._core.params() == env.unwrapped._core.params()
    assert (twin.unwrapped.torque_noise_max, twin.unwrapped.book_or_nips) == (0.1, "nips")


def test_negative_actions_index_the_torques_from_the_end_as_in_gymnasium():
    """Gymnasium's step indexes ``AVAIL_TORQUE`` with the action unchecked, so -1, -2 and -3
    are the torques of actions 2, 1 and 0: fastgym takes them too, single and batched (the
    sync env passes them on unchecked); beyond them both refuse (Gymnasium with an
    IndexError, fastgym with an InvalidAction naming the action)."""
    ours, theirs = AcrobotEnv(), GymAcrobot()
    ours.reset(seed=6)
    theirs.reset(seed=6)
    rng = np.random.default_rng(9)
    forms = [int, np.int64, np.int8, lambda a: np.array(a, dtype=np.int32)]
    actions = [forms[k % 4](int(a)) for k, a in enumerate(rng.integers(-3, 3, 300))]
    h.play_actions(ours, theirs, actions)
    for bad in (-4, 3, np.int64(-5)):
        with pytest.raises(IndexError):
            theirs.step(bad)
        with pytest.raises(InvalidAction, match=re.escape(f"invalid action {bad!r}") + r".*-3\.\.-1"):
            ours.step(bad)
    n = 4
    fast = fastgym.make_vec("Acrobot-v1", n)
    ref = gym.make_vec("fastgym/Acrobot-v1", n, vectorization_mode="sync")
    for v in (fast, ref):
        v.reset(seed=2)
    for t in range(60):
        act = rng.integers(-3, 3, n)
        a, b = fast.step(act), ref.step(act)
        for x, y in zip(a[:4], b[:4]):
            assert x.dtype == y.dtype and x.tobytes() == y.tobytes(), t
    with pytest.raises(InvalidAction, match="sub-env 1"):
        fast.step(np.array([0, -4, 1, 2]))


def test_old_pickles_fail_naming_the_version_they_came_from():
    """fastgym 0.1.0 pickled AcrobotCore as a tuple read by position."""
    params = ([0.2, 1.0, 1.0, 1.0, 1.0, 0.5, 0.5, 1.0, 4 * np.pi, 9 * np.pi], [-1.0, 0.0, 1.0], 0.0, False)
    old = (params, ([0.0] * 4, True), None)
    with pytest.raises(
        ValueError, match=r"Acrobot was pickled by fastgym 0\.1\.0 or earlier \(pickle format version 0"
    ):
        AcrobotEnv()._core.__setstate__(old)


def test_an_infinite_torque_noise_is_refused_clearly():
    """Gymnasium's step would raise NumPy's OverflowError for ``uniform(-inf, inf)``:
    fastgym refuses the value when it is set, keeping the one before."""
    theirs = GymAcrobot()
    theirs.reset(seed=0)
    theirs.torque_noise_max = np.inf
    with pytest.raises(OverflowError):
        theirs.step(1)
    env = AcrobotEnv()
    with pytest.raises(ValueError, match="torque_noise_max=inf"):
        env.torque_noise_max = np.inf
    assert env.torque_noise_max == 0.0


def test_stepping_after_termination_goes_on_as_in_gymnasium():
    ours, theirs = AcrobotEnv(), GymAcrobot()
    o, _ = ours.reset(seed=2)
    theirs.reset(seed=2)
    while True:
        r1, r2 = ours.step(pump(o)), theirs.step(pump(o))
        h.assert_same_step(r1, r2)
        o = r1[0]
        if r1[2]:
            break
    # Gymnasium lets the episode go on after termination; so does fastgym.
    h.play_actions(ours, theirs, (0, 2, 1, 2))


# -- the picture ---------------------------------------------------------------------------

#: Share of the pixels Gymnasium draws (non-white) at which the two frames differ by more
#: than 64 levels in some channel. The drawings agree but for anti-aliasing at the edges:
#: 4-7% on the states below; a blank frame is 100% away, a mirrored one 100% or more, an
#: upside-down one 150% or more. `test_the_threshold_rejects_broken_frames` checks them.
MAX_MISMATCH = 0.15
#: (theta1, theta2) of the states compared, none of them symmetric.
STATES = [(0.3, 0.5), (2.0, -1.0), (-2.8, 2.5), (1.2, 1.9), (-0.7, -2.2), (np.pi, 0.4)]


def set_angles(state):
    return lambda env: setattr(env, "state", np.array([state[0], state[1], 0.0, 0.0]))


@pytest.fixture(scope="module")
def frames():
    return [(*h.frame_pair("Acrobot-v1", set_angles(state)), state) for state in STATES]


def test_frames_look_like_gymnasiums(frames):
    h.assert_frames_close(frames, h.mismatch, MAX_MISMATCH, shape=(500, 500, 3))
    # The batch draws each sub-env as the single env does.
    batch = fastgym.make_vec("Acrobot-v1", len(frames), render_mode="rgb_array")
    batch.reset(seed=0)
    batch.set_attr("state", [np.array([s[0], s[1], 0.0, 0.0]) for _, _, s in frames])
    for (_, ours, state), drawn in zip(frames, batch.render()):
        assert np.array_equal(ours, drawn), state


def test_the_threshold_rejects_broken_frames(frames):
    for theirs, ours, state in frames:
        h.assert_rejected(theirs, h.mirrored_and_blank(ours), h.mismatch, MAX_MISMATCH, state)
    # The links drawn with the angles of another state.
    assert h.mismatch(frames[0][0], frames[1][1]) > MAX_MISMATCH


def test_frames_through_an_episode():
    h.assert_frames_follow_gymnasium("Acrobot-v1", [2] * 20, h.mismatch, MAX_MISMATCH, every=20)


def test_screen_dim_attribute_sizes_the_frame():
    env = AcrobotEnv(render_mode="rgb_array")
    env.reset(seed=0)
    env.SCREEN_DIM = 200
    assert env.render().shape == (200, 200, 3)
    env.SCREEN_DIM = 0
    with pytest.raises(ValueError, match="screen_dim=0"):
        env.render()

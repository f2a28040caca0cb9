"""Taxi-v4: fastgym's env against Gymnasium's, bit for bit, and its Python face."""

import copy
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import fastgym
from fastgym import dp
from fastgym.envs.toy_text.taxi import TaxiEnv
from fastgym.error import BadKeyword, InvalidAction, ResetNeeded, UnknownEnv

pytestmark = pytest.mark.filterwarnings("ignore:.*Taxi-v3 is out of date:DeprecationWarning")

VARIANTS = [
    pytest.param({}, id="dry"),
    pytest.param({"is_rainy": True}, id="rainy"),
    pytest.param({"fickle_passenger": True}, id="fickle"),
    pytest.param({"is_rainy": True, "fickle_passenger": True}, id="rainy-fickle"),
    pytest.param(
        {"is_rainy": True, "fickle_passenger": True, "rainy_probability": 0.55, "fickle_probability": 0.9},
        id="tuned",
    ),
]


def _rng_state(env):
    return env.unwrapped.np_random.bit_generator.state


def assert_same_info(i1, i2, where):
    assert i1.keys() == i2.keys() == {"prob", "action_mask"}, where
    assert i1["prob"] == i2["prob"] and type(i1["prob"]) is type(i2["prob"]) is float, (where, i1, i2)
    m1, m2 = i1["action_mask"], i2["action_mask"]
    assert m1.dtype == m2.dtype == np.int8 and m1.shape == (6,) and np.array_equal(m1, m2), (where, m1, m2)


def assert_same_step(r1, r2, where):
    assert r1[0] == r2[0] and type(r1[0]) is type(r2[0]) is int, (where, r1, r2)
    assert r1[1] == r2[1] and type(r1[1]) is type(r2[1]) is int, (where, r1, r2)
    assert r1[2:4] == r2[2:4] and all(type(x) is bool for x in r1[2:4]), (where, r1, r2)
    assert_same_info(r1[4], r2[4], where)


def play(ours, theirs, seed, episodes, action_rng, masked=False):
    """Plays ``episodes`` through make's wrappers (TimeLimit included), seeding only the
    first reset, and asserts every step is identical. Returns how the episodes ended."""
    ends = []
    for ep in range(episodes):
        s = seed if ep == 0 else None
        (o1, i1), (o2, i2) = ours.reset(seed=s), theirs.reset(seed=s)
        assert o1 == o2 and type(o1) is type(o2) is int, (seed, ep)
        assert_same_info(i1, i2, (seed, ep))
        assert ours.unwrapped.fickle_step == theirs.unwrapped.fickle_step
        for t in range(250):
            mask = i1["action_mask"]
            if masked and mask.any() and action_rng.random() < 0.9:
                a = int(action_rng.choice(np.flatnonzero(mask)))
            else:
                a = int(action_rng.integers(6))
            r1, r2 = ours.step(a), theirs.step(a)
            assert_same_step(r1, r2, (seed, ep, t))
            i1 = r1[4]
            if r1[2] or r1[3]:
                ends.append("terminated" if r1[2] else "truncated")
                break
    assert _rng_state(ours) == _rng_state(theirs)
    return ends


@pytest.mark.parametrize("kwargs", VARIANTS)
def test_trajectories_equal_gymnasiums(kwargs):
    action_rng = np.random.default_rng(7)
    ends = []
    for seed in range(0, 36, 3):
        ours, theirs = fastgym.make("Taxi-v4", **kwargs), gym.make("Taxi-v4", **kwargs)
        ends += play(ours, theirs, seed, 6, action_rng, masked=seed % 2 == 0)
    # Both ways an episode ends are exercised: deliveries and the 200-step time limit.
    assert "terminated" in ends and "truncated" in ends


def test_fickle_passengers_change_their_minds_as_gymnasiums_do():
    kwargs = {"fickle_passenger": True, "fickle_probability": 1.0}
    ours, theirs = fastgym.make("Taxi-v4", **kwargs), gym.make("Taxi-v4", **kwargs)
    solution = dp.optimal(ours)
    changed = 0
    for seed in range(40):
        o1, _ = ours.reset(seed=seed)
        o2, _ = theirs.reset(seed=seed)
        goal = ours.unwrapped.decode(o1)[3]
        for t in range(200):
            a = int(solution.policy[o1])
            r1, r2 = ours.step(a), theirs.step(a)
            assert_same_step(r1, r2, (seed, t))
            o1 = r1[0]
            changed += ours.unwrapped.decode(o1)[3] != goal
            goal = ours.unwrapped.decode(o1)[3]
            if r1[2]:
                break
        assert r1[2], "the optimal policy delivers even a fickle passenger"
    assert changed == 40  # with probability 1, every passenger changes their mind once


def test_big_seeds_and_registration():
    for seed in (2**32, 2**64 + 1, 2**127, 2**300 + 5):
        play(fastgym.make("Taxi-v4"), gym.make("Taxi-v4"), seed, 3, np.random.default_rng(seed % 97))
    ours, theirs = fastgym.spec("Taxi-v4"), gym.spec("Taxi-v4")
    assert ours.max_episode_steps == theirs.max_episode_steps == 200
    assert ours.reward_threshold == theirs.reward_threshold == 8
    assert ours.kwargs == theirs.kwargs == {}
    assert isinstance(gym.make("fastgym/Taxi-v4").unwrapped, TaxiEnv)


def test_taxi_v3_is_refused_as_gymnasium_refuses_it():
    # Gymnasium 1.4 registers only Taxi-v4; gym.make("Taxi-v3") raises DeprecatedEnv.
    with pytest.raises(gym.error.Error):
        gym.make("Taxi-v3")
    with pytest.raises(UnknownEnv, match=r"old id: use fastgym.make\('Taxi-v4'\)"):
        fastgym.make("Taxi-v3")


@pytest.mark.parametrize("kwargs", VARIANTS)
def test_model_equals_gymnasiums_entry_for_entry(kwargs):
    ours, theirs = TaxiEnv(**kwargs), gym.make("Taxi-v4", **kwargs).unwrapped
    assert ours.P == theirs.P
    for s in (0, 123, 499):
        for a in range(6):
            for e1, e2 in zip(ours.P[s][a], theirs.P[s][a]):
                assert [type(x) for x in e1] == [type(x) for x in e2]
    assert ours.initial_state_distrib.dtype == np.float64
    assert np.array_equal(ours.initial_state_distrib, theirs.initial_state_distrib)
    assert ours._rainy_lateral_probability == theirs._rainy_lateral_probability
    assert (ours.rainy_probability, ours.fickle_probability) == (theirs.rainy_probability, theirs.fickle_probability)
    assert np.array_equal(ours.desc, theirs.desc) and ours.locs == theirs.locs
    assert ours.locs_colors == theirs.locs_colors and (ours.max_row, ours.max_col) == (theirs.max_row, theirs.max_col)


def test_encode_decode_and_action_masks_equal_gymnasiums():
    ours, theirs = TaxiEnv(), gym.make("Taxi-v4").unwrapped
    for s in range(500):
        d = ours.decode(s)
        assert d == theirs.decode(s) and all(type(x) is int for x in d)
        assert ours.encode(*d) == theirs.encode(*d) == s
        m1, m2 = ours.action_mask(s), theirs.action_mask(s)
        assert m1.dtype == m2.dtype and np.array_equal(m1, m2)
    with pytest.raises(ValueError, match="500 is not a Taxi state"):
        ours.decode(500)


def test_setting_the_state_as_tutorials_do():
    ours, theirs = fastgym.make("Taxi-v4"), gym.make("Taxi-v4")
    ours.reset(seed=1)
    theirs.reset(seed=1)
    ours.unwrapped.s = theirs.unwrapped.s = 328
    for a in (1, 1, 3, 0, 4, 2, 5):
        assert_same_step(ours.step(a), theirs.step(a), a)
    assert ours.unwrapped.s == theirs.unwrapped.s and ours.unwrapped.lastaction == theirs.unwrapped.lastaction
    with pytest.raises(ValueError, match="not a Taxi state"):
        ours.unwrapped.s = 500


def test_stepping_on_after_a_delivery_follows_p_as_gymnasium_does():
    ours, theirs = TaxiEnv(), gym.make("Taxi-v4").unwrapped
    for env in (ours, theirs):
        env.reset(seed=0)
        env.s = env.encode(4, 3, 4, 3)  # at Blue with the passenger, who wants Blue
    r1, r2 = ours.step(5), theirs.step(5)
    assert r1[1:3] == (20, True)
    assert_same_step(r1, r2, "delivery")
    for a in (4, 5, 0, 1, 4):
        assert_same_step(ours.step(a), theirs.step(a), a)


def test_np_random_is_a_shared_numpy_generator():
    ours, theirs = fastgym.make("Taxi-v4", is_rainy=True), gym.make("Taxi-v4", is_rainy=True)
    ours.reset(seed=5)
    theirs.reset(seed=5)
    g1, g2 = ours.unwrapped.np_random, theirs.unwrapped.np_random
    for t in range(60):
        assert g1.random() == g2.random()
        assert_same_step(ours.step(t % 6), theirs.step(t % 6), t)
    assert g1.bit_generator.state == g2.bit_generator.state


def test_check_env_passes_without_warnings():
    for kwargs in ({}, {"is_rainy": True, "fickle_passenger": True}):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(fastgym.make("Taxi-v4", **kwargs).unwrapped)
        assert [str(w.message) for w in caught] == []


@pytest.mark.parametrize("clone", [lambda e: pickle.loads(pickle.dumps(e)), copy.deepcopy])
def test_pickle_and_deepcopy_continue_the_same_trajectory(clone):
    env = fastgym.make("Taxi-v4", is_rainy=True, fickle_passenger=True, fickle_probability=0.7)
    env.reset(seed=11)
    for a in (0, 1, 2):
        env.step(a)
    twin = clone(env)
    assert twin.unwrapped.P == env.unwrapped.P
    assert twin.unwrapped.fickle_step == env.unwrapped.fickle_step
    rng = np.random.default_rng(0)
    for t in range(300):
        a = int(rng.integers(6))
        r1, r2 = env.step(a), twin.step(a)
        assert_same_step(r1, r2, t)
        if r1[2] or r1[3]:
            assert env.reset()[0] == twin.reset()[0]
    assert _rng_state(env) == _rng_state(twin)


@pytest.mark.parametrize("bad", [6, -1, 0.5, "north", None, 1.0, np.float64(1.0), np.array([1]), [0]])
def test_invalid_actions_are_refused_clearly(bad):
    env = TaxiEnv()
    env.reset(seed=0)
    with pytest.raises(InvalidAction, match=r"invalid action .*Discrete\(6\)"):
        env.step(bad)


@pytest.mark.parametrize("good", [0, 5, True, np.int64(3), np.uint8(4), np.array(2)])
def test_actions_the_space_accepts_work(good):
    env = TaxiEnv()
    env.reset(seed=0)
    assert good in env.action_space
    env.step(good)


def test_step_and_render_before_reset():
    env = TaxiEnv(render_mode="ansi")
    with pytest.raises(ResetNeeded, match="before reset"):
        env.step(0)
    with pytest.raises(ResetNeeded):
        env.render()
    with pytest.raises(ResetNeeded):
        env.s
    with pytest.raises(ResetNeeded, match="cannot set the state before reset"):
        env.s = 3
    assert env.lastaction is None and env.fickle_step is False


def test_bad_keywords_are_refused_clearly():
    with pytest.raises(BadKeyword, match="Did you mean 'is_rainy'"):
        fastgym.make("Taxi-v4", rainy=True)
    with pytest.raises(ValueError, match=r"rainy_probability=1.5 is not a probability"):
        TaxiEnv(is_rainy=True, rainy_probability=1.5)
    with pytest.raises(ValueError, match=r"fickle_probability=NaN is not a probability"):
        TaxiEnv(fickle_probability=float("nan"))
    with pytest.raises(TypeError, match="rainy_probability must be a number"):
        TaxiEnv(rainy_probability="0.8")
    with pytest.raises(TypeError, match="is_rainy must be True or False"):
        TaxiEnv(is_rainy="yes")
    with pytest.raises(ValueError, match="render_mode='video'"):
        TaxiEnv(render_mode="video")


# --------------------------------------------------------------------------- pictures


def test_ansi_render_is_gymnasiums_string():
    ours = fastgym.make("Taxi-v4", render_mode="ansi")
    theirs = gym.make("Taxi-v4", render_mode="ansi")
    rng = np.random.default_rng(3)
    seen_aboard = False
    for seed in range(25):
        ours.reset(seed=seed)
        theirs.reset(seed=seed)
        assert ours.render() == theirs.render()
        for t in range(40):
            a = int(rng.integers(6))
            r = ours.step(a)
            theirs.step(a)
            assert ours.render() == theirs.render(), (seed, t)
            seen_aboard |= ours.unwrapped.decode(r[0])[2] == 4
    assert seen_aboard
    # Every state, including those with the taxi on the passenger's or the destination's pad.
    u1, u2 = ours.unwrapped, theirs.unwrapped
    for s in range(500):
        u1.s, u2.s = s, s
        u1.lastaction = u2.lastaction = s % 6
        assert u1.render() == u2.render(), s


def _frame(env, s, lastaction):
    u = env.unwrapped
    u.s = s
    u.lastaction = lastaction
    return env.render().astype(np.int16)


def test_rgb_array_looks_like_gymnasiums():
    """fastgym draws its own pixel art in Gymnasium's layout. Wherever Gymnasium's picture
    of a state differs from its picture of a nearby state (the taxi one square over, the
    passenger aboard or elsewhere, another destination, another heading), ours must be
    closer to the right one: a taxi drawn in the wrong square, in the wrong colour or
    facing the wrong way, a missing passenger or destination would fail."""
    ours = fastgym.make("Taxi-v4", render_mode="rgb_array")
    theirs = gym.make("Taxi-v4", render_mode="rgb_array")
    ours.reset(seed=0)
    theirs.reset(seed=0)
    u = ours.unwrapped
    rng = np.random.default_rng(0)
    ratios = []
    for s in rng.choice(500, size=8, replace=False):
        r, c, p, d = u.decode(int(s))
        for heading in (0, 1, 2, 3):
            mine, ref = _frame(ours, int(s), heading), _frame(theirs, int(s), heading)
            assert mine.shape == ref.shape == (456, 536, 3) and ours.render().dtype == np.uint8
            # The whole picture is close: the same background, pads and walls.
            assert np.abs(mine - ref).mean() < 3.0, (s, heading)
            nearby = [
                (u.encode(min(r + 1, 4), c, p, d), heading),
                (u.encode(r, (c + 1) % 5, p, d), heading),
                (u.encode(r, c, 4 if p < 4 else 0, d), heading),
                (u.encode(r, c, p, (d + 1) % 4), heading),
                (int(s), (heading + 1) % 4),
                (int(s), (heading + 2) % 4),
            ]
            for s2, h2 in nearby:
                other = _frame(theirs, s2, h2)
                region = np.any(other != ref, axis=-1)
                if region.sum() < 50:
                    continue
                right = np.abs(mine - ref)[region].mean()
                wrong = np.abs(mine - other)[region].mean()
                # (A taxi on a pad, facing east or west, is the closest call: about 0.83.)
                assert right < 0.9 * wrong, (u.decode(int(s)), heading, u.decode(s2), h2, right, wrong)
                ratios.append(right / wrong)
    assert len(ratios) > 150 and np.mean(ratios) < 0.3


def test_rgb_array_turns_the_taxi_when_drawn_as_gymnasium_does():
    # Gymnasium turns the taxi at render time, to the last action if it was a move.
    ours = fastgym.make("Taxi-v4", render_mode="rgb_array")
    theirs = gym.make("Taxi-v4", render_mode="rgb_array")
    ours.reset(seed=2)
    theirs.reset(seed=2)
    for a in (2, 4, 1, 5, 3):
        ours.step(a)
        theirs.step(a)
        if a != 1:  # skip a render: the heading then lags as it does in Gymnasium
            ours.render()
            theirs.render()
        assert ours.unwrapped.taxi_orientation == theirs.unwrapped.taxi_orientation


def test_human_render_with_the_dummy_driver():
    env = TaxiEnv(render_mode="human")
    env.reset(seed=0)
    env.step(1)
    env.close()


def test_render_without_a_mode_warns_like_gymnasium():
    env = fastgym.make("Taxi-v4")
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="without specifying any render mode"):
        assert env.unwrapped.render() is None

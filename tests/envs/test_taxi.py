"""Taxi-v4: what is particular to fastgym's Taxi against Gymnasium's (the checks every env gets
are in test_every_env.py)."""

import gymnasium as gym
import harness as h
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import fastgym
from fastgym import _core, dp
from fastgym.envs.toy_text.taxi import TaxiEnv
from fastgym.error import BadKeyword, ResetNeeded, UnknownEnv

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


def masked_policy(rng, masked):
    """Random actions; with ``masked``, nine in ten of them among those the info's action mask
    allows."""

    def policy(obs, t, info):
        if masked and info["action_mask"].any() and rng.random() < 0.9:
            return int(rng.choice(np.flatnonzero(info["action_mask"])))
        return int(rng.integers(6))

    return policy


def same_fickle_step(ours, theirs, where):
    assert ours.unwrapped.fickle_step == theirs.unwrapped.fickle_step, where


@pytest.mark.parametrize("kwargs", VARIANTS)
def test_trajectories_equal_gymnasiums(kwargs):
    action_rng = np.random.default_rng(7)
    ends = []
    for k, seed in enumerate(range(0, 36, 5)):
        policy = masked_policy(action_rng, masked=k % 2 == 0)
        ends += h.play(*h.pair("Taxi-v4", **kwargs), seed, 6, policy, check=same_fickle_step)
    # Both ways an episode ends are exercised: deliveries and the 200-step time limit.
    assert "terminated" in ends and "truncated" in ends


def test_fickle_passengers_change_their_minds_as_gymnasiums_do():
    kwargs = {"fickle_passenger": True, "fickle_probability": 1.0}
    ours, theirs = h.pair("Taxi-v4", **kwargs)
    solution = dp.optimal(ours)
    changed = 0
    for seed in range(40):
        o1, _ = ours.reset(seed=seed)
        o2, _ = theirs.reset(seed=seed)
        goal = ours.unwrapped.decode(o1)[3]
        for t in range(200):
            a = int(solution.policy[o1])
            r1, r2 = ours.step(a), theirs.step(a)
            h.assert_same_step(r1, r2, (seed, t))
            o1 = r1[0]
            changed += ours.unwrapped.decode(o1)[3] != goal
            goal = ours.unwrapped.decode(o1)[3]
            if r1[2]:
                break
        assert r1[2], "the optimal policy delivers even a fickle passenger"
    assert changed == 40  # with probability 1, every passenger changes their mind once


def test_infos_hold_the_probability_and_the_action_mask():
    env = fastgym.make("Taxi-v4")
    for info in (env.reset(seed=0)[1], env.step(0)[4]):
        assert info.keys() == {"prob", "action_mask"} and type(info["prob"]) is float
        mask = info["action_mask"]
        assert mask.dtype == np.int8 and mask.shape == (6,)


def test_the_registration():
    ours = fastgym.spec("Taxi-v4")
    assert (ours.max_episode_steps, ours.reward_threshold, ours.kwargs) == (200, 8, {})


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
    h.assert_same_value(ours.P, theirs.P)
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
    h.play_actions(ours, theirs, (1, 1, 3, 0, 4, 2, 5))
    assert ours.unwrapped.s == theirs.unwrapped.s and ours.unwrapped.lastaction == theirs.unwrapped.lastaction
    with pytest.raises(ValueError, match="not a Taxi state"):
        ours.unwrapped.s = 500


def test_stepping_on_after_a_delivery_follows_p_as_gymnasium_does():
    ours, theirs = h.unwrapped_pair("Taxi-v4")
    for env in (ours, theirs):
        env.reset(seed=0)
        env.s = env.encode(4, 3, 4, 3)  # at Blue with the passenger, who wants Blue
    r1, r2 = ours.step(5), theirs.step(5)
    assert r1[1:3] == (20, True)
    h.assert_same_step(r1, r2, "delivery")
    h.play_actions(ours, theirs, (4, 5, 0, 1, 4))


def test_np_random_is_shared_in_the_rain():
    actions = iter(range(10**6))
    h.assert_np_random_shared(*h.pair("Taxi-v4", is_rainy=True), lambda: next(actions) % 6, rounds=60)


def test_check_env_passes_without_warnings_in_the_rain_with_a_fickle_passenger(monkeypatch):
    h.unpace(monkeypatch, "Taxi-v4")  # (check_env draws in human mode too)
    kwargs = {"is_rainy": True, "fickle_passenger": True}
    assert h.warnings_of(lambda: check_env(fastgym.make("Taxi-v4", **kwargs).unwrapped)) == []


@pytest.mark.parametrize("clone", h.CLONES)
def test_pickles_and_copies_keep_the_rules_and_the_fickle_step(clone):
    env = fastgym.make("Taxi-v4", is_rainy=True, fickle_passenger=True, fickle_probability=0.7)
    env.reset(seed=11)
    for a in (0, 1, 2):
        env.step(a)
    copied = clone(env)
    assert copied.unwrapped.P == env.unwrapped.P
    assert copied.unwrapped.fickle_step == env.unwrapped.fickle_step
    h.assert_clone_continues(env, clone, 300, masked_policy(np.random.default_rng(0), masked=False))


def test_an_old_pickle_fails_naming_the_version_it_came_from():
    # fastgym 0.1.0's TaxiCore pickled as TaxiCore(*keywords) and (keywords, state, heading, rng).
    revived = _core.TaxiCore(False, False, 0.8, 0.3)
    with pytest.raises(ValueError, match=r"Taxi was pickled by fastgym 0\.1\.0 or earlier \(pickle format version 0"):
        revived.__setstate__(((False, False, 0.8, 0.3), (328, False, None), 0, None))
    env = TaxiEnv(is_rainy=True, rainy_probability=0.6)
    env.reset(seed=4)
    env.step(2)
    saved = env._core.__getstate__()
    assert saved["params"] == {
        "is_rainy": True,
        "fickle_passenger": False,
        "rainy_probability": 0.6,
        "fickle_probability": 0.3,
    }
    assert saved["state"] == {"s": env.s, "fickle_step": False, "lastaction": 2, "taxi_orientation": 0}


def test_setting_the_state_before_reset():
    env = TaxiEnv(render_mode="ansi")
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
    drawn = {}  # Gymnasium's frame of each (state, heading): a state's headings are each other's nearby

    def gymnasiums(s, heading):
        if (s, heading) not in drawn:
            drawn[s, heading] = _frame(theirs, s, heading)
        return drawn[s, heading]

    for s in rng.choice(500, size=8, replace=False):
        r, c, p, d = u.decode(int(s))
        for heading in (0, 1, 2, 3):
            mine, ref = _frame(ours, int(s), heading), gymnasiums(int(s), heading)
            assert mine.shape == ref.shape == (456, 536, 3) and ours.render().dtype == np.uint8
            # The whole picture is close: the same background, pads and walls.
            off = np.abs(mine - ref)
            assert off.mean() < 3.0, (s, heading)
            nearby = [
                (u.encode(min(r + 1, 4), c, p, d), heading),
                (u.encode(r, (c + 1) % 5, p, d), heading),
                (u.encode(r, c, 4 if p < 4 else 0, d), heading),
                (u.encode(r, c, p, (d + 1) % 4), heading),
                (int(s), (heading + 1) % 4),
                (int(s), (heading + 2) % 4),
            ]
            for s2, h2 in nearby:
                other = gymnasiums(s2, h2)
                region = np.any(other != ref, axis=-1)
                if region.sum() < 50:
                    continue
                right = off[region].mean()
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


def test_get_surf_loc_is_gymnasiums():
    ours, theirs = h.unwrapped_pair("Taxi-v4")
    for loc in [(0, 0), (4, 3), (2, 1), (1, 4)]:
        assert ours.get_surf_loc(loc) == theirs.get_surf_loc(loc)


@pytest.mark.parametrize("env_id", ["FrozenLake-v1", "CliffWalking-v1", "Taxi-v4"])
def test_an_invalid_action_is_also_an_assertion_error(env_id):
    """Code written for Gymnasium's envs, which assert that the action space contains the
    action, catches fastgym's refusal with ``except AssertionError``."""
    env = fastgym.make(env_id)
    env.reset(seed=0)
    with pytest.raises(AssertionError, match="invalid action"):
        env.step(99)
    vec = fastgym.make_vec(env_id, 2)
    vec.reset(seed=0)
    with pytest.raises(AssertionError, match="invalid action"):
        vec.step(np.array([0, 99]))

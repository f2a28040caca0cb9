"""The Monte Carlo chapter of Sutton & Barto: exploring starts, epsilon-soft control, importance
sampling; Blackjack's start-state reset option; the one-state MDP of Figure 5.4."""

import copy
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import fastgym
from fastgym import dp, mc
from fastgym._tabular import rng_state
from fastgym.envs.toy_text import InfiniteVarianceEnv
from fastgym.error import InvalidAction, ResetNeeded

BOOK_STATE = (13, 2, 1)
DECK = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 10, 10, 10]


def _equal(a, b):
    assert set(a) == set(b), set(a) ^ set(b)
    for k in a:
        assert np.array_equal(a[k], b[k]), (k, a[k], b[k])
        assert np.array_equal(a.counts[k], b.counts[k]), (k, a.counts[k], b.counts[k])
    assert set(a.weights) == set(b.weights)
    for k in a.weights:
        assert np.array_equal(a.weights[k], b.weights[k]), (k, a.weights[k], b.weights[k])


def _stick20(obs):
    return 0 if obs[0] >= 20 else 1


class PyInfiniteVariance(gym.Env):
    """The book's Example 5.5 written directly in Python, as a Gymnasium toy-text env would:
    the generic path's reference for fastgym's InfiniteVariance-v0."""

    observation_space = gym.spaces.Discrete(2)
    action_space = gym.spaces.Discrete(2)

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        if options and options.get("state", 0) != 0:
            raise ValueError("only state 0")
        return 0, {}

    def step(self, action):
        if action == 0 and self.np_random.random() < 0.9:
            return 0, 0.0, False, False, {}
        return 1, 1.0 if action == 0 else 0.0, True, False, {}


# -- Blackjack's reset option ----------------------------------------------------------------


def _decision_states():
    return [(s, d, u) for u in (0, 1) for s in (range(12, 22) if u else range(4, 22)) for d in range(1, 11)]


def test_reset_option_starts_at_every_decision_state_with_the_documented_hand():
    env = fastgym.make("Blackjack-v1")
    for i, state in enumerate(_decision_states()):
        obs, info = env.reset(seed=i, options={"state": state})
        assert obs == state and info == {}
        assert all(type(x) is int for x in obs)
        s, d, u = state
        player, dealer = env.unwrapped.player, env.unwrapped.dealer
        if u:
            assert player == ([1, 5, 5] if s == 21 else [1, s - 11])
        else:
            assert player == ([10, 9, 2] if s == 21 else [2, s - 2] if s <= 11 else [10, s - 10])
        assert len(dealer) == 2 and dealer[0] == d
        assert sorted(player) != [1, 10]  # never a natural


def test_reset_option_draws_the_hidden_card_suit_and_picture_in_that_order():
    env = fastgym.make("Blackjack-v1")
    for seed in range(60):
        d = 1 + seed % 10
        env.reset(seed=seed, options={"state": (15, d, 0)})
        rng = np.random.default_rng(seed)
        hidden = int(rng.choice(DECK))
        suit = rng.choice(["C", "D", "H", "S"])
        picture = {1: "A", 10: None}.get(d, str(d))
        if picture is None:
            picture = rng.choice(["J", "Q", "K"])
        base = env.unwrapped
        assert base.dealer == [d, hidden]
        assert base.dealer_top_card_suit == suit and base.dealer_top_card_value_str == picture
        assert base.np_random.bit_generator.state == rng.bit_generator.state


def test_a_started_game_plays_on_as_gymnasiums_started_the_same_way():
    """Gymnasium's Blackjack takes no reset options; fastgym.mc starts it by setting the hands
    with the same draws, and from there both envs give the same steps."""
    action_rng = np.random.default_rng(0)
    for rules in (dict(sab=True), dict(sab=False, natural=True)):
        ours, theirs = fastgym.make("Blackjack-v1", **rules), gym.make("Blackjack-v1", **rules)
        for i, state in enumerate(_decision_states()):
            seed = i if i % 3 == 0 else None
            assert ours.reset(seed=seed, options={"state": state})[0] == mc._start(theirs, state, seed) == state
            while True:
                action = int(action_rng.integers(0, 2))
                r1, r2 = ours.step(action), theirs.step(action)
                assert r1 == r2, (state, r1, r2)
                if r1[2]:
                    break
        assert ours.unwrapped.np_random.bit_generator.state == theirs.unwrapped.np_random.bit_generator.state


def test_no_state_option_deals_as_gymnasium_does():
    ours, theirs = fastgym.make("Blackjack-v1"), gym.make("Blackjack-v1")
    for seed in range(20):
        options = [None, {}, {"state": None}][seed % 3]
        assert ours.reset(seed=seed, options=options) == theirs.reset(seed=seed)


def test_reset_option_accepts_numpy_ints_and_bools():
    env = fastgym.make("Blackjack-v1")
    assert env.reset(seed=0, options={"state": (np.int64(18), np.int32(10), np.True_)})[0] == (18, 10, 1)
    assert env.reset(options={"state": [20, 1, False]})[0] == (20, 1, 0)


@pytest.mark.parametrize(
    "state,match",
    [
        ((11, 2, 1), "usable ace and sums to 11"),
        ((22, 2, 1), "usable ace and sums to 22"),
        ((22, 5, 0), "player sum 22"),
        ((3, 5, 0), "player sum 3"),
        ((-1, 5, 0), "player sum -1"),
        ((300, 5, 0), "player sum 300"),
        ((15, 0, 0), "dealer card 0"),
        ((15, 11, 0), "dealer card 11"),
        ((15, 5, 2), "usable_ace must be 0 or 1"),
        ((15, 5), "tuple of ints"),
        ((15.0, 5, 0), "tuple of ints"),
        ("15,5,0", "tuple of ints"),
    ],
)
def test_reset_option_refuses_states_no_game_starts_at(state, match):
    env = fastgym.make("Blackjack-v1")
    env.reset(seed=1)
    before = env.unwrapped.np_random.bit_generator.state
    with pytest.raises(ValueError, match=match):
        env.reset(options={"state": state})
    assert env.unwrapped.np_random.bit_generator.state == before


def test_reset_option_refuses_unknown_options_and_the_core_checks_too():
    env = fastgym.make("Blackjack-v1")
    with pytest.raises(ValueError, match="unknown option.*'start'"):
        env.reset(options={"start": (13, 2, 1)})
    with pytest.raises(TypeError, match="options must be a dict"):
        env.reset(options=[("state", (13, 2, 1))])
    with pytest.raises(ValueError, match=r"at \(13, 12, 0\).*dealer card 12"):
        env.reset(options={"state": (13, 12, False)})
    with pytest.raises(ValueError, match=r"at \(300, 2, 1\).*usable ace and sums to 300"):
        env.reset(options={"state": (300, 2, True)})
    with pytest.raises(ValueError, match="usable_ace must be 0 or 1"):
        env.reset(options={"state": (13, 2, 2)})


def test_started_game_pickles_and_checks():
    env = fastgym.make("Blackjack-v1")
    env.reset(seed=4, options={"state": (16, 10, 0)})
    twin = pickle.loads(pickle.dumps(env))
    assert twin.unwrapped.player == env.unwrapped.player
    for _ in range(30):
        r1, r2 = env.step(1), twin.step(1)
        assert r1 == r2
        if r1[2]:
            assert env.reset(options={"state": (12, 3, 1)}) == twin.reset(options={"state": (12, 3, 1)})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(fastgym.make("Blackjack-v1").unwrapped)
    assert [str(w.message) for w in caught] == []


# -- InfiniteVariance-v0 -----------------------------------------------------------------------


def test_infinite_variance_is_registered_and_passes_check_env():
    env = fastgym.make("InfiniteVariance-v0")
    assert isinstance(env.unwrapped, InfiniteVarianceEnv)
    assert isinstance(gym.make("fastgym/InfiniteVariance-v0").unwrapped, InfiniteVarianceEnv)
    assert env.spec.max_episode_steps is None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    assert [str(w.message) for w in caught] == []
    assert env.unwrapped.P[0][0] == [(0.9, 0, 0.0, False), (pytest.approx(0.1), 1, 1.0, True)]
    assert env.unwrapped.P[0][1] == [(1.0, 1, 0.0, True)]
    assert InfiniteVarianceEnv.__doc__.count("## ") >= 8


def test_infinite_variance_steps_as_the_book_writes_it_drawing_from_np_random():
    ours, ref = fastgym.make("InfiniteVariance-v0"), PyInfiniteVariance()
    action_rng = np.random.default_rng(3)
    for episode in range(300):
        seed = 7 if episode == 0 else None
        assert ours.reset(seed=seed) == ref.reset(seed=seed) == (0, {})
        while True:
            a = int(action_rng.integers(0, 2))
            r1, r2 = ours.step(a), ref.step(a)
            assert r1 == r2
            assert type(r1[0]) is int and type(r1[1]) is float
            if r1[2]:
                break
    assert ours.unwrapped.np_random.bit_generator.state == ref.np_random.bit_generator.state


@pytest.mark.parametrize("clone", [lambda e: pickle.loads(pickle.dumps(e)), copy.deepcopy])
def test_infinite_variance_pickles_and_continues(clone):
    env = fastgym.make("InfiniteVariance-v0")
    env.reset(seed=11)
    env.step(0)
    twin = clone(env)
    for _ in range(200):
        r1, r2 = env.step(0), twin.step(0)
        assert r1 == r2
        if r1[2]:
            assert env.reset() == twin.reset()


def test_infinite_variance_refuses_what_it_should():
    env = InfiniteVarianceEnv()
    with pytest.raises(ResetNeeded):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(InvalidAction):
        env.step(2)
    assert env.reset(options={"state": 0})[0] == 0
    with pytest.raises(ValueError, match="only in s"):
        env.reset(options={"state": 1})
    with pytest.raises(ValueError, match="unknown option"):
        env.reset(options={"start": 0})
    while not env.step(1)[2]:
        pass
    # After the end the episode stays ended, with nothing drawn and nothing paid.
    before = env.np_random.bit_generator.state
    assert env.step(0) == (1, 0.0, True, False, {})
    assert env.np_random.bit_generator.state == before
    # an unlisted render mode builds with Gymnasium's warning, as Gymnasium's envs do
    with pytest.warns(UserWarning, match="not in the possible render_modes"):
        fastgym.make("InfiniteVariance-v0", render_mode="human")
    text = InfiniteVarianceEnv(render_mode="ansi")
    text.reset(seed=0)
    assert "in s" in text.render()


def test_infinite_variance_pickles_by_name_and_an_old_pickle_fails_naming_its_version():
    env = fastgym.make("InfiniteVariance-v0")
    env.reset(seed=2)
    twin = pickle.loads(pickle.dumps(env))
    assert twin.unwrapped.s == env.unwrapped.s == 0
    for _ in range(20):
        assert env.step(0) == twin.step(0)
    # fastgym 0.1.0 pickled InfiniteVarianceCore as a tuple (state, done, generator).
    with pytest.raises(ValueError, match=r"InfiniteVariance was pickled by fastgym 0\.1\.0 or earlier"):
        fastgym._core.InfiniteVarianceCore().__setstate__((0, False, None))


# -- native == generic, exactly ----------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs",
    [dict(), dict(first_visit=False), dict(alpha=0.05), dict(initial_value=0.5, alpha=0.1), dict(gamma=0.9)],
)
def test_exploring_starts_native_equals_generic_on_gymnasiums_blackjack(kwargs):
    native = mc.exploring_starts_mc_control(fastgym.make("Blackjack-v1"), 2000, seed=3, **kwargs)
    generic = mc.exploring_starts_mc_control(gym.make("Blackjack-v1"), 2000, seed=3, **kwargs)
    _equal(native, generic)
    assert set(native) == set(dp.BOOK_STATES)


def test_exploring_starts_other_rules_start_states_and_wrappers():
    starts = [(12, 1, 0), (20, 10, 0), (21, 5, 1), (6, 6, 0)]
    for rules in (dict(sab=False), dict(sab=False, natural=True)):
        native = mc.exploring_starts_mc_control(
            fastgym.make("Blackjack-v1", **rules), 1500, start_states=starts, seed=9
        )
        generic = mc.exploring_starts_mc_control(gym.make("Blackjack-v1", **rules), 1500, start_states=starts, seed=9)
        _equal(native, generic)
    # A wrapper the native path cannot see through: the generic path through fastgym's reset option.
    wrapped = gym.wrappers.TransformReward(fastgym.make("Blackjack-v1"), lambda r: r)
    _equal(
        mc.exploring_starts_mc_control(fastgym.make("Blackjack-v1"), 1500, seed=2),
        mc.exploring_starts_mc_control(wrapped, 1500, seed=2),
    )
    # A time limit is seen by both paths.
    _equal(
        mc.exploring_starts_mc_control(fastgym.make("Blackjack-v1", max_episode_steps=1), 1500, seed=2),
        mc.exploring_starts_mc_control(gym.make("Blackjack-v1", max_episode_steps=1), 1500, seed=2),
    )


@pytest.mark.parametrize("kwargs", [dict(), dict(epsilon=0.3, first_visit=False), dict(alpha=0.02, initial_value=1.0)])
def test_on_policy_control_native_equals_generic(kwargs):
    native = mc.on_policy_mc_control(fastgym.make("Blackjack-v1"), 2000, seed=4, **kwargs)
    generic = mc.on_policy_mc_control(gym.make("Blackjack-v1"), 2000, seed=4, **kwargs)
    _equal(native, generic)


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(),
        dict(weighted=False),
        dict(weighted=False, alpha=0.01),
        dict(first_visit=True, gamma=0.8),
        dict(behavior_policy={(o[0], o[1], o[2]): [0.3, 0.7] for o in dp.DECISION_STATES}),
    ],
)
def test_off_policy_prediction_native_equals_generic(kwargs):
    native = mc.off_policy_mc_prediction(fastgym.make("Blackjack-v1"), 2000, mc.StickAt(20), seed=5, **kwargs)
    generic = mc.off_policy_mc_prediction(gym.make("Blackjack-v1"), 2000, _stick20, seed=5, **kwargs)
    _equal(native, generic)
    assert bool(native.weights) == kwargs.get("weighted", True)


def test_off_policy_prediction_of_a_stochastic_target_given_as_a_dict():
    target = {o: [0.8, 0.2] if o[0] >= 17 else [0.1, 0.9] for o in dp.DECISION_STATES}
    native = mc.off_policy_mc_prediction(fastgym.make("Blackjack-v1"), 2000, target, seed=6)
    generic = mc.off_policy_mc_prediction(gym.make("Blackjack-v1"), 2000, lambda o: target.get(o, 0), seed=6)
    _equal(native, generic)


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(),
        dict(epsilon=0.5),
        dict(behavior_policy="random"),
        dict(weighted=False),
        dict(first_visit=True, initial_value=-1.0),
    ],
)
def test_off_policy_control_native_equals_generic(kwargs):
    native = mc.off_policy_mc_control(fastgym.make("Blackjack-v1"), 2000, seed=7, **kwargs)
    generic = mc.off_policy_mc_control(gym.make("Blackjack-v1"), 2000, seed=7, **kwargs)
    _equal(native, generic)


@pytest.mark.parametrize("weighted", [True, False])
def test_state_value_native_equals_generic(weighted):
    env = fastgym.make("Blackjack-v1")
    native = mc.off_policy_state_value(env, BOOK_STATE, 3000, mc.StickAt(20), weighted=weighted, seed=8)
    generic = mc.off_policy_state_value(gym.make("Blackjack-v1"), BOOK_STATE, 3000, _stick20, weighted=weighted, seed=8)
    assert native.dtype == np.float64 and native.shape == (3000,)
    assert np.array_equal(native, generic)
    at = [1, 10, 100, 2999]
    sampled = mc.off_policy_state_value(
        env, BOOK_STATE, 3000, mc.StickAt(20), weighted=weighted, checkpoints=at, seed=8
    )
    assert np.array_equal(sampled, native[np.array(at) - 1])


def test_infinite_variance_native_equals_generic_on_a_python_env():
    env = fastgym.make("InfiniteVariance-v0")
    for weighted in (True, False):
        for first_visit in (True, False):
            kw = dict(weighted=weighted, first_visit=first_visit, seed=10)
            native = mc.off_policy_state_value(env, 0, 3000, {0: 0}, **kw)
            generic = mc.off_policy_state_value(PyInfiniteVariance(), 0, 3000, lambda s: 0, **kw)
            assert np.array_equal(native, generic)
        kw = dict(weighted=weighted, seed=11)
        _equal(
            mc.off_policy_mc_prediction(env, 3000, {0: 0}, **kw),
            mc.off_policy_mc_prediction(PyInfiniteVariance(), 3000, lambda s: 0, **kw),
        )
    _equal(
        mc.on_policy_mc_control(env, 2000, epsilon=0.5, seed=12),
        mc.on_policy_mc_control(PyInfiniteVariance(), 2000, epsilon=0.5, seed=12),
    )
    _equal(
        mc.exploring_starts_mc_control(env, 2000, start_states=[0], seed=13),
        mc.exploring_starts_mc_control(PyInfiniteVariance(), 2000, start_states=[0], seed=13),
    )
    _equal(mc.off_policy_mc_control(env, 2000, seed=14), mc.off_policy_mc_control(PyInfiniteVariance(), 2000, seed=14))


def test_native_runs_in_chunks_give_the_one_run_result_and_continue_the_env_stream():
    env = fastgym.make("Blackjack-v1")
    whole = mc.on_policy_mc_control(env, 50_000, seed=1)
    after = env.unwrapped.np_random.bit_generator.state
    shown = mc.on_policy_mc_control(fastgym.make("Blackjack-v1"), 50_000, seed=1, progress=True)
    _equal(whole, shown)
    theirs = gym.make("Blackjack-v1")
    mc.on_policy_mc_control(theirs, 3000, seed=1)
    ours = fastgym.make("Blackjack-v1")
    mc.on_policy_mc_control(ours, 3000, seed=1)
    assert ours.unwrapped.np_random.bit_generator.state == theirs.unwrapped.np_random.bit_generator.state
    assert after != ours.unwrapped.np_random.bit_generator.state


def test_qtable_keeps_weights_and_initial_value_through_pickle():
    Q = mc.off_policy_mc_control(fastgym.make("Blackjack-v1"), 500, initial_value=0.25, seed=0)
    back = pickle.loads(pickle.dumps(Q))
    _equal(Q, back)
    assert back.initial == 0.25 and np.array_equal(back[(4, 1, 0)], [0.25, 0.25])


# -- results approach the exact values ---------------------------------------------------------


@pytest.mark.slow
def test_exploring_starts_finds_the_optimal_policy_but_for_near_ties():
    env = fastgym.make("Blackjack-v1")
    best = dp.optimal(env)
    for seed in range(3):
        Q = mc.exploring_starts_mc_control(env, 3_000_000, seed=seed)
        wrong = best.disagreements(Q.greedy_policy())
        assert all(best.margin(o) < 0.02 for o in wrong), [(o, best.margin(o)) for o in wrong]
        assert best.agreement(Q.greedy_policy(), exclude_ties_within=0.02) == 1.0


@pytest.mark.slow
def test_epsilon_soft_and_off_policy_control_are_near_optimal():
    env = fastgym.make("Blackjack-v1")
    best = dp.optimal(env)
    for Q in (mc.on_policy_mc_control(env, 2_000_000, seed=0), mc.off_policy_mc_control(env, 2_000_000, seed=0)):
        policy = Q.greedy_policy()
        assert best.agreement(policy) > 0.96
        assert best.agreement(policy, exclude_ties_within=0.1) == 1.0


def test_figure_5_3_weighted_and_ordinary_estimates_of_the_book_state():
    env = fastgym.make("Blackjack-v1")
    exact = dp.evaluate(env, mc.StickAt(20)).v[BOOK_STATE]
    assert exact == pytest.approx(-0.2772, abs=1e-4)  # the book: -0.27726, from 100 million returns
    runs = {
        w: np.stack(
            [mc.off_policy_state_value(env, BOOK_STATE, 10_000, mc.StickAt(20), weighted=w, seed=s) for s in range(100)]
        )
        for w in (True, False)
    }
    for w, estimates in runs.items():
        mse = ((estimates - exact) ** 2).mean(axis=0)
        assert mse[-1] < 0.003, (w, mse[-1])
        assert abs(estimates[:, -1].mean() - exact) < 0.015
    early = {w: ((r[:, :10] - exact) ** 2).mean() for w, r in runs.items()}
    assert early[True] < early[False] / 3  # weighted sampling's error is far lower at first


@pytest.mark.slow
def test_off_policy_q_of_stick_at_20_approaches_dp():
    env = fastgym.make("Blackjack-v1")
    exact = dp.evaluate(env, mc.StickAt(20))
    for weighted in (True, False):
        Q = mc.off_policy_mc_prediction(env, 3_000_000, mc.StickAt(20), weighted=weighted, seed=0)
        # (21, d, 1) is also observed for a natural, which dp's values there leave out.
        states = [o for o in dp.BOOK_STATES if o[0] != 21 or not o[2]]
        well_seen = [(o, a) for o in states for a in (0, 1) if Q.counts[o][a] >= 5000]
        assert len(well_seen) > 150
        assert max(abs(Q[o][a] - exact.q[o][a]) for o, a in well_seen) < 0.06


def test_figure_5_4_ordinary_sampling_does_not_settle_weighted_is_exact():
    env = fastgym.make("InfiniteVariance-v0")
    at = np.unique(np.logspace(0, 5, 20).astype(int))
    ordinary = np.stack(
        [mc.off_policy_state_value(env, 0, 100_000, {0: 0}, weighted=False, checkpoints=at, seed=s) for s in range(10)]
    )
    weighted = np.stack([mc.off_policy_state_value(env, 0, 100_000, {0: 0}, checkpoints=at, seed=s) for s in range(10)])
    assert ordinary.shape == weighted.shape == (10, len(at))
    assert np.all(weighted[:, -1] == 1.0) and set(np.unique(weighted)) <= {0.0, 1.0}
    assert np.ptp(ordinary[:, -1]) > 0.1  # ten runs, still far apart after 100,000 episodes
    assert np.all(ordinary >= 0)


# -- bad arguments -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "call,error,match",
    [
        (lambda env: mc.exploring_starts_mc_control(env, 10, alpha=0.0), ValueError, "alpha"),
        (lambda env: mc.exploring_starts_mc_control(env, 10, alpha=2), ValueError, "alpha"),
        (lambda env: mc.exploring_starts_mc_control(env, 10, start_states=[(11, 2, 1)]), ValueError, "usable ace"),
        (lambda env: mc.exploring_starts_mc_control(env, 10, start_states=[]), ValueError, "empty"),
        (lambda env: mc.exploring_starts_mc_control(env, 10, first_visit="yes"), TypeError, "first_visit"),
        (lambda env: mc.exploring_starts_mc_control(env, 10, initial_value=float("inf")), ValueError, "initial_value"),
        (lambda env: mc.exploring_starts_mc_control(env, -1), ValueError, "num_of_episodes"),
        (lambda env: mc.on_policy_mc_control(env, 10, epsilon=1.5), ValueError, "epsilon"),
        (lambda env: mc.on_policy_mc_control(env, 10, gamma=2), ValueError, "gamma"),
        (lambda env: mc.on_policy_mc_control(env, 10, seed=-1), ValueError, "seed"),
        (lambda env: mc.off_policy_mc_prediction(env, 10, None), TypeError, "target_policy is required"),
        (lambda env: mc.off_policy_mc_prediction(env, 10, "stick"), ValueError, "unknown policy"),
        (
            lambda env: mc.off_policy_mc_prediction(env, 10, mc.StickAt(20), alpha=0.1),
            ValueError,
            "ordinary importance",
        ),
        (
            lambda env: mc.off_policy_mc_prediction(env, 10, {(13, 2, 1): [0.5, 0.6]}),
            ValueError,
            r"\(13, 2, 1\).*sum to 1",
        ),
        (lambda env: mc.off_policy_mc_prediction(env, 10, {(13, 2, 1): 2}), ValueError, "action 2"),
        (lambda env: mc.off_policy_mc_prediction(env, 10, {(13, 2, 1): "hit"}), TypeError, "expected an action"),
        (
            lambda env: mc.off_policy_mc_prediction(env, 10, mc.StickAt(20), behavior_policy={(13, 2, 1): [-1, 2]}),
            ValueError,
            "non-negative",
        ),
        (
            lambda env: mc.off_policy_mc_control(env, 10, behavior_policy="random", epsilon=0.2),
            TypeError,
            "epsilon applies",
        ),
        (lambda env: mc.off_policy_mc_control(env, 10, epsilon=-0.1), ValueError, "epsilon"),
        (lambda env: mc.off_policy_state_value(env, (22, 2, 0), 10, mc.StickAt(20)), ValueError, "player sum 22"),
        (
            lambda env: mc.off_policy_state_value(env, BOOK_STATE, 10, mc.StickAt(20), checkpoints=[5, 3]),
            ValueError,
            "increasing",
        ),
        (
            lambda env: mc.off_policy_state_value(env, BOOK_STATE, 10, mc.StickAt(20), checkpoints=[11]),
            ValueError,
            "checkpoints",
        ),
        (lambda env: mc.off_policy_state_value(env, BOOK_STATE, 10, mc.StickAt(20), weighted=1), TypeError, "weighted"),
    ],
)
def test_bad_arguments_are_refused_clearly(call, error, match):
    with pytest.raises(error, match=match):
        call(fastgym.make("Blackjack-v1"))


def test_envs_the_algorithms_cannot_use_are_refused_clearly():
    with pytest.raises(TypeError, match="Discrete action space"):
        mc.on_policy_mc_control(gym.make("Pendulum-v1"), 10)
    with pytest.raises(TypeError, match="hashable observations"):
        mc.on_policy_mc_control(gym.make("CartPole-v1"), 10)
    with pytest.raises(TypeError, match="need start_states"):
        mc.exploring_starts_mc_control(PyInfiniteVariance(), 10)
    with pytest.raises(ValueError, match="not a state an episode can start from"):
        mc.exploring_starts_mc_control(fastgym.make("InfiniteVariance-v0"), 10, start_states=[1])

    class IgnoresOptions(PyInfiniteVariance):
        observation_space = gym.spaces.Discrete(3)

        def reset(self, seed=None, options=None):
            super().reset(seed=seed)
            return 0, {}

    with pytest.raises(ValueError, match=r"reset to 0 when asked to start at 2.*options=\{'state': s\}"):
        mc.exploring_starts_mc_control(IgnoresOptions(), 10, start_states=[2])


def test_the_core_refuses_bad_tables_without_panicking():
    core = fastgym.make("Blackjack-v1").unwrapped
    core.reset(seed=0)
    rng = rng_state(np.random.default_rng(0))
    with pytest.raises(ValueError, match=r"shape \(704, 2\)"):
        fastgym._core.OffPolicyMc(core._core, rng, np.zeros((3, 2)), None, None, True, 1.0, False)
    bad = np.full((704, 2), 0.5)
    bad[100] = [0.9, 0.9]
    with pytest.raises(ValueError, match="index 100 .* sum to 1.8"):
        fastgym._core.OffPolicyMc(core._core, rng, bad, None, None, True, 1.0, False)
    with pytest.raises(ValueError, match="index 5 is not a state"):
        fastgym._core.ExploringStarts(core._core, rng, [5], 1.0, True)
    with pytest.raises(ValueError, match="increasing"):
        fastgym._core.OffPolicyStateValue(
            core._core, rng, 600, np.full((704, 2), 0.5), None, True, 1.0, True, checkpoints=[0]
        )
    with pytest.raises(TypeError, match=r"marked tabular in the registry \(FrozenLakeCore, .*InfiniteVarianceCore\)"):
        fastgym._core.OnPolicyControl(object(), rng, 0.1, 1.0, True)
    with pytest.raises(
        TypeError, match=r"marked starts in the registry \(BlackjackCore, InfiniteVarianceCore\), got CartPoleCore"
    ):
        fastgym._core.ExploringStarts(fastgym._core.CartPoleCore(), rng, [0], 1.0, True)

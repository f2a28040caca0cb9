"""fastgym.mc: the lecture's algorithms, native and generic, giving the same Q."""

import gymnasium as gym
import numpy as np
import pytest

import fastgym
from fastgym import mc


def _equal(a, b):
    assert set(a) == set(b)
    for k in a:
        assert np.array_equal(a[k], b[k]), (k, a[k], b[k])


def _stick20(obs):
    return 0 if obs[0] >= 20 else 1


@pytest.mark.parametrize("fn", [mc.every_visit_mc_prediction, mc.first_visit_mc_prediction])
@pytest.mark.parametrize("rules", [dict(sab=True), dict(sab=False), dict(sab=False, natural=True)])
def test_native_prediction_equals_python_on_gymnasiums_env(fn, rules):
    for seed in (0, 1, 99):
        native = fn(fastgym.make("Blackjack-v1", **rules), 2000, policy=mc.StickAt(20), seed=seed)
        generic = fn(gym.make("Blackjack-v1", **rules), 2000, policy=_stick20, seed=seed)
        _equal(native, generic)
        random_native = fn(fastgym.make("Blackjack-v1", **rules), 2000, policy="random", seed=seed)
        random_generic = fn(gym.make("Blackjack-v1", **rules), 2000, policy=mc.RandomPolicy(), seed=seed)
        _equal(random_native, random_generic)


def test_native_and_generic_discounting_agree():
    a = mc.every_visit_mc_prediction(fastgym.make("Blackjack-v1"), 3000, gamma=0.9, policy="random", seed=4)
    b = mc.every_visit_mc_prediction(gym.make("Blackjack-v1"), 3000, gamma=0.9, policy="random", seed=4)
    _equal(a, b)


@pytest.mark.parametrize("seed", [0, 7, 2**40])
def test_native_control_equals_python_control(seed):
    kw = dict(alpha=0.03, gamma=1.0, epsilon=1.0, epsilon_decay=0.999, epsilon_min=0.05, seed=seed)
    native = mc.every_visit_mc_control(fastgym.make("Blackjack-v1"), 4000, **kw)
    generic = mc.every_visit_mc_control(gym.make("Blackjack-v1"), 4000, **kw)
    _equal(native, generic)
    # A fastgym env with a wrapper the native path cannot see through runs the generic path.
    wrapped = gym.wrappers.TransformReward(fastgym.make("Blackjack-v1"), lambda r: r)
    _equal(native, mc.every_visit_mc_control(wrapped, 4000, **kw))


def test_the_lecture_calls_work_as_written():
    env = fastgym.make("Blackjack-v1")

    def play_single_episode(env):
        episode = []
        state, _ = env.reset()
        while True:
            action = 0 if state[0] >= 20 else 1
            next_state, reward, terminated, truncated, info = env.step(action)
            episode.append((state, action, reward))
            state = next_state
            if terminated or truncated:
                return episode

    Q = mc.every_visit_mc_prediction(env, 2000, play_single_episode, seed=3)
    # The generator sees the env seeded once: the same numbers as the built-in policy.
    _equal(Q, mc.every_visit_mc_prediction(fastgym.make("Blackjack-v1"), 2000, policy=mc.StickAt(20), seed=3))
    V = dict((k, (k[0] >= 20) * v[0] + (k[0] < 20) * v[1]) for k, v in Q.items())
    assert len(V) > 100

    def play_eps(env, Q, epsilon):
        episode = []
        state, _ = env.reset()
        while True:
            action = mc.epsilon_greedy_action(epsilon, env.action_space.n, Q[state])
            next_state, reward, terminated, truncated, info = env.step(action)
            episode.append((state, action, reward))
            state = next_state
            if terminated or truncated:
                return episode

    Qc = mc.every_visit_mc_control(env, 2000, play_eps, 0.01, 1.0, 1.0, 0.9999, 0.09)
    policy = dict((k, np.argmax(v)) for k, v in Qc.items())
    assert set(policy.values()) <= {0, 1}


def test_qtable_acts_like_the_lectures_defaultdict():
    Q = mc.QTable(2)
    row = Q[(13, 2, 1)]
    assert np.array_equal(row, [0.0, 0.0]) and (13, 2, 1) in Q
    Q[(20, 5, 0)] = np.array([0.6, -0.8])
    assert Q.greedy_policy()[(20, 5, 0)] == 0
    assert Q.state_values()[(20, 5, 0)] == 0.6
    assert Q.state_values(lambda s: 1)[(20, 5, 0)] == -0.8
    assert Q.state_values({(13, 2, 1): 0, (20, 5, 0): 1}) == {(13, 2, 1): 0.0, (20, 5, 0): -0.8}
    # A dict policy without an observation takes action 0 there, as every policy reader does.
    assert Q.state_values({(13, 2, 1): 1}) == {(13, 2, 1): 0.0, (20, 5, 0): 0.6}


def test_epsilon_greedy_action_probabilities():
    rng = np.random.default_rng(0)
    picks = np.array([mc.epsilon_greedy_action(0.4, 4, [0, 0, 0, 1.0], seed=rng) for _ in range(20000)])
    share = np.bincount(picks, minlength=4) / len(picks)
    assert abs(share[3] - (1 - 0.4 + 0.1)) < 0.015
    assert np.all(np.abs(share[:3] - 0.1) < 0.015)
    assert mc.epsilon_greedy_action(0.0, 3, [1, 5, 2], seed=1) == 1
    assert mc.epsilon_greedy_action(0.5, 2, [0, 1], seed=5) == mc.epsilon_greedy_action(0.5, 2, [0, 1], seed=5)


def test_chunked_native_runs_match_one_run():
    checkpoints = []
    env = fastgym.make("Blackjack-v1")
    whole = mc.every_visit_mc_control(env, 10_000, alpha=0.02, seed=1, on_chunk=lambda n, Q: checkpoints.append(n))
    assert checkpoints[-1] == 10_000 and len(checkpoints) >= 10
    _equal(whole, mc.every_visit_mc_control(fastgym.make("Blackjack-v1"), 10_000, alpha=0.02, seed=1))


def test_control_learns_close_to_the_exact_optimum():
    from fastgym import dp

    env = fastgym.make("Blackjack-v1")
    Q = mc.every_visit_mc_control(env, 3_000_000, alpha=0.002, epsilon_decay=0.999999, seed=0)
    best = dp.optimal(env)
    assert best.agreement(Q.greedy_policy()) > 0.85
    # Nothing learned: the all-stick policy agrees far less.
    assert best.agreement({}) < 0.6


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(alpha=None), "needs alpha"),
        (dict(alpha=1.5), "alpha must be"),
        (dict(alpha=0.0), r"alpha must be a number in \(0.0, 1.0\], got 0.0 \(the step size; 0 would never learn\)"),
        (dict(alpha=0.1, epsilon=float("nan")), "epsilon must be"),
        (dict(alpha=0.1, epsilon_decay=2), "epsilon_decay must be"),
        (dict(alpha=0.1, gamma=-0.1), "gamma must be"),
        (dict(alpha=0.1, seed=-3), "seed must be"),
    ],
)
def test_control_refuses_bad_arguments(kwargs, match):
    with pytest.raises((TypeError, ValueError), match=match):
        mc.every_visit_mc_control(fastgym.make("Blackjack-v1"), 10, **kwargs)


def test_prediction_refuses_bad_arguments():
    env = fastgym.make("Blackjack-v1")
    with pytest.raises(TypeError, match="episode_generator .* or policy="):
        mc.every_visit_mc_prediction(env, 10)
    with pytest.raises(ValueError, match="unknown policy"):
        mc.every_visit_mc_prediction(env, 10, policy="stick")
    with pytest.raises(ValueError, match="num_of_episodes"):
        mc.first_visit_mc_prediction(env, -1, policy="random")
    with pytest.raises(TypeError, match="Discrete action space"):
        mc.every_visit_mc_control(gym.make("Pendulum-v1"), 10, alpha=0.1)

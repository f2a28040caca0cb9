"""BipedalWalker-v3 and BipedalWalkerHardcore-v3 against Gymnasium 1.4's (with pybox2d 2.3.10),
bit for bit: random and scripted (walking) episodes, normal and hardcore, float32 and float64
actions (the reward's type follows the action's, float16 too), the NumPy generator, batches against
``SyncVectorEnv``, pickles, and the actions refused.

Gymnasium keeps its Box2D world across resets: its broad phase then numbers a new episode's
bodies from the nodes the last one freed, which orders the contacts. Many consecutive episodes
on one env (reset with and without seeds) check that fastgym's world does the same."""

import pickle
import zlib

import gymnasium as gym
import harness as h
import numpy as np
import pytest
from gymnasium.envs.box2d.bipedal_walker import BipedalWalkerHeuristics

import fastgym
from fastgym.error import InvalidAction

pytestmark = h.QUIET

IDS = ["BipedalWalker-v3", "BipedalWalkerHardcore-v3"]


def walker(dtype=np.float64):
    """Gymnasium's own heuristic (a walking gait), on the observation; its actions are float64
    arrays, or cast to ``dtype``."""
    heuristic = BipedalWalkerHeuristics()
    return lambda obs, t, info: np.asarray(heuristic.step_heuristic(obs), dtype=dtype)


def first_episode(env_id, seed, policy, max_steps=None, **kwargs):
    """One seeded episode of a new pair of envs, asserted identical step by step; returns how
    it ended, its length and the observations."""
    ours, theirs = h.pair(env_id, **kwargs)
    ends = h.play(ours, theirs, seed, 1, policy, max_episode_steps=max_steps)
    return ends[0], ours


@pytest.mark.parametrize("env_id", IDS)
def test_random_episodes_equal_gymnasiums_over_many_seeds(env_id):
    ends = []
    for seed in range(6):
        rng = np.random.default_rng(seed)
        ours, theirs = h.pair(env_id)
        ends += h.play(ours, theirs, seed * 7919, 1, h.random_policy(ours.action_space, rng, spread=1.5))
    assert set(ends) <= {"terminated", "truncated"}, ends
    assert "terminated" in ends  # some random walkers fall (the hull's contact, -100)


@pytest.mark.parametrize("env_id", IDS)
def test_float64_and_list_actions_give_gymnasiums_float64_rewards(env_id):
    for seed, make in [(3, lambda a: a.astype(np.float64)), (4, lambda a: [float(x) for x in a])]:
        rng = np.random.default_rng(seed)
        ours, theirs = h.pair(env_id)
        draw = h.random_policy(ours.action_space, rng)
        h.play(ours, theirs, seed, 1, lambda obs, t, info: make(draw(obs, t, info)), max_episode_steps=300)
    obs, _ = ours.reset(seed=0)
    r32 = ours.step(np.full(4, 0.3, np.float32))[1]
    r64 = ours.step(np.full(4, 0.3, np.float64))[1]
    assert (type(r32), type(r64)) == (np.float32, np.float64)


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_the_heuristic_walks_as_in_gymnasium(env_id, dtype):
    """The scripted gait puts each leg down and lifts it again (both contact flags change
    often) and moves the walker forward, step for step as in Gymnasium."""
    for seed in range(2):
        ours, theirs = h.pair(env_id)
        contacts, xs = [], []

        def check(o, t, where):
            state = o.unwrapped._core.get("state")
            contacts.append((state[8], state[13]))
            xs.append(o.unwrapped._core.get("bodies")[0][0])

        h.play(ours, theirs, seed, 1, walker(dtype), max_episode_steps=400, check=check)
        flips = sum(a != b for a, b in zip(contacts, contacts[1:]))
        assert flips >= 4, (seed, flips)
        assert xs[-1] > xs[0] + 2.0, (seed, xs[0], xs[-1])


def test_a_whole_heuristic_episode_equals_gymnasiums():
    """Hundreds of steps of walking, to the episode's end, exact throughout."""
    end, ours = first_episode("BipedalWalker-v3", 1, walker())
    assert end == "terminated"
    start = 14 / 30 * 20 / 2  # the hull's initial x
    assert ours.unwrapped._core.get("bodies")[0][0] > start + 5.0


def test_hardcore_terrain_has_obstacles_and_the_walker_meets_them():
    """Hardcore's stumps, stairs and pit walls are polygons: walking into them exercises the
    polygon-polygon contacts, exact as the rest."""
    ends = []
    for seed in range(4):
        end, _ = first_episode("BipedalWalkerHardcore-v3", 100 + seed, walker(), max_steps=1200)
        ends.append(end)
    assert "terminated" in ends, ends


@pytest.mark.parametrize("env_id", IDS)
def test_a_batch_equals_gymnasiums_sync_vector_env_through_autoresets(env_id):
    n = 4
    fast = fastgym.make_vec(env_id, n)
    ref = gym.make_vec(env_id, n, vectorization_mode="sync")
    o1, _ = fast.reset(seed=3)
    o2, _ = ref.reset(seed=3)
    assert o1.tobytes() == o2.tobytes()
    rng = np.random.default_rng(0)
    ends = 0
    for t in range(300):  # (eight ends in each: three sub-envs reset, one of them four times)
        a = rng.uniform(-1.2, 1.2, (n, 4)).astype(np.float32)
        r1, r2 = fast.step(a), ref.step(a)
        for k in range(4):
            assert np.asarray(r1[k]).tobytes() == np.asarray(r2[k]).tobytes(), (t, k)
        ends += int(np.sum(r1[2] | r1[3]))
    assert ends >= 6, ends  # sub-envs went on in their reused worlds, again and again


@pytest.mark.parametrize("env_id", IDS)
def test_consecutive_random_episodes_on_one_env_equal_gymnasiums(env_id):
    """Episodes after the first reuse the world (its dynamic tree's freed nodes): many on one
    pair of envs, resets going on from the generator, falls and cut episodes mixed."""
    ends = []
    for seed in range(6):
        rng = np.random.default_rng(seed)
        ours, theirs = h.pair(env_id)
        policy = h.random_policy(ours.action_space, rng, spread=1.5)
        ends += h.play(ours, theirs, 31 * seed + 5, 6, policy, max_episode_steps=150 + 40 * seed)
    assert "terminated" in ends and "cut" in ends, ends


@pytest.mark.parametrize("env_id", IDS)
def test_consecutive_seeded_episodes_on_one_env_equal_gymnasiums(env_id):
    """A reset with a seed keeps the world too (the same seed twice on one env need not give the
    same contact order as on a new env: Gymnasium's does not either)."""
    ours, theirs = h.pair(env_id)
    for k, seed in enumerate([7, 7, 123, 0, 7, 99, 5, 5]):
        rng = np.random.default_rng(k)
        h.play(ours, theirs, seed, 1, h.random_policy(ours.action_space, rng, spread=1.5), max_episode_steps=200)


@pytest.mark.parametrize("env_id", IDS)
def test_consecutive_heuristic_episodes_on_one_env_equal_gymnasiums(env_id):
    """The walking gait's many leg contacts, episode after episode on one env."""
    for seed in range(3):
        ours, theirs = h.pair(env_id)
        h.play(ours, theirs, seed, 4, walker(), max_episode_steps=350)


@pytest.mark.parametrize("env_id", IDS)
def test_a_pickle_of_a_later_episode_continues_as_gymnasium(env_id):
    """A pickle mid-episode of a third episode carries the world (tree and free list included):
    the copy goes on as Gymnasium's env, through that episode and the next ones."""
    ours, theirs = h.pair(env_id)
    rng = np.random.default_rng(1)
    policy = h.random_policy(ours.action_space, rng)
    h.play(ours, theirs, 11, 2, policy, max_episode_steps=120)
    r1, r2 = ours.reset(), theirs.reset()
    h.assert_same_reset(r1, r2, "third reset")
    h.play_actions(ours, theirs, [policy(None, t, {}) for t in range(40)], "before")
    twin = pickle.loads(pickle.dumps(ours))
    actions = [policy(None, t, {}) for t in range(60)]
    h.play_actions(twin, theirs, actions, "after")
    h.play(twin, theirs, None, 3, policy, max_episode_steps=150)
    assert twin.unwrapped._core.get("snapshot") != ours.unwrapped._core.get("snapshot")


@pytest.mark.parametrize(
    "bad",
    [np.array([np.nan, 0.0, 0.0, 0.0], np.float32), [0.0, np.inf, 0.0, 0.0], [1.0], np.zeros(5), "left", [[0.0] * 4]],
    ids=["nan", "inf", "shape1", "shape5", "str", "2d"],
)
def test_bad_actions_are_refused(bad):
    h.assert_refused_single_and_batched("BipedalWalker-v3", bad, good=[0.0] * 4)


def test_registration_and_spaces_match_gymnasiums():
    for env_id in IDS:
        ours, theirs = fastgym.spec(env_id), gym.spec(env_id)
        assert (ours.max_episode_steps, ours.reward_threshold, ours.kwargs) == (
            theirs.max_episode_steps,
            theirs.reward_threshold,
            theirs.kwargs,
        )
        a, b = fastgym.make(env_id), gym.make(env_id)
        assert (a.observation_space, a.action_space) == (b.observation_space, b.action_space)
        assert a.unwrapped.hardcore == b.unwrapped.hardcore
        assert a.metadata == b.unwrapped.metadata


def test_float16_actions_step_as_gymnasiums_in_float16():
    """Gymnasium computes a float16 action's motor torques (``80 * clip(|a|, 0, 1)``) and
    costs in float16, and so its reward (NEP 50: the Python floats take the half's type):
    whole episodes of them, with their bits and ``np.float16`` rewards, single and batched
    (each sub-env as the single env)."""
    rng = np.random.default_rng(zlib.crc32(b"bipedal float16"))
    ours, theirs = h.pair("BipedalWalker-v3")
    policy = h.random_policy(ours.action_space, rng, spread=1.3)

    def half(obs, t, info):
        return policy(obs, t, info).astype(np.float16)

    h.play(ours, theirs, 5, 2, half, max_episode_steps=300)
    theirs.reset(seed=0)
    assert type(theirs.step(half(None, 0, {}))[1]) is np.float16
    single = fastgym.make("BipedalWalker-v3")
    vec = fastgym.make_vec("BipedalWalker-v3", 2)
    single.reset(seed=0)
    vec.reset(seed=0)
    for t in range(60):
        actions = np.stack([half(None, t, {}), half(None, t, {})])
        _, rewards, *_ = vec.step(actions)
        _, reward, *_ = single.step(actions[0])
        assert rewards[0] == reward and type(reward) is np.float16, t
    # LunarLanderContinuous, whose Gymnasium env casts the action to float64, takes it too.
    lander = fastgym.make("LunarLanderContinuous-v3")
    lander.reset(seed=0)
    lander.step(np.array([0.5, 0.5], np.float16))


def test_a_long_double_action_is_refused():
    """Gymnasium would compute with a float128 action in the C long double's precision,
    which fastgym's core does not have: refused, naming it, not computed in float64."""
    if np.dtype(np.longdouble).itemsize <= 8:
        pytest.skip("long double is float64 here")
    action = np.array([0.5, -0.25, 1.0, 0.0], np.longdouble)
    env = fastgym.make("BipedalWalker-v3")
    env.reset(seed=0)
    with pytest.raises(InvalidAction, match="long double"):
        env.step(action)

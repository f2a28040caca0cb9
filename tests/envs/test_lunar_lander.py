"""LunarLander-v3 and LunarLanderContinuous-v3 against Gymnasium 1.4's (with pybox2d 2.3.10),
bit for bit: random and scripted episodes, wind and turbulence, gravity, the NumPy generator,
batches against ``SyncVectorEnv``, and the actions refused."""

import gymnasium as gym
import harness as h
import numpy as np
import pytest
from gymnasium.envs.box2d.lunar_lander import heuristic

import fastgym
from fastgym.error import InvalidAction

pytestmark = h.QUIET

IDS = ["LunarLander-v3", "LunarLanderContinuous-v3"]


def scripted(env):
    """Gymnasium's own heuristic pilot (which lands and comes to rest), on the observation."""
    return lambda obs, t, info: heuristic(env.unwrapped, obs)


@pytest.mark.parametrize("env_id", IDS)
def test_random_episodes_equal_gymnasiums_over_many_seeds(env_id):
    ours, theirs = h.pair(env_id)
    for seed in range(40):
        rng = np.random.default_rng(seed)
        policy = h.random_policy(ours.action_space, rng, spread=1.5)
        ends = h.play(ours, theirs, seed * 7919, 2, policy)
        assert set(ends) <= {"terminated", "truncated"}


@pytest.mark.parametrize("env_id", IDS)
def test_the_heuristic_pilot_lands_and_rests_as_in_gymnasium(env_id):
    ours, theirs = h.pair(env_id)
    rewards = []
    for seed in range(6):
        policy = scripted(theirs)
        obs, _ = ours.reset(seed=seed)
        theirs_obs, _ = theirs.reset(seed=seed)
        assert obs.tobytes() == theirs_obs.tobytes()
        total, t = 0.0, 0
        while True:
            a = policy(obs, t, {})
            r1, r2 = ours.step(a), theirs.step(a)
            h.assert_same_step(r1, r2, (seed, t))
            obs, total, t = r1[0], total + r1[1], t + 1
            if r1[2] or r1[3]:
                break
        rewards.append((r1[1], total))
        assert h.rng_state(ours) == h.rng_state(theirs)
    # The pilot lands: both legs down, and the episode ends at rest (+100) for most seeds.
    assert sum(r == 100 for r, _ in rewards) >= 3, rewards


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize(
    "kwargs",
    [
        {"enable_wind": True},
        {"enable_wind": True, "wind_power": 20.0, "turbulence_power": 2.0},
        {"gravity": -3.5},
        {"gravity": -11.99, "enable_wind": True, "wind_power": 5.0, "turbulence_power": 0.5},
    ],
)
def test_wind_turbulence_and_gravity_equal_gymnasiums(env_id, kwargs):
    ours, theirs = h.pair(env_id, **kwargs)
    for seed in range(8):
        rng = np.random.default_rng(100 + seed)
        h.play(ours, theirs, seed, 2, h.random_policy(ours.action_space, rng, spread=1.5))
        h.play(ours, theirs, seed + 1000, 1, scripted(theirs))


def test_long_episodes_and_later_unseeded_resets():
    """Episodes follow one another from the generator's state, as a training loop runs them."""
    ours, theirs = h.pair("LunarLanderContinuous-v3", enable_wind=True)
    rng = np.random.default_rng(5)
    random = h.random_policy(ours.action_space, rng)
    pilot = scripted(theirs)
    policy = lambda obs, t, info: pilot(obs, t, info) if t % 3 else random(obs, t, info)  # noqa: E731
    h.play(ours, theirs, 12345, 12, policy)


@pytest.mark.parametrize("env_id", IDS)
def test_a_batch_equals_gymnasiums_sync_vector_env(env_id):
    n = 5
    fast = fastgym.make_vec(env_id, n)
    ref = gym.make_vec(env_id, n, vectorization_mode="sync")
    o1, _ = fast.reset(seed=3)
    o2, _ = ref.reset(seed=3)
    assert o1.tobytes() == o2.tobytes()
    rng = np.random.default_rng(0)
    for t in range(400):
        if env_id.startswith("LunarLanderContinuous"):
            a = rng.uniform(-1.2, 1.2, (n, 2)).astype(np.float32)
        else:
            a = rng.integers(0, 4, n)
        r1, r2 = fast.step(a), ref.step(a)
        for k in range(4):
            assert np.asarray(r1[k]).tobytes() == np.asarray(r2[k]).tobytes(), (t, k)


def test_continuous_actions_are_clipped_as_gymnasium_clips_them():
    ours, theirs = h.pair("LunarLanderContinuous-v3")
    h.assert_same_reset(ours.reset(seed=9), theirs.reset(seed=9))
    actions = [[5.0, -3.0], np.array([0.2, 0.7], np.float64), (-0.5, 0.5), np.array([1, -1]), [0.0, 0.50001]]
    h.play_actions(ours, theirs, actions * 20, "clipped")


@pytest.mark.parametrize(
    "bad",
    [np.array([np.nan, 0.0], np.float32), [0.0, np.inf], [1.0], np.zeros(3, np.float32), "left", [[0.0, 0.0]]],
    ids=["nan", "inf", "shape1", "shape3", "str", "2d"],
)
def test_bad_continuous_actions_are_refused(bad):
    h.assert_refused_single_and_batched("LunarLanderContinuous-v3", bad, good=[0.0, 0.0])


@pytest.mark.parametrize("bad", [4, -1, 1.5, "2"])
def test_bad_discrete_actions_are_refused(bad):
    env = fastgym.make("LunarLander-v3").unwrapped
    env.reset(seed=0)
    with pytest.raises((InvalidAction, AssertionError)):
        env.step(bad)


def test_keywords_are_checked_as_gymnasium_checks_them():
    with pytest.raises(AssertionError, match="gravity"):
        fastgym.make("LunarLander-v3", gravity=-12.5)
    with pytest.raises(AssertionError, match="gravity"):
        fastgym.make("LunarLander-v3", gravity=0.0)
    assert h.warnings_of(lambda: fastgym.make("LunarLander-v3", wind_power=25.0)) == h.warnings_of(
        lambda: gym.make("LunarLander-v3", wind_power=25.0)
    )


def test_registration_matches_gymnasiums():
    for env_id in IDS:
        ours, theirs = fastgym.spec(env_id), gym.spec(env_id)
        assert (ours.max_episode_steps, ours.reward_threshold, ours.kwargs) == (
            theirs.max_episode_steps,
            theirs.reward_threshold,
            theirs.kwargs,
        )


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("clone", h.CLONES)
def test_a_copy_mid_landing_continues_bit_identically(env_id, clone):
    """Pickled or deep-copied with a leg on the ground (contacts, warm-started impulses, the
    time-of-impact state in the world), the copy plays on as the original and as Gymnasium."""
    ours, theirs = h.pair(env_id)
    policy = scripted(theirs)
    obs, _ = ours.reset(seed=4, options=None)
    theirs.reset(seed=4)
    t = 0
    while not obs[6] and not obs[7]:  # fly down to the first leg contact, and two steps on
        a = policy(obs, t, {})
        r = ours.step(a)
        h.assert_same_step(r, theirs.step(a), t)
        obs, t = r[0], t + 1
        assert not (r[2] or r[3]), "the pilot ended the episode before touching down"
    for _ in range(2):
        a = policy(obs, t, {})
        r = ours.step(a)
        h.assert_same_step(r, theirs.step(a), t)
        obs, t = r[0], t + 1
    assert obs[6] or obs[7]
    copy = clone(ours)
    assert copy.unwrapped._core.get("snapshot") == ours.unwrapped._core.get("snapshot")
    while True:
        a = policy(obs, t, {})
        r1, r2, r3 = copy.step(a), ours.step(a), theirs.step(a)
        h.assert_same_step(r1, r3, t)
        h.assert_same_step(r2, r3, t)
        obs, t = r1[0], t + 1
        if r1[2] or r1[3]:
            break
    assert h.rng_state(copy) == h.rng_state(theirs)


def test_a_snapshot_that_is_not_one_is_refused_and_views_are_read_only():
    env = fastgym.make("LunarLander-v3").unwrapped
    env.reset(seed=0)
    core = env._core
    good = core.get("snapshot")
    with pytest.raises(ValueError, match="snapshot"):
        core.set("snapshot", good[:-8])  # a word short
    with pytest.raises(ValueError, match="snapshot"):
        core.set("snapshot", good + "00000000")  # a word over
    corrupt = "000000ff" + good[8:]  # the gravity's x, then ids and lists beyond their storage
    core.set("snapshot", corrupt)  # a float is any bits
    with pytest.raises(ValueError, match="snapshot"):
        core.set("snapshot", "ffffffff" * (len(good) // 8))
    core.set("snapshot", good)
    with pytest.raises(ValueError, match="read-only"):
        core.set("game_over", True)
    core.set("game_over", False)  # the value it has: taken (a pickle sets it so)
    assert core.get("snapshot") == good


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("seed", [0, 1])
def test_frames_equal_gymnasiums_without_the_particles(env_id, seed):
    """Every ``rgb_array`` frame through random episodes (and the heuristic pilot's landings,
    legs on the ground) is Gymnasium's pixel for pixel, once Gymnasium's engine particles
    (which fastgym does not draw) are taken out of its world before each frame. The steps
    stay Gymnasium's with a render mode set (its particles never touch the lander)."""
    ours = fastgym.make(env_id, render_mode="rgb_array")
    theirs = gym.make(env_id, render_mode="rgb_array")
    for episode in range(2):
        obs, _ = ours.reset(seed=seed * 100 + episode)
        theirs.reset(seed=seed * 100 + episode)
        rng = np.random.default_rng(seed)
        random = h.random_policy(ours.action_space, rng)
        pilot = scripted(theirs)
        policy = random if episode == 0 else pilot
        for t in range(300):
            theirs.unwrapped._clean_particles(True)
            a, b = ours.render(), theirs.render()
            assert a.shape == b.shape == (400, 600, 3) and a.dtype == b.dtype == np.uint8
            diff = np.argwhere((a != b).any(axis=2))
            assert not len(diff), f"episode {episode} step {t}: {len(diff)} pixels differ, first {diff[:5].tolist()}"
            action = policy(obs, t, {})
            r1, r2 = ours.step(action), theirs.step(action)
            h.assert_same_step(r1, r2, (episode, t))
            obs = r1[0]
            if r1[2] or r1[3]:
                break

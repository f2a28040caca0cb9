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


def batch_actions(env_id, rng, n, spread):
    """Random actions for ``n`` sub-envs: uniform in ``±spread`` (continuous), or 0..3."""
    if env_id.startswith("LunarLanderContinuous"):
        return rng.uniform(-spread, spread, (n, 2)).astype(np.float32)
    return rng.integers(0, 4, n)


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
        a = batch_actions(env_id, rng, n, 1.2)
        r1, r2 = fast.step(a), ref.step(a)
        for k in range(4):
            assert np.asarray(r1[k]).tobytes() == np.asarray(r2[k]).tobytes(), (t, k)


@pytest.mark.parametrize("name, value", [("wind_power", np.inf), ("turbulence_power", -np.inf), ("wind_power", np.nan)])
def test_infinite_wind_or_turbulence_is_refused(name, value):
    """Gymnasium takes an infinite power (after its warning) and steps to NaN states; fastgym
    refuses it, at make and when the attribute is assigned (NaN as every parameter's NaN)."""
    message = f"{name}=nan is not a number" if np.isnan(value) else f"{name} \\(current value: -?inf\\) must be finite"
    with pytest.raises(ValueError, match=message):
        fastgym.make("LunarLander-v3", enable_wind=True, **{name: value})
    env = fastgym.make("LunarLander-v3", enable_wind=True)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        setattr(env.unwrapped, name, value)
    assert getattr(env.unwrapped, name) == {"wind_power": 15.0, "turbulence_power": 1.5}[name]  # unchanged
    env.step(0)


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
    # An earlier core's snapshot ended before the particles (two words: none, none dropped).
    assert good.endswith("0" * 16)
    core.set("snapshot", good[:-16])
    assert core.get("snapshot") == good and len(core.get("particles")) == 0
    core.set("snapshot", good)
    with pytest.raises(ValueError, match="read-only"):
        core.set("game_over", True)
    core.set("game_over", False)  # the value it has: taken (a pickle sets it so)
    assert core.get("snapshot") == good


def their_particles(env):
    """Gymnasium's particles as fastgym's core shows them: ``(x, y, ttl)``, oldest first."""
    return tuple((float(p.position[0]), float(p.position[1]), float(p.ttl)) for p in env.unwrapped.particles)


def age_their_particles(env):
    """What Gymnasium's ``render()`` does to its particles, without drawing the frame (its
    pygame drawing is most of a test's time): each one's ttl down by 0.15, then the oldest
    past their time removed from the world (``test_aging_without_a_frame_is_gymnasiums``)."""
    env = env.unwrapped
    for p in env.particles:
        p.ttl -= 0.15
    env._clean_particles(False)


def same_frame(ours, theirs, where, compare=True):
    """Both envs' next frames, equal pixel for pixel (600x400); returns ours. Not
    ``compare``d, Gymnasium's frame is not drawn: its particles are only aged."""
    if not compare:
        age_their_particles(theirs)
        return ours.render()
    a = h.assert_same_frame(ours.render(), theirs.render(), where)
    assert a.shape == (400, 600, 3), where
    return a


def touched(env):
    """Whether one of Gymnasium's particles has reached the terrain (has a contact with it)."""
    return any(len(p.contacts) for p in env.unwrapped.particles)


def fly_and_draw(ours, theirs, seed, policy, every=1, steps=1000, where=None, compare=3):
    """One episode on both envs, a frame every ``every`` steps (Gymnasium ages its particles
    only then): each step equal, and the particles (position and ttl) equal after every step,
    in flight and on the terrain; every ``compare``-th frame, and each with the lander near
    a side edge, equal pixel for pixel (Gymnasium's other frames only age its particles, as
    its ``render()`` does, undrawn). Returns Gymnasium's particle bodies seen, the frames
    compared and the number of steps after which a particle touched the terrain."""
    obs, _ = ours.reset(seed=seed)
    h.assert_same_value(obs, theirs.reset(seed=seed)[0], (where, "reset"))
    seen, frames, touching = {}, 0, 0
    for t in range(steps):
        if t % every == 0:
            drawn = t // every % compare == 0 or abs(obs[0]) > 0.9
            same_frame(ours, theirs, (where, t), drawn)
            frames += drawn
        a = policy(obs, t, {})
        r1, r2 = ours.step(a), theirs.step(a)
        h.assert_same_step(r1, r2, (where, t))
        touching += touched(theirs)
        assert ours.unwrapped._core.get("particles") == their_particles(theirs), (where, t)
        for p in theirs.unwrapped.particles:
            # Holding each body keeps its id from being reused by a later particle's.
            seen.setdefault(id(p), p)
        obs = r1[0]
        if r1[2] or r1[3]:
            break
    same_frame(ours, theirs, (where, "end"))
    assert h.rng_state(ours) == h.rng_state(theirs), where
    return seen, frames, touching


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("kwargs", [{}, {"enable_wind": True}], ids=["calm", "wind"])
def test_frames_equal_gymnasiums_with_its_particles(env_id, kwargs):
    """Every ``rgb_array`` frame of random-action episodes (both side engines and the main
    one) is Gymnasium's pixel for pixel, its engine particles included: made at each
    firing, flying, falling and bouncing on the terrain, aged at each frame and removed as
    Gymnasium removes them."""
    ours = fastgym.make(env_id, render_mode="rgb_array", **kwargs)
    theirs = gym.make(env_id, render_mode="rgb_array", **kwargs)
    seen_all, frames, touching = {}, 0, 0
    for episode in range(3):
        rng = np.random.default_rng(episode)
        policy = h.random_policy(ours.action_space, rng, spread=1.5)
        seen, n, touches = fly_and_draw(ours, theirs, 50 + episode, policy, where=(episode,))
        seen_all.update(seen)
        frames, touching = frames + n, touching + touches
    assert frames > 50
    assert len(seen_all) > 100  # particles were made (and compared) all along
    assert touching > 0  # and some reached the terrain


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("every", [2, 5])
def test_particles_age_only_when_a_frame_is_drawn(env_id, every):
    """Gymnasium ages its particles in ``render()``, so a frame every few steps keeps each
    longer (more of them live, and more reach the ground): the same here, frame for frame."""
    ours = fastgym.make(env_id, render_mode="rgb_array")
    theirs = gym.make(env_id, render_mode="rgb_array")
    seen, touching = {}, 0
    for seed in range(3):
        rng = np.random.default_rng(seed)
        policy = h.random_policy(ours.action_space, rng)
        more, _, touches = fly_and_draw(ours, theirs, 7 + seed, policy, every, where=every)
        seen.update(more)
        touching += touches
    assert len(seen) > 20 and touching > 0


@pytest.mark.parametrize("env_id", IDS)
def test_observations_are_the_same_with_and_without_a_render_mode(env_id):
    """Gymnasium's particles live in the lander's Box2D world but never touch the lander: its
    episodes with a render mode (particles) are those without one, and so are fastgym's,
    over long episodes of random and landing actions with wind."""
    kwargs = {"enable_wind": True}
    plain, drawn = fastgym.make(env_id, **kwargs), fastgym.make(env_id, render_mode="rgb_array", **kwargs)
    theirs = gym.make(env_id, render_mode="rgb_array", **kwargs)
    # One core for both; the render mode sets whether it makes particles.
    assert type(drawn.unwrapped._core) is type(plain.unwrapped._core)
    assert drawn.unwrapped._core.param("make_particles") and not plain.unwrapped._core.param("make_particles")
    pilot = scripted(theirs)
    for episode in range(4):
        rng = np.random.default_rng(episode)
        random = h.random_policy(plain.action_space, rng)
        obs, _ = plain.reset(seed=episode)
        h.assert_same_reset(drawn.reset(seed=episode), theirs.reset(seed=episode))
        for t in range(1000):
            a = pilot(obs, t, {}) if (episode % 2 and t % 4) else random(obs, t, {})
            r0, r1, r2 = plain.step(a), drawn.step(a), theirs.step(a)
            h.assert_same_step(r0, r2, (episode, t))
            h.assert_same_step(r1, r2, (episode, t))
            if t % 3 == 0:
                drawn.render(), age_their_particles(theirs)
            obs = r0[0]
            if r0[2] or r0[3]:
                break
        assert h.rng_state(plain) == h.rng_state(drawn) == h.rng_state(theirs)


def test_aging_without_a_frame_is_gymnasiums():
    """The tests' ``age_their_particles`` does to Gymnasium's particles what its ``render()``
    does: the same particles (positions and ttl) after each of many frames, made by both
    side engines and the main one, as some die and others are made."""
    drawn = gym.make("LunarLanderContinuous-v3", render_mode="rgb_array")
    aged = gym.make("LunarLanderContinuous-v3", render_mode="rgb_array")
    drawn.reset(seed=2), aged.reset(seed=2)
    rng = np.random.default_rng(2)
    removed = 0
    for t in range(60):
        a = rng.uniform(-1, 1, 2).astype(np.float32)
        drawn.step(a), aged.step(a)
        if t % 2:
            before = len(aged.unwrapped.particles)
            drawn.render(), age_their_particles(aged)
            removed += before - len(aged.unwrapped.particles)
            assert their_particles(aged) == their_particles(drawn), t
    assert removed > 0 and len(aged.unwrapped.particles) > 3


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("clone", h.CLONES)
def test_a_copy_taken_while_particles_live_draws_the_same_later_frames(env_id, clone):
    ours = fastgym.make(env_id, render_mode="rgb_array")
    theirs = gym.make(env_id, render_mode="rgb_array")
    policy = h.random_policy(ours.action_space, np.random.default_rng(11))
    obs, _ = ours.reset(seed=11)
    theirs.reset(seed=11)
    t = 0
    while len(theirs.unwrapped.particles) < 3:
        same_frame(ours, theirs, t)
        a = policy(obs, t, {})
        r = ours.step(a)
        h.assert_same_step(r, theirs.step(a), t)
        obs, t = r[0], t + 1
        assert not (r[2] or r[3]) and t < 1000
    copy = clone(ours)
    assert copy.unwrapped._core.get("particles") == ours.unwrapped._core.get("particles") == their_particles(theirs)
    later, touching = 0, 0
    while True:
        later += 1
        frame = same_frame(copy, theirs, t, later % 3 == 1)  # (Gymnasium's every third frame)
        h.assert_same_frame(frame, ours.render(), ("copy vs original", t))
        a = policy(obs, t, {})
        r1, r2, r3 = copy.step(a), ours.step(a), theirs.step(a)
        h.assert_same_step(r1, r3, t)
        h.assert_same_step(r2, r3, t)
        assert copy.unwrapped._core.get("particles") == their_particles(theirs), t
        touching += touched(theirs)
        obs, t = r1[0], t + 1
        if r1[2] or r1[3]:
            break
    assert later > 3 and touching > 0


def test_too_many_particles_warn_and_never_change_the_episode():
    """Stepped without frames, Gymnasium's particles pile up (it ages them only in render):
    fastgym holds 128, warns at the next frame, and plays the episode on unchanged."""
    ours = fastgym.make("LunarLander-v3", render_mode="rgb_array")
    theirs = gym.make("LunarLander-v3", render_mode="rgb_array")
    h.assert_same_reset(ours.reset(seed=3), theirs.reset(seed=3))
    for t in range(150):
        h.assert_same_step(ours.step(2), theirs.step(2), t)
    assert len(theirs.unwrapped.particles) == 150
    core = ours.unwrapped._core
    assert len(core.get("particles")) == 128 and core.get("particles_dropped")
    assert core.get("particles") == their_particles(theirs)[:128]
    warned = h.warnings_of(ours.render)
    assert len(warned) == 1 and "at most 128 engine particles" in warned[0]
    assert h.warnings_of(ours.render) == []  # once
    for t in range(150, 300):
        r = ours.step(t % 4)
        h.assert_same_step(r, theirs.step(t % 4), t)
        if r[2] or r[3]:
            break
    ours.reset(seed=4), theirs.reset(seed=4)  # a reset empties the particles: exact again
    assert not core.get("particles_dropped")
    for t in range(30):
        h.assert_same_step(ours.step(t % 4), theirs.step(t % 4), t)
        same_frame(ours, theirs, t)
    ours.reset(seed=5)
    for _ in range(135):
        ours.step(2)
    assert len(h.warnings_of(ours.render)) == 1  # once an episode


@pytest.mark.parametrize("env_id", IDS)
def test_a_batch_with_a_render_mode_draws_each_sub_envs_frame_with_its_particles(env_id):
    n = 3
    fast = fastgym.make_vec(env_id, n, render_mode="rgb_array")
    refs = [gym.make(env_id, render_mode="rgb_array") for _ in range(n)]
    fast.reset(seed=[20, 21, 22])
    for i, ref in enumerate(refs):
        ref.reset(seed=20 + i)
    rng = np.random.default_rng(1)
    touching = 0
    for t in range(150):
        a = batch_actions(env_id, rng, n, 1.0)
        fast.step(a)
        done = [ref.step(a[i])[2] for i, ref in enumerate(refs)]
        touching += any(touched(ref) for ref in refs)
        frames = fast.render()
        for i, ref in enumerate(refs):
            if t % 3:  # Gymnasium draws every third frame, and ages its particles at each
                age_their_particles(ref)
            else:
                h.assert_same_frame(frames[i], ref.render(), f"sub-env {i}, step {t}")
        if any(done):
            break


@pytest.mark.parametrize("env_id", ["LunarLander-v2", "LunarLanderContinuous-v2"])
def test_gym_021s_ids_in_fastgym_legacy(env_id):
    """Gym 0.21's ids (gym v0.21.0's ``envs/__init__.py`` and ``box2d/lunar_lander.py``): 1000
    steps, threshold 200, the observation space ``Box(-inf, inf, (8,), float32)``, no wind
    (it did not exist); the observation, reward and termination rules are v3's, so a seeded
    episode is the one Gymnasium's v3 plays with its defaults, frames too. Gym 0.21 made its
    engine particles at every firing, rendering or not, and drew them (aged at each
    ``render()``): the legacy env's frames have them, as Gymnasium's with a render mode."""
    from fastgym import legacy

    env = legacy.make(env_id)
    assert env.spec.id == env_id and env.spec.max_episode_steps == 1000 and env.spec.reward_threshold == 200
    space = env.observation_space
    assert space.shape == (8,) and space.dtype == np.float32
    assert np.all(space.high == np.inf) and np.all(space.low == -np.inf)
    assert repr(space) == "Box(-inf, inf, (8,), float32)"
    ref = gym.make(env_id.replace("-v2", "-v3"), render_mode="rgb_array")
    assert not ref.unwrapped.enable_wind and not env.unwrapped.enable_wind
    assert env.action_space == ref.action_space
    assert env.seed(5) == [5]
    obs = env.reset()
    np.testing.assert_array_equal(obs, ref.reset(seed=5)[0])
    pilot = scripted(ref)
    made = 0
    for t in range(1000):
        if t % 6 == 0:  # (a frame ages the particles, on both sides)
            h.assert_same_frame(env.render(mode="rgb_array"), ref.render(), (env_id, t))
        elif t % 3 == 0:  # (Gymnasium's particles aged, its frame not drawn)
            env.render(mode="rgb_array"), age_their_particles(ref)
        action = pilot(obs, t, {})
        obs, reward, done, info = env.step(action)
        r_obs, r_reward, terminated, truncated, _ = ref.step(action)
        np.testing.assert_array_equal(obs, r_obs)
        assert reward == r_reward and type(reward) is type(r_reward) and info == {}
        assert done == (terminated or truncated)
        assert env.unwrapped._core.get("particles") == their_particles(ref), t
        made = max(made, len(ref.unwrapped.particles))
        if done:
            break
    assert done and reward in (100, -100)
    assert made > 3  # made without a render mode, as Gym 0.21 made them
    h.assert_same_frame(env.render(mode="rgb_array"), ref.render(), (env_id, "end"))
    env.close()


def test_gymnasiums_particles_move_as_in_a_world_of_their_own():
    """The premise of fastgym's drawn env, checked on Box2D itself: each of Gymnasium's
    particles, copied before its first step into a pybox2d world holding only the terrain and
    it, moves there bit for bit as in Gymnasium's world (with the lander, its legs and the
    other particles), through the heuristic pilot's landings."""
    import Box2D
    from Box2D.b2 import circleShape, edgeShape, fixtureDef

    env = gym.make("LunarLander-v3", render_mode="rgb_array").unwrapped
    copies, compared = {}, [0]

    def copy_of(p):
        world = Box2D.b2World(gravity=(0, env.gravity))
        moon = world.CreateStaticBody(shapes=edgeShape(vertices=[(0, 0), (600 / 30.0, 0)]))
        for poly in env.sky_polys:
            moon.CreateEdgeFixture(vertices=[poly[0], poly[1]], density=0, friction=0.1)
        fixture = fixtureDef(
            shape=circleShape(radius=2 / 30.0, pos=(0, 0)),
            density=p.fixtures[0].density,
            friction=0.1,
            categoryBits=0x0100,
            maskBits=0x001,
            restitution=0.3,
        )
        q = world.CreateDynamicBody(position=p.position, angle=0.0, fixtures=fixture)
        q.linearVelocity, q.angularVelocity = p.linearVelocity, p.angularVelocity
        return world, q

    class Stepping:
        """Gymnasium's world, whose Step also steps each particle's copy and compares."""

        def __init__(self, world):
            self.__dict__["world"] = world

        def __getattr__(self, name):
            return getattr(self.world, name)

        def __setattr__(self, name, value):
            setattr(self.world, name, value)

        def Step(self, *args):
            for p in env.particles:
                copies.setdefault(id(p), (p, *copy_of(p)))
            self.world.Step(*args)
            for key, (p, world, q) in list(copies.items()):
                if not any(p is r for r in env.particles):
                    del copies[key]
                    continue
                world.Step(*args)
                assert tuple(q.position) == tuple(p.position) and tuple(q.linearVelocity) == tuple(p.linearVelocity)
                compared[0] += 1

    landed = 0
    for seed in range(3):
        obs, _ = env.reset(seed=50 + seed)
        copies.clear()
        env.world = Stepping(env.world)
        for _ in range(1000):
            age_their_particles(env)
            obs, reward, terminated, _, _ = env.step(heuristic(env, obs))
            if terminated:
                landed += reward == 100
                break
    assert compared[0] > 1000 and landed >= 2


@pytest.mark.parametrize("env_id", IDS)
def test_particles_on_the_terrain_equal_gymnasiums(env_id):
    """A particle that reaches the terrain bounces, slides and comes to rest there as in
    Gymnasium, bit for bit, through the heuristic pilot's landings (its side engines throw
    particles onto the terrain near the pad, several at once against two edges or a vertex,
    some fast enough for Box2D's time of impact)."""
    ours = fastgym.make(env_id, render_mode="rgb_array")
    theirs = gym.make(env_id, render_mode="rgb_array")
    touching = 0
    for seed in (51, 52):
        touching += fly_and_draw(ours, theirs, seed, scripted(theirs), every=2, where=("landing", seed))[2]
    assert touching > 100


def test_frames_with_the_lander_at_the_screen_edge_equal_gymnasiums():
    """The lander leaving the screen sideways: its polygons clipped at x=0 as pygame's
    ``draw.polygon`` clips them (a row's crossing between -1 and 0 is truncated to 0, so
    that column's pixel is filled, then anti-aliased over). Every frame is Gymnasium's."""
    ours = fastgym.make("LunarLander-v3", render_mode="rgb_array")
    theirs = gym.make("LunarLander-v3", render_mode="rgb_array")
    xs = []
    for seed in range(3):
        policy = h.random_policy(ours.action_space, np.random.default_rng(seed))

        def watched(obs, t, info, policy=policy):
            xs.append(float(obs[0]))
            return policy(obs, t, info)

        fly_and_draw(ours, theirs, 7 + seed, watched, every=2, where=seed)
    assert min(xs) < -0.95  # the lander's centre came within 15 pixels of the left edge

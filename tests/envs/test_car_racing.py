"""CarRacing-v3 against Gymnasium 1.4's (with pybox2d 2.3.10), bit for bit: every byte of
every observation (the 96x96 frame), rewards (and their types), flags, infos and the NumPy
generator, over random continuous and discrete episodes, a driver that goes round the track
(so that tiles are visited and laps end), domain randomisation and its ``randomize`` option,
many episodes of one env (Gymnasium keeps its Box2D world: a new episode's proxies take the
nodes the last one freed, which orders the tiles' contacts), pickles, batches against
``SyncVectorEnv``, ``rgb_array`` frames (skid marks included), the ``human`` window and the
actions refused.

Gymnasium's CarRacing draws a 1000x800 surface each step (milliseconds a step), so the
tests play few but long episodes; the longest are marked ``slow``."""

import pickle

import gymnasium as gym
import harness as h
import numpy as np
import pytest

import fastgym
from fastgym.error import InvalidAction

pytestmark = h.QUIET

ID = "CarRacing-v3"


def continuous_policy(seed):
    """Random continuous actions: mostly gas, sometimes brake, any steering (float32)."""
    rng = np.random.default_rng(seed)

    def act(obs, t, info):
        gas = rng.uniform(0, 1) if rng.random() < 0.7 else 0.0
        brake = rng.uniform(0, 1) if rng.random() < 0.1 else 0.0
        return np.array([rng.uniform(-1, 1), gas, brake], dtype=np.float32)

    return act


def discrete_policy(seed):
    """Random discrete actions, gas the likeliest (so the car moves)."""
    rng = np.random.default_rng(seed)
    return lambda obs, t, info: int(rng.choice(5, p=[0.1, 0.15, 0.15, 0.5, 0.1]))


def driver(theirs, discrete=False):
    """Steers Gymnasium's car towards the track a few tiles ahead of the nearest one, at a
    moderate speed, so that it visits tile after tile (its actions go to both envs)."""

    def act(obs, t, info):
        e = theirs.unwrapped
        hull = e.car.hull
        x, y = hull.position
        near = int(np.argmin([(p[2] - x) ** 2 + (p[3] - y) ** 2 for p in e.track]))
        tx, ty = e.track[(near + 4) % len(e.track)][2:4]
        fx, fy = -np.sin(hull.angle), np.cos(hull.angle)
        cross = (fx * (ty - y) - fy * (tx - x)) / max(np.hypot(tx - x, ty - y), 1e-6)
        speed = np.hypot(*hull.linearVelocity)
        steer, gas = float(np.clip(-3.0 * cross, -1, 1)), 0.3 if speed < 30 else 0.0
        if discrete:
            return 2 if steer < -0.3 else 1 if steer > 0.3 else 3 if gas else 0
        return np.array([steer, gas, 0.0], dtype=np.float32)

    return act


def same_state(ours, theirs, where):
    """A ``play`` check: the attributes around the frame are Gymnasium's too."""
    a, b = ours.unwrapped, theirs.unwrapped
    assert (a.reward, a.prev_reward, a.tile_visited_count, a.t, a.new_lap) == (
        b.reward,
        b.prev_reward,
        b.tile_visited_count,
        b.t,
        b.new_lap,
    ), where


def test_tracks_and_first_frames_equal_gymnasiums_over_many_seeds():
    ours, theirs = h.pair(ID)
    for seed in range(8):
        h.assert_same_reset(ours.reset(seed=seed), theirs.reset(seed=seed), seed)
        assert h.rng_state(ours) == h.rng_state(theirs), seed
        assert ours.unwrapped.track.tolist() == [list(map(float, p)) for p in theirs.unwrapped.track], seed


@pytest.mark.parametrize("continuous", [True, False])
def test_random_episodes_equal_gymnasiums(continuous):
    policy = continuous_policy if continuous else discrete_policy
    ours, theirs = h.pair(ID, continuous=continuous)
    h.play(ours, theirs, 0, 1, policy(0), max_episode_steps=100, check=same_state)


def test_a_driven_lap_equals_gymnasiums_with_domain_randomization():
    ours, theirs = h.pair(ID, domain_randomize=True)
    ends = h.play(ours, theirs, 1, 1, driver(theirs), max_episode_steps=150, check=same_state)
    assert ours.unwrapped.tile_visited_count > 10, ends  # the driver visited tiles in order


def test_episodes_of_one_env_equal_gymnasiums():
    """One env reset again and again, seeded and not: its broad phase keeps the freed nodes."""
    ours, theirs = h.pair(ID)
    for k, seed in enumerate([5, 5, None, 2]):
        h.play(ours, theirs, seed, 1, driver(theirs), max_episode_steps=25 + 10 * k)


def test_the_randomize_option_keeps_or_draws_colours_as_gymnasiums():
    ours, theirs = h.pair(ID, domain_randomize=True)
    h.assert_same_reset(ours.reset(seed=4), theirs.reset(seed=4))
    for options in [{"randomize": False}, {"randomize": True}, {"randomize": 0}, {}, None]:
        h.play(ours, theirs, None, 1, continuous_policy(1), options=options, max_episode_steps=5)
    plain = fastgym.make(ID)
    first = plain.reset(seed=4)[0]
    assert plain.reset(seed=4, options={"randomize": False})[0].tobytes() == first.tobytes()


def test_a_finished_lap_and_other_steps_give_gymnasiums_infos():
    """A finished lap gives ``lap_finished`` True; other steps an empty info and a float."""
    ours, theirs = h.pair(ID)
    ours.reset(seed=2), theirs.reset(seed=2)
    r = h.play_actions(ours, theirs, [np.array([0.0, 1.0, 0.0], np.float32)] * 5)
    assert r[-1][4] == {} and type(r[-1][1]) is float
    # With lap_complete_percent=0, the first contact with tile 0 ends the lap.
    ours, theirs = h.pair(ID, lap_complete_percent=0.0)
    assert h.play(ours, theirs, 0, 1, driver(theirs)) == ["terminated"]
    assert ours.unwrapped.new_lap and ours.unwrapped.t == theirs.unwrapped.t


@pytest.mark.slow
def test_leaving_the_playfield_gives_gymnasiums_int_reward_and_info():
    ours, theirs = h.pair(ID)
    ours.reset(seed=2), theirs.reset(seed=2)
    for t in range(400):  # straight on: off the track, then off the playfield (262 steps)
        r1, r2 = ours.step([0.0, 0.6, 0.0]), theirs.step(np.array([0.0, 0.6, 0.0]))
        h.assert_same_step(r1, r2, t)
        if r1[2]:
            break
    assert r1[4] == {"lap_finished": False} and r1[1] == -100 and type(r1[1]) is int


@pytest.mark.parametrize("kwargs", [{}, {"lap_complete_percent": 0.0, "continuous": False}])
def test_a_batch_equals_gymnasiums_sync_vector_env(kwargs):
    """Random episodes; with ``lap_complete_percent=0`` each episode ends at its first step
    (``lap_finished`` in the infos), so the sub-envs reset again and again in their worlds."""
    n = 3
    fast = fastgym.make_vec(ID, n, **kwargs)
    ref = gym.make_vec(ID, n, vectorization_mode="sync", **kwargs)
    o1, i1 = fast.reset(seed=3)
    o2, i2 = ref.reset(seed=3)
    assert o1.shape == (n, 96, 96, 3) and o1.dtype == np.uint8
    assert o1.tobytes() == o2.tobytes() and i1 == i2 == {}
    fast.action_space.seed(0)
    ends = 0
    for t in range(30):
        a = fast.action_space.sample()
        r1, r2 = fast.step(a), ref.step(a)
        for k in range(4):
            assert np.asarray(r1[k]).tobytes() == np.asarray(r2[k]).tobytes(), (t, k)
        h.assert_same_value(r1[4], r2[4], (t, "infos"))
        ends += int(np.sum(r1[2] | r1[3]))
    assert ends >= (10 if kwargs else 0), ends


def test_a_pickle_mid_episode_continues_as_gymnasium():
    ours, theirs = h.pair(ID)
    policy = driver(theirs)
    h.play(ours, theirs, 11, 1, policy, max_episode_steps=20)
    h.play_actions(ours, theirs, [policy(None, t, {}) for t in range(20)], "before")
    twin = pickle.loads(pickle.dumps(ours))
    h.play_actions(twin, theirs, [policy(None, t, {}) for t in range(20)], "after")
    h.play(twin, theirs, None, 1, policy, max_episode_steps=15)


def skidding_actions():
    """Full gas from rest (the rear wheels spin), locked wheels while turning, the car off
    the road (mud-coloured marks), then gas and brakes in turn: more than the 30 marks
    Gymnasium's car keeps, some 30 points long."""
    start = [[0, 1, 0]] * 30 + [[-1, 0, 1]] * 10 + [[1, 1, 0]] * 30 + [[0, 0, 1]] * 10 + [[-1, 1, 0]] * 40
    return [np.array(a, np.float32) for a in start + ([[0.5, 1, 0]] * 6 + [[-0.8, 0, 1]] * 3) * 14]


@pytest.mark.slow
def test_rgb_array_frames_with_skid_marks_equal_gymnasiums():
    """The 600x400 frame with the skid marks (``car.particles``, ``pygame.draw.lines`` 2
    pixels wide) as Gymnasium draws them, every step of an episode that skids, on the road
    and off it; a pickle taken mid-skid draws on as Gymnasium's."""
    ours, theirs = h.pair(ID, render_mode="rgb_array")
    ours.reset(seed=6), theirs.reset(seed=6)
    assert ours.render().tobytes() == theirs.render().tobytes()
    marks, muddy, longest = set(), 0, 0
    for t, a in enumerate(skidding_actions()):
        if t == 100:
            ours = pickle.loads(pickle.dumps(ours))
        h.assert_same_step(ours.step(a), theirs.step(a), t)
        frame = ours.render()
        assert frame.shape == (400, 600, 3)
        assert frame.tobytes() == theirs.render().tobytes(), t
        marks |= {id(p) for p in theirs.unwrapped.car.particles}
        muddy += sum(p.grass for p in theirs.unwrapped.car.particles)
        longest = max([longest] + [len(p.poly) for p in theirs.unwrapped.car.particles])
    # The episode made what the test is about: marks on grass and more than the deque holds.
    assert len(marks) > 30 and muddy > 0 and longest == 30, (len(marks), muddy, longest)


def test_skid_marks_are_not_in_the_observation():
    """The observation (``state_pixels``) is drawn without the marks, as Gymnasium's is."""
    ours, theirs = h.pair(ID)
    h.assert_same_reset(ours.reset(seed=6), theirs.reset(seed=6))
    h.play_actions(ours, theirs, skidding_actions()[:45])
    assert len(theirs.unwrapped.car.particles) > 0


def test_human_mode_shows_gymnasiums_1000x800_surface(monkeypatch):
    """``human`` draws Gymnasium's whole 1000x800 surface (skid marks included) into a
    pygame window (SDL's dummy driver here) at reset and every step: the display, read
    after each env's step (the two share pygame's one display), is Gymnasium's."""
    pygame = pytest.importorskip("pygame")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    ours, theirs = h.pair(ID, render_mode="human")

    def shown():
        return np.array(pygame.surfarray.pixels3d(pygame.display.get_surface())).transpose(1, 0, 2)

    ours.reset(seed=6)
    assert ours.unwrapped.screen is not None and ours.unwrapped.clock is not None
    mine = shown()
    theirs.reset(seed=6)
    assert mine.shape == (800, 1000, 3) and mine.tobytes() == shown().tobytes()
    for t, a in enumerate(skidding_actions()[:40]):
        r1 = ours.step(a)
        mine = shown()
        h.assert_same_step(r1, theirs.step(a), t)
        assert mine.tobytes() == shown().tobytes(), t
    assert len(theirs.unwrapped.car.particles) > 0
    ours.close()
    theirs.close()


def test_state_pixels_frames_equal_gymnasiums():
    """``render()`` in ``state_pixels`` mode shows the reward after the step (the observation
    the one before its -0.1): Gymnasium's 96x96 frame, byte for byte."""
    ours, theirs = h.pair(ID, render_mode="state_pixels")
    ours.reset(seed=9), theirs.reset(seed=9)
    policy = continuous_policy(9)
    for t in range(12):
        frame = ours.render()
        assert frame.shape == (96, 96, 3) and frame.tobytes() == theirs.render().tobytes(), t
        a = policy(None, t, {})
        h.assert_same_step(ours.step(a), theirs.step(a), t)


@pytest.mark.parametrize(
    "bad",
    [np.array([np.nan, 0.0, 0.0], np.float32), [0.0, np.inf, 0.0], [1.0], np.zeros(4), "left", [[0.0] * 3]],
    ids=["nan", "inf", "shape1", "shape4", "str", "2d"],
)
def test_bad_continuous_actions_are_refused(bad):
    h.assert_refused_single_and_batched(ID, bad, good=[0.0] * 3)


@pytest.mark.parametrize("bad", [5, -1, 2.5, np.array([1, 2]), "gas"])
def test_bad_discrete_actions_are_refused_as_gymnasium_refuses_them(bad):
    theirs = gym.make(ID, continuous=False)
    theirs.reset(seed=0)
    with pytest.raises(gym.error.InvalidAction):
        theirs.step(bad)
    env = fastgym.make(ID, continuous=False)
    env.reset(seed=0)
    with pytest.raises(InvalidAction):
        env.step(bad)
    vec = fastgym.make_vec(ID, 2, continuous=False)
    vec.reset(seed=0)
    with pytest.raises(InvalidAction):
        vec.step(np.array([bad, 0], dtype=object) if isinstance(bad, (str, np.ndarray)) else [bad, 0])


def test_an_out_of_range_continuous_action_is_taken_as_gymnasium_takes_it():
    """Gymnasium's env does not clip the action to its space (the car clips the gas)."""
    ours, theirs = h.pair(ID)
    h.assert_same_reset(ours.reset(seed=8), theirs.reset(seed=8))
    h.play_actions(ours, theirs, [np.array([-3.0, 2.0, 0.0], np.float32), np.array([2.0, -1.0, 5.0])] * 10)


def test_registration_spaces_and_keywords_match_gymnasiums():
    ours, theirs = fastgym.spec(ID), gym.spec(ID)
    assert (ours.max_episode_steps, ours.reward_threshold, ours.kwargs) == (
        theirs.max_episode_steps,
        theirs.reward_threshold,
        theirs.kwargs,
    )
    for kwargs in [{}, {"continuous": False}]:
        a, b = fastgym.make(ID, **kwargs), gym.make(ID, **kwargs)
        assert (a.observation_space, a.action_space) == (b.observation_space, b.action_space)
        for name in ("continuous", "domain_randomize", "lap_complete_percent", "verbose"):
            assert getattr(a.unwrapped, name) == getattr(b.unwrapped, name), name
    env = fastgym.make(ID, lap_complete_percent=0.5)
    assert env.unwrapped.lap_complete_percent == 0.5
    with pytest.raises(ValueError):
        fastgym.make(ID, lap_complete_percent=float("nan"))


def test_gym_021s_id_in_fastgym_legacy():
    from fastgym import legacy

    env = legacy.make("CarRacing-v0")
    assert env.spec.max_episode_steps == 1000 and env.spec.reward_threshold == 900
    env.seed(3)
    obs = env.reset()
    theirs = gym.make(ID)
    assert np.asarray(obs).tobytes() == theirs.reset(seed=3)[0].tobytes()


@pytest.mark.slow
@pytest.mark.parametrize("continuous", [True, False])
def test_long_episodes_equal_gymnasiums(continuous):
    """A whole episode (1000 steps, the time limit, or a finished lap) on one env, then the
    start of another from its generator."""
    ours, theirs = h.pair(ID, continuous=continuous, domain_randomize=not continuous)
    policy = driver(theirs, discrete=not continuous)
    ends = h.play(ours, theirs, 21, 1, policy, check=same_state)
    assert set(ends) <= {"terminated", "truncated"}, ends
    h.play(ours, theirs, None, 1, policy, max_episode_steps=60, check=same_state)


@pytest.mark.slow
def test_long_random_episodes_equal_gymnasiums():
    for seed in range(2):  # continuous, then discrete
        ours, theirs = h.pair(ID, continuous=seed != 1)
        policy = continuous_policy(seed) if seed != 1 else discrete_policy(seed)
        h.play(ours, theirs, 100 + seed, 1, policy)

"""CarRacing-v3 against Gymnasium 1.4's (with pybox2d 2.3.10), bit for bit: every byte of
every observation (the 96x96 frame), rewards (and their types), flags, infos and the NumPy
generator, over random continuous and discrete episodes, a driver that goes round the track
(so that tiles are visited and laps end), domain randomisation and its ``randomize`` option,
many episodes of one env (Gymnasium keeps its Box2D world: a new episode's proxies take the
nodes the last one freed, which orders the tiles' contacts), pickles, batches against
``SyncVectorEnv``, ``rgb_array`` frames (skid marks included), the ``human`` window and the
actions refused.

Both envs draw the observation on a 1000x800 surface each step (some 15-30 ms of CPU a step on
either side, nearly all of it: Gymnasium's physics takes a quarter of a millisecond), so the
tests play few episodes. Most have Gymnasium draw its frame only where it is compared
(``SparseFrames``): after each reset, at each step a tile is visited, at each episode's end and
every few steps, all else (rewards, flags, infos, the env's counters) at every step; a few
short runs compare every frame. The longest is marked ``slow``."""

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


def play_actions_sparse(ours, theirs, sparse, actions, where):
    """``h.play_actions`` with ``sparse``'s comparison."""
    for t, a in enumerate(actions):
        sparse.same_step(ours.step(a), theirs.step(a), (where, t, a))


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


class SparseFrames:
    """Gymnasium's CarRacing made to draw its observation only where a test compares it.

    Gymnasium's step draws the observation (``_render("state_pixels")``) after its physics, and
    only its score then changes (the step's -0.1); so the frame a step returned is drawn
    afterwards, from the same state, by putting back the score it showed. Here Gymnasium's
    step draws nothing (its observation is None); ``same_reset`` and ``same_step``, the
    comparisons ``h.play`` takes, compare every other part of each result at every step and
    fastgym's frame, byte for byte, against the one Gymnasium then draws: after each reset, at
    each of the first ``first`` steps, at each step a tile is visited (unless ``tiles`` is
    False) or the episode ends, and at every ``every``-th step."""

    def __init__(self, theirs, every=10, first=0, tiles=True):
        self.env = theirs.unwrapped
        self.every, self.first, self.at_tiles = every, first, tiles
        self._draw = self.env._render
        self.env._render = self._skip  # (an instance attribute: the env's own step calls it)
        self.shown = None  # the score the skipped frame showed
        self.steps = self.frames = 0
        self.tiles = None

    def _skip(self, mode):
        if mode != "state_pixels":
            return self._draw(mode)
        self.shown = self.env.reward
        return None

    def frame(self):
        """The frame Gymnasium's last step (or reset) would have returned."""
        now, self.env.reward = self.env.reward, self.shown
        try:
            return self._draw("state_pixels")
        finally:
            self.env.reward = now

    def _compare_frame(self, obs, where):
        h.assert_same_value(obs, self.frame(), (where, "obs"))
        self.frames += 1

    def same_reset(self, r1, r2, where):
        assert r2[0] is None, where
        h.assert_same_reset(r1, (r1[0], r2[1]), where)
        self._compare_frame(r1[0], where)
        self.tiles = self.env.tile_visited_count

    def same_step(self, r1, r2, where):
        assert r2[0] is None, where
        h.assert_same_step(r1, (r1[0], *r2[1:]), where)
        self.steps += 1
        tiles = self.env.tile_visited_count
        visited = self.at_tiles and tiles != self.tiles
        if self.steps <= self.first or self.steps % self.every == 0 or visited or r1[2] or r1[3]:
            self._compare_frame(r1[0], where)
        self.tiles = tiles


def sparse_pair(first=0, every=10, tiles=True, **kwargs):
    """fastgym's env and Gymnasium's (without its env checker, which reads the observation)
    with its ``SparseFrames``."""
    ours = fastgym.make(ID, **kwargs)
    theirs = gym.make(ID, disable_env_checker=True, **kwargs)
    return ours, theirs, SparseFrames(theirs, every=every, first=first, tiles=tiles)


def play_sparse(ours, theirs, sparse, seed, policy, **kwargs):
    """``h.play`` with ``sparse``'s comparisons and ``same_state``."""
    kwargs.setdefault("check", same_state)
    return h.play(ours, theirs, seed, 1, policy, same_reset=sparse.same_reset, same_step=sparse.same_step, **kwargs)


def test_sparse_frames_compare_gymnasiums_own_frames():
    """``SparseFrames`` redraws the very frames Gymnasium's step returns (its score included),
    and a wrong frame fails its comparison."""
    plain, theirs = gym.make(ID), gym.make(ID, disable_env_checker=True)
    sparse = SparseFrames(theirs, every=1)
    first = plain.reset(seed=3)
    sparse.same_reset(first, theirs.reset(seed=3), "reset")
    policy = continuous_policy(3)
    for t in range(8):
        a = policy(None, t, {})
        r1 = plain.step(a)
        sparse.same_step(r1, theirs.step(a), t)
    assert sparse.frames == 9 and theirs.unwrapped.reward != 0
    broken = r1[0].copy()
    broken[40, 40] ^= 1
    with pytest.raises(AssertionError):
        sparse.same_step((broken, *r1[1:]), (None, *r1[1:]), "broken")
    with pytest.raises(AssertionError):
        sparse.same_reset((first[0], first[1]), (None, {}), "reset's frame now")


def test_tracks_and_first_frames_equal_gymnasiums_over_many_seeds():
    ours, theirs = h.pair(ID)
    for seed in range(8):
        h.assert_same_reset(ours.reset(seed=seed), theirs.reset(seed=seed), seed)
        assert h.rng_state(ours) == h.rng_state(theirs), seed
        assert ours.unwrapped.track.tolist() == [list(map(float, p)) for p in theirs.unwrapped.track], seed


@pytest.mark.parametrize("continuous", [True, False])
def test_random_and_driven_episodes_equal_gymnasiums(continuous):
    """Random actions, every frame of the first 60 steps compared (the zoom of the first second,
    50 steps, the car leaving the road), then on over the grass; then (from the generator) the
    driver, with domain randomisation for the discrete actions."""
    ours, theirs, sparse = sparse_pair(first=60, continuous=continuous, domain_randomize=not continuous)
    play_sparse(
        ours,
        theirs,
        sparse,
        100 + (not continuous),
        (continuous_policy if continuous else discrete_policy)(0),
        max_episode_steps=250,
    )
    assert sparse.frames > 60, sparse.frames
    sparse.first = 0
    play_sparse(ours, theirs, sparse, None, driver(theirs, discrete=not continuous), max_episode_steps=150)


def test_a_driven_lap_equals_gymnasiums_with_domain_randomization():
    ours, theirs, sparse = sparse_pair(domain_randomize=True)
    ends = play_sparse(ours, theirs, sparse, 1, driver(theirs), max_episode_steps=150)
    assert ours.unwrapped.tile_visited_count > 10, ends  # the driver visited tiles in order


def test_episodes_of_one_env_equal_gymnasiums():
    """One env reset again and again, seeded and not: its broad phase keeps the freed nodes."""
    ours, theirs, sparse = sparse_pair()
    for k, seed in enumerate([5, 5, None, 2]):
        play_sparse(ours, theirs, sparse, seed, driver(theirs), max_episode_steps=25 + 10 * k)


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


def test_leaving_the_playfield_gives_gymnasiums_int_reward_and_info():
    ours, theirs, sparse = sparse_pair()
    sparse.same_reset(ours.reset(seed=2), theirs.reset(seed=2), "reset")
    for t in range(400):  # straight on: off the track, then off the playfield (262 steps)
        r1, r2 = ours.step([0.0, 0.6, 0.0]), theirs.step(np.array([0.0, 0.6, 0.0]))
        sparse.same_step(r1, r2, t)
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
    ours, theirs, sparse = sparse_pair()
    policy = driver(theirs)
    play_sparse(ours, theirs, sparse, 11, policy, max_episode_steps=40)
    twin = pickle.loads(pickle.dumps(ours))
    play_actions_sparse(twin, theirs, sparse, [policy(None, t, {}) for t in range(20)], "after")
    play_sparse(twin, theirs, sparse, None, policy, max_episode_steps=15)


def skidding_actions():
    """Full gas from rest (the rear wheels spin), locked wheels while turning, the car off
    the road (mud-coloured marks), then gas and brakes in turn: more than the 30 marks
    Gymnasium's car keeps, some 30 points long."""
    start = [[0, 1, 0]] * 30 + [[-1, 0, 1]] * 10 + [[1, 1, 0]] * 30 + [[0, 0, 1]] * 10 + [[-1, 1, 0]] * 40
    return [np.array(a, np.float32) for a in start + ([[0.5, 1, 0]] * 6 + [[-0.8, 0, 1]] * 3) * 14]


@pytest.mark.slow
def test_rgb_array_frames_with_skid_marks_equal_gymnasiums():
    """The 600x400 frame with the skid marks (``car.particles``, ``pygame.draw.lines`` 2
    pixels wide) as Gymnasium draws them, every other step of an episode that skids (a mark
    lasts 30 of them), on the road and off it; a pickle taken mid-skid draws on as
    Gymnasium's. Every step's results are compared, the observation sparsely
    (``SparseFrames``: Gymnasium's draws are the time)."""
    ours = fastgym.make(ID, render_mode="rgb_array")
    theirs = gym.make(ID, render_mode="rgb_array", disable_env_checker=True)
    sparse = SparseFrames(theirs)
    sparse.same_reset(ours.reset(seed=6), theirs.reset(seed=6), "reset")
    assert ours.render().tobytes() == theirs.render().tobytes()
    marks, muddy, longest = set(), 0, 0
    for t, a in enumerate(skidding_actions()):
        if t == 100:
            ours = pickle.loads(pickle.dumps(ours))
        sparse.same_step(ours.step(a), theirs.step(a), t)
        if t % 2 == 0:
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
    h.unpace(monkeypatch, ID)  # (both windows' clocks skip their 20 ms waits)
    ours = fastgym.make(ID, render_mode="human")
    theirs = gym.make(ID, render_mode="human", disable_env_checker=True)
    sparse = SparseFrames(theirs)  # (Gymnasium's observation, drawn besides the window, sparsely)

    def shown():
        return np.array(pygame.surfarray.pixels3d(pygame.display.get_surface())).transpose(1, 0, 2)

    first = ours.reset(seed=6)
    assert ours.unwrapped.screen is not None and ours.unwrapped.clock is not None
    mine = shown()
    sparse.same_reset(first, theirs.reset(seed=6), "reset")
    assert mine.shape == (800, 1000, 3) and mine.tobytes() == shown().tobytes()
    for t, a in enumerate(skidding_actions()[:40]):
        r1 = ours.step(a)
        mine = shown()
        sparse.same_step(r1, theirs.step(a), t)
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
def test_a_whole_driven_episode_equals_gymnasiums():
    """A whole episode on one env, to its time limit (1000 steps) or a finished lap, the driver
    visiting tile after tile, then the start of another from its generator. Every step's
    rewards, flags, infos and counters are compared; Gymnasium draws the frame (most of the
    time) only every 40th step and at each reset and end: the frames at tile visits are
    compared by the shorter driven tests."""
    ours, theirs, sparse = sparse_pair(every=40, tiles=False)
    policy = driver(theirs)
    ends = play_sparse(ours, theirs, sparse, 21, policy)
    assert set(ends) <= {"terminated", "truncated"}, ends
    assert ours.unwrapped.tile_visited_count > 50, ours.unwrapped.tile_visited_count
    play_sparse(ours, theirs, sparse, None, policy, max_episode_steps=60)
    assert sparse.frames > 25, sparse.frames

"""BipedalWalker-v3 and BipedalWalkerHardcore-v3's ``rgb_array`` frames against Gymnasium 1.4's
(pygame 2.6, pybox2d 2.3.10), pixel for pixel: the terrain scrolling with the walker, the
clouds, the lidar's sweep, the obstacles of hardcore, through long random and walking
episodes, single and batched; ``human`` mode through pygame's dummy video driver; and the
bad actions refused.

Each episode is the first of a new pair of envs (see tests/envs/test_bipedal_walker.py: later
episodes of one env are not bit-identical yet)."""

import os

import gymnasium as gym
import harness as h
import numpy as np
import pytest
from gymnasium.envs.box2d.bipedal_walker import BipedalWalkerHeuristics

import fastgym
from fastgym.error import InvalidAction, ResetNeeded

pytestmark = h.QUIET

IDS = ["BipedalWalker-v3", "BipedalWalkerHardcore-v3"]


def walker():
    """Gymnasium's own heuristic gait, on the observation."""
    heuristic = BipedalWalkerHeuristics()
    return lambda obs, t: heuristic.step_heuristic(obs)


def random_actions(seed):
    rng = np.random.default_rng(seed)
    return lambda obs, t: rng.uniform(-1, 1, 4).astype(np.float32)


def frames_of_one_episode(env_id, seed, policy, steps, every=1):
    """Plays the first episode of a new pair of envs, drawing and comparing the frame at every
    ``every``-th step (both sides draw the same frames, so the lidar's sweep, which moves on
    at each draw, stays in step and still shows each of its rays), and the last; returns the
    steps played and the walker's largest x."""
    ours = fastgym.make(env_id, render_mode="rgb_array")
    theirs = gym.make(env_id, render_mode="rgb_array")
    obs, _ = ours.reset(seed=seed)
    theirs.reset(seed=seed)
    far = 0.0
    for t in range(steps):
        if t % every == 0:
            h.assert_same_frame(ours.render(), theirs.render(), (env_id, seed, t))
        action = policy(obs, t)
        r1, r2 = ours.step(action), theirs.step(action)
        h.assert_same_step(r1, r2, (env_id, seed, t))
        obs = r1[0]
        far = max(far, theirs.unwrapped.hull.position.x)
        if r1[2] or r1[3]:
            h.assert_same_frame(ours.render(), theirs.render(), (env_id, seed, t, "last"))
            break
    return t + 1, far


@pytest.mark.parametrize("env_id", IDS)
def test_frames_of_random_episodes_equal_gymnasiums(env_id):
    """Random walkers flail and fall: the lidar's sweep (twenty frames out and back, then
    eighty without), the walker's colours and the crash frame."""
    played = 0
    for seed in range(4):
        played += frames_of_one_episode(env_id, seed, random_actions(seed), 160)[0]
    assert played >= 200


@pytest.mark.slow
@pytest.mark.parametrize(
    ("env_id", "seed", "far"), [("BipedalWalker-v3", 6, 88.0), ("BipedalWalkerHardcore-v3", 4, 30.0)]
)
def test_frames_of_walking_episodes_equal_gymnasiums(env_id, seed, far):
    """The heuristic walks a long episode (on v3 with seed 6, the whole terrain to its far
    end, 1,544 steps, a frame every tenth of them): the terrain and the clouds scroll by
    (the surface grows with the scroll and the frame is its last 600 columns), and in
    hardcore the stumps, stairs and pits pass under the walker."""
    steps, reached = frames_of_one_episode(env_id, seed, walker(), 2000, every=10)
    assert reached > far, (steps, reached)


def test_batched_frames_equal_gymnasiums_sync_vector_env():
    n = 3
    ours = fastgym.make_vec("BipedalWalkerHardcore-v3", n, render_mode="rgb_array")
    theirs = gym.make_vec("BipedalWalkerHardcore-v3", n, vectorization_mode="sync", render_mode="rgb_array")
    ours.reset(seed=5)
    theirs.reset(seed=5)
    rng = np.random.default_rng(5)
    for t in range(40):
        mine, gyms = ours.render(), theirs.render()
        assert len(mine) == len(gyms) == n
        for k, (a, b) in enumerate(zip(mine, gyms, strict=True)):
            h.assert_same_frame(a, b, (k, t))
        actions = rng.uniform(-1, 1, (n, 4)).astype(np.float32)
        r1, r2 = ours.step(actions), theirs.step(actions)
        assert np.array_equal(r1[0], r2[0]), t
        if r1[2].any() or r1[3].any():
            break  # an autoreset starts a later episode, not bit-identical yet
    ours.close()
    theirs.close()


def test_render_before_reset_and_without_a_mode():
    env = fastgym.make("BipedalWalker-v3", render_mode="rgb_array")
    with pytest.raises(ResetNeeded, match="reset"):
        env.unwrapped.render()  # (make's order enforcer refuses it first, as Gymnasium's)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (400, 600, 3) and frame.dtype == np.uint8 and frame.flags.c_contiguous
    plain = fastgym.make("BipedalWalker-v3")
    plain.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert plain.render() is None
    # An unknown mode is warned about at make, as Gymnasium's make warns.
    assert h.warnings_of(lambda: fastgym.make("BipedalWalker-v3", render_mode="ansi"))[-1:] == [
        m for m in h.warnings_of(lambda: gym.make("BipedalWalker-v3", render_mode="ansi")) if "render_mode" in m
    ]


@pytest.mark.slow
def test_human_mode_opens_a_window_and_keeps_the_lidar_in_step(monkeypatch):
    """``human`` draws into a pygame window (SDL's dummy driver here) at reset and at every
    step; Gymnasium's reset draws twice, and so does fastgym's, so an ``rgb_array`` env
    stepped beside it draws the same ray as Gymnasium's window shows."""
    pytest.importorskip("pygame")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    h.unpace(monkeypatch, "BipedalWalker-v3")  # (both windows' clocks skip their 20 ms waits)
    ours = fastgym.make("BipedalWalker-v3", render_mode="human")
    theirs = gym.make("BipedalWalker-v3", render_mode="human")
    ours.reset(seed=2)
    theirs.reset(seed=2)
    assert ours.unwrapped.screen is not None and ours.unwrapped.clock is not None
    for t in range(25):
        action = np.full(4, 0.2 * ((t % 3) - 1), np.float32)
        ours.step(action)
        theirs.step(action)
        assert ours.unwrapped._core.get("lidar_render") == theirs.unwrapped.lidar_render, t
    screen = np.transpose(np.array(__import__("pygame").surfarray.pixels3d(ours.unwrapped.screen)), (1, 0, 2))
    assert screen.shape == (400, 600, 3) and len(np.unique(screen.reshape(-1, 3), axis=0)) > 5
    ours.close()
    theirs.close()
    assert os.environ["SDL_VIDEODRIVER"] == "dummy"


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize(
    "bad",
    [
        np.array([0.0, np.nan, 0.0, 0.0], np.float32),
        np.array([np.inf, 0.0, 0.0, 0.0]),
        np.zeros(3, np.float32),
        np.zeros((2, 4), np.float32),
        [0.0, 0.0, 0.0],
        "walk",
    ],
    ids=["nan", "inf", "short", "2d", "short-list", "str"],
)
def test_bad_actions_are_refused(env_id, bad):
    env = fastgym.make(env_id)
    env.reset(seed=0)
    with pytest.raises(InvalidAction):
        env.step(bad)
    env.step(np.zeros(4, np.float32))  # the env is still usable

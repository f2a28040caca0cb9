"""FrozenLake-v1 and FrozenLake8x8-v1: fastgym's env against Gymnasium's, bit for bit, and
its Python face."""

import copy
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.toy_text.frozen_lake import generate_random_map as gym_random_map
from gymnasium.utils.env_checker import check_env

import fastgym
from fastgym import _core
from fastgym.envs.toy_text import FrozenLakeEnv
from fastgym.envs.toy_text.frozen_lake import MAPS, generate_random_map
from fastgym.error import InvalidAction, ResetNeeded

IDS = ["FrozenLake-v1", "FrozenLake8x8-v1"]
# Keyword sets Gymnasium 1.4 accepts, over maps of several shapes and start counts.
KWARGS = [
    {},
    dict(is_slippery=False),
    dict(success_rate=0.75),
    dict(success_rate=1.0),
    dict(success_rate=0.0),
    dict(success_rate=1),  # an int: Gymnasium's P then holds the int, and so does ours
    dict(reward_schedule=(1.0, -1.0, -0.01)),
    dict(reward_schedule=(10, -5, 0), is_slippery=False),
    dict(map_name="8x8", success_rate=0.5),
    dict(desc=["SFFHFG", "FHFFFF", "FFFHHF"]),  # not square
    dict(desc=["SFS", "FHS", "FFG"]),  # three starts
    dict(desc=[["S", "F"], ["H", "G"]]),  # lists of letters
    dict(desc=np.asarray(["SFFG", "HFHF"], dtype="c")),  # Gymnasium's own env.desc
    dict(desc=["SGHF"]),
]


def _types(x):
    return [type(v) for v in x]


def _rng_state(env):
    return env.unwrapped.np_random.bit_generator.state


def _side_by_side(ours, theirs, seed, steps, action_rng):
    """Plays ``steps`` steps on both envs (resetting both at each episode end, seeding the
    first reset only) and asserts every observation, reward, flag and info is identical,
    Python types included."""
    o1, i1 = ours.reset(seed=seed)
    o2, i2 = theirs.reset(seed=seed)
    assert (o1, i1) == (o2, i2) and _types([o1, i1["prob"]]) == _types([o2, i2["prob"]])
    for _ in range(steps):
        a = int(action_rng.integers(0, 4))
        r1, r2 = ours.step(a), theirs.step(a)
        assert r1 == r2, (seed, a, r1, r2)
        assert _types(r1) == _types(r2) and type(r1[4]["prob"]) is type(r2[4]["prob"])
        assert type(r1[0]) is int
        if r1[2] or r1[3]:
            o1, o2 = ours.reset(), theirs.reset()
            assert o1 == o2
    assert _rng_state(ours) == _rng_state(theirs)


@pytest.mark.parametrize("env_id", IDS)
def test_trajectories_equal_gymnasiums_through_make(env_id):
    action_rng = np.random.default_rng(0)
    ours, theirs = fastgym.make(env_id), gym.make(env_id)
    for seed in range(0, 40, 3):
        _side_by_side(ours, theirs, seed, 400, action_rng)


@pytest.mark.parametrize("kwargs", KWARGS, ids=lambda k: ",".join(f"{n}" for n in k) or "defaults")
def test_every_keyword_plays_as_gymnasiums(kwargs):
    action_rng = np.random.default_rng(1)
    ours, theirs = fastgym.make("FrozenLake-v1", **kwargs), gym.make("FrozenLake-v1", **kwargs)
    for seed in (0, 7, 2**40 + 3):
        _side_by_side(ours, theirs, seed, 300, action_rng)


def test_long_run_on_a_random_map():
    desc = gym_random_map(size=12, p=0.85, seed=4)
    ours = fastgym.make("FrozenLake-v1", desc=desc, max_episode_steps=500)
    theirs = gym.make("FrozenLake-v1", desc=desc, max_episode_steps=500)
    _side_by_side(ours, theirs, 123, 20_000, np.random.default_rng(2))


@pytest.mark.parametrize("kwargs", KWARGS[:10], ids=lambda k: ",".join(k) or "defaults")
def test_transition_model_is_gymnasiums_entry_for_entry(kwargs):
    ours, theirs = FrozenLakeEnv(**kwargs), gym.make("FrozenLake-v1", **kwargs).unwrapped
    assert ours.P.keys() == theirs.P.keys()
    for s in theirs.P:
        assert ours.P[s].keys() == theirs.P[s].keys()
        for a in theirs.P[s]:
            assert ours.P[s][a] == theirs.P[s][a], (s, a)
            for mine, gyms in zip(ours.P[s][a], theirs.P[s][a]):
                assert _types(mine) == _types(gyms), (s, a, mine, gyms)
    np.testing.assert_array_equal(ours.initial_state_distrib, theirs.initial_state_distrib)
    np.testing.assert_array_equal(ours.desc, theirs.desc)
    assert ours.desc.dtype == theirs.desc.dtype
    assert (ours.nrow, ours.ncol) == (theirs.nrow, theirs.ncol)
    assert ours.reward_range == theirs.reward_range
    assert ours.observation_space == theirs.observation_space and ours.action_space == theirs.action_space
    assert ours.window_size == theirs.window_size and ours.cell_size == theirs.cell_size


def test_random_maps_are_gymnasiums_for_the_same_seed():
    for seed in range(60):
        for size, p in [(8, 0.8), (4, 0.5), (3, 0.3), (11, 0.7), (2, 0.9), (6, 1), (5, 1.7)]:
            assert generate_random_map(size, p, seed) == gym_random_map(size, p, seed), (seed, size, p)
    assert generate_random_map(seed=2**70 + 1) == gym_random_map(seed=2**70 + 1)
    m = generate_random_map()
    assert len(m) == 8 and all(len(r) == 8 for r in m) and m[0][0] == "S" and m[-1][-1] == "G"
    assert m != generate_random_map() or m != generate_random_map()  # fresh entropy each call


def test_random_map_arguments_are_checked():
    for size in (0, 1, -3):
        with pytest.raises(ValueError, match="size"):
            generate_random_map(size)
    for bad_size in (2.5, "8", True):
        with pytest.raises(ValueError, match="size must be an int"):
            generate_random_map(bad_size)
    with pytest.raises(ValueError, match="p=0"):
        generate_random_map(4, 0.0)
    with pytest.raises(ValueError, match="not a probability"):
        generate_random_map(4, -0.2)
    with pytest.raises(ValueError, match="p must be a number"):
        generate_random_map(4, "0.8")
    # Gymnasium's min(1, p) turns a NaN into 1: all frozen.
    assert generate_random_map(3, float("nan"), 0) == gym_random_map(3, float("nan"), 0) == ["SFF", "FFF", "FFG"]
    for bad_seed in (-1, 1.5):
        with pytest.raises(gym.error.Error, match="Seed must be"):
            generate_random_map(4, 0.8, bad_seed)


def test_maps_given_as_bytes_or_letters_read_as_strings():
    # (NumPy garbles rows of bytes in Gymnasium's np.asarray(desc, dtype="c"); fastgym reads them.)
    for desc in ([b"SFFF", b"FHFH", b"FFFH", b"HFFG"], [list("SFFF"), list("FHFH"), list("FFFH"), list("HFFG")]):
        assert FrozenLakeEnv(desc=desc).P == FrozenLakeEnv(map_name="4x4").P


def test_no_map_means_a_random_8x8_one():
    env = FrozenLakeEnv(map_name=None)
    assert (env.nrow, env.ncol) == (8, 8)
    assert env.desc[0, 0] == b"S" and env.desc[-1, -1] == b"G"


def test_registrations_are_gymnasiums():
    for env_id in IDS:
        ours, theirs = fastgym.spec(env_id), gym.spec(env_id)
        assert (ours.kwargs, ours.max_episode_steps, ours.reward_threshold) == (
            theirs.kwargs,
            theirs.max_episode_steps,
            theirs.reward_threshold,
        )
    env = fastgym.make("FrozenLake-v1", is_slippery=False)
    env.reset(seed=0)
    for _t in range(100):
        obs, reward, terminated, truncated, info = env.step(0)  # walk into the left wall forever
    assert (terminated, truncated) == (False, True)
    assert isinstance(gym.make("fastgym/FrozenLake8x8-v1").unwrapped, FrozenLakeEnv)


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes_without_warnings(env_id):
    env = fastgym.make(env_id)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    assert [str(w.message) for w in caught] == []


def test_np_random_is_a_shared_numpy_generator():
    ours, theirs = fastgym.make("FrozenLake8x8-v1"), gym.make("FrozenLake8x8-v1")
    ours.reset(seed=5)
    theirs.reset(seed=5)
    g1, g2 = ours.unwrapped.np_random, theirs.unwrapped.np_random
    for k in range(100):
        assert g1.random() == g2.random()
        assert ours.step(k % 4) == theirs.step(k % 4)
    assert g1.bit_generator.state == g2.bit_generator.state


def test_unseeded_reset_draws_os_entropy_and_reports_it():
    env = FrozenLakeEnv()
    env.reset()
    seed = env.np_random_seed
    steps = [env.step(a) for a in (1, 2, 1, 2, 1, 2)]
    replay = gym.make("FrozenLake-v1").unwrapped
    replay.reset(seed=seed)
    assert steps == [replay.step(a) for a in (1, 2, 1, 2, 1, 2)]


@pytest.mark.parametrize("clone", [lambda e: pickle.loads(pickle.dumps(e)), copy.deepcopy])
def test_pickle_and_deepcopy_continue_the_same_trajectory(clone):
    env = fastgym.make("FrozenLake8x8-v1", success_rate=0.6, reward_schedule=(2.0, -1, 0))
    env.reset(seed=11)
    for a in (1, 2, 2):
        env.step(a)
    twin = clone(env)
    assert twin.unwrapped.s == env.unwrapped.s and twin.unwrapped.lastaction == env.unwrapped.lastaction
    for k in range(300):
        r1, r2 = env.step(k % 4), twin.step(k % 4)
        assert r1 == r2 and _types(r1) == _types(r2)
        if r1[2] or r1[3]:
            assert env.reset() == twin.reset()
    assert _rng_state(env) == _rng_state(twin)
    assert twin.unwrapped.P == env.unwrapped.P


def test_setting_the_state_works_as_in_gymnasium():
    ours, theirs = FrozenLakeEnv(), gym.make("FrozenLake-v1").unwrapped
    ours.reset(seed=3)
    theirs.reset(seed=3)
    for s in (14, 10, 5):
        ours.s = s
        theirs.s = s
        for a in range(4):
            assert ours.step(a) == theirs.step(a)
    with pytest.raises(ValueError, match="not a state"):
        ours.s = 16


@pytest.mark.parametrize("bad", [4, -1, 0.5, "up", None, 1.0, np.float64(1.0), np.array([1]), [0]])
def test_invalid_actions_are_refused_clearly(bad):
    env = FrozenLakeEnv()
    env.reset(seed=0)
    with pytest.raises(InvalidAction, match=r"invalid action .*Discrete\(4\)"):
        env.step(bad)


@pytest.mark.parametrize("good", [0, 3, True, np.int64(2), np.uint8(1), np.array(3)])
def test_actions_the_space_accepts_work(good):
    env = FrozenLakeEnv()
    env.reset(seed=0)
    assert good in env.action_space
    env.step(good)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(desc=["SFF", "FHF", "FFF"]), "no goal"),
        (dict(desc=["FFF", "FHF", "FFG"]), "no start"),
        (dict(desc=["SFX", "FHG"]), "'X' at row 0, column 2"),
        (dict(desc=["SFF", "FG"]), "row 1 of the map has 2 tiles"),
        (dict(desc=[]), "no rows"),
        (dict(desc="SFFG"), "desc must be a map"),
        (dict(desc=5), "desc must be a map"),
        (dict(desc=[["S", "FF"], ["H", "G"]]), "desc must be a map"),
        (dict(map_name="5x5"), "unknown map_name '5x5'"),
        (dict(success_rate=1.5), "success_rate=1.5 is not a probability"),
        (dict(success_rate=-0.1), "not a probability"),
        (dict(success_rate=float("nan")), "not a probability"),
        (dict(success_rate="high"), "success_rate must be a number"),
        (dict(reward_schedule=(1, 0)), "reward_schedule must be three numbers"),
        (dict(reward_schedule="100"), "reward_schedule must be three numbers"),
        (dict(reward_schedule=(1, "a", 0)), "must be a number"),
        (dict(render_mode="video"), "render_mode='video'"),
    ],
)
def test_bad_keywords_are_refused_clearly(kwargs, message):
    with pytest.raises(ValueError, match=message):
        FrozenLakeEnv(**kwargs)


def test_step_and_render_before_reset():
    env = FrozenLakeEnv(render_mode="ansi")
    with pytest.raises(ResetNeeded, match="before reset"):
        env.step(0)
    with pytest.raises(ResetNeeded):
        env.render()
    with pytest.raises(ResetNeeded):
        env.s


def test_stepping_on_after_the_end_stays_put_as_in_gymnasium():
    ours, theirs = FrozenLakeEnv(is_slippery=False), gym.make("FrozenLake-v1", is_slippery=False).unwrapped
    ours.reset(seed=0)
    theirs.reset(seed=0)
    for a in (2, 1):  # into the hole at 5
        assert ours.step(a) == theirs.step(a)
    for a in range(4):
        assert ours.step(a) == theirs.step(a) == (5, 0, True, False, {"prob": 1.0})


@pytest.mark.parametrize("kwargs", [dict(map_name="4x4"), dict(map_name="8x8"), dict(desc=["SFHF", "FFFG"])])
def test_ansi_text_is_gymnasiums(kwargs):
    ours = fastgym.make("FrozenLake-v1", render_mode="ansi", **kwargs)
    theirs = gym.make("FrozenLake-v1", render_mode="ansi", **kwargs)
    rng = np.random.default_rng(3)
    ours.reset(seed=2)
    theirs.reset(seed=2)
    assert ours.render() == theirs.render()
    for _ in range(60):
        a = int(rng.integers(0, 4))
        r = ours.step(a)
        theirs.step(a)
        assert ours.render() == theirs.render()
        if r[2] or r[3]:
            ours.reset()
            theirs.reset()
            assert ours.render() == theirs.render()


# -- pictures ----------------------------------------------------------------------------

# Mean absolute difference, in grey levels over the whole frame, between fastgym's frame and
# Gymnasium's. The drawings are alike but not the same (holes, cracks, letters and the
# agent are drawn differently), which costs 0.6 to 1.6 levels; a blank frame is 40 or more
# away, and one mirrored or upside down 4.7 or more.
MAX_MEAN_ABS_DIFF = 2.5
SCENES = [
    (dict(map_name="4x4"), 6),
    (dict(map_name="4x4"), 5),  # in a hole: no agent
    (dict(map_name="8x8"), 9),
    (dict(desc=["SFFFFFFFFF"] * 9 + ["FFFHFFFFFG"]), 3),  # 51-pixel tiles, black margin
    (dict(desc=["SFFHFFFFFF", "FFFFHFFFFG"]), 11),  # 51 x 64 tiles
]


def gray(frame):
    return frame.astype(np.float64) @ np.array([0.299, 0.587, 0.114])


def mean_abs_diff(a, b):
    return float(np.abs(gray(a) - gray(b)).mean())


@pytest.fixture(scope="module")
def frames():
    pytest.importorskip("pygame")
    out = []
    for kwargs, s in SCENES:
        theirs = gym.make("FrozenLake-v1", render_mode="rgb_array", **kwargs).unwrapped
        ours = FrozenLakeEnv(render_mode="rgb_array", **kwargs)
        theirs.reset(seed=0)
        ours.reset(seed=0)
        theirs.s = ours.s = s
        out.append((theirs.render(), ours.render(), (kwargs, s)))
        theirs.close()
    return out


def test_frames_are_close_to_gymnasiums(frames):
    for theirs, ours, scene in frames:
        assert ours.shape == theirs.shape and ours.dtype == np.uint8, scene
        assert mean_abs_diff(theirs, ours) < MAX_MEAN_ABS_DIFF, scene


def test_threshold_rejects_broken_frames(frames):
    for theirs, ours, scene in frames:
        for broken in (np.full_like(ours, 255), np.zeros_like(ours), ours[:, ::-1], ours[::-1]):
            assert mean_abs_diff(theirs, broken) > MAX_MEAN_ABS_DIFF, scene


def test_the_agent_is_drawn_where_it_is():
    env = FrozenLakeEnv(render_mode="rgb_array")
    env.reset(seed=0)
    a = env.render()
    env.s = 14
    b = env.render()
    changed = np.argwhere(np.any(a != b, axis=-1))
    # Only the start tile (row 0, col 0) and tile 14 (row 3, col 2) change.
    tiles = {(int(y) // 64, int(x) // 64) for y, x in changed}
    assert tiles == {(0, 0), (3, 2)}


def test_render_modes():
    env = FrozenLakeEnv(render_mode="rgb_array")
    env.reset(seed=0)
    assert env.render().shape == (256, 256, 3)
    with pytest.warns(UserWarning, match="without specifying any render mode"):
        assert fastgym.make("FrozenLake-v1").unwrapped.render() is None
    assert _core.FrozenLakeCore  # the core is what draws


def test_human_render_with_the_dummy_driver():
    env = fastgym.make("FrozenLake-v1", render_mode="human")
    env.reset(seed=0)
    for a in (1, 2):
        env.step(a)
    env.close()


def test_save_side_by_side(frames, tmp_path):
    pygame = pytest.importorskip("pygame")
    theirs, ours, _ = frames[0]
    side_by_side = np.ascontiguousarray(np.concatenate([theirs, np.zeros((256, 8, 3), np.uint8), ours], axis=1))
    path = tmp_path / "frozen_lake_compare.png"
    pygame.image.save(pygame.surfarray.make_surface(side_by_side.transpose(1, 0, 2)), str(path))
    assert path.stat().st_size > 0


def test_maps_are_gymnasiums():
    from gymnasium.envs.toy_text.frozen_lake import MAPS as GYM_MAPS

    assert MAPS == GYM_MAPS

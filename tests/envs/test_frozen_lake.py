"""FrozenLake-v1 and FrozenLake8x8-v1: what is particular to fastgym's FrozenLake against
Gymnasium's (the checks every env gets are in test_every_env.py)."""

import gymnasium as gym
import harness as h
import numpy as np
import pytest
from gymnasium.envs.toy_text.frozen_lake import generate_random_map as gym_random_map

import fastgym
from fastgym import _core
from fastgym.envs.toy_text import FrozenLakeEnv
from fastgym.envs.toy_text.frozen_lake import MAPS, generate_random_map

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


@pytest.mark.parametrize("env_id", IDS)
def test_trajectories_equal_gymnasiums_through_make(env_id):
    action_rng = np.random.default_rng(0)
    ours, theirs = h.pair(env_id)
    for seed in range(0, 40, 3):
        h.play(ours, theirs, seed, None, rng=action_rng, steps=400)


@pytest.mark.parametrize("kwargs", KWARGS, ids=lambda k: ",".join(f"{n}" for n in k) or "defaults")
def test_every_keyword_plays_as_gymnasiums(kwargs):
    action_rng = np.random.default_rng(1)
    ours, theirs = h.pair("FrozenLake-v1", **kwargs)
    for seed in (0, 7, 2**40 + 3):
        h.play(ours, theirs, seed, None, rng=action_rng, steps=300)


def test_long_run_on_a_random_map():
    desc = gym_random_map(size=12, p=0.85, seed=4)
    ours, theirs = h.pair("FrozenLake-v1", desc=desc, max_episode_steps=500)
    h.play(ours, theirs, 123, None, rng=np.random.default_rng(2), steps=20_000)


@pytest.mark.parametrize("kwargs", KWARGS[:10], ids=lambda k: ",".join(k) or "defaults")
def test_transition_model_is_gymnasiums_entry_for_entry(kwargs):
    ours, theirs = FrozenLakeEnv(**kwargs), gym.make("FrozenLake-v1", **kwargs).unwrapped
    assert ours.P.keys() == theirs.P.keys()
    for s in theirs.P:
        assert ours.P[s].keys() == theirs.P[s].keys()
        for a in theirs.P[s]:
            h.assert_same_value(ours.P[s][a], theirs.P[s][a], (s, a))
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


def test_the_time_limit_truncates():
    env = fastgym.make("FrozenLake-v1", is_slippery=False)
    env.reset(seed=0)
    for _t in range(100):
        obs, reward, terminated, truncated, info = env.step(0)  # walk into the left wall forever
    assert (terminated, truncated) == (False, True)
    assert isinstance(gym.make("fastgym/FrozenLake8x8-v1").unwrapped, FrozenLakeEnv)


@pytest.mark.parametrize("clone", h.CLONES)
def test_pickles_and_copies_keep_the_map_and_the_rules(clone):
    env = fastgym.make("FrozenLake8x8-v1", success_rate=0.6, reward_schedule=(2.0, -1, 0))
    env.reset(seed=11)
    for a in (1, 2, 2):
        env.step(a)
    copied = clone(env)
    assert copied.unwrapped.s == env.unwrapped.s and copied.unwrapped.lastaction == env.unwrapped.lastaction == 2
    twin = h.assert_clone_continues(env, clone, 300, lambda obs, t, info: t % 4)
    assert twin.unwrapped.P == env.unwrapped.P


def test_an_old_pickle_fails_naming_the_version_it_came_from():
    # fastgym 0.1.0's FrozenLakeCore pickled as FrozenLakeCore(rows, ...) and (s, lastaction, rng).
    revived = _core.FrozenLakeCore(MAPS["4x4"], True, 1 / 3, (1, 0, 0))
    with pytest.raises(
        ValueError, match=r"FrozenLake was pickled by fastgym 0\.1\.0 or earlier \(pickle format version 0"
    ):
        revived.__setstate__((3, 1, None))
    saved = FrozenLakeEnv(desc=["SFH", "FFG"], success_rate=1, reward_schedule=(2.5, -1, 0))._core.__getstate__()
    assert saved["version"] == 1 and saved["env"] == "FrozenLake"
    assert saved["params"] == {
        "desc": ("SFH", "FFG"),
        "is_slippery": True,
        "success_rate": 1,
        "reward_schedule": (2.5, -1, 0),
    }


def test_setting_the_state_works_as_in_gymnasium():
    ours, theirs = FrozenLakeEnv(), gym.make("FrozenLake-v1").unwrapped
    ours.reset(seed=3)
    theirs.reset(seed=3)
    for s in (14, 10, 5):
        ours.s = s
        theirs.s = s
        h.play_actions(ours, theirs, range(4), s)
    with pytest.raises(ValueError, match="not a state"):
        ours.s = 16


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
    ],
)
def test_bad_keywords_are_refused_clearly(kwargs, message):
    with pytest.raises(ValueError, match=message):
        FrozenLakeEnv(**kwargs)


def test_stepping_on_after_the_end_stays_put_as_in_gymnasium():
    ours, theirs = h.unwrapped_pair("FrozenLake-v1", is_slippery=False)
    ours.reset(seed=0)
    theirs.reset(seed=0)
    h.play_actions(ours, theirs, (2, 1))  # into the hole at 5
    for r in h.play_actions(ours, theirs, range(4)):
        assert r == (5, 0, True, False, {"prob": 1.0})


@pytest.mark.parametrize("kwargs", [dict(map_name="4x4"), dict(map_name="8x8"), dict(desc=["SFHF", "FFFG"])])
def test_ansi_text_is_gymnasiums(kwargs):
    ours, theirs = h.pair("FrozenLake-v1", render_mode="ansi", **kwargs)
    h.play(ours, theirs, 2, None, rng=np.random.default_rng(3), steps=60, check=h.same_render)


# -- pictures ----------------------------------------------------------------------------

# Scenes set by hand, which test_render.py's random episodes need not reach: the agent in a
# hole, a map of nine starts with 51-pixel tiles and a black margin, tiles 51 x 64. Their
# frames are Gymnasium's, pixel for pixel.
SCENES = [
    (dict(map_name="4x4"), 6),
    (dict(map_name="4x4"), 5),  # in a hole: no agent
    (dict(map_name="8x8"), 9),
    (dict(desc=["SFFFFFFFFF"] * 9 + ["FFFHFFFFFG"]), 3),  # 51-pixel tiles, black margin
    (dict(desc=["SFFHFFFFFF", "FFFFHFFFFG"]), 11),  # 51 x 64 tiles
]


def set_s(s):
    return lambda env: setattr(env, "s", s)


@pytest.fixture(scope="module")
def frames():
    return [(*h.frame_pair("FrozenLake-v1", set_s(s), **kwargs), (kwargs, s)) for kwargs, s in SCENES]


def test_frames_of_hand_set_scenes_are_gymnasiums(frames):
    for theirs, ours, scene in frames:
        assert ours.dtype == np.uint8, scene
        np.testing.assert_array_equal(ours, theirs, err_msg=str(scene))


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
    assert _core.FrozenLakeCore  # the core is what draws


def test_save_side_by_side(frames, tmp_path):
    theirs, ours, _ = frames[0]
    h.save_side_by_side(theirs, ours, tmp_path / "frozen_lake_compare.png")


def test_maps_are_gymnasiums():
    from gymnasium.envs.toy_text.frozen_lake import MAPS as GYM_MAPS

    assert MAPS == GYM_MAPS


# -- what the three toy-text grid worlds share with Gymnasium's ------------------------------


@pytest.mark.parametrize("env_id", ["FrozenLake-v1", "CliffWalkingSlippery-v1", "Taxi-v4"])
def test_s_has_gymnasiums_type_and_a_bad_state_is_gymnasiums_key_error(env_id):
    ours, theirs = h.unwrapped_pair(env_id)
    h.assert_same_reset(ours.reset(seed=5), theirs.reset(seed=5))
    assert type(ours.s) is type(theirs.s) and ours.s == theirs.s  # a NumPy int after a reset
    for a in (1, 2, 0):
        h.assert_same_step(ours.step(a), theirs.step(a))
        assert type(ours.s) is type(theirs.s) and ours.s == theirs.s
    ours.s = theirs.s = 3.0  # Gymnasium's P finds P[3.0] as P[3]
    h.assert_same_step(ours.step(0), theirs.step(0))
    before = ours.s
    for bad in ("3", 2.7, None, 10**6):
        theirs.s = bad
        with pytest.raises(KeyError):
            theirs.step(0)
        with pytest.raises(KeyError, match="is not a"):
            ours.s = bad
    assert ours.s == before  # a refused state leaves the state as it was


# -- success_rate of any number type, and states set by hand, as Gymnasium has them (17.8) --

#: Success rates of each type Gymnasium computes with: Python numbers give float64
#: probabilities; a NumPy float32 or float16 gives probabilities of that type, which
#: Gymnasium's ``categorical_sample`` sums (``np.cumsum``) and compares with the draw in that
#: type; a NumPy float64 or int gives NumPy float64 fail rates.
RATES = [
    1 / 3,
    0.1,
    0.7,
    0.9999,
    0.5 + 2**-25,  # halfway between two float32s: as a Python float, float64 throughout
    1,
    0,
    np.float32(1 / 3),
    np.float32(0.1),
    np.float32(0.7),
    np.float32(0.9999),
    np.float32(0.5 + 2**-23),
    np.nextafter(np.float32(1 / 3), np.float32(0)),
    np.float64(1 / 3),
    np.float16(1 / 3),
    np.float16(0.1),
    np.float16(0.9999),  # rounds to 1.0 in float16
    np.int64(1),
]
RATE_IDS = [f"{type(r).__name__}({r!r})" for r in RATES]
#: PCG64's LCG multiplier (NumPy's PCG_DEFAULT_MULTIPLIER_128).
PCG64_MULTIPLIER = 0x2360ED051FC65DA44385DF649FCCF645


def generator_drawing(u: float) -> np.random.Generator:
    """A NumPy Generator whose next ``random()`` is ``u`` (a multiple of 2**-53, as every
    draw is): PCG64 one LCG step before a state whose output is ``u``'s bits (a state with
    its top 64 bits zero outputs its low 64 bits unrotated). A seed whose draw lands within
    a float32 rounding of a running total would take some 10**8 tries to find."""
    bits = int(u * 2**53)
    assert bits / 2**53 == u, u
    state = ((bits << 11) - 1) * pow(PCG64_MULTIPLIER, -1, 2**128) % 2**128
    bit_generator = np.random.PCG64()
    bit_generator.state = {
        "bit_generator": "PCG64",
        "state": {"state": state, "inc": 1},
        "has_uint32": 0,
        "uinteger": 0,
    }
    probe = np.random.Generator(np.random.PCG64())
    probe.bit_generator.state = bit_generator.state
    assert probe.random() == u
    return np.random.Generator(bit_generator)


def draws_at_the_totals(probs: list) -> list[float]:
    """Draws on and around each running total of ``probs`` as Gymnasium's sampling sums
    them (in the probabilities' dtype): the float64 neighbours of each total, the edges of
    the interval of draws that round to it in that dtype, and draws above the last total."""
    totals = np.cumsum(np.asarray(probs))
    grid = 2.0**-53
    out = set()
    for t in totals:
        t64 = float(t)
        half_ulp = float(np.spacing(t)) / 2 if t != 0 else 0.0
        for centre in (t64, t64 - half_ulp, t64 + half_ulp):
            for k in (-2, -1, 0, 1, 2):
                out.add(np.floor((centre + k * grid) / grid) * grid)
    out.update({1 - grid, 1 - 2.0**-25, 1 - 2.0**-12, 0.0})
    return sorted(u for u in out if 0 <= u < 1)


def pick(probs: list, u: float, dtype: type | None = None) -> int:
    """Gymnasium's ``categorical_sample`` pick for the draw ``u`` (sums in ``dtype``)."""
    return int(np.argmax(np.cumsum(np.asarray(probs, dtype=dtype)) > u))


@pytest.mark.parametrize("rate", RATES, ids=RATE_IDS)
def test_success_rates_of_every_type_build_gymnasiums_model(rate):
    ours, theirs = FrozenLakeEnv(success_rate=rate), gym.make("FrozenLake-v1", success_rate=rate).unwrapped
    h.assert_same_value(ours.P, theirs.P)  # the probabilities' types and values
    h.assert_same_value(ours.success_rate, rate)


@pytest.mark.parametrize("rate", RATES, ids=RATE_IDS)
def test_success_rates_of_every_type_play_as_gymnasiums(rate):
    action_rng = np.random.default_rng(4)
    ours, theirs = h.pair("FrozenLake8x8-v1", success_rate=rate)
    for seed in (0, 7, 2**40 + 3):
        h.play(ours, theirs, seed, None, rng=action_rng, steps=400)


@pytest.mark.parametrize("rate", RATES, ids=RATE_IDS)
def test_draws_at_the_running_totals_pick_the_branch_gymnasium_picks(rate):
    ours, theirs = h.unwrapped_pair("FrozenLake-v1", success_rate=rate)
    ours.reset(seed=0)
    theirs.reset(seed=0)
    unlike_float64 = 0
    for s, a in [(6, 0), (6, 1), (9, 2), (0, 3), (14, 2)]:
        probs = [t[0] for t in theirs.P[s][a]]
        for u in draws_at_the_totals(probs):
            ours.np_random, theirs.np_random = generator_drawing(u), generator_drawing(u)
            ours.s = theirs.s = s
            h.assert_same_step(ours.step(a), theirs.step(a), (s, a, u))
            assert ours.np_random.bit_generator.state == theirs.np_random.bit_generator.state
            unlike_float64 += pick(probs, u) != pick(probs, u, np.float64)
    # The draws reach where float32 (float16) sums pick another branch than float64 sums.
    assert unlike_float64 > 0 if isinstance(rate, (np.float32, np.float16)) else unlike_float64 == 0


@pytest.mark.parametrize("rate", [np.float32(1 / 3), np.float16(1 / 3), 1 / 3, np.float64(0.7)], ids=repr)
def test_the_batch_draws_as_the_sync_env_at_the_running_totals(rate):
    probs = [t[0] for t in FrozenLakeEnv(success_rate=rate).P[6][1]]
    draws = draws_at_the_totals(probs)
    n = len(draws)
    ours = fastgym.make_vec("FrozenLake-v1", n, success_rate=rate)
    theirs = gym.make_vec("FrozenLake-v1", n, vectorization_mode="sync", success_rate=rate)
    h.assert_same_value(ours.reset(seed=1), theirs.reset(seed=1))
    for env in (ours, theirs):
        env.set_attr("np_random", [generator_drawing(u) for u in draws])
        env.set_attr("s", [6] * n)
    actions = np.full(n, 1)
    h.assert_same_value(ours.step(actions), theirs.step(actions))  # info["prob"] of the probabilities' dtype
    # On: seeded draws, autoresets and all.
    for t in range(300):
        actions = np.arange(n) * 7 % 4 if t % 2 else np.full(n, t % 4)
        h.assert_same_value(ours.step(actions), theirs.step(actions), t)


def same_run(a, b):
    """Two tabular results alike bit for bit: Q tables (by key) and arrays."""
    if hasattr(a, "keys"):
        assert set(a) == set(b)
        for k in a:
            h.assert_same_value(np.asarray(a[k]), np.asarray(b[k]), k)
    elif isinstance(a, tuple):
        for x, y in zip(a, b, strict=True):
            same_run(x, y)
    else:
        h.assert_same_value(np.asarray(a), np.asarray(b))


@pytest.mark.parametrize("rate", [np.float16(1 / 3), np.float32(0.1), np.float64(0.7)], ids=repr)
def test_native_tabular_runs_use_the_probabilities_of_the_rates_type(rate):
    # float16 sums differ from float64 sums by about 2e-4 at the running totals, so a run
    # that summed in float64 would part from Gymnasium's: on Gymnasium's float16 lake, a float64
    # total first picks another branch at step 7,661 of this Q-learning run (about episode 450)
    # and at step 157 of this MC run, and a few times more in the episodes played here. A
    # float32 total is 1e-8 from a float64 one, a difference no run of this length would draw:
    # those runs are shorter.
    from fastgym import mc, td

    long = np.dtype(type(rate)) == np.float16
    for run in (
        lambda env: td.q_learning(env, 1000 if long else 500, alpha=0.3, gamma=0.95, epsilon=0.2, seed=7),
        lambda env: mc.every_visit_mc_control(env, 600 if long else 300, alpha=0.1, gamma=0.95, epsilon=0.3, seed=3),
    ):
        native_env, gym_env = (
            fastgym.make("FrozenLake-v1", success_rate=rate),
            gym.make("FrozenLake-v1", success_rate=rate),
        )
        same_run(run(native_env), run(gym_env))
        assert native_env.unwrapped.np_random.bit_generator.state == gym_env.unwrapped.np_random.bit_generator.state


def test_dp_solves_the_lake_of_a_float32_rate_from_its_probabilities():
    from fastgym import dp

    rate = np.float32(1 / 3)
    ours, theirs = FrozenLakeEnv(success_rate=rate), gym.make("FrozenLake-v1", success_rate=rate).unwrapped
    solved = dp.value_iteration(ours, gamma=0.9)
    h.assert_same_value(solved.v, dp.value_iteration(theirs, gamma=0.9).v)
    np.testing.assert_allclose(solved.v, dp.value_iteration(FrozenLakeEnv(), gamma=0.9).v, atol=1e-6)


def test_a_long_double_rate_is_refused_naming_it():
    with pytest.raises(ValueError, match="long double"):
        FrozenLakeEnv(success_rate=np.longdouble(1 / 3))


@pytest.mark.parametrize(
    "s", [np.int64(3), np.uint8(3), np.float32(3.0), np.float64(3.0), 3.0, True, np.True_, np.int32(14)], ids=repr
)
@pytest.mark.parametrize("rate", [np.float32(1 / 3), 1 / 3], ids=repr)
def test_states_set_by_hand_step_as_gymnasiums(s, rate):
    ours, theirs = h.unwrapped_pair("FrozenLake-v1", success_rate=rate)
    ours.reset(seed=2)
    theirs.reset(seed=2)
    for a in range(4):
        ours.s = theirs.s = s
        h.assert_same_step(ours.step(a), theirs.step(a), (s, a))
        assert type(ours.s) is type(theirs.s) and ours.s == theirs.s
    for bad in (np.float32(2.5), np.int64(-1), np.int64(16), "3", np.array([3])):
        theirs.s = bad
        with pytest.raises((KeyError, TypeError)) as theirs_error:
            theirs.step(0)
        with pytest.raises(theirs_error.type, match="is not a"):
            ours.s = bad

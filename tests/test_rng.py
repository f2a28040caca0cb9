"""fastgym's Rust SeedSequence, PCG64 and Generator draws against NumPy's, side by side."""

import numpy as np
import pytest

from fastgym import _core

SEEDS = [0, 1, 2, 7, 42, 123, 2**31 - 1, 2**32, 2**32 + 5, 2**63 + 11, 2**64 - 1, 2**127 + 3, 2**200 + 17]
SEEDS += list(np.random.default_rng(2024).integers(0, 2**62, size=40))


def _bytes(seed: int) -> bytes:
    seed = int(seed)
    return seed.to_bytes(max(1, (seed.bit_length() + 7) // 8), "little")


def _pair(seed, spawn_key=()):
    ours = _core.Generator(_bytes(seed), list(spawn_key))
    theirs = np.random.Generator(np.random.PCG64(np.random.SeedSequence(int(seed), spawn_key=spawn_key)))
    return ours, theirs


def _state(gen):
    s = gen.bit_generator.state
    return (s["state"]["state"], s["state"]["inc"], bool(s["has_uint32"]), s["uinteger"])


@pytest.mark.parametrize("seed", SEEDS)
def test_seed_sequence_generates_numpys_state(seed):
    for n_words in (1, 4, 8, 13):
        expected = np.random.SeedSequence(int(seed)).generate_state(n_words, np.uint32)
        assert _core.seed_sequence_state(_bytes(seed), n_words) == [int(x) for x in expected]


@pytest.mark.parametrize("spawn_key", [(0,), (1,), (3, 9), (2**32 - 1,)])
def test_spawned_children_match(spawn_key):
    for seed in (0, 5, 2**40):
        expected = np.random.SeedSequence(seed, spawn_key=spawn_key).generate_state(4, np.uint32)
        assert _core.seed_sequence_state(_bytes(seed), 4, list(spawn_key)) == [int(x) for x in expected]
    child = np.random.SeedSequence(17).spawn(2)[1]
    assert _core.seed_sequence_state(_bytes(17), 4, [1]) == [int(x) for x in child.generate_state(4)]


@pytest.mark.parametrize("seed", SEEDS)
def test_pcg64_seeding_gives_numpys_state(seed):
    ours, theirs = _pair(seed)
    assert ours.state() == _state(theirs)


@pytest.mark.parametrize("seed", SEEDS[:20])
def test_random_matches(seed):
    ours, theirs = _pair(seed)
    assert np.array_equal(ours.random(1000), theirs.random(1000))
    assert ours.state() == _state(theirs)


@pytest.mark.parametrize(
    "low,high",
    [
        (0, 1),
        (0, 2),
        (0, 3),
        (0, 4),
        (0, 13),
        (-5, 5),
        (1, 11),
        (0, 1000),
        (-(2**31), 2**31 - 1),
        (0, 2**32 - 1),
        (0, 2**32),
        (0, 2**32 + 1),
        (0, 2**40 + 3),
        (-(2**62), 2**62),
        (0, 2**63 - 1),
        (-(2**63), 2**63 - 1),
    ],
)
def test_integers_match_across_bounds(low, high):
    for seed in (0, 3, 99, 2**33):
        ours, theirs = _pair(seed)
        for size in (1, 2, 7, 500):
            assert np.array_equal(ours.integers(low, high, size), theirs.integers(low, high, size=size)), (
                low,
                high,
                size,
            )
        assert ours.state() == _state(theirs)


@pytest.mark.parametrize(
    "low,high", [(0.0, 1.0), (-0.05, 0.05), (-0.6, -0.4), (-np.pi, np.pi), (-1.0, 1.0), (5.0, 1e6)]
)
def test_uniform_matches(low, high):
    for seed in (1, 8, 2**50):
        ours, theirs = _pair(seed)
        assert np.array_equal(ours.uniform(low, high, 333), theirs.uniform(low, high, size=333))


@pytest.mark.parametrize("k", [1, 2, 3, 4, 13, 100, 2**20])
def test_uniform_choice_matches(k):
    for seed in (0, 12, 777):
        ours, theirs = _pair(seed)
        assert np.array_equal(ours.choice(k, 256), theirs.choice(k, size=256))
        assert ours.state() == _state(theirs)


@pytest.mark.parametrize(
    "p",
    [
        [0.5, 0.5],
        [0.95, 0.05],
        [0.1, 0.2, 0.3, 0.4],
        [1.0, 0.0],
        [0.0, 1.0],
        [1 / 3] * 3,
        list(np.random.default_rng(5).dirichlet(np.ones(17))),
        [0.25, 0.25, 0.25, 0.25],
    ],
)
def test_weighted_choice_matches(p):
    for seed in (0, 4, 2**45 + 1):
        ours, theirs = _pair(seed)
        assert np.array_equal(ours.choice(len(p), 400, p), theirs.choice(len(p), size=400, p=p))


def test_32_bit_halves_are_shared_across_draw_kinds():
    """Bounded integers take 32 bits at a time and keep the other half for the next
    bounded draw, while ``random`` takes a whole 64-bit word: interleaving must match."""
    ours, theirs = _pair(31)
    for _ in range(200):
        assert ours.integers(0, 13, 1)[0] == theirs.integers(0, 13)
        assert ours.random(1)[0] == theirs.random()
        assert ours.integers(0, 13, 3).tolist() == theirs.integers(0, 13, size=3).tolist()
        assert ours.state() == _state(theirs)


def test_bad_weights_are_refused_like_numpy():
    ours, theirs = _pair(0)
    for p in ([0.5, 0.6], [1.5, -0.5], [np.nan, 1.0]):
        with pytest.raises(ValueError):
            theirs.choice(2, p=p)
        with pytest.raises(ValueError, match="probabilities"):
            ours.choice(2, 1, p)


def test_os_entropy_is_128_bits_and_fresh():
    values = {_core.os_entropy() for _ in range(8)}
    assert len(values) == 8
    assert all(0 <= v < 2**128 for v in values)

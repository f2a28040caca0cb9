"""fastgym.make, register, spec and pprint_registry, as Gymnasium's behave."""

import gymnasium as gym
import numpy as np
import pytest

import fastgym
from fastgym import spaces
from fastgym.error import BadKeyword, UnknownEnv


def test_make_wraps_as_gymnasium_does():
    ours, theirs = fastgym.make("Blackjack-v1"), gym.make("Blackjack-v1")

    def chain(env):
        names = []
        while hasattr(env, "env"):
            names.append(type(env).__name__)
            env = env.env
        return names

    assert chain(ours) == chain(theirs) == ["OrderEnforcing", "PassiveEnvChecker"]
    assert ours.spec.id == "Blackjack-v1"
    assert ours.spec.kwargs == {"sab": True, "natural": False}
    assert fastgym.make("Blackjack-v1", disable_env_checker=True).env.__class__.__name__ == "BlackjackEnv"
    assert chain(fastgym.make("Blackjack-v1", max_episode_steps=3)) == chain(
        gym.make("Blackjack-v1", max_episode_steps=3)
    )
    assert "TimeLimit" in chain(fastgym.make("Blackjack-v1", max_episode_steps=3))


def _chain(env):
    names = []
    while isinstance(env, gym.Wrapper):
        names.append(type(env).__name__)
        env = env.env
    return names


@pytest.mark.parametrize(
    "kwargs",
    [
        {},
        {"disable_env_checker": True},
        {"max_episode_steps": 7},
        {"max_episode_steps": -1},
        {"render_mode": "rgb_array"},
    ],
)
@pytest.mark.parametrize("env_id", ["CartPole-v1", "Blackjack-v1", "Taxi-v4"])
def test_make_builds_the_chain_and_spec_gymnasium_make_builds(env_id, kwargs):
    ours, theirs = fastgym.make(env_id, **kwargs), gym.make(fastgym.spec(env_id), **kwargs)
    assert _chain(ours) == _chain(theirs)
    assert ours.spec == theirs.spec and ours.unwrapped.spec == theirs.unwrapped.spec
    assert ours.render_mode == theirs.render_mode
    assert _chain(gym.make(ours.spec)) == _chain(theirs)  # the spec remakes the chain
    ours.reset(seed=1)
    theirs.reset(seed=1)
    a, b = ours.step(0), theirs.step(0)
    assert np.array_equal(a[0], b[0]) and a[1:4] == b[1:4]


def test_order_enforcing_refuses_step_before_reset():
    env = fastgym.make("Blackjack-v1")
    with pytest.raises(gym.error.ResetNeeded):
        env.step(0)


def test_keywords_reach_the_env():
    env = fastgym.make("Blackjack-v1", natural=True, sab=False, render_mode="ansi")
    assert env.unwrapped.natural is True and env.unwrapped.sab is False
    assert env.render_mode == "ansi"


def test_unknown_id_suggests_the_nearest():
    with pytest.raises(UnknownEnv, match="Did you mean 'Blackjack-v1'"):
        fastgym.make("Blackjak-v1")
    with pytest.raises(UnknownEnv, match=r"old id.*Blackjack-v1.*fastgym.legacy"):
        fastgym.make("Blackjack-v0")
    with pytest.raises(gym.error.NameNotFound):
        fastgym.make("NoSuchThing-v9")
    with pytest.raises(TypeError):
        fastgym.make(42)


def test_bad_keyword_suggests_the_nearest():
    with pytest.raises(BadKeyword, match="'naturl'.*Did you mean 'natural'"):
        fastgym.make("Blackjack-v1", naturl=True)
    with pytest.raises(TypeError, match="render_mod"):
        fastgym.make("Blackjack-v1", render_mod="ansi")


def test_spec_and_namespaced_ids():
    assert fastgym.spec("Blackjack-v1") is fastgym.spec("fastgym/Blackjack-v1")
    assert gym.spec("fastgym/Blackjack-v1").entry_point == fastgym.spec("Blackjack-v1").entry_point


def test_register_a_new_env_and_make_it():
    fastgym.register(
        id="MyBlackjack-v0", entry_point="fastgym.envs.toy_text.blackjack:BlackjackEnv", kwargs={"natural": True}
    )
    try:
        env = fastgym.make("MyBlackjack-v0")
        assert env.unwrapped.natural is True
        assert isinstance(gym.make("fastgym/MyBlackjack-v0").unwrapped, fastgym.envs.BlackjackEnv)
    finally:
        # Registries are process-wide: leave them as found for the tests that list them.
        fastgym.registry.pop("MyBlackjack-v0", None)
        gym.registry.pop("fastgym/MyBlackjack-v0", None)


def test_a_spec_without_entry_point_is_refused_as_gymnasium_refuses_it():
    from gymnasium.envs.registration import EnvSpec

    bare = EnvSpec("NoEntry-v0")
    with pytest.raises(gym.error.Error, match="NoEntry-v0 registered but entry_point is not specified"):
        gym.make(bare)
    with pytest.raises(gym.error.Error, match="NoEntry-v0 registered but entry_point is not specified"):
        fastgym.make(bare)


def test_specs_round_trip_through_json_as_gymnasiums_do():
    from gymnasium.envs.registration import EnvSpec

    ids = [k for k, s in fastgym.registry.items() if not fastgym.atari._is_atari_spec(s)]
    assert "CartPole-v1" in ids and len(ids) >= 12
    for key in ids:
        spec = fastgym.spec(key)
        again = EnvSpec.from_json(spec.to_json())
        assert again == spec, key
    env = gym.make_vec(fastgym.spec("Taxi-v4"), 2, vectorization_mode="vector_entry_point")
    assert type(env).__name__ == "FastVectorEnv" and fastgym.spec("Taxi-v4").vector_entry_point.startswith(
        "fastgym.vector:"
    )


def test_pprint_registry_lists_blackjack():
    text = fastgym.pprint_registry(disable_print=True)
    assert "Blackjack-v1" in text and "toy_text" in text


def test_spaces_are_gymnasiums():
    assert spaces.Discrete is gym.spaces.Discrete and spaces.Box is gym.spaces.Box
    env = fastgym.make("Blackjack-v1")
    assert env.observation_space == spaces.Tuple((spaces.Discrete(32), spaces.Discrete(11), spaces.Discrete(2)))
    assert env.action_space == spaces.Discrete(2)

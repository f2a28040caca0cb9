"""What every env shares (fastgym.envs._base): the copies of the core's state an env hands
out are read-only, so an edit in place, which would change nothing, raises instead."""

import copy
import pickle

import numpy as np
import pytest

import fastgym

STATE_ENVS = ["CartPole-v1", "MountainCar-v0", "MountainCarContinuous-v0", "Acrobot-v1", "Pendulum-v1"]


@pytest.mark.parametrize("env_id", STATE_ENVS)
def test_state_is_a_read_only_copy_and_assigning_a_new_one_works(env_id):
    env = fastgym.make(env_id)
    env.reset(seed=0)
    base = env.unwrapped
    state = base.state
    with pytest.raises(ValueError, match="read-only"):
        state[0] = 0.1
    edited = np.array(state, dtype=np.float64)
    edited[0] = 0.1
    base.state = edited
    assert float(base.state[0]) == 0.1
    twin = fastgym.make(env_id)
    twin.reset(seed=0)
    twin.unwrapped.state = edited
    action = env.action_space.sample()
    assert np.array_equal(env.step(action)[0], twin.step(action)[0])


@pytest.mark.parametrize("env_id", ["FrozenLake-v1", "CliffWalking-v1", "Taxi-v4"])
def test_the_model_and_start_distribution_refuse_edits(env_id):
    base = fastgym.make(env_id).unwrapped
    P = base.P
    with pytest.raises(TypeError, match="read-only copy"):
        P[5][0] = [(1.0, 6, 0.5, False)]
    with pytest.raises(TypeError, match="read-only copy"):
        P[5][0].append((1.0, 6, 0.5, False))
    with pytest.raises(TypeError, match="read-only copy"):
        P[5] = {}
    with pytest.raises(ValueError, match="read-only"):
        base.initial_state_distrib[5] = 1.0
    with pytest.raises(AttributeError, match="initial_state_distrib is fixed"):
        base.initial_state_distrib = np.eye(base.observation_space.n)[5]
    # Copies are plain and writable, equal to the model; the env's own model is unchanged.
    for mine in (copy.deepcopy(P), pickle.loads(pickle.dumps(P))):
        assert type(mine) is dict and type(mine[5]) is dict and type(mine[5][0]) is list and mine == P
        mine[5][0] = [(1.0, 6, 0.5, False)]
    assert base.P[5][0] != [(1.0, 6, 0.5, False)]
    assert base.initial_state_distrib.sum() == pytest.approx(1.0)


def test_blackjack_hands_refuse_edits_and_point_to_the_state_option():
    env = fastgym.make("Blackjack-v1")
    env.reset(seed=0)
    base = env.unwrapped
    player = base.player
    assert player == list(player) and isinstance(player, list)
    with pytest.raises(TypeError, match="read-only copy"):
        base.player.append(1)
    with pytest.raises(TypeError, match="read-only copy"):
        base.dealer[0] = 10
    with pytest.raises(AttributeError, match=r"reset\(options=\{'state'"):
        base.player = [1, 5]
    with pytest.raises(AttributeError, match=r"reset\(options=\{'state'"):
        base.dealer = [10, 7]
    assert base.player == player
    writable = copy.copy(player)
    writable.append(1)
    assert writable == player + [1]


@pytest.mark.parametrize(
    "env_id, name",
    [
        ("CartPole-v1", "screen_width"),
        ("MountainCar-v0", "screen_height"),
        ("FrozenLake-v1", "window_size"),
        ("CliffWalking-v1", "cell_size"),
        ("Taxi-v4", "cell_size"),
    ],
)
def test_picture_sizes_refuse_a_new_value_the_core_would_not_draw_at(env_id, name):
    base = fastgym.make(env_id, render_mode="rgb_array").unwrapped
    size = getattr(base, name)
    setattr(base, name, size)  # the same value is fine
    bigger = tuple(2 * v for v in size) if isinstance(size, tuple) else 2 * size
    with pytest.raises(AttributeError, match=f"{name} is .*cannot be changed"):
        setattr(base, name, bigger)
    assert getattr(base, name) == size and getattr(pickle.loads(pickle.dumps(base)), name) == size


@pytest.mark.parametrize("render_mode", [None, "rgb_array"])
@pytest.mark.parametrize("env_id", STATE_ENVS)
def test_close_leaves_isopen_and_render_before_reset_as_gymnasiums(env_id, render_mode):
    """``close`` sets ``isopen`` False only once the env has drawn (Gymnasium's envs have a
    screen to close from their first render on); a render before the first reset raises
    ``ResetNeeded`` where Gymnasium's env fails on its missing state, else returns None."""
    import gymnasium

    from fastgym.error import ResetNeeded

    ours, theirs = fastgym.make(env_id, render_mode=render_mode), gymnasium.make(env_id, render_mode=render_mode)
    if render_mode is not None:
        try:
            theirs.unwrapped.render()
        except Exception:
            with pytest.raises(ResetNeeded, match="reset"):
                ours.unwrapped.render()
        else:
            assert ours.unwrapped.render() is None
    for env in (ours, theirs):
        env.reset(seed=0)
        env.close()
    assert ours.unwrapped.isopen == theirs.unwrapped.isopen == (render_mode is None)

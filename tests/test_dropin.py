"""The drop-in edges of the registration and the vector entry points (issues 17 and 18): a
program written for Gymnasium 1.4's ids runs unchanged on the ``fastgym/`` ids and gets the
same results. Each test plays Gymnasium's own env beside fastgym's."""

from __future__ import annotations

import inspect
import json
import os
import re
import subprocess
import sys
import threading

import gymnasium as gym
import harness as h
import numpy as np
import pytest
from gymnasium.vector import AsyncVectorEnv, AutoresetMode, SyncVectorEnv
from gymnasium.wrappers import TransformReward

import fastgym
from fastgym.vector import FastVectorEnv

#: The ids with a core batch, and those of them Gymnasium vectorizes with sync by default.
BATCHED = [i for i in h.REFERENCE_IDS if fastgym.spec(i).vector_entry_point]
SYNC_BY_DEFAULT = [i for i in BATCHED if gym.spec(i).vector_entry_point is None]


def same(a, b, where):
    """``h.assert_same_value``, reading object arrays (final observations) element by element."""
    if isinstance(a, np.ndarray) and a.dtype == object:
        assert isinstance(b, np.ndarray) and b.dtype == object and a.shape == b.shape, where
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, (where, i))
    elif isinstance(a, (tuple, list)) and not isinstance(a, str):
        assert type(a) is type(b) and len(a) == len(b), (where, a, b)
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, (where, i))
    elif isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), (where, list(a), list(b))
        for k in a:
            same(a[k], b[k], (where, k))
    else:
        h.assert_same_value(a, b, where)


def play_vec(ours, theirs, steps=25, seed=3):
    """Resets both vector envs with ``seed``, steps both with the same random actions and
    asserts every result identical."""
    same(ours.reset(seed=seed), theirs.reset(seed=seed), "reset")
    theirs.action_space.seed(seed)
    for t in range(steps):
        action = theirs.action_space.sample()
        same(ours.step(action), theirs.step(action), ("step", t))


def build(make):
    """``make()``, or the exception it raised."""
    try:
        return make()
    except Exception as e:  # noqa: BLE001  (compared with the other side's)
        return e


def assert_built_alike(ours, theirs, env_id):
    """Both built, or both raised the same error (naming each its own id)."""
    if isinstance(theirs, Exception):
        assert isinstance(ours, Exception), f"Gymnasium raised {theirs!r}, fastgym built {ours!r}"
        assert type(ours) is type(theirs)
        assert str(ours).replace(f"fastgym/{env_id}", env_id) == str(theirs)
        return False
    assert not isinstance(ours, Exception), f"Gymnasium built {theirs!r}, fastgym raised {ours!r}"
    return True


# -- gymnasium.make_vec of a fastgym/ id takes what it takes for Gymnasium's id (17.1, 17.2) ---


@pytest.mark.parametrize("env_id", BATCHED)
def test_gymnasium_make_vec_defaults_to_the_mode_of_gymnasiums_id(env_id):
    # Gymnasium batches CartPole itself (CartPoleVectorEnv); every other id it runs synchronously.
    assert set(BATCHED) - set(SYNC_BY_DEFAULT) == {"CartPole-v0", "CartPole-v1"}
    assert len(SYNC_BY_DEFAULT) == len(h.REFERENCE_IDS) - 2 >= 10
    ours, theirs = gym.make_vec(f"fastgym/{env_id}", 2), gym.make_vec(env_id, 2)
    assert ours.spec.kwargs["vectorization_mode"] == theirs.spec.kwargs["vectorization_mode"]
    assert ours.spec.id == f"fastgym/{env_id}"
    if env_id in SYNC_BY_DEFAULT:
        assert type(ours) is type(theirs) is SyncVectorEnv
        play_vec(ours, theirs)
    else:  # Gymnasium's CartPoleVectorEnv; fastgym's core batch, equal to the sync env
        assert isinstance(ours, FastVectorEnv)
    # fastgym's own spec keeps the core batch as its vector entry point.
    assert isinstance(fastgym.make_vec(env_id, 2), FastVectorEnv)
    assert isinstance(gym.make_vec(fastgym.spec(env_id), 2), FastVectorEnv)
    # SyncVectorEnv's own arguments get SyncVectorEnv, from fastgym.make_vec too.
    no_copy = fastgym.make_vec(env_id, 2, vector_kwargs={"copy": False})
    assert isinstance(no_copy, SyncVectorEnv) and no_copy.copy is False


def _double(env):
    return TransformReward(env, lambda r: 2 * r)


#: What a program may give gymnasium.make_vec beside the id.
CALLS = {
    "same-step": {"vector_kwargs": {"autoreset_mode": AutoresetMode.SAME_STEP}},
    "no-copy": {"vector_kwargs": {"copy": False, "autoreset_mode": "NextStep"}},
    "wrappers": {"wrappers": [_double]},
    "limit": {"max_episode_steps": 7},
}


@pytest.mark.parametrize("vectorization_mode", [None, "sync", "vector_entry_point"])
@pytest.mark.parametrize("call", list(CALLS))
@pytest.mark.parametrize("env_id", [*SYNC_BY_DEFAULT, "CartPole-v1"])
def test_gymnasium_make_vec_takes_every_argument_it_takes_for_gymnasiums_id(env_id, call, vectorization_mode):
    kwargs = {**CALLS[call], "vectorization_mode": vectorization_mode}
    theirs = build(lambda: gym.make_vec(env_id, 3, **kwargs))
    ours = build(lambda: gym.make_vec(f"fastgym/{env_id}", 3, **kwargs))
    if not assert_built_alike(ours, theirs, env_id):
        return
    assert ours.spec.kwargs["vectorization_mode"] == theirs.spec.kwargs["vectorization_mode"]
    if isinstance(theirs, SyncVectorEnv):
        assert isinstance(ours, SyncVectorEnv)
        # An image-observed env (CarRacing: each of Gymnasium's steps draws a frame, the slow
        # part here) plays 3 steps, as no episode of it ends within 12 anyway; the time limit's
        # case keeps 12, as it ends every episode at step 7 and autoresets after.
        play_vec(ours, theirs, steps=3 if call != "limit" and h.frames_observed(env_id) else 12)
    else:  # CartPole's own vector env: the same kind of env, not the same streams
        assert isinstance(ours, FastVectorEnv) and ours.num_envs == theirs.num_envs
        assert ours.observation_space == theirs.observation_space and ours.action_space == theirs.action_space


@pytest.mark.slow
@pytest.mark.parametrize(
    ("env_id", "context"),
    # Each observation kind (a Box, a Discrete, a Tuple in the workers' shared memory) with the
    # default context; spawn once, for the Tuple: a spawned worker imports fastgym afresh, the
    # same for every id (and test_a_spawned_process_finds_the_id_without_importing_fastgym
    # covers it for another), where each spawn of the two envs' workers costs an interpreter.
    [("Pendulum-v1", None), ("FrozenLake-v1", None), ("Blackjack-v1", None), ("Blackjack-v1", "spawn")],
)
def test_gymnasium_make_vec_async_equals_gymnasiums(env_id, context):
    vector_kwargs = {"autoreset_mode": "SameStep"} if context is None else {"context": context}
    make = {"vectorization_mode": "async", "vector_kwargs": vector_kwargs, "wrappers": [_double]}
    ours, theirs = gym.make_vec(f"fastgym/{env_id}", 2, **make), gym.make_vec(env_id, 2, **make)
    try:
        assert isinstance(ours, AsyncVectorEnv)
        play_vec(ours, theirs, steps=8)
    finally:
        ours.close()
        theirs.close()


@pytest.mark.parametrize(
    "render_mode", ["rgb_array_list", pytest.param("human", marks=pytest.mark.slow)]
)  # human: windows at 50 frames per second (the dummy video driver of conftest)
@pytest.mark.parametrize("env_id", ["CartPole-v0", "CartPole-v1"])
def test_render_modes_the_core_batch_cannot_draw_give_the_sync_env(env_id, render_mode):
    ours = gym.make_vec(f"fastgym/{env_id}", 3, render_mode=render_mode)
    theirs = gym.make_vec(env_id, 3, vectorization_mode="sync", render_mode=render_mode)
    assert isinstance(ours, SyncVectorEnv) and ours.render_mode == theirs.render_mode == render_mode
    assert ours.spec.kwargs["vectorization_mode"] == "vector_entry_point"
    try:
        play_vec(ours, theirs, steps=4)
        frames, want = ours.render(), theirs.render()
        if render_mode == "human":
            assert frames == want == (None, None, None)
        else:  # each sub-env's frames since its reset
            assert [len(f) for f in frames] == [len(f) for f in want] == [5, 5, 5]
            for i, (f, w) in enumerate(zip(frames, want)):
                same(f, w, ("frames", i))
    finally:
        ours.close()
        theirs.close()
    # fastgym.make_vec's vector_entry_point mode and fastgym's spec give the same.
    for env in (
        fastgym.make_vec(env_id, 2, vectorization_mode="vector_entry_point", render_mode=render_mode),
        gym.make_vec(fastgym.spec(env_id), 2, render_mode=render_mode),
    ):
        assert isinstance(env, SyncVectorEnv) and env.render_mode == render_mode
        env.close()


# -- make with a render mode the env does not list (17.3) ----------------------------------


def _refuses_unlisted_render_modes_itself(env_id: str) -> bool:
    """Whether the env's class still has its own render-mode refusal (the envs not yet moved
    onto the generic ``CoreEnv._init_core`` of issue 12, whose check takes such a mode)."""
    creator = gym.envs.registration.load_env_creator(fastgym.spec(env_id).entry_point)
    return "is not one of" in inspect.getsource(creator.__init__)


@pytest.mark.parametrize("env_id", h.REFERENCE_IDS)
def test_an_unlisted_render_mode_warns_and_builds_as_gymnasium(env_id, request):
    if _refuses_unlisted_render_modes_itself(env_id):
        request.applymarker(pytest.mark.xfail(strict=True, reason="its own check; goes with its move (issue 12)"))
    theirs_warned = h.warnings_of(lambda: gym.make(env_id, render_mode="bogus"))
    ours_warned = h.warnings_of(lambda: fastgym.make(env_id, render_mode="bogus"))

    def unlisted(warned):
        # the modes listed are each env's own metadata (fastgym's Blackjack adds "ansi")
        return [re.sub(r"\(\[.*?\]\)", "(...)", w) for w in warned if "not in the possible render_modes" in w]

    assert unlisted(theirs_warned) and unlisted(theirs_warned) == unlisted(ours_warned)
    ours, theirs = fastgym.make(env_id, render_mode="bogus"), gym.make(env_id, render_mode="bogus")
    assert ours.render_mode == theirs.render_mode == "bogus"
    assert ours.spec.kwargs["render_mode"] == theirs.spec.kwargs["render_mode"] == "bogus"
    h.assert_same_reset(ours.reset(seed=5), theirs.reset(seed=5), "reset")
    # The env checker's first render refuses the mode, in both.
    if env_id.startswith("Blackjack"):
        # the message lists the env's modes, and fastgym's Blackjack also has "ansi"
        with pytest.raises(Exception) as expected:
            theirs.render()
        with pytest.raises(type(expected.value)) as got:
            ours.render()
        assert str(got.value).split(" modes:")[0] == str(expected.value).split(" modes:")[0]
    else:
        h.assert_raises_as_gymnasium(ours.render, theirs.render, prefix_only=False)
    theirs.action_space.seed(5)
    for t in range(5):
        action = theirs.action_space.sample()
        h.assert_same_step(ours.step(action), theirs.step(action), t)
    with pytest.raises(TypeError, match="render_mode must be None or a string"):
        fastgym.make(env_id, render_mode=3)
    # The env's class takes it as Gymnasium's class does, without a word.
    assert h.warnings_of(lambda: type(ours.unwrapped)(render_mode="video")) == []
    assert (
        type(ours.unwrapped)(render_mode="video").render_mode == type(theirs.unwrapped)(render_mode="video").render_mode
    )
    with pytest.raises(TypeError, match="render_mode must be None or a string"):
        type(ours.unwrapped)(render_mode=3)


# -- the CartPole vector env's state and prev_done (17.4) ------------------------------------


def test_cartpole_vector_env_has_state_and_prev_done_as_gymnasiums():
    ours, theirs = gym.make_vec("fastgym/CartPole-v1", 4), gym.make_vec("CartPole-v1", 4)
    assert type(theirs).__name__ == "CartPoleVectorEnv"
    assert ours.state is None and theirs.state is None
    same(ours.prev_done, theirs.prev_done, "prev_done before reset")
    obs, _ = ours.reset(seed=0)
    theirs.reset(seed=0)
    assert ours.state.shape == theirs.state.shape == (4, 4) and ours.state.dtype == theirs.state.dtype
    assert np.array_equal(ours.state.T.astype(np.float32), obs)  # Gymnasium's obs of its state
    # The same states in both: the same steps, up to the first autoreset (whose start
    # states each draws from its own streams).
    start = np.array([[0.0, 0.5, -1.0, 2.0], [0.1, 0.0, 0.3, -0.2], [0.02, -0.1, 0.15, 0.0], [0.0, 0.2, -0.5, 0.1]])
    ours.state = start
    theirs.state = start.copy()
    same(ours.state, theirs.state, "assigned state")
    actions = np.array([1, 1, 0, 1])
    for t in range(40):
        resetting = theirs.prev_done.copy()
        a, b = ours.step(actions), theirs.step(actions)
        kept = ~resetting  # the sub-envs stepped rather than reset
        np.testing.assert_allclose(a[0][kept], b[0][kept], rtol=1e-6, atol=1e-7, err_msg=str(t))
        np.testing.assert_allclose(ours.state[:, kept], theirs.state[:, kept], rtol=1e-12, atol=1e-15, err_msg=str(t))
        for k in (1, 2, 3):
            same(a[k].astype(b[k].dtype), b[k], (t, k))
        same(ours.prev_done, theirs.prev_done, ("prev_done", t))
        if resetting.any():
            break
    assert resetting.any(), "no sub-env ended"
    with pytest.raises(ValueError, match="shape"):
        ours.state = np.zeros((4, 3))


@pytest.mark.parametrize("env_id", ["MountainCar-v0", "Acrobot-v1", "Pendulum-v1"])
def test_state_and_prev_done_of_the_other_vector_envs(env_id):
    ours = fastgym.make_vec(env_id, 3, max_episode_steps=5)
    sync = gym.make_vec(env_id, 3, vectorization_mode="sync", max_episode_steps=5)
    ours.reset(seed=2)
    sync.reset(seed=2)
    for t in range(7):
        action = sync.action_space.sample()
        _, _, terminated, truncated, _ = sync.step(action)
        ours.step(action)
        same(ours.state, np.stack(sync.get_attr("state"), axis=-1).astype(np.float64), ("state", t))
        same(ours.prev_done, terminated | truncated, ("prev_done", t))
    assert not hasattr(fastgym.make_vec("FrozenLake-v1", 2), "state")


# -- reset_mask leaves the caller's options as SyncVectorEnv leaves them (17.6) --------------


def test_masked_reset_takes_the_mask_out_of_the_options_and_vector_statistics_agree():
    from gymnasium.wrappers.vector import RecordEpisodeStatistics

    disabled = {"autoreset_mode": AutoresetMode.DISABLED}
    envs = {
        "gymnasium": gym.make_vec("CartPole-v1", 3, vectorization_mode="sync", vector_kwargs=disabled),
        "fastgym": fastgym.make_vec("CartPole-v1", 3, vector_kwargs=disabled),
    }
    seen = {}
    for name, env in envs.items():
        env = RecordEpisodeStatistics(env)
        env.reset(seed=0)
        rng = np.random.default_rng(0)
        log = []
        for _ in range(300):
            _, _, terminated, truncated, info = env.step(rng.integers(0, 2, size=3))
            if "episode" in info:
                log.append((info["_episode"].copy(), info["episode"]["r"].copy(), info["episode"]["l"].copy()))
            ended = terminated | truncated
            if ended.any():
                options = {"reset_mask": ended, "low": -0.02}
                env.reset(options=options)
                assert options == {"low": -0.02}, name
        seen[name] = log
    assert len(seen["gymnasium"]) > 5
    same(seen["fastgym"], seen["gymnasium"], "episode statistics")


# -- gymnasium.make of a fastgym id in a spawned process (17.12) ------------------------------


def _run_child(code: str) -> str:
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    return out.stdout


@pytest.mark.slow
def test_a_spawned_process_finds_the_id_without_importing_fastgym():
    # A fresh interpreter that imports only gymnasium, as a SubprocVecEnv or an
    # AsyncVectorEnv worker started with spawn is: the id names the module to import.
    code = (
        "import sys, numpy as np, gymnasium as gym\n"
        "assert 'fastgym' not in sys.modules\n"
        "env = gym.make('fastgym:fastgym/CartPole-v1')\n"
        "assert type(env.unwrapped).__module__.startswith('fastgym.')\n"
        "obs, _ = env.reset(seed=4)\n"
        "rows = [obs]\n"
        "for t in range(30):\n"
        "    rows.append(env.step(t % 2)[0])\n"
        "vec = gym.make_vec('fastgym:fastgym/CartPole-v1', 2, vectorization_mode='async',\n"
        "                   vector_kwargs={'context': 'spawn'})\n"
        "vobs, _ = vec.reset(seed=4)\n"
        "for t in range(30):\n"
        "    vobs = vec.step(np.array([t % 2, 1]))[0]\n"
        "vec.close()\n"
        "print(np.array(rows).tobytes().hex()); print(vobs.tobytes().hex())\n"
    )
    single, vector = _run_child(code).split()
    env = gym.make("CartPole-v1")
    rows = [env.reset(seed=4)[0]] + [env.step(t % 2)[0] for t in range(30)]
    assert bytes.fromhex(single) == np.array(rows).tobytes()
    sync = gym.make_vec("CartPole-v1", 2, vectorization_mode="sync")
    sync.reset(seed=4)
    for t in range(30):
        vobs = sync.step(np.array([t % 2, 1]))[0]
    assert bytes.fromhex(vector) == vobs.tobytes()


# -- check_env and human rendering with no display (18.2) -------------------------------------


#: A line of the human-mode children: the env's frames unpaced. A human window's clock waits
#: ``1 / render_fps`` after each frame (a quarter second for the toy-text envs' 4 fps, on either
#: side), which those tests do not look at: an instance's own ``metadata`` with a high rate,
#: read by both sides' windows, leaves every drawing call as it is and skips the waits.
UNPACED = h.unpaced_line(8)


def _headless() -> dict:
    return {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER")}


#: What the child below prints for each env with a human mode on Gymnasium's side: the type of
#: each pygame handle Gymnasium's env and fastgym's hold once a human-mode step has drawn
#: (17.11: the handles libraries read), read before ``render`` and ``close``.
HANDLES = "        found.append({n: type(getattr(env.unwrapped, n)).__name__ for n in ('screen', 'window', 'window_surface', 'clock') if hasattr(env.unwrapped, n)})\n"


@pytest.mark.slow
def test_check_env_and_human_rendering_pass_headless_as_gymnasiums():
    """check_env passes on each env of both sides, a human-mode step and render run with no
    display, and the pygame handles that step leaves are of Gymnasium's types (17.11): one
    child draws the human windows for both checks."""
    pytest.importorskip("pygame")
    code = (
        "import json, warnings; warnings.simplefilter('ignore')\n"
        "import gymnasium as gym, fastgym\n"
        "from gymnasium.utils.env_checker import check_env\n"
        f"for env_id in {h.OWN_IDS!r}:\n"
        "    check_env(fastgym.make(env_id).unwrapped)\n"
        "    if env_id in gym.registry:\n"
        "        check_env(gym.make(env_id).unwrapped)\n"
        "    if 'human' not in fastgym.make(env_id).metadata['render_modes']:\n"
        "        print(env_id, None, None); continue\n"
        "    ours, theirs = fastgym.make(env_id, render_mode='human'), gym.make(env_id, render_mode='human')\n"
        "    found = []\n"
        "    for env in (ours, theirs):\n"
        f"{UNPACED}"
        "        env.reset(seed=0)\n"
        "        env.step(env.action_space.sample())\n"
        f"{HANDLES}"
        "    print('HANDLES', env_id, json.dumps(found))\n"
        "    print(env_id, ours.render(), theirs.render())\n"
        "    ours.close(); theirs.close()\n"
    )
    out = subprocess.run([sys.executable, "-c", code], env=_headless(), capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stdout + out.stderr
    lines = out.stdout.split("\n")
    for env_id in h.OWN_IDS:
        assert f"{env_id} None None" in lines, out.stdout
    handles = {line.split()[1]: json.loads(line.split(maxsplit=2)[2]) for line in lines if line.startswith("HANDLES ")}
    for env_id in h.REFERENCE_IDS:
        if "human" not in gym.spec(env_id).make().metadata["render_modes"]:
            continue
        assert env_id in handles, (env_id, out.stdout)
        ours, theirs = handles[env_id]
        assert theirs == ours, (env_id, handles[env_id])
        assert "clock" in theirs and theirs["clock"] == "Clock", (env_id, handles[env_id])


# -- the vector env's render, spec, threads and invalid actions (18.3) ------------------------


def test_render_without_a_render_mode_gives_what_the_sync_env_gives():
    ours, theirs = fastgym.make_vec("CartPole-v1", 2), gym.make_vec("CartPole-v1", 2, vectorization_mode="sync")
    h.assert_raises_as_gymnasium(ours.render, theirs.render, prefix_only=False)  # before reset
    ours.reset(seed=0)
    theirs.reset(seed=0)
    with pytest.warns(UserWarning, match="without specifying any render mode"):
        frames = ours.render()
    assert frames == theirs.render() == (None, None)


@pytest.mark.parametrize("env_id", ["CartPole-v1", "Taxi-v4"])
def test_the_sub_envs_spec_is_one_spec_on_every_path(env_id):
    single = fastgym.make(env_id).spec
    for env in (fastgym.make_vec(env_id, 2), fastgym.make_vec(env_id, 2, vectorization_mode="sync")):
        assert env.get_attr("spec")[0] == single, type(env)
    twin = gym.make(f"fastgym/{env_id}").spec
    assert twin.id == f"fastgym/{env_id}"
    sync = gym.make_vec(f"fastgym/{env_id}", 2, vectorization_mode="sync").get_attr("spec")[0]
    assert sync == twin
    assert FastVectorEnv(f"fastgym/{env_id}", 2).get_attr("spec")[0] == twin
    if gym.spec(f"fastgym/{env_id}").vector_entry_point:  # CartPole
        assert gym.make_vec(f"fastgym/{env_id}", 2).get_attr("spec")[0] == twin


def test_two_threads_on_one_vector_env_get_a_plain_error():
    env = fastgym.make_vec("CartPole-v1", 4096)  # large enough to step without the GIL
    env.reset(seed=0)
    errors: list[BaseException] = []
    actions = np.zeros(4096, dtype=np.int64)

    def run():  # until the threads meet (at once on an idle machine; a loaded one may take longer)
        try:
            for _ in range(20_000):
                env.step(actions)
                if errors:
                    return
        except RuntimeError as e:
            errors.append(e)

    threads = [threading.Thread(target=run) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors, "the two threads never met inside the env"
    error = errors[0]
    assert isinstance(error, fastgym.error.ConcurrentUse) and isinstance(error, RuntimeError)
    assert "not to be used from two threads at once" in str(error) and "borrowed" not in str(error)
    env.step(actions)  # usable afterwards


def test_an_invalid_action_says_that_no_sub_env_stepped():
    ours = fastgym.make_vec("CartPole-v1", 3)
    ours.reset(seed=0)
    before = ours.state
    with pytest.raises(fastgym.error.InvalidAction, match=r"sub-env 1.*No sub-env was stepped"):
        ours.step(np.array([0, 2, 1]))
    same(ours.state, before, "state after the refused step")


# -- actions Gymnasium takes for a Discrete space: floats, np.bool_, 0-d arrays (17.7, 18.3) ---

DISCRETE_IDS = [i for i in h.REFERENCE_IDS if isinstance(gym.spec(i).make().action_space, gym.spaces.Discrete)]
#: Ways a caller may give the Discrete action ``a``.
DISCRETE_FORMS = {
    "float": float,
    "float64": np.float64,
    "float32": np.float32,
    "float16": np.float16,
    "np.bool_": lambda a: np.bool_(a % 2),
    "0-d int array": lambda a: np.array(a),
    "0-d float array": lambda a: np.array(float(a)),
    "int64": np.int64,
    "half": lambda a: a + 0.5,
    "nan": lambda a: float("nan"),
    "out of range float": lambda a: 7.0 + a,
    "string": str,
    "list": lambda a: [a],
}


def outcome(call):
    """``("ok", result)`` or ``("error", exception)``."""
    try:
        return ("ok", call())
    except Exception as e:  # noqa: BLE001  (compared with the other side's)
        return ("error", e)


def assert_same_outcome(ours, theirs, where):
    """Both stepped alike, or both raised: fastgym's exception an instance of Gymnasium's type."""
    if theirs[0] == "error":
        assert ours[0] == "error", f"{where}: Gymnasium raised {theirs[1]!r}, fastgym gave {ours[1]!r}"
        assert isinstance(ours[1], type(theirs[1])), f"{where}: {ours[1]!r} is no {type(theirs[1]).__name__}"
        assert isinstance(ours[1], (fastgym.error.InvalidAction, TypeError)), where
    else:
        assert ours[0] == "ok", f"{where}: Gymnasium stepped, fastgym raised {ours[1]!r}"
        h.assert_same_step(ours[1], theirs[1], where)


@pytest.mark.parametrize("form", list(DISCRETE_FORMS))
@pytest.mark.parametrize("env_id", DISCRETE_IDS)
def test_discrete_actions_of_other_types_do_what_gymnasium_does(env_id, form):
    ours, theirs = h.unwrapped_pair(env_id)
    convert = DISCRETE_FORMS[form]
    n = int(theirs.action_space.n)
    rng = np.random.default_rng(7)
    for episode in range(3):
        h.assert_same_reset(ours.reset(seed=episode), theirs.reset(seed=episode), (form, episode))
        for t in range(40):
            a = int(rng.integers(n))
            where = (env_id, form, episode, t, a)
            got = outcome(lambda: ours.step(convert(a)))
            expected = outcome(lambda: theirs.step(convert(a)))
            assert_same_outcome(got, expected, where)
            result = expected[1]
            if expected[0] == "error":
                # Both refused: play on with the plain action.
                result = theirs.step(a)
                h.assert_same_step(ours.step(a), result, where)
            if hasattr(theirs, "lastaction"):
                # The last action is kept as it was given (its type too), as Gymnasium keeps it.
                x, y = ours.lastaction, theirs.lastaction
                assert type(x) is type(y) and x == y, (where, x, y)
                assert type(ours.s) is type(theirs.s) and ours.s == theirs.s, where
            if result[2] or result[3]:
                break


#: Batches of Discrete actions as a caller may give them to a vector env.
BATCH_FORMS = {
    "float64 array": lambda a: a.astype(np.float64),
    "float32 array": lambda a: a.astype(np.float32),
    "list of floats": lambda a: [float(x) for x in a],
    "bool array": lambda a: (a % 2).astype(bool),
    "list of np.bool_": lambda a: [np.bool_(x % 2) for x in a],
    "half floats": lambda a: a + 0.5,
    "uint8 array": lambda a: a.astype(np.uint8),
}


@pytest.mark.parametrize("form", list(BATCH_FORMS))
@pytest.mark.parametrize("env_id", BATCHED)
def test_batched_discrete_actions_of_other_types_do_what_the_sync_env_does(env_id, form):
    if not isinstance(gym.spec(env_id).make().action_space, gym.spaces.Discrete):
        pytest.skip("a Box action space")
    ours = fastgym.make_vec(env_id, 3)
    theirs = gym.make_vec(env_id, 3, vectorization_mode="sync")
    same(ours.reset(seed=4), theirs.reset(seed=4), "reset")
    rng = np.random.default_rng(3)
    n = int(theirs.single_action_space.n)
    for t in range(30):
        a = rng.integers(n, size=3)
        got = outcome(lambda: ours.step(BATCH_FORMS[form](a)))
        expected = outcome(lambda: theirs.step(BATCH_FORMS[form](a)))
        if expected[0] == "error":
            assert got[0] == "error", (t, got)
            assert isinstance(got[1], type(expected[1])), (t, got[1], expected[1])
            # fastgym steps no sub-env (and says so); the sync env stepped those before the
            # bad one (a documented difference): start both again from the same seed.
            same(ours.reset(seed=t), theirs.reset(seed=t), ("reset", t))
            continue
        assert got[0] == "ok", (t, got[1])
        same(got[1], expected[1], (form, t))
        if env_id in ("FrozenLake-v1", "CliffWalking-v1", "Taxi-v4"):
            # Each sub-env's last action has the type the sync env handed it.
            x, y = ours.get_attr("lastaction"), theirs.get_attr("lastaction")
            for i, (u, v) in enumerate(zip(x, y)):
                assert type(u) is type(v) and u == v, (form, t, i, u, v)


# -- reset(seed=True) is seed 1 and seed=False seed 0, as in Gymnasium (18.3) ------------------


@pytest.mark.parametrize("seed", [True, False])
@pytest.mark.parametrize("env_id", ["CartPole-v1", "FrozenLake-v1", "Blackjack-v1", "Pendulum-v1"])
def test_a_bool_seed_is_the_int_seed_as_in_gymnasium(env_id, seed):
    ours, theirs = h.pair(env_id)
    h.assert_same_reset(ours.reset(seed=seed), theirs.reset(seed=seed), "single")
    assert ours.unwrapped.np_random_seed == theirs.unwrapped.np_random_seed
    assert type(ours.unwrapped.np_random_seed) is type(theirs.unwrapped.np_random_seed)
    action = 1 if isinstance(theirs.action_space, gym.spaces.Discrete) else np.array([1.0], dtype=np.float32)
    h.assert_same_step(ours.step(action), theirs.step(action), "single step")
    vec_ours = fastgym.make_vec(env_id, 2)
    vec_theirs = gym.make_vec(env_id, 2, vectorization_mode="sync")
    same(vec_ours.reset(seed=seed), vec_theirs.reset(seed=seed), "batch")
    assert list(vec_ours.get_attr("np_random_seed")) == list(vec_theirs.get_attr("np_random_seed"))
    from fastgym import legacy

    old = legacy.make(env_id)
    assert old.seed(seed) == [seed]
    first = old.reset()
    obs, _ = theirs.reset(seed=seed)
    same(np.asarray(first) if isinstance(obs, np.ndarray) else first, obs, "legacy")


# -- the pygame handles libraries read (17.11) --------------------------------------------------


@pytest.mark.parametrize("env_id", h.REFERENCE_IDS)
def test_pygame_handles_exist_as_in_gymnasium_before_human_rendering(env_id):
    ours, theirs = h.unwrapped_pair(env_id)
    handles = [k for k, v in vars(theirs).items() if v is None and k not in ("render_mode", "state", "lastaction")]
    # (and not the physics engine's objects the env declares it keeps in its core, which
    # Gymnasium has, as None before its reset, and the env has not)
    engine = type(ours)._engine_attrs
    for name in engine:
        assert name in handles and not hasattr(ours, name), name
    handles = [k for k in handles if k != "steps_beyond_terminated" and k not in engine]
    for name in handles:
        assert hasattr(ours, name), name
        assert getattr(ours, name) is None, name
    for name in ("screen", "clock", "window", "window_surface"):
        assert hasattr(ours, name) == hasattr(theirs, name), name


# Their types once a human-mode step has drawn are checked by
# test_check_env_and_human_rendering_pass_headless_as_gymnasiums, whose child has both sides'
# human windows open anyway.

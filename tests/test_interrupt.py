"""Ctrl-C stops a long native run (issue 18): a child process runs one (MC, TD, a DP solve,
a batch step or reset over very many sub-envs), gets SIGINT while inside the native loop, and
must raise KeyboardInterrupt there, the env and the process usable. The env's generator is as documented: untouched by an MC run (``fastgym.mc`` hands it
back only when a run completes), where the completed episodes left it after a TD run."""

import signal
import subprocess
import sys
import textwrap

import pytest

#: ``(env id, a run that cannot finish, whether the env's generator is left untouched)``: 10**11
#: episodes take hours. (TD keeps a learning curve of every episode, so it runs on FrozenLake,
#: whose episodes are longer.)
RUNS = {
    "constant-alpha MC": ("Blackjack-v1", "mc.every_visit_mc_control(env, 10**11, alpha=0.01)", True),
    "exploring starts": ("Blackjack-v1", "mc.exploring_starts_mc_control(env, 10**11)", True),
    "off-policy state value": (
        "InfiniteVariance-v0",
        "mc.off_policy_state_value(env, 0, 10**11, {0: 0}, checkpoints=[10**11])",
        True,
    ),
    "Q-learning": ("FrozenLake-v1", "td.q_learning(env, 10**11, alpha=0.1)", False),
    # DP on RING (the child's): 2000 states in a ring, reward 1, a discount so close to 1 that
    # the values creep towards 1e12 for ever, each sweep changing them by more than theta.
    "value iteration": ("FrozenLake-v1", "dp.value_iteration(RING, 1 - 1e-12, 1e-300, 10**15)", True),
    "policy iteration": ("FrozenLake-v1", "dp.policy_iteration(RING, 1 - 1e-12, 1e-300, 10**15)", True),
    "policy evaluation": ("FrozenLake-v1", "dp.policy_evaluation(RING, [0] * 2000, 1 - 1e-12, 1e-300, 10**15)", True),
}


def _interrupt_child(code: str, wait: float = 1.5) -> str:
    """Runs ``code`` in a child, which prints "running" just before its long native call;
    sends SIGINT ``wait`` seconds later and returns the child's output (it must exit 0).
    The child first takes SIGINT as Python's KeyboardInterrupt even if this process was
    started with SIGINT ignored (a background job of a script, as some CI runners start
    it): Python installs its handler only when it starts with the default disposition."""
    code = "import signal\nsignal.signal(signal.SIGINT, signal.default_int_handler)\n" + code
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout is not None and child.stdout.readline().strip() == "running"
        try:
            child.wait(timeout=wait)
        except subprocess.TimeoutExpired:
            pass
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=600)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert child.returncode == 0, out + err
    return out.strip()


@pytest.mark.slow
@pytest.mark.parametrize("env_id, run, untouched", RUNS.values(), ids=RUNS.keys())
def test_ctrl_c_stops_a_native_run_and_leaves_the_env_usable(env_id, run, untouched):
    code = textwrap.dedent(
        f"""
        import sys
        import fastgym
        from fastgym import dp, mc, td

        RING = {{s: {{0: [(1.0, (s + 1) % 2000, 1.0, False)], 1: [(1.0, s, 0.5, False)]}} for s in range(2000)}}
        env = fastgym.make({env_id!r})
        env.reset(seed=0)
        before = env.unwrapped.np_random.bit_generator.state
        print("running", flush=True)
        try:
            {run}
        except KeyboardInterrupt:
            moved = env.unwrapped.np_random.bit_generator.state != before
            assert moved != {untouched}, "the generator moved" if moved else "the generator did not move"
            env.reset(seed=1)
            env.step(0)
            assert dp.value_iteration(fastgym.make("FrozenLake-v1")).converged  # DP works on
            print("interrupted", flush=True)
            sys.exit(0)
        print("finished", flush=True)
        sys.exit(3)
        """
    )
    # Inside the native loop: the run cannot finish (10**11 episodes take hours).
    assert _interrupt_child(code) == "interrupted"


@pytest.mark.slow
@pytest.mark.parametrize("call", ["step", "reset"])
def test_ctrl_c_stops_a_batch_step_over_very_many_sub_envs(call):
    """A step (or reset) of a million Acrobot sub-envs is cut short by Ctrl-C: with a time
    limit of one step, ``prev_done`` shows which sub-envs the interrupted call reached (a
    step ends each, a reset clears each), and both kinds are there; then the batch plays on.
    Without the stop check, the call runs to its end and the interrupt comes after it (every
    sub-env reached): the child then says so and the test fails. An interrupt that lands in
    the Python code around the native calls (the traceback's innermost line is not the call
    into ``_core``, or it is but no sub-env was reached: Python raised it on that line before
    the native loop began) is tried again: such an interrupt cannot stop a native loop."""
    code = textwrap.dedent(
        f"""
        import sys
        import traceback
        import numpy as np
        import fastgym

        n = 1_000_000
        env = fastgym.make_vec("Acrobot-v1", n, max_episode_steps=1)
        env.reset()
        ones = np.ones(n, dtype=np.int64)
        env.step(ones)  # every sub-env ends (truncated)
        phase = None
        print("running", flush=True)
        try:
            while True:  # each call takes a second or so; one of them is interrupted
                phase = "reset"
                env.reset()  # clears every sub-env's flag
                phase = "step"
                env.step(ones)  # ends every sub-env
        except KeyboardInterrupt as e:
            innermost = traceback.extract_tb(e.__traceback__)[-1].line or ""  # None: no source line
            native = "self._core." in innermost
            done = env.prev_done
            reached = done if phase == "step" else ~done
            env.reset()
            env.step(ones)  # the batch plays on
            assert env.prev_done.all()
            if phase != {call!r} or not native:
                print("another call", flush=True)
            elif 0 < reached.sum() < n:
                print("interrupted", flush=True)
            elif reached.sum() == 0:  # raised on the call's line before the native loop began
                print("another call", flush=True)
            else:
                print(f"reached {{reached.sum()}} of {{n}}", flush=True)
            sys.exit(0)
        """
    )
    for attempt in range(10):
        out = _interrupt_child(code, wait=2.0 + 0.3 * attempt)
        if out == "interrupted":  # a signal in the call's last piece lets it finish: try again
            break
    assert out == "interrupted"

"""Ctrl-C stops a long native run (issue 18): a child process runs one (MC, TD, a DP solve,
a batch step or reset over very many sub-envs), gets SIGINT while inside the native loop, and
must raise KeyboardInterrupt there, the env and the process usable. The env's generator is as documented: untouched by an MC run (``fastgym.mc`` hands it
back only when a run completes), where the completed episodes left it after a TD run."""

import os
import signal
import subprocess
import sys
import textwrap
import time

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


#: The child's first lines: SIGINT raises KeyboardInterrupt (see ``_interrupt_child``).
TAKE_SIGINT = "import signal\nsignal.signal(signal.SIGINT, signal.default_int_handler)\n"


def _cpu_seconds(pid: int) -> float | None:
    """The CPU time (user + system) process ``pid`` has used, from /proc; None without it."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rpartition(")")[2].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")  # utime, stime


def _wait_in_the_call(child: subprocess.Popen, cpu: float, wall: float) -> None:
    """Returns once ``child`` has used ``cpu`` seconds of CPU more than when called (or has
    exited); where /proc cannot tell, once ``wall`` seconds have passed."""
    start = _cpu_seconds(child.pid)
    if start is None:
        try:
            child.wait(timeout=wall)
        except subprocess.TimeoutExpired:
            pass
        return
    deadline = time.monotonic() + 600
    while child.poll() is None and time.monotonic() < deadline:
        used = _cpu_seconds(child.pid)
        if used is None or used - start >= cpu:
            return
        time.sleep(0.02)


def _interrupt_child(code: str, cpu: float = 0.1, wall: float = 1.5) -> str:
    """Runs ``code`` in a child, which prints "running" just before its long native call;
    sends SIGINT once the child has spent ``cpu`` seconds of CPU after that line (so it is in
    the native loop, whatever the machine's load: the Python between the print and the loop
    takes a few milliseconds at most), or after ``wall`` seconds where /proc cannot tell, and returns the
    child's output (it must exit 0). The child first takes SIGINT as Python's
    KeyboardInterrupt even if this process was started with SIGINT ignored (a background job
    of a script, as some CI runners start it): Python installs its handler only when it
    starts with the default disposition."""
    code = TAKE_SIGINT + code
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout is not None and child.stdout.readline().strip() == "running"
        _wait_in_the_call(child, cpu, wall)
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


#: The child of the batch test. Its main thread plays 250,000 Acrobot sub-envs, each reset
#: then stepped (with a time limit of one step, each step ends every sub-env), while a helper
#: thread watches it and sends SIGINT to the process (as Ctrl-C does) only once it sees
#: that thread inside the native loop of the call under test: its innermost frame is on the
#: line of vector.py that calls ``self._core.<call>`` and the batch is borrowed (``prev_done``
#: refuses: another thread is inside the core). The helper runs only while the main thread has
#: released the interpreter, and holds it while it looks, so the main thread cannot leave the
#: call meanwhile; the batch releases it for the whole loop. A signal timed from outside
#: (the parent waiting a while) landed mostly in the Python around the calls or in the other
#: call: a native reset is a small part of a cycle (the step and the Python loops over the
#: sub-envs' seeds take most), so under load ten such tries could all miss it. What is left to
#: chance is only the end of the call outrunning its next stop check (one about every 20 ms;
#: the reset's native loop takes tens of milliseconds on a quiet machine, which is why there
#: are this many sub-envs): the child then says so and tries again in the same process.
BATCH_CHILD = """
import linecache
import os
import signal
import sys
import threading
import time
import traceback

import numpy as np

import fastgym

CALL = sys.argv[1]
n = 250_000
env = fastgym.make_vec("Acrobot-v1", n, max_episode_steps=1)
env.reset()
ones = np.ones(n, dtype=np.int64)
env.step(ones)  # every sub-env ends (truncated)
main = threading.main_thread().ident


def inside_the_call():
    frame = sys._current_frames().get(main)
    line = frame and frame.f_lineno and linecache.getline(frame.f_code.co_filename, frame.f_lineno)
    if not line or "self._core." + CALL + "(" not in line:
        return False
    try:
        env.prev_done
    except RuntimeError:  # ConcurrentUse: the main thread is inside the batch's core
        return True
    return False  # on the line, the call just returned


def interrupt_inside_the_call():
    while not inside_the_call():
        time.sleep(0.0002)
    os.kill(os.getpid(), signal.SIGINT)


outcomes = []
for attempt in range(10):
    helper = threading.Thread(target=interrupt_inside_the_call, daemon=True)
    helper.start()
    phase = None
    try:
        while helper.is_alive():  # (a helper that failed has said why on stderr)
            phase = "reset"
            env.reset()  # clears every sub-env's flag
            phase = "step"
            env.step(ones)  # ends every sub-env
    except KeyboardInterrupt as e:
        helper.join()
        innermost = traceback.extract_tb(e.__traceback__)[-1].line or ""  # None: no source line
        native = "self._core." + CALL + "(" in innermost
        done = env.prev_done
        reached = int((done if phase == "step" else ~done).sum())
        env.reset()
        env.step(ones)  # the batch plays on
        assert env.prev_done.all()
        if phase == CALL and native and 0 < reached < n:
            print("interrupted", flush=True)
            sys.exit(0)
        outcomes.append((phase, innermost.strip(), reached))
    else:
        sys.exit(4)
print(f"never interrupted inside the {CALL}: {outcomes}", flush=True)
"""


@pytest.mark.slow
@pytest.mark.parametrize("call", ["step", "reset"])
def test_ctrl_c_stops_a_batch_step_over_very_many_sub_envs(call):
    """A step (or reset) of 250,000 Acrobot sub-envs is cut short by Ctrl-C: with a time
    limit of one step, ``prev_done`` shows which sub-envs the interrupted call reached (a
    step ends each, a reset clears each), and both kinds are there; then the batch plays on.
    Without the stop check, the call runs to its end and the interrupt comes after it (every
    sub-env reached), in every try: the child then says so and the test fails. The signal is
    sent from inside the child, once its main thread is inside the call's native loop
    (``BATCH_CHILD``), not at a guessed time."""
    code = TAKE_SIGINT + BATCH_CHILD
    child = subprocess.run([sys.executable, "-c", code, call], capture_output=True, text=True, timeout=300)
    assert child.returncode == 0, child.stdout + child.stderr
    assert child.stdout.strip() == "interrupted"

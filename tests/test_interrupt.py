"""Ctrl-C stops a long native tabular run (issue 18): a child process runs one, gets SIGINT
while inside the native loop, and must raise KeyboardInterrupt there, the env and the process
usable. The env's generator is as documented: untouched by an MC run (``fastgym.mc`` hands it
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
}


@pytest.mark.slow
@pytest.mark.parametrize("env_id, run, untouched", RUNS.values(), ids=RUNS.keys())
def test_ctrl_c_stops_a_native_run_and_leaves_the_env_usable(env_id, run, untouched):
    code = textwrap.dedent(
        f"""
        import sys
        import fastgym
        from fastgym import mc, td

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
            print("interrupted", flush=True)
            sys.exit(0)
        print("finished", flush=True)
        sys.exit(3)
        """
    )
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout is not None and child.stdout.readline().strip() == "running"
        # Inside the native loop: the run cannot finish (10**11 episodes take hours).
        try:
            child.wait(timeout=1.5)
        except subprocess.TimeoutExpired:
            pass
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=60)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert child.returncode == 0, out + err
    assert out.strip() == "interrupted"

"""Exact dynamic programming speed: fastgym.dp's value and policy iteration (in Rust) against a
vectorised NumPy value iteration on the same model, measured in one run; and Blackjack's exact
solution.

For FrozenLake8x8-v1 (Gymnasium's), Taxi-v4 (fastgym's) and Taxi-v4 with ``is_rainy=True``
(Gymnasium's), the model ``P`` is built once, as envs do, and then each solver is timed from
``P`` to the solution, ``gamma`` 1.0 (the default) and ``theta`` 1e-10:

1. ``fastgym.dp.value_iteration(env)``: reads and checks ``P``, then sweeps in place in Rust;
2. ``fastgym.dp.policy_iteration(env)``: the same reading, then policy iteration in Rust;
3. NumPy value iteration: ``P`` turned into dense arrays once (outside the timing, which
   favours NumPy), then synchronous sweeps ``V = max_a (R + P V)`` until no value changes
   by ``theta``, as one would write it for a course.

``dp.optimal(sab=True)`` and ``dp.evaluate(None, StickAt(20), sab=True)`` time Blackjack's exact
backward pass with the visit weights of part 2 of issue 13 (all in Rust, plus the Python dicts
of the solution). Each figure is the median of ``--repeats`` runs.

Run: ``python benchmarks/bench_dp.py [--repeats 7]``. Prints a table and writes
``benchmarks/out/dp.json``.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
from _common import median, save

import fastgym
from fastgym import dp, mc

THETA = 1e-10


def dense(P, n_states: int, n_actions: int) -> tuple[np.ndarray, np.ndarray]:
    """``T[s, a, s']`` (terminal entries lead nowhere) and the expected rewards ``R[s, a]``."""
    rows = [(s, a, *entry) for s in range(n_states) for a in range(n_actions) for entry in P[s][a]]
    s, a, prob, nxt, reward, terminated = (np.array(column) for column in zip(*rows))
    T = np.zeros((n_states, n_actions, n_states))
    R = np.zeros((n_states, n_actions))
    np.add.at(R, (s, a), prob * reward)
    going_on = ~terminated.astype(bool)
    np.add.at(T, (s[going_on], a[going_on], nxt[going_on].astype(int)), prob[going_on])
    return T, R


def numpy_value_iteration(T: np.ndarray, R: np.ndarray, gamma: float = 1.0) -> tuple[np.ndarray, int]:
    V = np.zeros(T.shape[0])
    sweeps = 0
    while True:
        new = (R + gamma * T @ V).max(axis=1)
        sweeps += 1
        if np.max(np.abs(new - V)) < THETA:
            return new, sweeps
        V = new


def timed(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()

    envs = {
        "FrozenLake8x8-v1 (Gymnasium)": gym.make("FrozenLake8x8-v1"),
        "Taxi-v4 (fastgym)": fastgym.make("Taxi-v4"),
        "Taxi-v4 rainy (Gymnasium)": gym.make("Taxi-v4", is_rainy=True),
    }
    rows = {}
    print(f"{'model':<30} {'states':>6} {'value it.':>10} {'policy it.':>11} {'NumPy VI':>10} {'ratio':>7}")
    for name, env in envs.items():
        base = env.unwrapped
        P = base.P  # built once, as envs do
        n_s, n_a = int(base.observation_space.n), int(base.action_space.n)
        T, R = dense(P, n_s, n_a)
        vi = timed(lambda: dp.value_iteration(env), args.repeats)
        pi = timed(lambda: dp.policy_iteration(env), args.repeats)
        ref = timed(lambda: numpy_value_iteration(T, R), args.repeats)
        ours = dp.value_iteration(env)
        theirs, _ = numpy_value_iteration(T, R)
        assert np.allclose(ours.v, theirs, atol=1e-8), name  # the same answer
        rows[name] = {"states": n_s, "value_iteration_s": vi, "policy_iteration_s": pi, "numpy_vi_s": ref}
        print(f"{name:<30} {n_s:>6} {vi * 1e3:>8.2f}ms {pi * 1e3:>9.2f}ms {ref * 1e3:>8.2f}ms {ref / vi:>6.1f}x")

    blackjack = {
        "dp.optimal(sab=True)": timed(lambda: dp.optimal(sab=True), args.repeats),
        "dp.evaluate(None, StickAt(20), sab=True)": timed(
            lambda: dp.evaluate(None, mc.StickAt(20), sab=True), args.repeats
        ),
    }
    for name, seconds in blackjack.items():
        print(f"{name:<42} {seconds * 1e3:>8.2f} ms")
    path = save("dp", {"repeats": args.repeats, "tabular": rows, "blackjack": blackjack})
    print(f"wrote {path}")


if __name__ == "__main__":
    main()

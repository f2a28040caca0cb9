"""Blackjack speed, against the peers, measured in one run.

1. A single ``env.step`` through ``make``: ``fastgym.make("Blackjack-v1")`` against
   ``gymnasium.make("Blackjack-v1")`` (same wrappers), stepping with a fixed action
   pattern and resetting at each episode end (the reset time is counted too).
2. Every-visit constant-alpha MC control: fastgym's native run on one core against the
   lecture's own Python code (its ``every_visit_mc_control``, ``play_single_episode`` and
   ``epsilon_greedy_action``, as written) on Gymnasium's Blackjack, and the same lecture code on
   ``fastgym.legacy``'s env.

Run: ``python benchmarks/bench_blackjack.py [--repeats 5]``. Prints a table and writes
``benchmarks/out/blackjack.json``.
"""

from __future__ import annotations

import argparse
from collections import defaultdict

import gymnasium as gym
import numpy as np
from _common import median, rate, save

import fastgym
from fastgym import mc


# -- the lecture's code, as written (old Gym API) ---------------------------------------
def epsilon_greedy_action(epsilon, number_of_actions, Q):
    policy = np.ones(number_of_actions) * epsilon / number_of_actions
    max_action_index = np.argmax(Q)
    policy[max_action_index] = 1 - epsilon + (epsilon / number_of_actions)
    action = np.random.choice(np.arange(number_of_actions), p=policy)
    return action


def play_single_episode(env, Q, epsilon):
    episode = []
    state = env.reset()
    while True:
        action = epsilon_greedy_action(epsilon, env.action_space.n, Q[state])
        next_state, reward, done, info = env.step(action)
        episode.append((state, action, reward))
        state = next_state
        if done:
            break
    return episode


def every_visit_mc_control(
    env, num_of_episodes, episode_generator, alpha, gamma=1.0, epsilon=1.0, epsilon_decay=0.99999, epsilon_min=0.05
):
    Q = defaultdict(lambda: np.zeros(env.action_space.n))
    for i in range(1, num_of_episodes + 1):
        epsilon = max(epsilon * epsilon_decay, epsilon_min)
        episode = episode_generator(env, Q, epsilon)
        for i, (s, a, _r) in enumerate(episode):
            G = sum([x[2] * (gamma**i) for i, x in enumerate(episode[i:])])
            Q[s][a] = Q[s][a] + alpha * (G - Q[s][a])
    return Q


class OldApi:
    """Gymnasium's env behind the Gym 0.21 calls the lecture makes (reset -> obs, 4-tuple step)."""

    def __init__(self, env):
        self.env = env
        self.action_space = env.action_space

    def reset(self):
        return self.env.reset()[0]

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, terminated or truncated, info


# -- measurements ---------------------------------------------------------------------
def step_rate(env, steps: int) -> int:
    env.reset(seed=0)
    step = env.step
    reset = env.reset
    for i in range(steps):
        if step(i & 1)[2]:
            reset()
    return steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=5, help="runs of each measurement (the median is reported)")
    parser.add_argument("--steps", type=int, default=200_000, help="steps per single-step run")
    parser.add_argument("--native-episodes", type=int, default=20_000_000, help="episodes per native MC run")
    parser.add_argument("--lecture-episodes", type=int, default=10_000, help="episodes per lecture-code MC run")
    args = parser.parse_args()
    r = args.repeats

    ours_env, theirs_env = fastgym.make("Blackjack-v1"), gym.make("Blackjack-v1")
    ours_step = rate(lambda: step_rate(ours_env, args.steps), r)
    theirs_step = rate(lambda: step_rate(theirs_env, args.steps // 10), r)

    native = rate(
        lambda: (
            mc.every_visit_mc_control(
                fastgym.make("Blackjack-v1"),
                args.native_episodes,
                alpha=0.01,
                epsilon_decay=0.9999,
                epsilon_min=0.09,
                seed=0,
            ),
            args.native_episodes,
        )[1],
        r,
    )
    np.random.seed(0)
    lecture_gym = rate(
        lambda: (
            every_visit_mc_control(
                OldApi(gym.make("Blackjack-v1")),
                args.lecture_episodes,
                play_single_episode,
                0.01,
                1.0,
                1.0,
                0.9999,
                0.09,
            ),
            args.lecture_episodes,
        )[1],
        r,
    )
    results = {
        "step_fastgym_per_s": median(ours_step),
        "step_gymnasium_per_s": median(theirs_step),
        "mc_control_native_episodes_per_s": median(native),
        "mc_control_lecture_python_on_gymnasium_episodes_per_s": median(lecture_gym),
        "raw": {"step_fastgym": ours_step, "step_gymnasium": theirs_step, "native": native, "lecture_gym": lecture_gym},
    }
    try:
        import fastgym.legacy as legacy

        lecture_fast = rate(
            lambda: (
                every_visit_mc_control(
                    legacy.make("Blackjack-v1"),
                    args.lecture_episodes,
                    play_single_episode,
                    0.01,
                    1.0,
                    1.0,
                    0.9999,
                    0.09,
                ),
                args.lecture_episodes,
            )[1],
            r,
        )
        results["mc_control_lecture_python_on_fastgym_legacy_episodes_per_s"] = median(lecture_fast)
        results["raw"]["lecture_fastgym"] = lecture_fast
    except ImportError:
        pass

    s = results
    print(f"Blackjack-v1, median of {r} runs")
    print(
        f"  single step through make: fastgym {s['step_fastgym_per_s'] / 1e6:.2f} M/s "
        f"({1e9 / s['step_fastgym_per_s']:.0f} ns), gymnasium {s['step_gymnasium_per_s'] / 1e3:.0f} k/s "
        f"({1e9 / s['step_gymnasium_per_s']:.0f} ns): {s['step_fastgym_per_s'] / s['step_gymnasium_per_s']:.1f}x"
    )
    print(
        f"  constant-alpha MC control: native {s['mc_control_native_episodes_per_s'] / 1e6:.1f} M episodes/s, "
        f"lecture's Python on gymnasium {s['mc_control_lecture_python_on_gymnasium_episodes_per_s'] / 1e3:.1f} k episodes/s: "
        f"{s['mc_control_native_episodes_per_s'] / s['mc_control_lecture_python_on_gymnasium_episodes_per_s']:.0f}x"
    )
    if "mc_control_lecture_python_on_fastgym_legacy_episodes_per_s" in s:
        print(
            f"  lecture's Python on fastgym.legacy {s['mc_control_lecture_python_on_fastgym_legacy_episodes_per_s'] / 1e3:.1f} k episodes/s"
        )
    print(f"wrote {save('blackjack', results)}")


if __name__ == "__main__":
    main()

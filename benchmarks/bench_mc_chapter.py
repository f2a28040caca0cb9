"""Sutton & Barto's chapter 5 on Blackjack: every Monte Carlo algorithm of the chapter,
native against plain Python, measured in one run.

1. Episodes per second on one core (the process is pinned to one CPU for these) of each
   algorithm run natively through ``fastgym.mc`` on ``fastgym.make("Blackjack-v1",
   sab=True)``, beside the same algorithm written plainly in Python below (the textbook
   loops, NumPy and dicts) on Gymnasium's ``gymnasium.make("Blackjack-v1", sab=True)``.
   Both sides run the same settings; each rate is the median of ``--repeats`` runs.
2. How long Monte Carlo ES takes, natively, to reach the exact optimal policy
   (``fastgym.dp.optimal(sab=True)``) in every one of the book's 200 states except the near
   ties (``.ties(within=0.01)``): one run per seed played in chunks, the greedy policy
   checked after each; the time is the native running time up to the first checkpoint from
   which every later checkpoint agrees.
3. The wall time of each script of ``examples/sutton_barto/`` at its default settings (the
   book's sizes), run as a subprocess on all cores; Figure 5.4 also at the book's range of
   100 million episodes per run (its default is 10 million).

Run: ``python benchmarks/bench_mc_chapter.py [--repeats 5]`` (about two minutes). Prints a
table and writes ``benchmarks/out/mc_chapter.json``.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import gymnasium as gym
import numpy as np
from _common import median, rate, save

import fastgym
from fastgym import dp, mc
from fastgym._tabular import rng_state

ROOT = Path(__file__).resolve().parent.parent
FIGURES = ROOT / "examples" / "sutton_barto"
STICK, HIT = 0, 1
N_ACTIONS = 2
GAMMA = 1.0
#: The settings both sides run with.
ALPHA, EPSILON_START, EPSILON_DECAY, EPSILON_MIN = 0.01, 1.0, 0.9999, 0.05  # constant-alpha control
EPSILON = 0.1  # on-policy control, off-policy control's behaviour
THRESHOLD = 20  # the policy predicted: stick on 20 or 21


# -- the chapter in plain Python -----------------------------------------------------------
def stick_at_20(obs) -> int:
    return STICK if obs[0] >= THRESHOLD else HIT


def epsilon_greedy(q: np.ndarray, epsilon: float, rng: np.random.Generator) -> tuple[int, float]:
    """An epsilon-greedy action and the probability it had."""
    p = np.full(N_ACTIONS, epsilon / N_ACTIONS)
    p[np.argmax(q)] += 1.0 - epsilon
    a = int(rng.choice(N_ACTIONS, p=p))
    return a, p[a]


def play(env, obs, policy) -> list:
    """Plays from ``obs`` to the end with ``policy(t, obs) -> (action, prob)`` at step ``t``:
    ``[(obs, action, reward, prob), ...]``."""
    episode = []
    while True:
        a, prob = policy(len(episode), obs)
        next_obs, reward, terminated, truncated, _ = env.step(a)
        episode.append((obs, a, reward, prob))
        if terminated or truncated:
            return episode
        obs = next_obs


def py_prediction(env, n, rng, first_visit):
    """First-visit (of the state, as the lecture's) or every-visit MC prediction of Q for
    "stick on 20": ``Q(s, a)`` is the average of the returns that followed ``(s, a)``."""
    returns = defaultdict(float)
    counts = defaultdict(int)
    for _ in range(n):
        episode = play(env, env.reset()[0], lambda t, s: (stick_at_20(s), 1.0))
        first = {}
        for t, (s, _, _, _) in enumerate(episode):
            first.setdefault(s, t)
        G = 0.0
        for t in range(len(episode) - 1, -1, -1):
            s, a, r, _ = episode[t]
            G = GAMMA * G + r
            if not first_visit or first[s] == t:
                returns[(s, a)] += G
                counts[(s, a)] += 1
    return {k: returns[k] / counts[k] for k in counts}


def py_constant_alpha(env, n, rng):
    """Every-visit constant-alpha MC control, epsilon decaying before each episode."""
    Q = defaultdict(lambda: np.zeros(N_ACTIONS))
    epsilon = EPSILON_START
    for _ in range(n):
        epsilon = max(epsilon * EPSILON_DECAY, EPSILON_MIN)
        episode = play(env, env.reset()[0], lambda t, s: epsilon_greedy(Q[s], epsilon, rng))
        G = 0.0
        for s, a, r, _ in reversed(episode):
            G = GAMMA * G + r
            Q[s][a] += ALPHA * (G - Q[s][a])
    return Q


def start_hand(total: int, usable: int) -> list[int]:
    """Cards that give the player ``(total, usable ace)`` (the book's states, 12 to 21)."""
    if usable:
        return [1, 5, 5] if total == 21 else [1, total - 11]
    return [10, 9, 2] if total == 21 else [10, total - 10]


def start_at(env, state):
    """Gymnasium's Blackjack takes no start state: deal, then set the hands to ``state``."""
    env.reset()
    base = env.unwrapped
    total, dealer, usable = state
    base.player = start_hand(total, usable)
    base.dealer[0] = dealer
    return state


def py_exploring_starts(env, n, rng):
    """Monte Carlo ES (Figure 5.2's box): a random start state and action, then greedy;
    first visits of each pair averaged."""
    Q = defaultdict(lambda: np.zeros(N_ACTIONS))
    returns = defaultdict(float)
    counts = defaultdict(int)
    starts = list(dp.BOOK_STATES)
    for _ in range(n):
        s0 = starts[rng.integers(len(starts))]
        a0 = int(rng.integers(N_ACTIONS))
        obs = start_at(env, s0)
        episode = play(env, obs, lambda t, s: (a0, 1.0) if t == 0 else (int(np.argmax(Q[s])), 1.0))
        pairs = [(s, a) for s, a, _, _ in episode]
        G = 0.0
        for t in range(len(episode) - 1, -1, -1):
            s, a, r, _ = episode[t]
            G = GAMMA * G + r
            if (s, a) not in pairs[:t]:
                returns[(s, a)] += G
                counts[(s, a)] += 1
                Q[s][a] = returns[(s, a)] / counts[(s, a)]
    return Q


def py_on_policy(env, n, rng):
    """On-policy first-visit MC control for epsilon-soft policies (section 5.4)."""
    Q = defaultdict(lambda: np.zeros(N_ACTIONS))
    returns = defaultdict(float)
    counts = defaultdict(int)
    for _ in range(n):
        episode = play(env, env.reset()[0], lambda t, s: epsilon_greedy(Q[s], EPSILON, rng))
        pairs = [(s, a) for s, a, _, _ in episode]
        G = 0.0
        for t in range(len(episode) - 1, -1, -1):
            s, a, r, _ = episode[t]
            G = GAMMA * G + r
            if (s, a) not in pairs[:t]:
                returns[(s, a)] += G
                counts[(s, a)] += 1
                Q[s][a] = returns[(s, a)] / counts[(s, a)]
    return Q


def py_off_policy_prediction(env, n, rng, weighted):
    """Off-policy every-visit MC prediction of "stick on 20" from uniformly random play
    (section 5.6), weighted or ordinary importance sampling, incremental."""
    Q = defaultdict(lambda: np.zeros(N_ACTIONS))
    C = defaultdict(lambda: np.zeros(N_ACTIONS))  # cumulative weights (weighted)
    N = defaultdict(lambda: np.zeros(N_ACTIONS))  # returns averaged in (ordinary)
    for _ in range(n):
        episode = play(env, env.reset()[0], lambda t, s: (int(rng.integers(N_ACTIONS)), 1.0 / N_ACTIONS))
        G, W = 0.0, 1.0
        for s, a, r, b in reversed(episode):
            G = GAMMA * G + r
            if weighted:
                C[s][a] += W
                Q[s][a] += W / C[s][a] * (G - Q[s][a])
            else:
                N[s][a] += 1
                Q[s][a] += (W * G - Q[s][a]) / N[s][a]
            W *= (1.0 if a == stick_at_20(s) else 0.0) / b
            if weighted and W == 0.0:
                break
    return Q


def py_off_policy_control(env, n, rng):
    """Off-policy MC control (section 5.7's box), weighted importance sampling, behaviour
    epsilon-greedy in Q."""
    Q = defaultdict(lambda: np.zeros(N_ACTIONS))
    C = defaultdict(lambda: np.zeros(N_ACTIONS))
    for _ in range(n):
        episode = play(env, env.reset()[0], lambda t, s: epsilon_greedy(Q[s], EPSILON, rng))
        G, W = 0.0, 1.0
        for s, a, r, b in reversed(episode):
            G = GAMMA * G + r
            C[s][a] += W
            Q[s][a] += W / C[s][a] * (G - Q[s][a])
            if a != np.argmax(Q[s]):
                break
            W /= b
    return Q


# -- the same algorithms, native --------------------------------------------------------
def bj():
    return fastgym.make("Blackjack-v1", sab=True)


#: (name, native run of n episodes, Python run of n episodes on an env with a generator)
ALGORITHMS = [
    (
        "constant-alpha control (every visit)",
        lambda n: mc.every_visit_mc_control(
            bj(), n, alpha=ALPHA, epsilon=EPSILON_START, epsilon_decay=EPSILON_DECAY, epsilon_min=EPSILON_MIN, seed=0
        ),
        py_constant_alpha,
    ),
    (
        "first-visit prediction (stick on 20)",
        lambda n: mc.first_visit_mc_prediction(bj(), n, policy=mc.StickAt(THRESHOLD), seed=0),
        lambda env, n, rng: py_prediction(env, n, rng, first_visit=True),
    ),
    (
        "every-visit prediction (stick on 20)",
        lambda n: mc.every_visit_mc_prediction(bj(), n, policy=mc.StickAt(THRESHOLD), seed=0),
        lambda env, n, rng: py_prediction(env, n, rng, first_visit=False),
    ),
    ("exploring starts (first visit)", lambda n: mc.exploring_starts_mc_control(bj(), n, seed=0), py_exploring_starts),
    (
        "on-policy control (first visit, epsilon 0.1)",
        lambda n: mc.on_policy_mc_control(bj(), n, epsilon=EPSILON, seed=0),
        py_on_policy,
    ),
    (
        "off-policy prediction, ordinary IS",
        lambda n: mc.off_policy_mc_prediction(
            bj(), n, mc.StickAt(THRESHOLD), mc.RandomPolicy(), weighted=False, seed=0
        ),
        lambda env, n, rng: py_off_policy_prediction(env, n, rng, weighted=False),
    ),
    (
        "off-policy prediction, weighted IS",
        lambda n: mc.off_policy_mc_prediction(bj(), n, mc.StickAt(THRESHOLD), mc.RandomPolicy(), weighted=True, seed=0),
        lambda env, n, rng: py_off_policy_prediction(env, n, rng, weighted=True),
    ),
    (
        "off-policy control (weighted, epsilon 0.1)",
        lambda n: mc.off_policy_mc_control(bj(), n, epsilon=EPSILON, seed=0),
        py_off_policy_control,
    ),
]


def speed(native_episodes: int, python_episodes: int, repeats: int) -> list[dict]:
    rows = []
    for name, native, python in ALGORITHMS:
        native_rates = rate(lambda: (native(native_episodes), native_episodes)[1], repeats)
        env = gym.make("Blackjack-v1", sab=True)
        env.reset(seed=0)
        rng = np.random.default_rng(0)
        python_rates = rate(lambda: (python(env, python_episodes, rng), python_episodes)[1], repeats)
        row = {
            "algorithm": name,
            "native_episodes_per_s": median(native_rates),
            "python_gymnasium_episodes_per_s": median(python_rates),
            "raw_native": native_rates,
            "raw_python": python_rates,
        }
        row["ratio"] = row["native_episodes_per_s"] / row["python_gymnasium_episodes_per_s"]
        rows.append(row)
        print(
            f"  {name:<46} native {row['native_episodes_per_s'] / 1e6:6.2f} M/s   "
            f"python {row['python_gymnasium_episodes_per_s'] / 1e3:6.1f} k/s   {row['ratio']:8.0f}x",
            flush=True,
        )
    return rows


# -- time for exploring starts to find the optimal policy ----------------------------------
def native_exploring_starts(seed: int):
    """The resumable native Monte Carlo ES object ``mc.exploring_starts_mc_control(bj(), n,
    seed=seed)`` runs, built as that function builds it, so it can be run in chunks and
    looked at in between (the function itself returns only the final table)."""
    native, max_steps, _ = mc._chapter_native(bj())
    native._seed(seed)
    starts = [mc._core_index(native, s) for s in dp.BOOK_STATES]
    return mc._core.ExploringStarts(
        native._core, rng_state(mc.agent_rng(seed)), starts, GAMMA, True, None, 0.0, max_steps
    )


def check_native_exploring_starts(chunks: int = 3, chunk: int = 2_000) -> None:
    """The chunked object gives exactly the public function's table."""
    algo = native_exploring_starts(0)
    for _ in range(chunks):
        algo.run(chunk)
    Q = mc.exploring_starts_mc_control(bj(), chunks * chunk, seed=0)
    q = algo.q()
    for obs in dp.BOOK_STATES:
        s, d, u = obs
        if not np.array_equal(q[(s * 11 + d) * 2 + u], Q[obs]):
            raise AssertionError(f"chunked native ES differs from mc.exploring_starts_mc_control at {obs}")


def time_to_optimal(seeds: int, chunk: int, max_episodes: int) -> dict:
    best = dp.optimal(sab=True)
    ties = best.ties(within=0.01)
    near = {obs for obs, _ in ties}
    kept = [obs for obs in dp.BOOK_STATES if obs not in near]
    index = np.array([(s * 11 + d) * 2 + u for s, d, u in kept])
    wanted = np.array([best.policy[obs] for obs in kept])
    check_native_exploring_starts()
    runs = []
    for seed in range(seeds):
        algo = native_exploring_starts(seed)
        done, seconds, since = 0, 0.0, None  # since: (episodes, seconds) where the agreeing streak began
        while done < max_episodes:
            start = time.perf_counter()
            algo.run(chunk)
            seconds += time.perf_counter() - start
            done += chunk
            agree = bool(np.array_equal(np.argmax(algo.q()[index], axis=1), wanted))
            if not agree:
                since = None
            elif since is None:
                since = (done, seconds)
        runs.append(
            {
                "seed": seed,
                "episodes": None if since is None else since[0],
                "seconds": None if since is None else since[1],
                "rate_episodes_per_s": done / seconds,
            }
        )
    reached = [r for r in runs if r["seconds"] is not None]
    return {
        "ties_within": 0.01,
        "near_ties": [[list(obs), margin] for obs, margin in ties],
        "states_checked": len(kept),
        "chunk": chunk,
        "max_episodes": max_episodes,
        "runs": runs,
        "median_seconds": median([r["seconds"] for r in reached]) if len(reached) == len(runs) else None,
        "median_episodes": median([r["episodes"] for r in reached]) if len(reached) == len(runs) else None,
    }


# -- the figure scripts ---------------------------------------------------------------------
def figures(book_5_4: bool) -> list[dict]:
    jobs = [(f"figure_5_{i}.py", []) for i in (1, 2, 3, 4)]
    if book_5_4:
        jobs.append(("figure_5_4.py", ["--episodes", "1e8"]))
    rows = []
    with tempfile.TemporaryDirectory() as out:
        for script, extra in jobs:
            command = [sys.executable, str(FIGURES / script), *extra, "--out", out]
            start = time.perf_counter()
            done = subprocess.run(command, capture_output=True, text=True)
            wall = time.perf_counter() - start
            if done.returncode != 0:
                raise RuntimeError(f"{script} {' '.join(extra)} failed:\n{done.stderr}")
            settings = " ".join(extra) or "default settings"
            rows.append({"script": script, "settings": settings, "wall_s": wall})
            print(f"  {script:<16} {settings:<22} {wall:6.1f} s", flush=True)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=5, help="runs of each rate measurement (the median is reported)")
    parser.add_argument("--native-episodes", type=int, default=5_000_000, help="episodes per native run")
    parser.add_argument("--python-episodes", type=int, default=20_000, help="episodes per Python run")
    parser.add_argument("--es-seeds", type=int, default=5, help="seeds of the time-to-optimal runs")
    parser.add_argument("--es-chunk", type=int, default=100_000, help="episodes between policy checks")
    parser.add_argument("--es-max", type=int, default=10_000_000, help="episodes of each time-to-optimal run")
    parser.add_argument("--no-figures", action="store_true", help="skip the figure scripts")
    parser.add_argument(
        "--no-book-5-4", action="store_true", help="skip Figure 5.4 at the book's 100 million episodes per run"
    )
    parser.add_argument(
        "--cpu", type=int, default=None, help="the CPU the rates are measured on (default: the first allowed)"
    )
    args = parser.parse_args()

    allowed = os.sched_getaffinity(0)
    cpu = min(allowed) if args.cpu is None else args.cpu
    os.sched_setaffinity(0, {cpu})
    try:
        print(
            f"episodes per second on CPU {cpu}, median of {args.repeats} runs "
            f"(native {args.native_episodes:,} episodes a run, Python {args.python_episodes:,})",
            flush=True,
        )
        rows = speed(args.native_episodes, args.python_episodes, args.repeats)
        print(
            f"Monte Carlo ES to the optimal policy off the near ties ({args.es_seeds} seeds, checked every "
            f"{args.es_chunk:,} episodes up to {args.es_max:,})",
            flush=True,
        )
        es = time_to_optimal(args.es_seeds, args.es_chunk, args.es_max)
    finally:
        os.sched_setaffinity(0, allowed)
    for r in es["runs"]:
        reached = "never" if r["seconds"] is None else f"{r['episodes']:>10,} episodes  {r['seconds']:5.2f} s"
        print(f"  seed {r['seed']}: {reached}   ({r['rate_episodes_per_s'] / 1e6:.1f} M episodes/s)")
    figure_rows = []
    if not args.no_figures:
        print(f"figure scripts, wall time on {len(allowed)} cores", flush=True)
        figure_rows = figures(not args.no_book_5_4)

    results = {
        "rules": "Blackjack-v1, sab=True, both sides",
        "cpu": cpu,
        "repeats": args.repeats,
        "native_episodes": args.native_episodes,
        "python_episodes": args.python_episodes,
        "algorithms": rows,
        "exploring_starts_to_optimal": es,
        "figures": figure_rows,
    }
    path = save("mc_chapter", results)

    print()
    print(f"{'algorithm (Blackjack, one core)':<46} {'native M/s':>11} {'Python k/s':>11} {'ratio':>8}")
    for r in rows:
        print(
            f"{r['algorithm']:<46} {r['native_episodes_per_s'] / 1e6:>11.2f} "
            f"{r['python_gymnasium_episodes_per_s'] / 1e3:>11.1f} {r['ratio']:>7.0f}x"
        )
    if es["median_seconds"] is not None:
        print(
            f"exploring starts to the optimal policy (all but {len(es['near_ties'])} near ties): median "
            f"{es['median_seconds']:.2f} s, {es['median_episodes']:,.0f} episodes over {len(es['runs'])} seeds"
        )
    else:
        print("exploring starts: not every seed reached the optimal policy; see the runs above")
    for f in figure_rows:
        print(f"{f['script']:<16} {f['settings']:<22} {f['wall_s']:6.1f} s")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()

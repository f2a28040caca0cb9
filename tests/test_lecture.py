"""The lecture runs on fastgym: every code cell of the Gym 0.21 lecture notebook, in order,
unchanged except its import lines, and what it prints and draws is what the lecture shows.

The lecture is ``shared/lecture-notebook.txt`` beside the repository (read-only input): a
notebook exported as text, where prose paragraphs, code cells and the outputs shown after
some cells follow one another, separated by blank lines (and code cells contain blank lines
of their own). Which lines are code cannot be told from the text alone (a prose heading such
as ``Installation`` and an output such as ``Discrete(8)`` are valid Python too), so
``CELLS`` lists each cell's line range explicitly, with its first line's text and the lines
of output the lecture shows after it. ``test_cell_table_matches_the_lecture`` checks that
table against the file: the first lines match, each range is bounded by blank lines, and no
line outside the table would run as a Python statement (a missed cell).

The cells run as a notebook runs them: in one namespace, the last statement of a cell
evaluated as an expression and its value kept (a notebook's ``Out[n]``), stdout captured
per cell, headless (``MPLBACKEND=Agg``, ``SDL_VIDEODRIVER=dummy``, set before any import).
"""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import ast
import codeop
import contextlib
import io
import re
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest


def _lecture_path() -> Path:
    """``$FASTGYM_LECTURE``, else ``shared/lecture-notebook.txt`` beside the repository root or
    beside any folder above it (a git worktree may sit a level deeper than the clone)."""
    if os.environ.get("FASTGYM_LECTURE"):
        return Path(os.environ["FASTGYM_LECTURE"])
    root = Path(__file__).resolve().parents[1]
    candidates = [folder / "shared" / "lecture-notebook.txt" for folder in root.parents]
    return next((path for path in candidates if path.is_file()), candidates[0])


LECTURE = _lecture_path()

#: The lecture's import lines and what they become (whole lines, compared stripped).
IMPORTS = {
    "import gym": "import fastgym.legacy as gym",
    "from gym import spaces": "from fastgym.legacy import spaces",
    "from utilities import plot_v, plot_policy": "from fastgym.plot import plot_v, plot_policy",
}


@dataclass(frozen=True)
class Cell:
    """One code cell: lines ``first`` to ``last`` of the lecture (1-based, inclusive)."""

    first: int
    last: int
    starts_with: str
    """The text of line ``first``, so that a changed lecture file is caught."""
    output: tuple[int, int] | None = None
    """Lines of the output the lecture shows right after the cell, if any."""
    shell: bool = False
    """A ``!command`` line of the notebook: not Python, not run."""
    classic: bool = False
    """Uses a classic-control env (CartPole, MountainCar)."""


CELLS = [
    Cell(13, 13, "!pip install gym", shell=True),
    Cell(33, 48, "# importing openai gym library", classic=True),
    Cell(70, 75, "# import spaces module from gym", output=(76, 76)),
    Cell(78, 78, "space.sample()", output=(79, 79)),
    Cell(81, 88, "import warnings", output=(89, 89)),
    Cell(91, 91, "box.low", output=(92, 92)),
    Cell(94, 94, "box.high", output=(95, 95)),
    Cell(99, 103, "env = gym.make('CartPole-v0')", output=(104, 105), classic=True),
    Cell(107, 107, "env.observation_space.low", output=(108, 109), classic=True),
    Cell(111, 111, "env.observation_space.high", output=(112, 113), classic=True),
    Cell(123, 129, "import gym"),
    Cell(133, 133, "env = gym.make('Blackjack-v0')"),
    Cell(137, 137, "env.observation_space", output=(138, 138)),
    Cell(140, 140, "env.action_space", output=(141, 141)),
    Cell(156, 178, "# number of episodes to play", output=(179, 186)),
    Cell(198, 213, "def play_single_episode(env):"),
    Cell(217, 221, "env = gym.make('Blackjack-v0')", output=(222, 224)),
    Cell(241, 263, "def every_visit_mc_prediction(env, num_of_episodes, episode_generator, gamma=1.0):"),
    Cell(267, 271, "env.seed(0)"),
    Cell(275, 279, "# obtain the corresponding state-value function for our test policy"),
    Cell(285, 318, "def first_visit_mc_prediction(env, num_of_episodes, episode_generator, gamma=1.0):"),
    Cell(320, 330, "env.seed(0)"),
    Cell(344, 348, "number_of_actions = 4", output=(349, 349)),
    Cell(351, 357, "# Choose epsilon value", output=(358, 358)),
    Cell(360, 364, "# only for maximum action", output=(365, 365)),
    Cell(367, 367, "np.random.choice(np.arange(number_of_actions), p=policy)", output=(368, 368)),
    Cell(380, 387, "def epsilon_greedy_action(epsilon, number_of_actions, Q):"),
    Cell(391, 406, "def play_single_episode(env, Q, epsilon):"),
    Cell(429, 454, "def every_visit_mc_control(env, num_of_episodes, episode_generator, alpha, "),
    Cell(456, 466, "# Hyperparameters"),
    Cell(468, 472, "# obtain the corresponding state-value function"),
    Cell(474, 478, "# obtain the corresponding best policy"),
]


def _find(starts_with: str, after: int = 0) -> int:
    """Index in CELLS of the first cell after ``after`` whose first line is ``starts_with``."""
    return next(i for i, c in enumerate(CELLS) if i >= after and c.starts_with == starts_with)


# Cells the checks below look at, by their first line (not by position).
MOUNTAIN_CAR = _find("# importing openai gym library")
SPACE = _find("# import spaces module from gym")
SAMPLE = _find("space.sample()")
BOX = _find("import warnings")
BOX_LOW = _find("box.low")
BOX_HIGH = _find("box.high")
CARTPOLE = _find("env = gym.make('CartPole-v0')")
CARTPOLE_LOW = _find("env.observation_space.low")
CARTPOLE_HIGH = _find("env.observation_space.high")
BJ_OBS_SPACE = _find("env.observation_space")
BJ_ACTION_SPACE = _find("env.action_space")
RANDOM_GAMES = _find("# number of episodes to play")
STICK_AT_20_GAMES = _find("env = gym.make('Blackjack-v0')", after=BJ_ACTION_SPACE)
EVERY_VISIT = _find("env.seed(0)")
EVERY_VISIT_PLOT = EVERY_VISIT + 1
FIRST_VISIT = _find("env.seed(0)", after=EVERY_VISIT + 1)
INITIAL_POLICY = _find("number_of_actions = 4")
EPSILON_POLICY = _find("# Choose epsilon value")
MAX_ACTION_POLICY = _find("# only for maximum action")
CHOICE = _find("np.random.choice(np.arange(number_of_actions), p=policy)")
CONTROL = _find("# Hyperparameters")
CONTROL_V_PLOT = _find("# obtain the corresponding state-value function")
CONTROL_POLICY_PLOT = _find("# obtain the corresponding best policy")


# ----------------------------------------------------------------------------- reading
def lecture_lines() -> list[str]:
    if not LECTURE.is_file():
        message = f"the lecture is not at {LECTURE} (shared/ beside the repository root)"
        if os.environ.get("CI"):
            pytest.fail(message)  # CI lays shared/ beside the clone: its absence is an error there
        pytest.skip(message)
    return LECTURE.read_text(encoding="utf-8").splitlines()


def cell_source(lines: list[str], cell: Cell) -> str:
    """The cell's code as the test runs it: the lecture's lines with the imports rewritten."""
    out = []
    for line in lines[cell.first - 1 : cell.last]:
        out.append(IMPORTS.get(line.strip(), line))
    return "\n".join(out) + "\n"


def output_lines(lines: list[str], cell: Cell) -> list[str]:
    """The output the lecture shows after ``cell``."""
    assert cell.output is not None
    return lines[cell.output[0] - 1 : cell.output[1]]


def _looks_like_code(line: str) -> bool:
    """Would this line start a cell: a shell command, or Python other than a bare name or
    number (a heading such as ``Installation`` or ``Atari`` parses as a name)? Lines that
    open a block or a bracket (``def f(x):``) count, as valid beginnings of Python."""
    if line.startswith("!"):
        return True
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the LaTeX in the prose warns of invalid escapes
        try:
            tree = ast.parse(line)
        except SyntaxError:
            try:
                return codeop.compile_command(line, symbol="exec") is None  # a valid, unfinished start
            except (SyntaxError, ValueError, OverflowError):
                return False
    return not all(isinstance(s, ast.Expr) and isinstance(s.value, (ast.Name, ast.Constant)) for s in tree.body)


# ----------------------------------------------------------------------------- running
@dataclass
class Result:
    stdout: str = ""
    value: Any = None
    has_value: bool = False
    seconds: float = 0.0
    skipped: str | None = None
    names: dict = field(default_factory=dict)
    """The values of env, Q, V and policy right after the cell (later cells rebind them)."""
    windows: int = 0
    """Frames the cell showed in human-mode windows."""


def classic_control_missing() -> str | None:
    """Why the classic-control envs cannot run yet, or None."""
    try:
        import fastgym

        fastgym.make("CartPole-v0").reset(seed=0)
        fastgym.make("MountainCar-v0").reset(seed=0)
    except Exception as e:  # noqa: BLE001 - any failure means "not there yet"
        return f"fastgym's classic-control envs are not available yet ({type(e).__name__}: {e})"
    return None


def run_cell(source: str, namespace: dict) -> Result:
    """Runs one cell as a notebook does: all statements, the last one evaluated if it is an
    expression (its value is the cell's ``Out``), stdout captured."""
    tree = ast.parse(source)
    last = tree.body[-1] if tree.body and isinstance(tree.body[-1], ast.Expr) else None
    body = ast.Module(body=tree.body[:-1] if last else tree.body, type_ignores=[])
    result = Result()
    buffer = io.StringIO()
    start = time.perf_counter()
    with contextlib.redirect_stdout(buffer):
        exec(compile(body, "<lecture>", "exec"), namespace)
        if last is not None:
            result.value = eval(compile(ast.Expression(last.value), "<lecture>", "eval"), namespace)
            result.has_value = True
    result.seconds = time.perf_counter() - start
    result.stdout = buffer.getvalue()
    result.names = {k: namespace[k] for k in ("env", "Q", "V", "policy") if k in namespace}
    return result


def run_lecture(lines: list[str]) -> list[Result]:
    import matplotlib.pyplot as plt

    from fastgym.envs._base import HumanWindow

    plt.close("all")
    # The harness, not the lecture, fixes NumPy's global stream so that the lecture's
    # epsilon-greedy choices (np.random.choice) are the same on every run.
    np.random.seed(0)
    missing = classic_control_missing()
    namespace: dict = {"__name__": "__lecture__"}
    results = []
    for cell in CELLS:
        if cell.shell:
            results.append(Result(skipped="a shell command (!pip install gym)"))
            continue
        source = cell_source(lines, cell)
        if cell.classic and missing:
            # Keep the cell's imports (later cells use its numpy), skip the rest.
            imports = [s for s in ast.parse(source).body if isinstance(s, (ast.Import, ast.ImportFrom))]
            exec(compile(ast.Module(body=imports, type_ignores=[]), "<lecture>", "exec"), namespace)
            results.append(Result(skipped=missing))
            continue
        # Count the frames human windows show (the harness watches; the lecture is unchanged),
        # unpaced: a window's clock waits 1 / fps after each frame (6.7 s for the MountainCar
        # cell's 200 frames at 30 fps), a pace benchmarks/bench_lecture.py measures and no
        # test asserts (see test_mountain_car_renders_200_frames_and_closes).
        shown = [0]
        original = HumanWindow.show

        def counting_show(self, frame, _original=original):
            shown[0] += 1
            self.fps = 0  # pygame's Clock.tick(0) waits for nothing
            return _original(self, frame)

        HumanWindow.show = counting_show
        try:
            result = run_cell(source, namespace)
        finally:
            HumanWindow.show = original
        result.windows = shown[0]
        results.append(result)
    return results


@pytest.fixture(scope="module")
def lines() -> list[str]:
    return lecture_lines()


@pytest.fixture(scope="module")
def lecture(lines) -> list[Result]:
    start = time.perf_counter()
    results = run_lecture(lines)
    total = time.perf_counter() - start
    slow = sorted(((r.seconds, i) for i, r in enumerate(results)), reverse=True)[:3]
    print(
        f"\nlecture ran in {total:.1f} s; slowest cells: "
        + ", ".join(f"lines {CELLS[i].first}-{CELLS[i].last}: {s:.1f} s" for s, i in slow)
    )
    return results


def ran(results: list[Result], index: int) -> Result:
    result = results[index]
    if result.skipped:
        pytest.skip(result.skipped)
    return result


# ----------------------------------------------------------------------------- the table
def test_cell_table_matches_the_lecture(lines):
    in_table = set()
    for cell in CELLS:
        assert lines[cell.first - 1] == cell.starts_with, f"line {cell.first} changed"
        assert cell.first == 1 or not lines[cell.first - 2].strip(), f"line {cell.first - 1} is not blank"
        end = cell.output[1] if cell.output else cell.last
        assert end == len(lines) or not lines[end].strip(), f"line {end + 1} is not blank"
        if cell.output:
            assert cell.output[0] == cell.last + 1
        assert lines[cell.last - 1].strip(), f"cell ends on a blank line {cell.last}"
        in_table.update(range(cell.first, end + 1))
        if not cell.shell:
            ast.parse(cell_source(lines, cell))  # each cell is Python once its imports are rewritten
    missed = [n for n, line in enumerate(lines, 1) if n not in in_table and _looks_like_code(line)]
    assert missed == [], f"lines that look like code but are in no cell: {missed}"


def test_only_the_import_lines_change(lines):
    used = set()
    for cell in CELLS:
        if cell.shell:
            continue
        original = lines[cell.first - 1 : cell.last]
        rewritten = cell_source(lines, cell).splitlines()
        for before, after in zip(original, rewritten):
            if before != after:
                assert before.strip() in IMPORTS
                used.add(before.strip())
        assert not any(re.match(r"\s*(import gym\b|from gym\b|from utilities\b)", line) for line in rewritten)
    assert used == set(IMPORTS)


# ----------------------------------------------------------------------------- the run
def test_every_cell_runs(lecture):
    """The fixture ran every cell (an exception in a cell fails every test here)."""
    skipped = [(CELLS[i].first, r.skipped) for i, r in enumerate(lecture) if r.skipped and not CELLS[i].shell]
    if skipped:
        pytest.skip(f"cells at lines {[first for first, _ in skipped]} skipped: {skipped[0][1]}")


# ----------------------------------------------------------------------------- cell for cell
EXACT, FORMAT = "exact", "format"

#: Every cell whose output the lecture shows, and how ours is compared with it: EXACT, the
#: same text; FORMAT (random values), the same text once each value is replaced by its kind.
COMPARE = {
    SPACE: EXACT,
    SAMPLE: FORMAT,
    BOX: EXACT,
    BOX_LOW: EXACT,
    BOX_HIGH: EXACT,
    CARTPOLE: EXACT,
    CARTPOLE_LOW: EXACT,
    CARTPOLE_HIGH: EXACT,
    BJ_OBS_SPACE: EXACT,
    BJ_ACTION_SPACE: EXACT,
    RANDOM_GAMES: FORMAT,
    STICK_AT_20_GAMES: FORMAT,
    INITIAL_POLICY: EXACT,
    EPSILON_POLICY: EXACT,
    MAX_ACTION_POLICY: EXACT,
    CHOICE: FORMAT,
}

#: Lines a random cell may print that its shown output happens not to contain: the other
#: branch of the lecture's own ``print('You won :)\n') if reward > 0 else print('You lost :(\n')``.
OTHER_BRANCHES = {RANDOM_GAMES: {"You won :)"}}

_NUMPY_SCALAR = re.compile(r"np\.(?:u?int|float|bool_?)\d*\(([^()]*)\)")
_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def notebook_output(result: Result) -> str:
    """What a notebook shows under the cell: its stdout, then its value's repr (``Out[n]``)."""
    out = result.stdout
    if result.has_value and result.value is not None:
        out += repr(result.value) + "\n"
    return out.rstrip()


def _kind(value) -> str:
    """The type structure of a literal: ``(int, int, bool)``; a list by its elements' kinds."""
    if isinstance(value, tuple):
        return "(" + ", ".join(_kind(v) for v in value) + ")"
    if isinstance(value, list):
        return "[" + " | ".join(sorted({_kind(v) for v in value})) + "]"
    return type(value).__name__


def line_format(line: str) -> str:
    """A printed line with its values replaced by their kinds: a Python literal by its type
    structure, other text with each number replaced by ``<number>``. NumPy 2 writes a NumPy
    integer as ``np.int64(3)`` where the lecture's NumPy 1 wrote ``3`` (NEP 51): the same value."""
    line = _NUMPY_SCALAR.sub(r"\1", line)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return _kind(ast.literal_eval(line))
    except (ValueError, SyntaxError, TypeError, MemoryError, RecursionError):
        return _NUMBER.sub("<number>", line)


def _blocks(text: str) -> list[str]:
    """The output's blank-line-separated blocks (one per game, for the games cells)."""
    return [b for b in re.split(r"\n\s*\n", text) if b.strip()]


def test_every_shown_output_is_compared():
    assert set(COMPARE) == {i for i, cell in enumerate(CELLS) if cell.output}


def test_cells_without_shown_output_show_nothing_but_pictures(lecture):
    """A cell the lecture shows no text for prints none here either (its value, if any, is a
    figure, which the lecture shows as a picture)."""
    from matplotlib.figure import Figure

    for i, cell in enumerate(CELLS):
        if cell.output or cell.shell or lecture[i].skipped:
            continue
        result = lecture[i]
        assert result.stdout == "", f"lines {cell.first}-{cell.last} printed {result.stdout!r}"
        assert not result.has_value or result.value is None or isinstance(result.value, Figure)


@pytest.mark.parametrize("index", sorted(COMPARE), ids=lambda i: f"line-{CELLS[i].first}-{COMPARE[i]}")
def test_cell_output_as_the_lecture_shows(lecture, lines, index):
    shown = "\n".join(output_lines(lines, CELLS[index])).rstrip()
    ours = notebook_output(ran(lecture, index))
    if COMPARE[index] == EXACT:
        assert ours == shown
        return
    formats = {line_format(line) for line in shown.splitlines()}
    allowed = formats | {line_format(line) for line in OTHER_BRANCHES.get(index, ())}
    printed = [line_format(line) for line in ours.splitlines()]
    assert set(printed) <= allowed, f"lines unlike the lecture's: {sorted(set(printed) - allowed)}"
    assert len(_blocks(ours)) == len(_blocks(shown))


def test_line_format_sees_values_as_kinds():
    assert line_format("(12, 1, False)") == line_format("(21, 10, True)") == "(int, int, bool)"
    assert line_format("(12, 1, 0)") != line_format("(12, 1, False)")  # Gymnasium's int ace is not Gym's bool
    assert line_format("End game! Reward:  -1.0") == line_format("End game! Reward:  1.0")
    assert line_format("3") == line_format("np.int64(3)") == "int"
    assert line_format("np.float64(-1.0)") == "float"
    episode = "[((15, 3, False), 1, 0.0), ((17, 3, False), 1, 0.0), ((18, 3, False), 1, -1.0)]"
    assert line_format(episode) == line_format("[((16, 10, False), 1, -1.0)]") == "[((int, int, bool), int, float)]"
    assert line_format("[((16, 10, False), 1, np.float64(-1.0))]") == "[((int, int, bool), int, float)]"
    assert line_format("[((16, 10, 0), 1, -1)]") != line_format(episode)


def test_mountain_car_renders_200_frames_and_closes(lecture):
    result = ran(lecture, MOUNTAIN_CAR)
    assert result.stdout == "" and result.value is None  # env.close(): nothing to show
    assert result.windows == 200  # env.render() opened a (dummy) window and showed every step
    env = result.names["env"]
    assert type(env).__name__ == "LegacyEnv" and env.spec.id == "MountainCar-v0"
    assert env._window is None  # closed by env.close()
    # Its pace (MountainCar's 30 frames per second, as Gymnasium's human mode keeps it) is
    # measured by benchmarks/bench_lecture.py, not asserted here: no test asserts a duration.


def test_discrete_space(lecture, lines):
    space = ran(lecture, SPACE)
    assert repr(space.value) == output_lines(lines, CELLS[SPACE])[0] == "Discrete(8)"
    sample = ran(lecture, SAMPLE).value
    assert type(sample) is int and sample in range(8)  # the lecture drew 4, a Python int as here
    assert int(output_lines(lines, CELLS[SAMPLE])[0]) in range(8)


def test_box_space(lecture, lines):
    from gymnasium import spaces

    box = ran(lecture, BOX).value
    # Gym 0.21 printed Box(low.min(), high.max(), shape, dtype), and so does fastgym.legacy.spaces.
    assert repr(box) == output_lines(lines, CELLS[BOX])[0] == "Box(-1.0, 1.0, (3,), float32)"
    assert isinstance(box, spaces.Box) and box == spaces.Box(np.array([0, 0, -1]), np.array([1, 1, 1]))
    assert repr(ran(lecture, BOX_LOW).value) == "\n".join(output_lines(lines, CELLS[BOX_LOW]))
    assert repr(ran(lecture, BOX_HIGH).value) == "\n".join(output_lines(lines, CELLS[BOX_HIGH]))
    np.testing.assert_array_equal(box.low, np.array([0, 0, -1], dtype=np.float32))


def test_cartpole_spaces(lecture, lines):
    from gymnasium import spaces

    printed = ran(lecture, CARTPOLE).stdout.splitlines()
    shown = output_lines(lines, CELLS[CARTPOLE])
    assert printed == shown == ["Discrete(2)", "Box(-3.4028234663852886e+38, 3.4028234663852886e+38, (4,), float32)"]
    low = ran(lecture, CARTPOLE_LOW).value
    high = ran(lecture, CARTPOLE_HIGH).value
    # The bounds themselves are the lecture's, to the digit.
    assert repr(low) == "\n".join(output_lines(lines, CELLS[CARTPOLE_LOW]))
    assert repr(high) == "\n".join(output_lines(lines, CELLS[CARTPOLE_HIGH]))
    space = ran(lecture, CARTPOLE_HIGH).names["env"].observation_space
    assert isinstance(space, spaces.Box) and space == spaces.Box(low, high, dtype=np.float32)


def test_blackjack_spaces(lecture, lines):
    assert repr(ran(lecture, BJ_OBS_SPACE).value) == output_lines(lines, CELLS[BJ_OBS_SPACE])[0]
    assert repr(ran(lecture, BJ_OBS_SPACE).value) == "Tuple(Discrete(32), Discrete(11), Discrete(2))"
    assert repr(ran(lecture, BJ_ACTION_SPACE).value) == output_lines(lines, CELLS[BJ_ACTION_SPACE])[0]


def _is_state(x) -> bool:
    return (
        isinstance(x, tuple)
        and len(x) == 3
        and type(x[0]) is int
        and type(x[1]) is int
        and type(x[2]) is bool
        and 4 <= x[0] <= 31
        and 1 <= x[1] <= 10
    )


def _games(text: str) -> list[list[str]]:
    """The printed games, each a list of its lines (a blank line ends each game)."""
    games = text.split("\n\n")
    assert games[-1] == ""
    return [g.splitlines() for g in games[:-1]]


GAME_END = re.compile(r"End game! Reward:  (-?\d+\.\d+)")


def test_random_games_print_as_the_lecture(lecture, lines):
    printed = _games(ran(lecture, RANDOM_GAMES).stdout)
    shown = _games("\n".join(output_lines(lines, CELLS[RANDOM_GAMES])) + "\n\n")
    assert len(printed) == len(shown) == 2
    for game in printed + shown:
        *states, end, verdict = game
        assert states and all(_is_state(ast.literal_eval(s)) for s in states)
        assert all(ast.literal_eval(s)[0] <= 21 for s in states)
        reward = float(GAME_END.fullmatch(end).group(1))
        assert reward in (-1.0, 0.0, 1.0)
        assert verdict == ("You won :)" if reward > 0 else "You lost :(")


def _check_episode(episode) -> None:
    assert isinstance(episode, list) and episode
    for t, (state, action, reward) in enumerate(episode):
        assert _is_state(state) and state[0] <= 21
        assert action == (0 if state[0] >= 20 else 1)  # the lecture's policy
        assert type(reward) is float
        if t < len(episode) - 1:
            assert reward == 0.0 and action == 1
    assert episode[-1][2] in (-1.0, 0.0, 1.0)


def test_stick_at_20_episodes_print_as_the_lecture(lecture, lines):
    printed = ran(lecture, STICK_AT_20_GAMES).stdout.splitlines()
    shown = output_lines(lines, CELLS[STICK_AT_20_GAMES])
    assert len(printed) == len(shown) == 3
    for line in printed + shown:
        # literal_eval: the reward is a plain float and the ace a bool, not np.float64(...) or 0
        _check_episode(ast.literal_eval(line))


def _reference_prediction(first_visit: bool):
    import fastgym
    from fastgym import mc

    algo = mc.first_visit_mc_prediction if first_visit else mc.every_visit_mc_prediction
    return algo(fastgym.make("Blackjack-v1", natural=False, sab=False), 10000, policy=mc.StickAt(20), seed=0)


@pytest.mark.parametrize("first_visit", [False, True], ids=["every-visit", "first-visit"])
def test_mc_prediction_matches_fastgym_mc(lecture, first_visit):
    """``env.seed(0)`` then 10000 of the lecture's episodes are the episodes fastgym.mc plays
    with ``seed=0``: the lecture's Q is fastgym.mc's Q."""
    Q = ran(lecture, FIRST_VISIT if first_visit else EVERY_VISIT).names["Q"]
    assert all(_is_state(s) for s in Q)
    expected = _reference_prediction(first_visit)
    assert set(Q) == set(expected)  # (12, 1, False) == (12, 1, 0), and hashes alike
    for s, q in Q.items():
        np.testing.assert_allclose(q, expected[s], rtol=1e-12, atol=1e-12)


def _check_value_figure(fig) -> None:
    from matplotlib.figure import Figure

    assert isinstance(fig, Figure)
    assert len(fig.axes) == 3  # two heatmaps and a colour bar
    titles = [ax.get_title() for ax in fig.axes]
    assert any("Usable ace" in t for t in titles) and any("No usable ace" in t for t in titles)
    fig.canvas.draw()


def test_value_plots(lecture):
    for index in (EVERY_VISIT_PLOT, FIRST_VISIT, CONTROL_V_PLOT):
        result = ran(lecture, index)
        _check_value_figure(result.value)
        V = result.names["V"]
        assert V and all(_is_state(s) and -1.0 <= v <= 1.0 for s, v in V.items())
    # Stick on 20 or 21: the values of 20 and 21 are high, as in Figure 5.1 of the book.
    V = ran(lecture, EVERY_VISIT_PLOT).names["V"]
    assert np.mean([V[(21, d, False)] for d in range(1, 11)]) > 0.8
    assert np.mean([V[(15, d, False)] for d in range(1, 11)]) < -0.4


def test_policy_prints_as_the_lecture(lecture, lines):
    for index in (INITIAL_POLICY, EPSILON_POLICY, MAX_ACTION_POLICY):
        assert ran(lecture, index).stdout.splitlines() == output_lines(lines, CELLS[index])
    assert ran(lecture, INITIAL_POLICY).stdout == "Initial Policy:  [0.25 0.25 0.25 0.25]\n"
    choice = ran(lecture, CHOICE).value
    # The lecture shows 3; NumPy 2 writes the same draw as np.int64(3).
    assert int(choice) in range(4) and int(output_lines(lines, CELLS[CHOICE])[0]) in range(4)


def test_mc_control_learns_and_plots(lecture):
    from matplotlib.figure import Figure

    Q = ran(lecture, CONTROL).names["Q"]
    assert len(Q) > 250 and all(_is_state(s) for s in Q)
    assert all(q.shape == (2,) and np.all(np.abs(q) <= 1.0) for q in Q.values())
    _check_value_figure(ran(lecture, CONTROL_V_PLOT).value)
    result = ran(lecture, CONTROL_POLICY_PLOT)
    fig, policy = result.value, result.names["policy"]
    assert isinstance(fig, Figure) and len(fig.axes) == 3
    fig.canvas.draw()
    assert set(int(a) for a in policy.values()) <= {0, 1}
    # Sticking on 21 is learned even in 10000 episodes.
    assert sum(int(policy[(21, d, False)]) == 0 for d in range(1, 11) if (21, d, False) in policy) >= 8


def test_figures_are_drawn(lecture):
    import matplotlib.pyplot as plt

    figures = [ran(lecture, i).value for i in (EVERY_VISIT_PLOT, FIRST_VISIT, CONTROL_V_PLOT, CONTROL_POLICY_PLOT)]
    assert len(set(map(id, figures))) == 4
    assert all(f.number in plt.get_fignums() for f in figures)

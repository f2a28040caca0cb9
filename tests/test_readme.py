"""The README's tour runs as written."""

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_tour_runs():
    text = README.read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "the README has a python example"
    namespace: dict = {}
    exec(compile(blocks[0], str(README), "exec"), namespace)
    assert isinstance(namespace["obs"], tuple) and len(namespace["obs"]) == 3
    assert 0.9 < namespace["best"].agreement(namespace["Q"].greedy_policy()) <= 1.0


# ----------------------------------------------------------------------------- a newcomer's first steps
SUBMODULES = ("dp", "mc", "td", "plot", "video", "experiment", "legacy")


def test_submodules_are_attributes_imported_on_first_use():
    """`import fastgym` then `fastgym.dp.optimal(...)` works, and the bare import loads none of
    the submodules (so it costs what it cost before they were attributes)."""
    import subprocess
    import sys

    script = (
        "import sys, fastgym\n"
        f"print(sorted(m for m in {SUBMODULES!r} if 'fastgym.' + m in sys.modules))\n"
        "print(fastgym.dp.optimal(sab=True).start_value)\n"
        f"print([getattr(fastgym, m).__name__ for m in {SUBMODULES!r}])\n"
        f"print(set({SUBMODULES!r}) <= set(dir(fastgym)))\n"
        "try:\n    fastgym.nonesuch\nexcept AttributeError as e:\n    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True).stdout.splitlines()
    assert out[0] == "[]"
    import fastgym.dp

    assert float(out[1]) == fastgym.dp.optimal(sab=True).start_value
    assert out[2] == str([f"fastgym.{m}" for m in SUBMODULES])
    assert out[3] == "True"
    assert out[4] == "module 'fastgym' has no attribute 'nonesuch'"


def test_fastgym_envs_aligns_its_columns(capsys):
    from fastgym import cli
    from fastgym.registration import registry

    assert cli.main(["envs"]) == 0
    text = capsys.readouterr().out
    own = text.split("===== atari =====")[0]
    rows = [line for line in own.splitlines() if line and not line.startswith("=====")]
    listed = [name for row in rows for name in row.split()]
    assert "MountainCarContinuous-v0" in listed and "Blackjack-v1" in listed
    assert set(listed) <= set(registry)
    # Every column starts at the same place in every row, whatever the names' lengths.
    starts = {len(row) - len(row.lstrip()) for row in rows} | {
        i for row in rows for i in range(1, len(row)) if row[i - 1] == " " and row[i] != " "
    }
    width = max(map(len, listed)) + 2
    assert starts == {0, width, 2 * width}

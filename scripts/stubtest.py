"""stubtest of the extension's stub, run only when what it checks changed.

stubtest takes about half a minute (it forces mypy's incremental mode off), so after a pass the
hash of its inputs (the stub, the installed extension, the allowlist and mypy's version) is kept
in ``target/stubtest.stamp``, and a run with the same inputs is skipped with a printed line.
``FASTGYM_LINT_STUBTEST=always`` runs it regardless. ``scripts/lint`` calls this (the suite
does not: its slow static checks run in lint only).

Run: ``python scripts/stubtest.py`` from the repository's root, in the built .venv.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
STAMP = ROOT / "target" / "stubtest.stamp"
ALLOWLIST = ROOT / "tests" / "stubtest_allowlist.txt"


def inputs_hash() -> str:
    import fastgym._core

    h = hashlib.sha256()
    for path in (ROOT / "python" / "fastgym" / "_core.pyi", Path(fastgym._core.__file__), ALLOWLIST):
        h.update(str(path).encode() + b"\0" + path.read_bytes())
    h.update(importlib.metadata.version("mypy").encode())
    return h.hexdigest()


def main() -> int:
    digest = inputs_hash()
    if os.environ.get("FASTGYM_LINT_STUBTEST") != "always" and STAMP.is_file() and STAMP.read_text().strip() == digest:
        print(
            f"[fastgym] stubtest skipped: the stub, the extension and the allowlist are unchanged since it passed ({STAMP.relative_to(ROOT)})"
        )
        return 0
    STAMP.unlink(missing_ok=True)
    argv = [sys.executable, "-m", "mypy.stubtest", "fastgym._core", "--allowlist", str(ALLOWLIST)]
    result = subprocess.run(argv, cwd=ROOT)
    if result.returncode == 0:
        STAMP.parent.mkdir(parents=True, exist_ok=True)
        STAMP.write_text(digest + "\n")
    return result.returncode


if __name__ == "__main__":
    sys.exit(main())

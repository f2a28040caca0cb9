# Sourced by scripts/main and scripts/test: makes .venv (Python 3.10+), installs what the
# project needs, and builds the extension afresh into it. Safe to run any number of times.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

find_python() {
  for candidate in "${PYTHON:-}" python3 python3.13 python3.12 python3.11 python3.10 python; do
    [ -n "$candidate" ] || continue
    command -v "$candidate" >/dev/null 2>&1 || continue
    if "$candidate" -c 'import sys; sys.exit(0 if sys.version_info >= (3, 10) else 1)' 2>/dev/null; then
      echo "$candidate"
      return 0
    fi
  done
  echo "fastgym needs Python 3.10 or newer on PATH (or set PYTHON=/path/to/python3)" >&2
  return 1
}

if ! command -v cargo >/dev/null 2>&1; then
  [ -f "$HOME/.cargo/env" ] && . "$HOME/.cargo/env"
fi
command -v cargo >/dev/null 2>&1 || { echo "fastgym needs Rust (cargo) on PATH: https://rustup.rs" >&2; exit 1; }

if [ ! -x .venv/bin/python ]; then
  PY="$(find_python)"
  echo "[fastgym] creating .venv with $PY"
  "$PY" -m venv .venv
fi
# shellcheck disable=SC1091
. .venv/bin/activate
echo "[fastgym] installing dependencies"
python -m pip install --quiet --disable-pip-version-check -r requirements/dev.txt
# The wheel test's dependencies, downloaded once into .venv/wheelhouse (kept while pyproject's
# requirements stay the same), so that its installs need no index.
python scripts/wheelhouse || echo "[fastgym] no wheelhouse: the wheel test will install from the index"
echo "[fastgym] building the extension (release)"
# The extension is one abi3 module (_core.abi3.so); an older per-version build left beside it
# would be imported first (Python prefers the version-tagged name), so it goes.
rm -f python/fastgym/_core.cpython-*.so python/fastgym/_core.cp3*-*.pyd
maturin develop --release --quiet 2>&1 | grep -v -E '^(📦|✏️|🛠|🔗|🐍)' || true
python -c "import fastgym" || { echo "[fastgym] the build did not produce an importable package" >&2; exit 1; }

"""Generates the documentation site's pages from the code, at build time (mkdocs-gen-files).

Nothing here restates the code: each page is made from what the build finds, so the site
follows whatever lands in the package.

- ``index.md``: the README's introduction.
- ``getting-started.md``: the README's set-up commands and install line, the lecture's
  import substitutions (``IMPORTS`` of ``tests/test_lecture.py``), the first lines of the
  README's tour and the extras of ``pyproject.toml``.
- ``envs/``: one page per env registered by fastgym, from its class docstring and its spec,
  with a GIF of an episode rendered by fastgym's own core and the differential tests that
  prove it equal to Gymnasium's.
- ``api/``: mkdocstrings pages for the public modules.
- ``lecture.md``: ``examples/lecture.ipynb`` executed in a Jupyter kernel, with its figures
  (docs/executions.py: the one execution that tests/test_notebook.py reads too).
- ``examples/``: each Sutton & Barto script run at a small budget, its output and figures.
- ``benchmarks.md``: BENCHMARKS.md with its plots.

``FASTGYM_DOCS_BUDGET`` (default 0.02) scales the examples' budgets.

What is slow to make (the GIFs, the executed lecture, the examples' runs) is kept between
builds in ``target/docs-cache/`` (or ``FASTGYM_DOCS_CACHE``), under a hash of everything
that makes it (``SOURCE_KEY``): a rebuild from the same sources replays it instead of drawing
and running again; any change to the sources makes a new key, so it is made afresh.
``FASTGYM_DOCS_CACHE=off`` makes everything afresh.
"""

from __future__ import annotations

import ast
import concurrent.futures
import functools
import hashlib
import importlib.metadata
import inspect
import io
import json
import logging
import os
import posixpath
import re
import shutil
import sys
import textwrap
import time
from pathlib import Path

import mkdocs_gen_files

log = logging.getLogger("mkdocs.plugins.fastgym")
ROOT = Path(__file__).resolve().parents[1]
BUDGET = float(os.environ.get("FASTGYM_DOCS_BUDGET", "0.02"))
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import fastgym  # noqa: E402  (after the headless settings)

sys.path.insert(0, str(ROOT / "docs"))
import executions  # noqa: E402  (docs/executions.py: the runs the tests read too)

#: The API reference: page name, title, what it documents (mkdocstrings identifiers).
API_PAGES = [
    ("make", "make and the registry", ["fastgym.registration"]),
    ("make_vec", "make_vec (vector envs)", ["fastgym.vector"]),
    ("legacy", "legacy (Gym 0.21's API)", ["fastgym.legacy"]),
    ("mc", "mc (Monte Carlo)", ["fastgym.mc"]),
    ("td", "td (temporal differences)", ["fastgym.td"]),
    ("dp", "dp (dynamic programming)", ["fastgym.dp"]),
    ("plot", "plot", ["fastgym.plot"]),
    ("video", "video", ["fastgym.video"]),
    ("experiment", "experiment", ["fastgym.experiment"]),
    ("wrappers", "wrappers", ["fastgym.wrappers"]),
    ("atari", "atari", ["fastgym.atari"]),
    ("errors", "errors", ["fastgym.error"]),
]

#: Policies that make an env's GIF show something (the rest act at random), by id prefix.
GIF_POLICIES = {
    "CartPole": lambda obs: int(obs[2] + 0.5 * obs[3] > 0),
    "MountainCarContinuous": lambda obs: [1.0 if obs[1] >= 0 else -1.0],
    "MountainCar": lambda obs: 2 if obs[1] >= 0 else 0,
    "Blackjack": lambda obs: 0 if obs[0] >= 20 else 1,
}
GIF_MAX_FRAMES = 120  # per GIF, after subsampling long episodes to every second frame


#: What the cached steps' output depends on: the package and the cores it is built from, the
#: lecture and the examples, this script, the budget and the libraries that run and draw them.
#: A GIF depends on code shared between envs (the RNG, the canvas, the bindings; and
#: MountainCarContinuous draws with mountain_car's render file), so the key is the whole tree
#: rather than one env's files: a narrower key would have to know that graph, and a wrong one
#: would show a stale picture without a word.
KEY_SOURCES = ["Cargo.lock", "crates", "python/fastgym", "examples", "docs/gen_pages.py"]
KEY_PACKAGES = ["numpy", "pillow", "matplotlib", "gymnasium", "nbclient", "nbconvert", "ipykernel"]


def source_key() -> str:
    digest = hashlib.sha256(f"{BUDGET} {sys.version}".encode())
    for name in KEY_PACKAGES:
        try:
            digest.update(f"{name}=={importlib.metadata.version(name)}".encode())
        except importlib.metadata.PackageNotFoundError:
            digest.update(name.encode())
    for name in KEY_SOURCES:
        path = ROOT / name
        files = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
        for f in files:
            if "__pycache__" in f.parts or ".ipynb_checkpoints" in f.parts or f.suffix in (".so", ".pyd", ".pyc"):
                continue
            digest.update(f.relative_to(ROOT).as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


CACHE_SETTING = os.environ.get("FASTGYM_DOCS_CACHE", "")
CACHE = None if CACHE_SETTING == "off" else Path(CACHE_SETTING or ROOT / "target" / "docs-cache") / source_key()
_recording: list[dict[str, bytes]] = []  # the files a cached step writes, while it runs
CACHE_KEEP = 3  # source states kept: the newest by use


def prune_cache() -> None:
    """Touches this source state's folder and removes all but the ``CACHE_KEEP`` newest."""
    if CACHE is None:
        return
    CACHE.mkdir(parents=True, exist_ok=True)
    os.utime(CACHE)
    states = sorted((p for p in CACHE.parent.iterdir() if p.is_dir()), key=lambda p: p.stat().st_mtime)
    for old in states[:-CACHE_KEEP]:
        shutil.rmtree(old, ignore_errors=True)


def write(path: str, text: str) -> None:
    write_bytes(path, text.encode())


def write_bytes(path: str, data: bytes) -> None:
    for files in _recording:
        files[path] = data
    with mkdocs_gen_files.open(path, "wb") as f:
        f.write(data)


def cached(name: str, step, *args):
    """``step(*args)``, or, when a build from the same sources (``SOURCE_KEY``) ran it, its
    pages written again from the cache and its result returned, without running it."""
    if CACHE is None:
        return step(*args)
    folder = CACHE / name
    done = folder / "result.json"
    if done.is_file():
        for f in sorted(p for p in (folder / "files").rglob("*") if p.is_file()):
            write_bytes(f.relative_to(folder / "files").as_posix(), f.read_bytes())
        log.info("gen_pages: %s from the cache (%s)", name, folder)
        return json.loads(done.read_text())["result"]
    files: dict[str, bytes] = {}
    _recording.append(files)
    try:
        result = step(*args)
    finally:
        _recording.remove(files)
    partial = folder.with_name(f"{name}.partial-{os.getpid()}")
    shutil.rmtree(partial, ignore_errors=True)
    partial.mkdir(parents=True)
    for path, data in files.items():
        (partial / "files" / path).parent.mkdir(parents=True, exist_ok=True)
        (partial / "files" / path).write_bytes(data)
    (partial / "result.json").write_text(json.dumps({"result": result}))
    try:
        partial.rename(folder)  # whole or not at all; a concurrent build that got there first wins
    except OSError:
        shutil.rmtree(partial, ignore_errors=True)
    return result


def readme_section(title: str) -> str:
    """The README's text under ``## title`` (to the next ``## ``), or '' when it has none."""
    text = (ROOT / "README.md").read_text()
    match = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## |\Z)", text, flags=re.S | re.M)
    return match.group(1).strip() if match else ""


def relink(markdown: str, source_dir: str, page: str, known: dict[str, str]) -> str:
    """Points the relative links of text taken from the repository (``source_dir``, a path
    from the repository's root) at their pages on the site: ``known`` maps repository paths
    to site paths. An image is copied onto the site beside ``page``; any other link to a
    file of the repository keeps its text and shows the path, since the site has no page
    for it."""

    def replace(match: re.Match) -> str:
        bang, text, target = match.group(1), match.group(2), match.group(3)
        if re.match(r"^[a-z]+:|^#|^/", target):
            return match.group(0)
        path, _, anchor = target.partition("#")
        repo_path = posixpath.normpath(posixpath.join(source_dir, path))
        page_dir = posixpath.dirname(page)
        if repo_path in known:
            link = posixpath.relpath(known[repo_path], page_dir or ".")
            return f"{bang}[{text}]({link}{'#' + anchor if anchor else ''})"
        if bang and (ROOT / repo_path).is_file():
            site_path = posixpath.join("assets", repo_path.replace("/", "_"))
            write_bytes(site_path, (ROOT / repo_path).read_bytes())
            return f"![{text}]({posixpath.relpath(site_path, page_dir or '.')})"
        return f"{text} (`{repo_path}`)" if text.strip("`") != repo_path else f"`{repo_path}`"

    return re.sub(r"(!?)\[([^\]]*)\]\(([^)\s]+)\)", replace, markdown)


KNOWN_LINKS = {"BENCHMARKS.md": "benchmarks.md", "examples/sutton_barto/README.md": "examples/index.md"}


# ---------------------------------------------------------------------------------------
# Home and getting started


def home() -> None:
    text = (ROOT / "README.md").read_text()
    intro = text.split("\n## ", 1)[0].split("\n", 1)[1].strip()  # without the "# fastgym" title
    write(
        "index.md",
        "# fastgym\n\n" + relink(intro, "", "index.md", KNOWN_LINKS) + "\n\n## Where to go\n\n"
        "- [Getting started](getting-started.md): install, the lecture's imports, a first run.\n"
        "- [Environments](envs/index.md): every env with its spaces, rewards and a picture of an episode.\n"
        "- [API reference](api/index.md): `make`, `make_vec`, `legacy`, `mc`, `td`, `dp`, `plot`, "
        "`video`, `experiment`, `wrappers`, errors.\n"
        "- [The lecture](lecture.md) and [Sutton & Barto's figures](examples/index.md), executed.\n"
        "- [Benchmarks](benchmarks.md).\n",
    )


def lecture_imports() -> dict[str, str]:
    """``IMPORTS`` of tests/test_lecture.py: the lecture's import lines and what they become."""
    tree = ast.parse((ROOT / "tests" / "test_lecture.py").read_text())
    for node in tree.body:
        targets = node.targets if isinstance(node, ast.Assign) else [getattr(node, "target", None)]
        if any(isinstance(t, ast.Name) and t.id == "IMPORTS" for t in targets) and node.value is not None:
            return ast.literal_eval(node.value)
    raise RuntimeError("tests/test_lecture.py has no IMPORTS table")


def extras() -> dict[str, list[str]]:
    try:
        import tomllib
    except ImportError:  # Python 3.10
        import tomli as tomllib
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    return project.get("optional-dependencies", {})


def getting_started() -> None:
    setup = readme_section("Set up and run")
    commands = re.search(r"```bash\n(.*?)```", setup, flags=re.S)
    installs = [p for p in setup.split("\n\n") if "pip install" in p and "```" not in p]
    tour = re.search(r"```python\n(.*?)```", readme_section("A short tour"), flags=re.S)
    if commands is None or tour is None:
        raise RuntimeError("the README has lost its set-up commands or its tour")
    install_text = relink("\n\n".join(installs), "", "getting-started.md", KNOWN_LINKS)
    imports = lecture_imports()
    rows = "\n".join(f"| `{old}` | `{new}` |" for old, new in imports.items())
    extra_rows = "\n".join(
        f"| `{name}` | {', '.join(f'`{d}`' for d in deps)} |" for name, deps in extras().items() if name != "test"
    )
    first_lines = "\n".join(tour.group(1).splitlines()[:10])
    write(
        "getting-started.md",
        f"""# Getting started

## Install

fastgym's wheel is built once for every CPython from 3.10 on (PyO3's stable ABI, `abi3`), so
installing it needs no Rust:

```bash
pip install fastgym
pip install "fastgym[plot,video]"      # with the extras you need (below)
```

From a clone of the repository, on a machine with Python 3.10+ and Rust (cargo):

```bash
{commands.group(1).strip()}
```

{install_text}

### Extras

| extra | installs |
|-------|----------|
{extra_rows}

## The lecture's imports

The lecture's code (written for Gym 0.21) runs unchanged with its import lines replaced:

| the lecture | with fastgym |
|-------------|--------------|
{rows}

## A first run

The first lines of the README's tour:

```python
{first_lines}
```

Then see the [environments](envs/index.md), the [API reference](api/index.md) and
[the lecture](lecture.md).
""",
    )


# ---------------------------------------------------------------------------------------
# The env gallery


def fastgym_env_ids() -> list[str]:
    """Every id fastgym registers with its own core (Atari ids are ale-py's), sorted by family."""
    ids = []
    for env_id, spec in fastgym.registry.items():
        entry = spec.entry_point if isinstance(spec.entry_point, str) else ""
        if entry.startswith("fastgym.envs."):
            ids.append(env_id)
    return sorted(ids, key=lambda i: (fastgym.registry[i].entry_point.split(".")[2], i))


def env_class(env_id: str) -> type:
    module, _, name = fastgym.registry[env_id].entry_point.partition(":")
    return getattr(__import__(module, fromlist=[name]), name)


@functools.cache
def _test_files() -> list[tuple[str, str, list[tuple[str, str]]]]:
    """Each test file: its path from the root, its source and its differential tests
    (``name``, the docstring's first line), read and parsed once for every env's page."""
    files = []
    for path in sorted((ROOT / "tests").rglob("test_*.py")):
        source = path.read_text()
        tests = []
        for node in ast.parse(source).body:
            if not isinstance(node, ast.FunctionDef) or not node.name.startswith("test_"):
                continue
            if re.search(r"(trajector|model).*(equal|gymnasium)|equals?_sync", node.name):
                tests.append((node.name, (ast.get_docstring(node) or "").split("\n")[0]))
        files.append((path.relative_to(ROOT).as_posix(), source, tests))
    return files


def differential_tests(env_id: str) -> list[tuple[str, str]]:
    """The tests that compare the env with Gymnasium's, in the test files that name the env:
    (``file::test``, its first line)."""
    return [
        (f"{path}::{name}", doc)
        for path, source, tests in _test_files()
        if f'"{env_id}"' in source or f"'{env_id}'" in source
        for name, doc in tests
    ]


def episode_gif(env_id: str) -> bytes | None:
    """A GIF of a few seeded episodes drawn by fastgym's core, or None for an env that draws
    no frames.

    The frames are ``fastgym.video.record_episode``'s; they are encoded here with one palette
    for the whole GIF (made from a sample of the frames), which is many times quicker than
    quantizing each frame on its own and looks the same for these flat drawings."""
    import numpy as np
    from PIL import Image

    from fastgym import video

    if "rgb_array" not in env_class(env_id).metadata.get("render_modes", []):
        return None
    env = fastgym.make(env_id, render_mode="rgb_array")
    policy = next((p for prefix, p in GIF_POLICIES.items() if env_id.startswith(prefix)), None)
    frames: list = []
    fps = env.metadata.get("render_fps") or 30
    for seed in range(8):
        frames.extend(video.record_episode(env, policy=policy, seed=seed, max_steps=2 * GIF_MAX_FRAMES))
        if len(frames) >= GIF_MAX_FRAMES:
            break
    env.close()
    if len(frames) > GIF_MAX_FRAMES:  # long episodes: every second frame, at half the rate
        frames, fps = frames[::2][:GIF_MAX_FRAMES], fps / 2
    sample = Image.fromarray(np.concatenate(frames[:: max(1, len(frames) // 6)], axis=0))
    palette = sample.quantize(colors=255, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    images = [Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in frames]
    out = io.BytesIO()
    images[0].save(
        out, format="GIF", save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0, optimize=False
    )
    return out.getvalue()


def env_gif(env_id: str) -> bool:
    """Writes ``envs/<env_id>.gif`` (``episode_gif``); False for an env that draws no frames."""
    gif = episode_gif(env_id)
    if gif is not None:
        write_bytes(f"envs/{env_id}.gif", gif)
    return gif is not None


def shift_headings(markdown: str, top: int) -> str:
    """Moves the docstring's headings so that its highest becomes level ``top``."""
    levels = [len(m) for m in re.findall(r"^(#+) ", markdown, flags=re.M)]
    if not levels:
        return markdown
    shift = top - min(levels)
    return re.sub(r"^(#+) ", lambda m: "#" * max(1, len(m.group(1)) + shift) + " ", markdown, flags=re.M)


def env_page(env_id: str) -> str:
    spec = fastgym.registry[env_id]
    cls = env_class(env_id)
    doc = inspect.cleandoc(cls.__doc__ or "")
    summary, _, body = doc.partition("\n")
    env = fastgym.make(env_id)
    facts = [
        ("Make", f'`fastgym.make("{env_id}")`'),
        ("Class", f"`{cls.__module__}.{cls.__name__}`"),
        ("Action space", f"`{env.action_space}`"),
        ("Observation space", f"`{env.observation_space}`"),
        ("Registered keywords", f"`{spec.kwargs}`" if spec.kwargs else "none"),
        ("Time limit", f"{spec.max_episode_steps} steps" if spec.max_episode_steps else "none"),
        ("Reward threshold", f"{spec.reward_threshold}" if spec.reward_threshold is not None else "none"),
        ("Render modes", ", ".join(f'`"{m}"`' for m in cls.metadata.get("render_modes", []))),
        ("Batch (`make_vec`)", "in the core" if spec.vector_entry_point else "Gymnasium's sync vector env"),
    ]
    env.close()
    table = "| | |\n|---|---|\n" + "\n".join(f"| {k} | {v} |" for k, v in facts)

    picture = ""
    if cached(f"gif-{env_id}", env_gif, env_id):
        picture = (
            f'<figure markdown="span">\n  ![An episode of {env_id}]({env_id}.gif){{ .env-gif }}\n'
            f"  <figcaption>Seeded episodes, drawn by fastgym's core at this build.</figcaption>\n</figure>\n"
        )

    import gymnasium

    tests = differential_tests(env_id)
    proof = "\n".join(f"    - `{name}`{': ' + first if first else ''}" for name, first in tests)
    run = f"    pytest {' '.join(sorted({name.split('::')[0] for name, _ in tests}))}" if tests else ""
    if env_id in gymnasium.registry:
        statement = (
            f'For the same seed and the same actions, `fastgym.make("{env_id}")` gives exactly the '
            f'trajectory `gymnasium.make("{env_id}")` gives (Gymnasium {gymnasium.__version__}): the '
            "same observations, rewards, `terminated`, `truncated` and `info`, bit for bit, and "
            "leaves `np_random` in the same state."
        )
    else:
        statement = f"`{env_id}` is fastgym's own: Gymnasium has no such env to compare with."
    exactness = f'!!! note "Exactness"\n    {statement}\n\n'
    if tests:
        exactness += f"    The tests that prove it:\n\n{proof}\n\n    Run them with:\n\n    ```bash\n{run}\n    ```\n"
    return f"# {env_id}\n\n{summary.strip()}\n\n{picture}\n{table}\n\n{exactness}\n{shift_headings(body.strip(), 2)}\n"


def gallery() -> list[str]:
    ids = fastgym_env_ids()
    rows = []
    for env_id in ids:
        write(f"envs/{env_id}.md", env_page(env_id))
        summary = inspect.cleandoc(env_class(env_id).__doc__ or "").split("\n")[0]
        rows.append(f"| [{env_id}]({env_id}.md) | {summary} |")
    write(
        "envs/index.md",
        "# Environments\n\nEvery env fastgym runs in its own core, with a page made from its "
        "docstring and spec. `fastgym envs` lists them; Atari ids come through ale-py "
        '(`pip install "fastgym[atari]"`, [`fastgym.atari`](../api/atari.md)).\n\n'
        "| id | |\n|---|---|\n" + "\n".join(rows) + "\n",
    )
    return ids


# ---------------------------------------------------------------------------------------
# The API reference


def api() -> None:
    for name, title, identifiers in API_PAGES:
        blocks = "\n\n".join(f"::: {ident}" for ident in identifiers)
        write(f"api/{name}.md", f"# {title}\n\n{blocks}\n")
    lines = "\n".join(f"- [{title}]({name}.md)" for name, title, _ in API_PAGES)
    write(
        "api/index.md",
        "# API reference\n\nGenerated from the docstrings at build time. The top-level names "
        "(`fastgym.make`, `fastgym.make_vec`, `fastgym.register`, `fastgym.spec`, ...) are "
        "those of the modules below.\n\n" + lines + "\n",
    )


# ---------------------------------------------------------------------------------------
# The lecture notebook and the Sutton & Barto examples, executed


def lecture() -> None:
    from nbconvert import MarkdownExporter

    # The execution tests/test_notebook.py reads too (docs/executions.py): one per source state.
    nb = executions.executed()
    note = (
        '!!! note "Run at this build"\n    `examples/lecture.ipynb`, executed top to bottom in a Jupyter '
        "kernel while the site was built, at the lecture's own counts.\n\n"
    )
    body, resources = MarkdownExporter().from_notebook_node(nb, resources={"output_files_dir": "lecture_files"})
    for name, data in resources.get("outputs", {}).items():
        write_bytes(name, data)
    title, _, rest = body.partition("\n\n")
    write("lecture.md", f"{title}\n\n{note}{rest}" if title.startswith("# ") else note + body)


def script_docstring(path: Path) -> str:
    return ast.get_docstring(ast.parse(path.read_text())) or ""


class Examples:
    """The Sutton & Barto scripts, each run at ``BUDGET`` in its own process (the run
    tests/test_examples.py reads too: docs/executions.py), started in threads before the
    lecture runs and read after it (two cores share the work)."""

    def __init__(self) -> None:
        self.folder = ROOT / "examples" / "sutton_barto"
        self.scripts = sorted(self.folder.glob("*.py"))
        self.pool = concurrent.futures.ThreadPoolExecutor(max_workers=len(self.scripts))
        self.runs = [self.pool.submit(executions.script_run, s, ["--budget", BUDGET]) for s in self.scripts]

    def pages(self) -> list[str]:
        pages = []
        for script, future in zip(self.scripts, self.runs):
            run = future.result()
            if run.returncode != 0:
                raise RuntimeError(f"{script.name} --budget {BUDGET} failed:\n{run.stderr}")
            figures = []
            for name, data in run.figures.items():
                write_bytes(f"examples/{name}", data)
                figures.append(f"![{Path(name).stem}]({name})")
            title, _, rest = script_docstring(script).partition("\n\n")
            name = script.stem
            write(
                f"examples/{name}.md",
                f"# {name.replace('_', ' ').capitalize()}\n\n{' '.join(title.split())}\n\n"
                f"{textwrap.dedent(rest)}\n\n"
                f"## This build's run\n\n`python examples/sutton_barto/{script.name} --budget {BUDGET}` "
                "(a small budget: the figures are noisier than the book's)\n\n"
                f"```text\n{run.stdout.strip()}\n```\n\n" + "\n\n".join(figures) + "\n",
            )
            pages.append(name)
        known = dict(KNOWN_LINKS)
        known.update({f"examples/sutton_barto/{s.name}": f"examples/{s.stem}.md" for s in self.scripts})
        readme = (self.folder / "README.md").read_text()
        write("examples/index.md", relink(readme, "examples/sutton_barto", "examples/index.md", known))
        self.pool.shutdown()
        return pages


def benchmarks() -> None:
    text = (ROOT / "BENCHMARKS.md").read_text()
    write("benchmarks.md", relink(text, "", "benchmarks.md", KNOWN_LINKS))


def summary(env_ids: list[str], example_pages: list[str]) -> None:
    envs = "\n".join(f"    - [{i}](envs/{i}.md)" for i in env_ids)
    apis = "\n".join(f"    - [{title}](api/{name}.md)" for name, title, _ in API_PAGES)
    exs = "\n".join(f"    - [{p.replace('_', ' ').capitalize()}](examples/{p}.md)" for p in example_pages)
    write(
        "SUMMARY.md",
        "- [Home](index.md)\n- [Getting started](getting-started.md)\n"
        f"- [Environments](envs/index.md)\n{envs}\n- [API reference](api/index.md)\n{apis}\n"
        f"- [The lecture](lecture.md)\n- [Sutton & Barto](examples/index.md)\n{exs}\n"
        "- [Benchmarks](benchmarks.md)\n",
    )


def timed(step, *args):
    start = time.perf_counter()
    result = step(*args)
    name = args[0] if step is cached else step.__name__
    log.info("gen_pages: %s in %.1f s", name, time.perf_counter() - start)
    return result


prune_cache()
running = None if CACHE is not None and (CACHE / "examples" / "result.json").is_file() else Examples()
timed(home)
timed(getting_started)
env_ids = timed(gallery)
timed(api)
timed(cached, "lecture", lecture)
example_pages = timed(cached, "examples", lambda: running.pages())
timed(benchmarks)
timed(summary, env_ids, example_pages)

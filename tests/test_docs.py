"""The documentation site: built once per run by MkDocs in strict mode from this checkout
(every page generated from the code by docs/gen_pages.py), then served on 127.0.0.1 and read
in headless Chromium from Debian's packages, driven by Selenium.

Chromium and chromedriver are installed by ``scripts/browser`` (apt-get) when missing; where
that cannot be done the browser tests are skipped with the reason, except under ``CI=true``,
where they fail. Screenshots go to ``results/docs-screenshots/`` (or ``FASTGYM_SCREENSHOTS``).
"""

from __future__ import annotations

import functools
import http.server
import json
import os
import re
import shutil
import subprocess
import sys
import threading
from pathlib import Path

import pytest
import yaml

import fastgym

ROOT = Path(__file__).resolve().parents[1]
SCREENSHOTS = Path(os.environ.get("FASTGYM_SCREENSHOTS", ROOT / "results" / "docs-screenshots"))
pytestmark = pytest.mark.slow


def mkdocs_build(config: Path, site: Path, timeout: float = 900) -> subprocess.CompletedProcess:
    env = dict(os.environ, MPLBACKEND="Agg", SDL_VIDEODRIVER="dummy", SDL_AUDIODRIVER="dummy", NO_MKDOCS_2_WARNING="1")
    env["DISABLE_MKDOCS_2_WARNING"] = "true"
    return subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--config-file", str(config), "--site-dir", str(site)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )


@pytest.fixture(scope="session")
def site(tmp_path_factory) -> Path:
    """The whole site, built once for the session exactly as scripts/docs builds it (or, with
    ``FASTGYM_DOCS_SITE`` naming a folder that ``scripts/docs --site-dir`` just built, that)."""
    prebuilt = os.environ.get("FASTGYM_DOCS_SITE")
    if prebuilt and (Path(prebuilt) / "index.html").is_file():
        return Path(prebuilt)
    out = tmp_path_factory.mktemp("site")
    result = mkdocs_build(ROOT / "mkdocs.yml", out)
    assert result.returncode == 0, f"mkdocs build --strict failed:\n{result.stderr[-4000:]}"
    return out


def fastgym_ids() -> list[str]:
    return sorted(i for i, s in fastgym.registry.items() if str(s.entry_point).startswith("fastgym.envs."))


# -- the build ------------------------------------------------------------------------------


def test_every_env_and_api_page_is_built(site):
    ids = fastgym_ids()
    assert "Blackjack-v1" in ids and "CartPole-v1" in ids
    for env_id in ids:
        page = (site / "envs" / env_id / "index.html").read_text()
        assert "<h1" in page and env_id in page
        assert "Exactness" in page
        doc_line = fastgym.registry[env_id].entry_point  # the page names the class it documents
        assert doc_line.split(":")[1] in page
    for name in ("make", "make_vec", "legacy", "mc", "td", "dp", "plot", "video", "experiment", "wrappers", "errors"):
        assert (site / "api" / name / "index.html").is_file(), name
    mc_page = (site / "api" / "mc" / "index.html").read_text()
    # mkdocstrings rendered the functions with their anchors, not a bare ::: line
    assert 'id="fastgym.mc.every_visit_mc_control"' in mc_page
    assert ":::" not in mc_page
    errors_page = (site / "api" / "errors" / "index.html").read_text()
    assert 'id="fastgym.error.InvalidAction"' in errors_page


def test_env_pages_carry_their_docstring_and_differential_tests(site):
    page = (site / "envs" / "Blackjack-v1" / "index.html").read_text()
    doc = fastgym.envs.toy_text.blackjack.BlackjackEnv.__doc__
    first = doc.strip().splitlines()[0].strip()
    assert first.split(":")[0] in page
    assert "tests/envs/test_blackjack.py::test_trajectories_equal_gymnasiums" in page
    assert "Version History" in page


def test_gifs_are_animated_episodes_drawn_at_build_time(site):
    from PIL import Image

    for env_id in ("CartPole-v1", "Blackjack-v1", "FrozenLake-v1", "MountainCar-v0"):
        gif = site / "envs" / f"{env_id}.gif"
        with Image.open(gif) as im:
            assert im.format == "GIF"
            assert im.n_frames > 1, env_id
            frame_size = im.size
        env = fastgym.make(env_id, render_mode="rgb_array")
        env.reset(seed=0)
        h, w, _ = env.render().shape
        assert frame_size == (w, h), env_id
    assert not list((ROOT / "docs").rglob("*.gif")), "GIFs are made at build time, not committed"


def test_lecture_and_examples_are_executed_with_figures(site):
    lecture = (site / "lecture" / "index.html").read_text()
    assert "identical Q: True" in lecture  # the notebook's output, so it ran
    assert len(re.findall(r"<img [^>]*src=\"[^\"]+\.png\"", lecture)) >= 3
    examples = sorted((ROOT / "examples" / "sutton_barto").glob("*.py"))
    assert examples
    for script in examples:
        page = (site / "examples" / script.stem / "index.html").read_text()
        assert "This build" in page and "<img" in page, script.name
        for img in re.findall(r"<img [^>]*src=\"([^\"]+\.png)\"", page):
            assert (site / "examples" / script.stem / img).resolve().is_file(), img
    bench = (site / "benchmarks" / "index.html").read_text()
    assert "vector.png" in bench


def test_getting_started_follows_the_readme_and_the_lecture_imports(site):
    page = re.sub(r"<[^>]+>", "", (site / "getting-started" / "index.html").read_text())  # the text, unhighlighted
    assert "bash scripts/test" in page and "pip install" in page
    assert "import fastgym.legacy as gym" in page
    assert "every_visit_mc_control" in page


def strict_probe(tmp_path: Path, page: str) -> subprocess.CompletedProcess:
    """The site's own mkdocs.yml, with a one-page docs folder instead of the generated one."""
    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
    docs = tmp_path / "docs"
    docs.mkdir(parents=True)
    (docs / "index.md").write_text(page)
    (docs / "SUMMARY.md").write_text("- [Home](index.md)\n")
    (docs / "gen.py").write_text("")
    config["docs_dir"] = str(docs)
    config["plugins"] = [
        {"gen-files": {"scripts": [str(docs / "gen.py")]}} if isinstance(p, dict) and "gen-files" in p else p
        for p in config["plugins"]
    ]
    ext = config["plugins"][-1]["mkdocstrings"]["handlers"]["python"]["options"]["extensions"]
    ext[:] = [str(ROOT / e) for e in ext]
    config["plugins"][-1]["mkdocstrings"]["handlers"]["python"]["paths"] = [str(ROOT / "python")]
    path = tmp_path / "mkdocs.yml"
    path.write_text(yaml.safe_dump(config))
    return mkdocs_build(path, tmp_path / "site", timeout=300)


def test_strict_mode_fails_on_a_broken_link_or_cross_reference(tmp_path):
    good = strict_probe(
        tmp_path / "good",
        "# Probe\n\n[mc](#probe) and [every_visit_mc_control][fastgym.mc.every_visit_mc_control]\n\n::: fastgym.mc.every_visit_mc_control\n",
    )
    assert good.returncode == 0, good.stderr[-3000:]
    # One build for both faults: strict mode reports every warning of the build before it
    # aborts, so each must be named (a check that lets either pass leaves its name out).
    broken = strict_probe(
        tmp_path / "broken", "# Probe\n\n[gone](missing-page.md)\n\n[gone][fastgym.mc.no_such_function]\n"
    )
    assert broken.returncode != 0, broken.stderr[-3000:]
    assert "missing-page.md" in broken.stderr and "fastgym.mc.no_such_function" in broken.stderr, broken.stderr[-3000:]


# -- in a real browser -------------------------------------------------------------------------


def browser_paths() -> tuple[str, str]:
    missing = [b for b in ("chromium", "chromedriver") if shutil.which(b) is None]
    if missing:
        result = subprocess.run(["bash", str(ROOT / "scripts" / "browser")], capture_output=True, text=True)
        missing = [b for b in ("chromium", "chromedriver") if shutil.which(b) is None]
        if missing:
            reason = f"{' and '.join(missing)} could not be installed: {result.stderr.strip()[-500:]}"
            if os.environ.get("CI") == "true":
                pytest.fail(reason)
            pytest.skip(reason)
    return shutil.which("chromium"), shutil.which("chromedriver")


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format, *args):  # noqa: A002 (the base class's name)
        pass


@pytest.fixture(scope="module")
def server(site):
    """``site`` served on the loopback address; yields its base URL."""
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_QuietHandler, directory=str(site)))
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{httpd.server_address[1]}"
    finally:
        httpd.shutdown()
        httpd.server_close()
        thread.join(timeout=10)


@pytest.fixture(scope="module")
def browser():
    chromium, chromedriver = browser_paths()
    webdriver = pytest.importorskip("selenium.webdriver")
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for arg in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1280,1000"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"performance": "ALL", "browser": "ALL"})
    driver = webdriver.Chrome(service=Service(executable_path=chromedriver), options=options)
    driver.set_page_load_timeout(300)
    try:
        yield driver
    finally:
        driver.quit()


def failed_requests(driver) -> list[str]:
    """Requests of the pages loaded since the last call that failed or got an error status."""
    failures = []
    for entry in driver.get_log("performance"):
        message = json.loads(entry["message"])["message"]
        params = message.get("params", {})
        if message["method"] == "Network.loadingFailed" and not params.get("canceled"):
            failures.append(f"{params.get('errorText')} ({params.get('requestId')})")
        elif message["method"] == "Network.responseReceived" and params["response"]["status"] >= 400:
            failures.append(f"{params['response']['status']} {params['response']['url']}")
    return failures


def open_page(driver, url: str, name: str):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support import expected_conditions
    from selenium.webdriver.support.ui import WebDriverWait

    driver.get(url)
    WebDriverWait(driver, 300).until(lambda d: d.execute_script("return document.readyState") == "complete")
    heading = WebDriverWait(driver, 120).until(
        expected_conditions.presence_of_element_located((By.CSS_SELECTOR, "article h1"))
    )
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    shot = SCREENSHOTS / f"{name}.png"
    assert driver.save_screenshot(str(shot)) and shot.stat().st_size > 1000
    return heading.text.replace("¶", "").strip()


def test_home_env_and_api_pages_in_chromium(server, browser):
    from selenium.webdriver.common.by import By

    browser.get_log("performance")  # start from a clean log
    assert open_page(browser, f"{server}/", "home") == "fastgym"
    assert browser.title == "fastgym"

    assert open_page(browser, f"{server}/envs/CartPole-v1/", "env-CartPole-v1") == "CartPole-v1"
    assert browser.title == "CartPole-v1 - fastgym"
    gif = browser.find_element(By.CSS_SELECTOR, "article img[src$='CartPole-v1.gif']")
    loaded = browser.execute_script("return arguments[0].complete && arguments[0].naturalWidth", gif)
    assert loaded and loaded > 0, "the env's GIF did not load"

    assert open_page(browser, f"{server}/api/mc/", "api-mc") == "mc (Monte Carlo)"
    assert browser.title == "mc (Monte Carlo) - fastgym"
    assert browser.find_elements(By.ID, "fastgym.mc.every_visit_mc_control")

    assert failed_requests(browser) == []


def test_search_finds_every_visit_mc_control(server, browser):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    browser.get_log("performance")
    open_page(browser, f"{server}/", "search-before")
    box = browser.find_element(By.CSS_SELECTOR, "input.md-search__input")
    WebDriverWait(browser, 120).until(lambda d: box.is_displayed())
    box.click()
    box.send_keys("every_visit_mc_control")

    def hits(driver):
        items = driver.find_elements(By.CSS_SELECTOR, ".md-search-result__item a")
        return [a for a in items if "every_visit_mc_control" in a.text] or False

    found = WebDriverWait(browser, 300).until(hits)
    assert any("/api/mc/" in a.get_attribute("href") for a in found)
    browser.save_screenshot(str(SCREENSHOTS / "search.png"))
    assert failed_requests(browser) == []

"""The documentation site (mkdocs.yml, docs/) builds with warnings as errors.

``mkdocs build --strict`` into a temporary folder runs the site's generators
(``docs/_gen/hooks.py``): the command references from click, the configuration reference from
the pydantic schema, the convergence figures, the examples (a block that raises fails the
build) and the checks that every command has its page and every cited test exists. It needs
the ``docs`` extra (``pip install -e ".[docs]"``); without it the test is skipped with the
reason, except under ``CI=true`` (``.ci/run`` installs the extra), where it fails.

The site works offline: nothing in mkdocs.yml or in the built pages is fetched from another
host, the math is typeset by the KaTeX bundled in docs/vendor/katex/ (every formula checked
under node.js where there is one, and in headless chromium that can reach no host but the
local server: skipped without a browser, failed under ``CI=true`` as in
test_report_browser.py).
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

#: the fast lane (pytest -m "not slow") leaves these out: the site is built (mkdocs) and read in a browser
pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[1]
IN_CI = os.environ.get("CI", "").strip().lower() in ("1", "true", "yes")
NEEDED = {"mkdocs": "mkdocs", "material": "mkdocs-material",
          "mkdocstrings_handlers.python": "mkdocstrings-python"}


def _missing() -> list[str]:
    out = []
    for module, package in NEEDED.items():
        try:
            found = importlib.util.find_spec(module) is not None
        except ModuleNotFoundError:  # the parent package of a dotted name is missing
            found = False
        if not found:
            out.append(package)
    return out


def test_every_command_has_a_page_in_the_nav():
    """Without mkdocs: each ``flexwing`` command has docs/cli/NAME.md, listed in the nav."""
    from flexwing.cli import main

    nav = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    for name in main.commands:
        assert (ROOT / "docs" / "cli" / f"{name}.md").is_file(), name
        assert f"cli/{name}.md" in nav, name
        assert f"<!-- flexwing: cli {name} -->" in (ROOT / "docs" / "cli" / f"{name}.md").read_text()


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    missing = _missing()
    if missing:
        message = (f"the docs extra is not installed ({', '.join(missing)} missing): "
                   "pip install -e \".[docs]\" to build the site")
        if IN_CI:
            pytest.fail(message + " (CI=true: .ci/run installs it, the site must build)",
                        pytrace=False)
        pytest.skip(message)
    out = tmp_path_factory.mktemp("site") / "site"
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    start = time.perf_counter()
    res = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=900,
    )
    seconds = time.perf_counter() - start
    assert res.returncode == 0, (
        f"mkdocs build --strict failed ({seconds:.0f} s):\n{res.stdout[-4000:]}\n"
        f"{res.stderr[-12000:]}")
    return out


def _text(path: Path) -> str:
    return path.read_text(encoding="utf-8")


def test_site_builds_strict(site):
    for page in ("index.html", "getting-started/index.html", "configuration/index.html",
                 "physics/index.html", "validation/index.html", "api/index.html",
                 "reproduction/index.html", "findings/index.html", "sweeps/index.html",
                 "force-model/index.html"):
        assert (site / page).is_file(), page


def test_command_pages_carry_clicks_options(site):
    from flexwing.cli import main

    for name, cmd in main.commands.items():
        page = _text(site / "cli" / name / "index.html")
        for param in cmd.params:
            for opt in getattr(param, "opts", []):
                if opt.startswith("-"):
                    assert opt in page, (name, opt)


def test_configuration_reference_has_every_key(site):
    from pydantic import BaseModel

    from flexwing import Config

    page = _text(site / "configuration" / "index.html")
    for section, field in Config.model_fields.items():
        default = field.get_default(call_default_factory=True)
        if isinstance(default, BaseModel):
            for key in type(default).model_fields:
                assert f"<code>{key}</code>" in page, (section, key)
    for key in ("[[point_masses]]", "[damping]", "[gravity]", "[[flapping.terms]]",
                'kind = "harmonic"', 'kind = "table"', "rotary_inertia"):
        assert key in page, key


def test_generated_figures_and_executed_examples(site):
    for name in ("modal-convergence", "elastica-convergence", "tip-mass-convergence",
                 "integrator-orders"):
        svg = site / "generated" / f"{name}.svg"
        assert svg.stat().st_size > 5000, name
        assert f"generated/{name}.svg" in _text(site / "validation" / "index.html")
    for page in ("examples/python-api", "examples/configuration-files"):
        html = _text(site / page / "index.html")
        assert html.count(">output<") >= 3, page  # the outputs of the blocks are shown
    api = _text(site / "api" / "wing" / "index.html")
    assert "WingModel" in api and re.search(r"inner_length", api)


def test_index_gives_the_version_and_leads_with_a_designers_tasks(site):
    """The home page says which version it documents (no directive left as an invisible
    comment anywhere), starts with the designer's tasks, each with the output of its command
    run at build time, and calls the inner wing neither massless nor weightless; no page
    has a table with an empty header cell."""
    import flexwing

    html = _text(site / "index.html")
    assert f"This is the documentation of flexwing {flexwing.__version__}." in re.sub(
        r"\s+", " ", re.sub(r"<[^>]+>", "", html))
    headings = re.findall(r"<h([23]) id=\"([^\"]+)\"", html)
    assert headings[0] == ("2", "what-a-designer-does"), headings
    tasks = [h for level, h in headings if level == "3"]
    assert len(tasks) == 5, tasks
    for task, word in zip(tasks, ("air", "damp", "tip-mass", "crf", "sweep")):
        assert word in task, (task, word)
    for key in ("mean_thrust", "propulsive_efficiency", "energy_dissipated", "f1 = 4.1",
                "final_tip_amplitude", "6 ok, 0 failed", "largest"):
        assert key in html, key
    assert "massless" not in html
    for page in site.rglob("*.html"):
        text = _text(page)
        assert "<!-- flexwing:" not in text, page.relative_to(site)
        assert not re.search(r"<th[^>]*>\s*</th>", text), page.relative_to(site)


# --- the site works offline -------------------------------------------------------------------

KATEX = ROOT / "docs" / "vendor" / "katex"
REMOTE = re.compile(r"^(?:[a-z][a-z0-9+.-]*:)?//", re.I)  # http://, https://, //host, ...
# what a page makes the browser fetch by itself: scripts, styles, fonts, images, frames (a
# <link> but rel="canonical" or "alternate", which name a page and fetch nothing)
FETCHED = re.compile(r"<(?:script|img|iframe|source|audio|video|embed)\b[^>]*?\bsrc=[\"']([^\"']+)"
                     r"|<link\b(?![^>]*\brel=[\"'](?:canonical|alternate))[^>]*?\bhref=[\"']"
                     r"([^\"']+)", re.I)
CSS_URL = re.compile(r"url\(\s*[\"']?([^\"')]+)[\"']?\s*\)|@import\s+[\"']([^\"']+)", re.I)


def _mkdocs_yml() -> dict:
    import yaml  # a dependency of mkdocs and of dask (the test extra)

    return yaml.safe_load((ROOT / "mkdocs.yml").read_text(encoding="utf-8"))


def test_mkdocs_yml_loads_no_script_or_style_from_the_network():
    """Without mkdocs: every extra script and style sheet is a file of docs/, the math renderer
    is the bundled KaTeX (its licence beside it) and the theme does not fetch Google Fonts."""
    config = _mkdocs_yml()
    assert config["theme"].get("font") is False, "theme: font: false (no Google Fonts)"
    assets = [a if isinstance(a, str) else a["path"]
              for key in ("extra_javascript", "extra_css") for a in config.get(key, [])]
    remote = [a for a in assets if REMOTE.match(a)]
    assert not remote, f"mkdocs.yml loads these from the network: {remote}"
    for asset in assets:
        assert (ROOT / "docs" / asset).is_file(), asset
    for name in ("katex.min.js", "katex.min.css"):
        assert f"vendor/katex/{name}" in assets, name
    assert "MIT License" in (KATEX / "LICENSE").read_text(encoding="utf-8")


def test_site_loads_nothing_from_the_network(site):
    """Every page of the built site fetches its scripts, styles, fonts and images from the
    site itself; the bundled KaTeX and every font its style sheet names are in the site."""
    pages = sorted(site.rglob("*.html"))
    assert len(pages) > 30
    for page in pages:
        html = _text(page)
        for m in FETCHED.finditer(html):
            url = m.group(1) or m.group(2)
            assert not REMOTE.match(url), (page.relative_to(site), m.group(0))
        assert 'class="mermaid"' not in html  # Material would fetch mermaid from unpkg
        if 'class="arithmatex"' in html:
            for name in ("vendor/katex/katex.min.js", "javascripts/katex.js",
                         "vendor/katex/katex.min.css"):
                assert name in html, (page.relative_to(site), name)
    css = site / "vendor" / "katex" / "katex.min.css"
    fonts = [m.group(1) for m in CSS_URL.finditer(_text(css)) if m.group(1)]
    assert len(fonts) == 20, fonts
    for font in fonts:
        assert not REMOTE.match(font) and (css.parent / font).is_file(), font
    for name in ("katex.min.js", "LICENSE"):
        assert (site / "vendor" / "katex" / name).is_file(), name
    for sheet in site.rglob("*.css"):  # no @import or url() of another host anywhere
        for m in CSS_URL.finditer(_text(sheet)):
            url = m.group(1) or m.group(2)
            assert not REMOTE.match(url), (sheet, url)


def _formulas(site: Path) -> list[tuple[str, str, bool]]:
    """(page, TeX, display) of every formula that pymdownx.arithmatex left in the site."""
    import html as htmllib

    out = []
    for page in sorted(site.rglob("*.html")):
        for m in re.finditer(r'<(span|div) class="arithmatex">(.*?)</\1>', _text(page), re.S):
            tex = htmllib.unescape(m.group(2)).strip()
            display = tex.startswith("\\[")
            assert tex[:2] in ("\\(", "\\[") and tex[-2:] in ("\\)", "\\]"), tex
            out.append((str(page.relative_to(site)), tex[2:-2], display))
    return out


def test_every_formula_renders_with_the_bundled_katex(site):
    """Every formula of every page is typeset by the bundled katex.min.js with errors raised
    (an unsupported command, a missing brace) and strict LaTeX checks reported (node.js runs
    it; without node the test is skipped: the browser test below checks the same pages)."""
    import json
    import shutil

    node = shutil.which("node") or shutil.which("nodejs")
    if node is None:
        pytest.skip("no node.js to run the bundled KaTeX (the browser test checks the pages)")
    formulas = _formulas(site)
    assert len(formulas) >= 90  # the physics page's
    script = r"""
const katex = require(process.argv[1]);
const problems = [];
for (const [page, tex, display] of JSON.parse(require("fs").readFileSync(0, "utf8"))) {
  try {
    katex.renderToString(tex, {displayMode: display, throwOnError: true,
      strict: (code, msg) => { problems.push(`${page}: ${tex}: strict ${code}: ${msg}`); return "ignore"; }});
  } catch (e) { problems.push(`${page}: ${tex}: ${e.message}`); }
}
console.log(JSON.stringify(problems));
"""
    res = subprocess.run([node, "-e", script, str(KATEX / "katex.min.js")],
                         input=json.dumps(formulas), capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    problems = json.loads(res.stdout)
    assert not problems, "\n".join(problems)


@pytest.fixture(scope="module")
def offline_browser():
    """Headless chromium (as in test_report_browser.py) that can reach 127.0.0.1 only."""
    browsers = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
    missing = []
    try:
        import selenium  # noqa: F401
    except ImportError:
        missing.append("the selenium package (pip install -e '.[test]')")
    import shutil

    browser = next((p for p in map(shutil.which, browsers) if p), None)
    driver = shutil.which("chromedriver")
    if browser is None:
        missing.append("a chromium binary (Debian: apt-get install chromium)")
    if driver is None:
        missing.append("chromedriver (Debian: apt-get install chromium-driver)")
    if missing:
        message = "no headless browser for the docs' math: missing " + "; ".join(missing)
        if IN_CI:
            pytest.fail(message + " (CI=true: this test must run in CI, not be skipped)",
                        pytrace=False)
        pytest.skip(message)
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    options = Options()
    options.binary_location = browser
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--window-size=1280,900", "--force-device-scale-factor=1", "--no-first-run",
                "--disable-extensions", "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    chrome = webdriver.Chrome(service=Service(executable_path=driver), options=options)
    yield chrome
    chrome.quit()


@pytest.fixture(scope="module")
def served(site):
    """The built site over HTTP on 127.0.0.1 (as ``mkdocs serve`` or any static server)."""
    import functools
    import http.server
    import threading

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):  # no line per request on stderr
            pass

    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(Quiet, directory=str(site)))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}/"
    server.shutdown()
    server.server_close()


def test_math_typesets_offline_in_a_browser(site, served, offline_browser):
    """Each page with math, in headless chromium that can reach no host but the local server:
    every formula is typeset by KaTeX (none left as TeX, none in KaTeX's red error form), its
    fonts are loaded, nothing came from another host and the console has no error."""
    from selenium.webdriver.support.ui import WebDriverWait

    pages = sorted({page for page, _, _ in _formulas(site)})
    assert "physics/index.html" in pages
    for page in pages:
        expected = sum(1 for p, _, _ in _formulas(site) if p == page)
        offline_browser.get(served + page)
        WebDriverWait(offline_browser, 30).until(lambda d: d.execute_script(
            "return document.readyState === 'complete' && "
            "document.querySelectorAll('.arithmatex:not([data-katex])').length === 0"),
            message=f"{page}: formulas left untypeset (docs/javascripts/katex.js marks each)")
        state = offline_browser.execute_async_script("""
            const done = arguments[arguments.length - 1];
            document.fonts.ready.then(() => done({
              math: document.querySelectorAll('.arithmatex').length,
              typeset: document.querySelectorAll('.arithmatex[data-katex="ok"] > .katex, '
                                                 + '.arithmatex[data-katex="ok"] > .katex-display')
                               .length,
              errors: Array.from(document.querySelectorAll('.arithmatex[data-katex="error"]'))
                           .map(e => e.title),
              loaded_fonts: Array.from(document.fonts).filter(f => f.status === 'loaded')
                                 .map(f => f.family),
              resources: performance.getEntriesByType('resource').map(r => r.name)}));
        """)
        assert not state["errors"], (page, state["errors"])
        assert state["math"] == state["typeset"] == expected, (page, state["math"],
                                                               state["typeset"], expected)
        assert {"KaTeX_Main", "KaTeX_Math"} <= set(state["loaded_fonts"]), (page, state)
        foreign = [r for r in state["resources"] if not r.startswith(served)]
        assert not foreign, (page, foreign)
        severe = [e for e in offline_browser.get_log("browser") if e.get("level") == "SEVERE"]
        assert not severe, (page, severe)


def test_readme_test_command_installs_the_docs_extra_and_ci_runs_it_verbatim():
    """The README's test command installs the docs extra (so this file's tests run, not skip),
    and .ci/run's last command is that line, character for character."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Two commands", 1)[1].split("\n## ", 1)[0]
    commands = re.findall(r"```bash\n(.*?)\n```", section, re.S)
    (test_command,) = [c for c in commands if "pytest" in c]
    assert '".[test,docs]"' in test_command, test_command
    ci = [line for line in (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
          if line.strip() and not line.lstrip().startswith("#")]
    assert ci[-1] == test_command


def test_design_map_figure_is_drawn_for_the_page_width():
    """docs/figures/aero_maps.png (benchmarks/aero_maps.py) is shown in a column of about
    690 px: drawn at most twice that wide (2 x 2 panels, 11 pt ticks), its labels stay at
    12 px or more; the four panels in a row of 2231 px were shrunk to 6 px text."""
    import struct

    head = (ROOT / "docs" / "figures" / "aero_maps.png").read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", head[16:24])
    assert width <= 1400 and height >= 0.7 * width, (width, height)

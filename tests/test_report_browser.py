"""``report.html`` in a real headless browser: Debian's ``chromium`` driven by selenium through
Debian's ``chromium-driver`` (``apt-get install chromium chromium-driver``; ``.ci/run`` installs
them where missing). Selenium is pointed at both binaries, so it never downloads a browser.

A small report (Model 1, published stiffness, 1.6 s) is loaded from disk: the browser must log
no severe console error, every image must have loaded, the verdict must come first with the
paper's numbers in its table, and nothing may stick out sideways. Screenshots and the report
are kept as CI artefacts in ``reproduction/browser-test/`` (ignored by git; another folder with
``FLEXWING_ARTIFACTS=DIR``).

Without a browser the test is skipped with the reason, except under ``CI=true``, where it fails.
"""

from __future__ import annotations

import base64
import os
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from flexwing.cli import main

#: the fast lane (pytest -m "not slow") leaves these out: a headless browser loads the report
pytestmark = pytest.mark.slow
IN_CI = os.environ.get("CI", "").strip().lower() in ("1", "true", "yes")
ARTIFACTS = Path(os.environ.get("FLEXWING_ARTIFACTS")
                 or Path(__file__).resolve().parents[1] / "reproduction" / "browser-test")
BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
WIDTH = 1280


def _find_browser() -> tuple[tuple[str, str] | None, str]:
    """((browser, driver) paths, "") or (None, why not)."""
    missing = []
    try:
        import selenium  # noqa: F401
    except ImportError:
        missing.append("the selenium package (pip install -e '.[test]')")
    browser = next((p for p in map(shutil.which, BROWSERS) if p), None)
    if browser is None:
        missing.append("a chromium binary (Debian: apt-get install chromium)")
    driver = shutil.which("chromedriver")
    if driver is None:
        missing.append("chromedriver (Debian: apt-get install chromium-driver)")
    if missing:
        return None, "missing " + "; ".join(missing)
    return (browser, driver), ""


@pytest.fixture(scope="module")
def browser():
    paths, why = _find_browser()
    if paths is None:
        message = f"no headless browser for the report test: {why}"
        if IN_CI:
            pytest.fail(message + " (CI=true: this test must run in CI, not be skipped)",
                        pytrace=False)
        pytest.skip(message)
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    options = Options()
    options.binary_location = paths[0]
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--hide-scrollbars", f"--window-size={WIDTH},900", "--force-device-scale-factor=1",
                "--disable-extensions", "--no-first-run"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(executable_path=paths[1]), options=options)
    yield driver
    driver.quit()


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("browser") / "reproduction"
    result = CliRunner().invoke(main, ["reproduce", "--out", str(out), "--models", "1",
                                       "--variant", "published", "--t-end", "1.6", "--no-runs",
                                       "-q"])
    assert result.exit_code == 0, result.output
    return out / "report.html"


def _screenshot(driver, path: Path) -> None:
    """The whole page, not only the window: the viewport is made as tall as the page first
    (Chrome DevTools Protocol), so that every image is painted."""
    height = driver.execute_cdp_cmd("Page.getLayoutMetrics", {})["cssContentSize"]["height"]
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", {
        "width": WIDTH, "height": int(height) + 1, "deviceScaleFactor": 1, "mobile": False})
    shot = driver.execute_cdp_cmd("Page.captureScreenshot", {"format": "png",
                                                             "captureBeyondViewport": True})
    driver.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})
    path.write_bytes(base64.b64decode(shot["data"]))


def test_report_in_headless_chromium(browser, report):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    shutil.copy(report, ARTIFACTS / "report.html")
    browser.get(report.as_uri())
    WebDriverWait(browser, 30).until(lambda d: d.execute_script(
        "return document.readyState === 'complete' && "
        "Array.from(document.images).every(i => i.complete)"))

    _screenshot(browser, ARTIFACTS / "report.png")  # as a reader first sees it
    browser.execute_script("document.querySelectorAll('details').forEach(d => d.open = true)")
    _screenshot(browser, ARTIFACTS / "report-details-open.png")

    severe = [e for e in browser.get_log("browser") if e.get("level") == "SEVERE"]
    assert not severe, severe

    images = browser.execute_script(
        "return Array.from(document.images).map(i => [i.alt, i.complete, i.naturalWidth])")
    assert len(images) >= 3, images  # Figs. 3, 4 and 6 of Model 1
    broken = [alt for alt, complete, width in images if not (complete and width > 0)]
    assert not broken, f"images that did not load: {broken}"

    # the verdict comes first, then the figures, then the folded details
    sections = [s.get_attribute("id") for s in browser.find_elements(By.CSS_SELECTOR, "section")]
    assert sections == ["verdict", "figures", "details"], sections
    headline = browser.find_element(By.CSS_SELECTOR, "#verdict table.headline").text
    for printed in ("0.804", "5.222", "32.728", "91.650", "0.760"):
        assert printed in headline, printed
    assert "✓ agrees" in headline
    assert browser.find_elements(By.CSS_SELECTOR, "#details details")

    overflow = browser.execute_script(
        "return document.documentElement.scrollWidth - document.documentElement.clientWidth")
    assert overflow <= 0, f"the page is {overflow} px wider than the window"
    assert (ARTIFACTS / "report.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

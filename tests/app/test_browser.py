"""The dashboard in a real browser: headless Chromium (Debian's chromium + chromium-driver) via
selenium, against a real uvicorn server.

Skipped, with the reason, where chromium or chromedriver is missing; install them with
``apt-get install -y chromium chromium-driver`` (.ci/run does).
"""

import os
import shutil
import time
from pathlib import Path

import pytest

from .server_process import uvicorn_server

pytestmark = pytest.mark.server

CHROMIUM = next((p for p in ("/usr/bin/chromium", shutil.which("chromium") or "") if p and Path(p).is_file()), None)
CHROMEDRIVER = next((p for p in ("/usr/bin/chromedriver", shutil.which("chromedriver") or "")
                     if p and Path(p).is_file()), None)
MISSING = [name for name, path in (("chromium", CHROMIUM), ("chromedriver", CHROMEDRIVER)) if path is None]
if MISSING:
    pytest.skip(
        f"the browser test needs Debian's chromium and chromium-driver; missing {', '.join(MISSING)} "
        "(apt-get install -y chromium chromium-driver)",
        allow_module_level=True,
    )

webdriver = pytest.importorskip("selenium.webdriver",
                                reason="selenium is a test extra: pip install -r requirements-test.lock")
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.support.ui import WebDriverWait  # noqa: E402

FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-extensions", "--hide-scrollbars", "--force-device-scale-factor=1")
WAIT_S = 60

LAGRANGE = ("100", "200", "250")
PITCH_UNSTABLE = ("200", "100", "250")  # Ix > Iy: Kz < 0


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with uvicorn_server(tmp_path_factory.mktemp("browser-server"), compute_threads=2) as running:
        yield running.base


OFFLINE_FLAG = "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1"
"""Every host name but the loopback address fails to resolve: a machine without internet."""


@pytest.fixture
def browser(tmp_path):
    yield from _chrome(tmp_path, FLAGS)


@pytest.fixture
def offline_browser(tmp_path):
    yield from _chrome(tmp_path, (*FLAGS, OFFLINE_FLAG))


def _chrome(tmp_path, flags):
    os.environ.setdefault("SE_OFFLINE", "true")  # never let selenium fetch a driver or a browser
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in flags:
        options.add_argument(flag)
    options.add_argument(f"--user-data-dir={tmp_path / 'chromium-profile'}")
    options.add_argument("--window-size=1280,2000")
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    service = webdriver.ChromeService(executable_path=CHROMEDRIVER, log_output=str(tmp_path / "chromedriver.log"))
    driver = webdriver.Chrome(options=options, service=service)
    driver.set_page_load_timeout(WAIT_S)
    try:
        yield driver
    finally:
        driver.quit()


def _wait_ready(driver):
    WebDriverWait(driver, WAIT_S).until(lambda d: d.execute_script("return document.body.dataset.state") == "ready")


def _text(driver, element_id):
    return driver.find_element(By.ID, element_id).get_attribute("textContent").strip()


def _fill(driver, values):
    for element_id, value in values.items():
        box = driver.find_element(By.ID, element_id)
        box.clear()
        box.send_keys(value)


def _analyse(driver):
    """Press Analyse and wait until the page has shown every answer (or an error)."""
    driver.execute_script("document.body.dataset.state = 'clicked'")
    driver.find_element(By.ID, "analyse").click()
    WebDriverWait(driver, WAIT_S).until(lambda d: d.execute_script("return document.body.dataset.state") == "done")


def _picture_size(driver, element_id):
    return driver.execute_script(
        "const i = document.getElementById(arguments[0]);"
        "return i.complete && i.dataset.loaded === 'true' ? [i.naturalWidth, i.naturalHeight] : null;",
        element_id,
    )


def _design(driver, moments, label):
    _fill(driver, {"ix": moments[0], "iy": moments[1], "iz": moments[2], "label": label,
                   "altitude": "500", "ax": "5", "ay": "5", "az": "5", "orbits": "3", "samples": "601"})
    _analyse(driver)
    assert not driver.find_element(By.ID, "error").is_displayed(), _text(driver, "error")


def test_dashboard_shows_verdicts_and_pictures(server, browser, tmp_path):
    t0 = time.monotonic()
    browser.get(server + "/")
    _wait_ready(browser)
    assert "gg-attitude" in browser.title
    assert browser.find_element(By.LINK_TEXT, "API docs (/docs)").get_attribute("href") == server + "/docs"

    # a Lagrange design: stable, region 1
    _design(browser, LAGRANGE, "Lagrange")
    assert _text(browser, "verdict") == "stable"
    assert _text(browser, "region") == "1: Lagrange"
    assert _text(browser, "verdict-pitch") == "stable" and _text(browser, "verdict-roll-yaw") == "stable"
    rows = browser.find_elements(By.CSS_SELECTOR, "#modes tbody tr")
    assert [r.find_elements(By.TAG_NAME, "td")[0].text for r in rows] == ["pitch", "roll_yaw_fast", "roll_yaw_slow"]
    assert rows[0].find_elements(By.TAG_NAME, "td")[2].text == "5182.3"  # pitch period (s), as in the README
    assert len(browser.find_elements(By.CSS_SELECTOR, "#eigenvalues li")) == 6
    assert _picture_size(browser, "diagram") == [600, 600]  # the SVG states its size in px
    assert _picture_size(browser, "time-history") == [600, 450]
    browser.save_screenshot(str(tmp_path / "dashboard-lagrange.png"))

    # a pitch-unstable design (Ix > Iy): unstable, region 6
    _design(browser, PITCH_UNSTABLE, "pitch unstable")
    assert _text(browser, "verdict") == "unstable"
    assert _text(browser, "verdict-pitch") == "unstable" and _text(browser, "verdict-roll-yaw") == "stable"
    assert _text(browser, "region") == "6: pitch unstable (Kx > Ky > 0)"
    assert "pitch (Kz > 0)" in _text(browser, "failed")
    assert _picture_size(browser, "diagram") == [600, 600]
    assert _picture_size(browser, "time-history") == [600, 450]
    shot = tmp_path / "dashboard-pitch-unstable.png"
    browser.save_screenshot(str(shot))
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    # the API refuses a body that cannot exist: the page shows its message
    _fill(browser, {"ix": "50", "iy": "100", "iz": "200"})
    _analyse(browser)
    error = browser.find_element(By.ID, "error")
    assert error.is_displayed()
    assert "Ix + Iy = 150 < Iz = 200" in error.text and "422" in error.text
    assert not browser.find_element(By.ID, "summary").is_displayed()
    browser.save_screenshot(str(tmp_path / "dashboard-error.png"))

    # the page talked to nothing but this server, and logged no errors
    urls = browser.execute_script("return performance.getEntriesByType('resource').map(e => e.name)")
    assert urls and all(u.startswith(server + "/") or u.startswith("blob:" + server + "/") for u in urls), urls
    severe = [e for e in browser.get_log("browser") if e["level"] == "SEVERE" and "status of 422" not in e["message"]]
    assert not severe, severe
    print(f"browser test {time.monotonic() - t0:.1f} s; screenshots in {tmp_path}")


def test_dashboard_fits_a_600_px_window(server, browser, tmp_path):
    browser.set_window_size(600, 3200)
    browser.get(server + "/")
    _wait_ready(browser)
    browser.find_element(By.ID, "mode-tensor").click()
    assert browser.find_element(By.ID, "j01").is_displayed() and not browser.find_element(By.ID, "ix").is_displayed()
    _fill(browser, {"j00": "100", "j01": "5", "j11": "200", "j22": "250", "label": "tensor"})
    assert browser.find_element(By.ID, "j10").get_attribute("value") == "5"  # the lower triangle mirrors
    _analyse(browser)
    assert not browser.find_element(By.ID, "error").is_displayed(), _text(browser, "error")
    assert _text(browser, "verdict") == "stable" and _text(browser, "region") == "1: Lagrange"
    assert _picture_size(browser, "diagram") == [600, 600]
    width = browser.execute_script("return [document.documentElement.scrollWidth, window.innerWidth]")
    assert width[0] <= width[1], f"the page scrolls sideways at 600 px: {width}"
    browser.save_screenshot(str(tmp_path / "dashboard-600px.png"))


def test_dashboard_sends_the_api_key_when_the_server_wants_one(browser, tmp_path):
    from app.settings import Settings

    if "api_keys" not in Settings.model_fields:
        pytest.skip("this server has no API keys (GG_API_KEYS)")
    with uvicorn_server(tmp_path, api_keys="s3cret-key", warm_up="false") as server:
        base = server.base
        browser.get(base + "/")  # the page itself is public; /v1 needs the key
        _wait_ready(browser)
        _fill(browser, {"orbits": "1", "samples": "101"})
        _analyse(browser)
        assert "needs an API key (HTTP 401" in browser.find_element(By.ID, "error").text
        browser.find_element(By.CSS_SELECTOR, "details.access summary").click()
        _fill(browser, {"api-key": "s3cret-key"})
        _analyse(browser)
        assert not browser.find_element(By.ID, "error").is_displayed(), _text(browser, "error")
        assert _text(browser, "verdict") == "stable"
        assert _picture_size(browser, "diagram") == [600, 600]
        assert _picture_size(browser, "time-history") == [600, 450]


def _only_loopback(driver, server):
    """Every resource the page loaded came from this server (or a blob/data URL it made).

    A URL the page's Content-Security-Policy refused (the console says so) never left the
    browser: ReDoc's footer asks cdn.redoc.ly for a logo, and /redoc's policy refuses it.
    """
    urls = driver.execute_script("return performance.getEntriesByType('resource').map(e => e.name)")
    refused = [e["message"] for e in driver.get_log("browser") if "violates the following Content Security" in
               e["message"] or "Refused to load" in e["message"]]
    outside = [u for u in urls if not u.startswith((server + "/", "blob:", "data:"))
               and not any(u in message for message in refused)]
    assert not outside, f"the page asked for resources outside {server}: {outside}"
    return urls


def test_api_docs_render_their_operations_without_internet(server, offline_browser, tmp_path):
    import httpx

    operations = sum(len(ops) for ops in httpx.get(server + "/openapi.json").json()["paths"].values())
    offline_browser.get(server + "/docs")
    WebDriverWait(offline_browser, WAIT_S).until(
        lambda d: len(d.find_elements(By.CSS_SELECTOR, ".opblock")) >= operations)
    summaries = [e.text for e in offline_browser.find_elements(By.CSS_SELECTOR, ".opblock-summary-path")]
    assert "/v1/stability" in summaries
    urls = _only_loopback(offline_browser, server)
    assert any(u.endswith("/docs-assets/swagger-ui-bundle.js") for u in urls), urls
    offline_browser.save_screenshot(str(tmp_path / "docs-offline.png"))

    offline_browser.get(server + "/redoc")
    WebDriverWait(offline_browser, WAIT_S).until(
        lambda d: d.execute_script("return document.body.innerText.includes('/v1/stability')"))
    _only_loopback(offline_browser, server)
    offline_browser.save_screenshot(str(tmp_path / "redoc-offline.png"))


def test_the_offline_browser_cannot_reach_the_internet(offline_browser):
    """The cut-off is real: a page on the internet does not load."""
    from selenium.common.exceptions import WebDriverException

    try:
        offline_browser.get("http://example.com/")
    except WebDriverException as exc:
        assert "ERR_NAME_NOT_RESOLVED" in str(exc)
    else:
        assert "example" not in offline_browser.title.lower(), offline_browser.title

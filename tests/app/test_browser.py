"""The dashboard in a real browser: headless Chromium (Debian's chromium + chromium-driver) via
selenium, against a real uvicorn server.

Skipped, with the reason, where chromium or chromedriver is missing; install them with
``apt-get install -y chromium chromium-driver`` (.ci/run does).
"""

import os
import shutil
import time
from pathlib import Path

import httpx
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
from selenium.webdriver.common.keys import Keys  # noqa: E402
from selenium.webdriver.support.ui import Select, WebDriverWait  # noqa: E402

FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-extensions", "--hide-scrollbars", "--force-device-scale-factor=1")
WAIT_S = 60

LAGRANGE = ("100", "200", "250")
PITCH_UNSTABLE = ("200", "100", "250")  # Ix > Iy: Kz < 0
DESIGN = {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0}}
"""The worked example the page opens on (presets.json "lagrange", 500 km Earth orbit)."""
SHOWN_RTOL = 5e-5
"""The page shows 5 significant digits: half a unit in the 5th digit is 5e-5 relative."""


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
    options.add_argument("--window-size=1280,1000")
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    service = webdriver.ChromeService(executable_path=CHROMEDRIVER, log_output=str(tmp_path / "chromedriver.log"))
    driver = webdriver.Chrome(options=options, service=service)
    driver.set_page_load_timeout(WAIT_S)
    (tmp_path / "downloads").mkdir(exist_ok=True)
    driver.execute_cdp_cmd("Browser.setDownloadBehavior",
                           {"behavior": "allow", "downloadPath": str(tmp_path / "downloads")})
    try:
        yield driver
    finally:
        driver.quit()


def _state(driver, name="state"):
    return driver.execute_script("return document.body.dataset[arguments[0]]", name)


def _wait_done(driver, name="state"):
    WebDriverWait(driver, WAIT_S).until(lambda d: _state(d, name) == "done")


def _open(driver, url):
    """Open the page and wait until it has shown its first answers (no button pressed)."""
    driver.get(url)
    _wait_done(driver)


def _text(driver, element_id):
    return driver.find_element(By.ID, element_id).get_attribute("textContent").strip()


def _fill(driver, values):
    for element_id, value in values.items():
        box = driver.find_element(By.ID, element_id)
        box.clear()
        box.send_keys(value)


def _click(driver, element_id, wait="state"):
    """Press a button and wait until the page has shown every answer (or an error)."""
    driver.execute_script("document.body.dataset[arguments[0]] = 'clicked'", wait)
    button = driver.find_element(By.ID, element_id)
    driver.execute_script("arguments[0].scrollIntoView({block: 'center'})", button)
    button.click()
    _wait_done(driver, wait)


def _analyse(driver):
    _click(driver, "analyse")


def _picture_size(driver, element_id):
    return driver.execute_script(
        "const i = document.getElementById(arguments[0]);"
        "return i.complete && i.dataset.loaded === 'true' ? [i.naturalWidth, i.naturalHeight] : null;",
        element_id,
    )


def _displayed(driver, element_id):
    return driver.find_element(By.ID, element_id).is_displayed()


def _no_error(driver):
    assert not driver.find_element(By.ID, "error").is_displayed(), _text(driver, "error")


def _design(driver, moments, label):
    driver.find_element(By.ID, "mode-principal").click()
    _fill(driver, {"ix": moments[0], "iy": moments[1], "iz": moments[2], "label": label,
                   "orbit-value": "500", "ax": "5", "ay": "5", "az": "5", "orbits": "2", "samples": "401"})
    _analyse(driver)
    _no_error(driver)


def _shot(driver, tmp_path, element_id, name):
    element = driver.find_element(By.ID, element_id)
    driver.execute_script("arguments[0].scrollIntoView()", element)
    path = tmp_path / f"{name}.png"
    element.screenshot(str(path))
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _download(tmp_path, name, binary=False):
    path = tmp_path / "downloads" / name
    deadline = time.monotonic() + WAIT_S
    while not path.is_file() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert path.is_file(), f"no download {name}: {sorted(p.name for p in (tmp_path / 'downloads').iterdir())}"
    return path.read_bytes() if binary else path.read_text()


def _as_shown(x, digits=5):
    """x as the page writes it (fmt in app/static/js/dom.js, for 1e-3 <= |x| < 1e6): rounded to `digits` digits, no trailing 0."""
    return f"{float(f'{x:.{digits}g}'):.12g}"


@pytest.mark.slow
def test_the_workbench_as_a_designer_walks_it(server, browser, tmp_path):
    t0 = time.monotonic()
    _open(browser, server + "/")
    browser.save_screenshot(str(tmp_path / "workbench-as-opened.png"))
    assert "gg-attitude" in browser.title
    assert browser.find_element(By.LINK_TEXT, "API docs (/docs)").get_attribute("href") == server + "/docs"

    # Stability: the worked example is answered on opening, and the numbers are the API's
    _no_error(browser)
    api = httpx.post(server + "/v1/stability", json=DESIGN).json()
    assert _text(browser, "verdict") == api["verdict"] == "stable"
    assert _text(browser, "region") == "1: Lagrange"
    rows = browser.find_elements(By.CSS_SELECTOR, "#modes tbody tr")
    assert [r.find_elements(By.TAG_NAME, "td")[0].text for r in rows] == [m["name"] for m in api["modes"]]
    pitch_period = float(rows[0].find_elements(By.TAG_NAME, "td")[2].text)
    assert pitch_period == pytest.approx(api["modes"][0]["period_s"], rel=SHOWN_RTOL)
    assert len(browser.find_elements(By.CSS_SELECTOR, "#eigenvalues li")) == 6
    assert _picture_size(browser, "diagram") == [600, 600]  # the SVG states its size in px
    ranking = httpx.post(server + "/v1/orientations", json=DESIGN).json()
    first = browser.find_elements(By.CSS_SELECTOR, "#orientations tbody tr")[0].find_elements(By.TAG_NAME, "td")
    assert first[1].text == ranking["options"][0]["description"]
    robust = httpx.post(server + "/v1/robustness", json=DESIGN).json()
    eps_shown = float(_text(browser, "rob-eps").split(" %")[0])
    assert eps_shown == pytest.approx(robust["inertia_tolerance"]["eps_percent"], rel=5e-4)  # 4 digits shown
    linear = httpx.post(server + "/v1/linear-model", json=DESIGN).json()
    browser.find_element(By.CSS_SELECTOR, "#linear-model summary").click()
    a_row = browser.find_elements(By.CSS_SELECTOR, "#state-matrix tbody tr")[3].find_elements(By.TAG_NAME, "td")
    assert a_row[0].text == "alpha_dot_x"
    shown_a = [float(td.text) for td in a_row[1:]]
    assert shown_a == pytest.approx(linear["state_matrix"][3], rel=5e-4, abs=1e-30)  # 4 digits shown
    _shot(browser, tmp_path, "stability-panel", "panel-stability")

    # Motion: both models drawn, three angle panels each, the design and orbit in the title
    paths = browser.find_elements(By.CSS_SELECTOR, "#motion-chart path")
    assert len(paths) == 6
    title = browser.find_element(By.CSS_SELECTOR, "#motion-chart svg text").text
    assert "Lagrange" in title and "100, 200, 250 kg m²" in title and "500 km" in title
    _shot(browser, tmp_path, "motion-panel", "panel-motion")

    # a pitch-unstable design (Ix > Iy): unstable, region 6; rates on request
    browser.find_element(By.ID, "show-rates").click()
    _design(browser, PITCH_UNSTABLE, "pitch unstable")
    assert _text(browser, "verdict") == "unstable"
    assert _text(browser, "verdict-pitch") == "unstable" and _text(browser, "verdict-roll-yaw") == "stable"
    assert _text(browser, "region") == "6: pitch unstable (Kx > Ky > 0)"
    assert "pitch (Kz > 0)" in _text(browser, "failed")
    assert len(browser.find_elements(By.CSS_SELECTOR, "#motion-chart path")) == 12  # angles and rates
    # unwrapped: no step between samples near a whole turn (pitch tumbles through 180 deg)
    jumps = browser.execute_script(
        "const d = [...document.querySelectorAll('#motion-chart path')][2].getAttribute('d');"
        "return d.slice(1).split('L').map(p => Number(p.split(',')[1]));")
    assert max(abs(a - b) for a, b in zip(jumps, jumps[1:], strict=False)) < 20, "the alpha_z curve jumps"

    # CSV and PNG downloads of the time history
    browser.find_element(By.ID, "download-csv").click()
    csv = _download(tmp_path, "simulation-nonlinear.csv")
    assert csv.startswith("time_s,alpha_x_rad,alpha_y_rad,alpha_z_rad") and len(csv.splitlines()) == 402
    browser.find_element(By.ID, "download-png").click()
    assert _download(tmp_path, "motion.png", binary=True)[:8] == b"\x89PNG\r\n\x1a\n"
    browser.find_element(By.ID, "diagram-png").click()
    assert _download(tmp_path, "stability-diagram.png", binary=True)[:8] == b"\x89PNG\r\n\x1a\n"
    browser.find_element(By.ID, "download-server-png").click()
    assert _download(tmp_path, "time-history.png", binary=True)[:8] == b"\x89PNG\r\n\x1a\n"

    # another central body: the mean motion shown is the API's for the Moon's mu and radius
    browser.find_element(By.ID, "show-rates").click()
    Select(browser.find_element(By.ID, "body")).select_by_value("moon")
    _analyse(browser)
    _no_error(browser)
    moon = httpx.get(server + "/v1/info").json()["bodies"]["moon"]
    lunar = httpx.post(server + "/v1/stability", json={"inertia_kg_m2": [200, 100, 250], "orbit": {
        "altitude_km": 500, "mu_km3_s2": moon["mu_km3_s2"], "body_radius_km": moon["radius_km"]}}).json()
    shown_n = float(_text(browser, "mean-motion").split(" rad/s")[0])
    assert shown_n == pytest.approx(lunar["mean_motion_rad_s"], rel=SHOWN_RTOL)
    sent = browser.execute_script("return page.sent")
    assert sent["/v1/stability"]["orbit"]["body"] == sent["/v1/simulate"]["orbit"]["body"] == "moon"  # by name
    assert "mu_km3_s2" not in sent["/v1/stability"]["orbit"]
    Select(browser.find_element(By.ID, "body")).select_by_value("earth")

    # an eccentric orbit: Motion integrates it, Stability answers about the periodic libration (or says why not
    # in its own place: this pitch-unstable design has none); nothing is refused beside the field
    browser.find_element(By.ID, "model-linear").click()
    _fill(browser, {"ecc": "0.05"})
    _analyse(browser)
    assert not browser.find_elements(By.CSS_SELECTOR, ".field-error")
    assert browser.find_element(By.ID, "stability-message").is_displayed() or _displayed(browser, "eccentric-summary")
    assert not browser.find_element(By.ID, "summary").is_displayed()
    assert _text(browser, "orbit-value-label") == "Perigee altitude (km)"
    assert len(browser.find_elements(By.CSS_SELECTOR, "#motion-chart path")) == 3
    assert "e = 0.05" in browser.find_element(By.CSS_SELECTOR, "#motion-chart svg text").text
    browser.find_element(By.ID, "model-linear").click()
    _fill(browser, {"ecc": "0"})
    browser.find_element(By.ID, "show-rates").click()

    # a refusal is shown next to its field, in the API's words
    _fill(browser, {"ix": "50", "iy": "100", "iz": "200"})
    _analyse(browser)
    assert "422" in _text(browser, "error") and "Ix + Iy = 150 < Iz = 200" in _text(browser, "error")
    beside = browser.find_element(By.CSS_SELECTOR, "#principal-inputs + .field-error")
    assert beside.is_displayed() and "Ix + Iy = 150 < Iz = 200" in beside.text
    assert browser.find_element(By.ID, "ix").get_attribute("aria-invalid") == "true"
    assert not browser.find_element(By.ID, "summary").is_displayed()
    _shot(browser, tmp_path, "design-form", "panel-design-refusal")

    # Design from parts: the inertia shown is the API's for the same parts
    browser.find_element(By.ID, "show-rates").click()
    _fill(browser, {"orbits": "1", "samples": "201"})
    browser.find_element(By.ID, "mode-parts").click()
    _analyse(browser)
    _no_error(browser)
    parts = browser.execute_script("return partsValue()")
    mass = httpx.post(server + "/v1/mass-properties", json={"parts": parts}).json()
    shown = _text(browser, "inertia-result")
    assert f"mass {_as_shown(mass['total_mass_kg'])} kg" in shown
    for moment in mass["principal_moments_kg_m2"]:
        assert _as_shown(moment) in shown, (moment, shown)
    # a part the API refuses: the message sits under that part
    mass_box = browser.find_elements(By.CSS_SELECTOR, "#parts tbody tr .p-mass")[1]
    mass_box.clear()
    mass_box.send_keys("-5")
    _analyse(browser)
    under = browser.find_element(By.CSS_SELECTOR, "#parts tbody tr.field-error-row")
    assert under.text == "must be > 0, found -5"
    assert under.find_element(By.XPATH, "preceding-sibling::tr[1]").get_attribute("data-kind") == "point"
    mass_box.clear()
    mass_box.send_keys("5")
    _analyse(browser)
    _no_error(browser)
    assert not browser.find_elements(By.CSS_SELECTOR, "#parts .field-error-row")
    # the boom-length helper, and its mass model taken as the design
    browser.find_element(By.CSS_SELECTOR, "#boom-helper summary").click()
    _click(browser, "boom-run", wait="tool")
    boom = httpx.post(server + "/v1/design/boom-length", json={
        "bus_mass_kg": 100, "bus_size_m": [1, 1, 1], "boom_mass_per_length_kg_m": 0.1, "tip_mass_kg": 5,
        "boom_axis": "x", "orbit": {"altitude_km": 500}, "target_pitch_period_s": 4000}).json()
    assert f"Boom {_as_shown(boom['boom_length_m'])} m" in _text(browser, "boom-result")
    _click(browser, "boom-use")
    _no_error(browser)
    assert len(browser.find_elements(By.CSS_SELECTOR, "#parts tbody tr")) == 3
    _shot(browser, tmp_path, "design-form", "panel-design-parts")

    # Uncertainty: a small sweep, its progress reaches 100 %, then the summary and a replay
    _design(browser, LAGRANGE, "Lagrange")
    _fill(browser, {"sw-runs": "0", "sw-orbits": "0.5", "sw-samples": "51"})
    browser.find_element(By.ID, "sweep-run").click()
    WebDriverWait(browser, WAIT_S).until(lambda d: _state(d, "sweep") == "failed")
    refusal = httpx.post(server + "/v1/sweeps", json={**DESIGN, "runs": 0}).json()["errors"][0]
    assert refusal["field"] == "runs"
    beside = browser.find_element(By.CSS_SELECTOR, "label[for='sw-runs'] + .field-error")
    assert beside.text == refusal["message"] and "422" in _text(browser, "error")
    _fill(browser, {"sw-runs": "16"})
    _click(browser, "sweep-run", wait="sweep")
    assert _text(browser, "sweep-percent").startswith("100 %")
    assert browser.execute_script("return document.getElementById('sweep-progress').value") == 1
    bars = browser.find_elements(By.CSS_SELECTOR, "#sweep-histogram rect[data-count]")
    counts = [int(r.get_attribute("data-count")) for r in bars]
    assert sum(counts) == 16
    assert browser.find_elements(By.CSS_SELECTOR, "#sweep-outcomes tbody tr")
    worst = browser.find_elements(By.CSS_SELECTOR, "#sweep-worst button.replay")
    assert worst
    run_id = worst[0].text.split()[2]
    driver_state = "state"
    browser.execute_script("document.body.dataset.state = 'clicked'")
    worst[0].click()
    _wait_done(browser, driver_state)
    _no_error(browser)
    assert f"sweep run {run_id}" in browser.find_element(By.CSS_SELECTOR, "#motion-chart svg text").text
    browser.find_element(By.ID, "sweep-csv").click()
    job = browser.execute_script("return page.sweepId")
    runs = _download(tmp_path, f"sweep-{job}-runs.csv")
    assert runs.startswith("run,") and len(runs.strip().splitlines()) == 17
    _shot(browser, tmp_path, "uncertainty-panel", "panel-uncertainty")

    # damper tuning curve, pointing budget, equilibria, e-Kz chart
    _click(browser, "damper-run", wait="tool")
    _no_error(browser)
    assert _picture_size(browser, "damper-curve") is not None and "Best rate damper" in _text(browser, "damper-text")
    browser.find_element(By.CSS_SELECTOR, "#options summary").click()
    _fill(browser, {"tq-x": "1e-6", "hm-k": "2", "hm-cy": "2e-6"})  # a constant torque and a harmonic at 2n
    _click(browser, "budget-run", wait="tool")
    _no_error(browser)
    disturbances = [{"kind": "constant_body", "torque_n_m": [1e-6, 0, 0]},
                    {"kind": "harmonic_body", "harmonic": 2, "cos_n_m": [0, 2e-6, 0], "sin_n_m": [0, 0, 0]}]
    sent = browser.execute_script("return page.sent")
    assert sent["/v1/pointing-budget"]["disturbances"] == disturbances
    assert sent["/v1/plots/pointing-budget"]["disturbances"] == disturbances
    budget = httpx.post(server + "/v1/pointing-budget", json={**DESIGN, "disturbances": disturbances}).json()
    assert [src["kind"] for src in budget["sources"]] == ["constant_body", "harmonic_body"]
    assert f"{_as_shown(budget['total']['max_angle_deg'], 4)} deg" in _text(browser, "budget-text")
    assert _picture_size(browser, "budget-chart") is not None  # the chart drawn with the harmonic's bar
    _click(browser, "equilibria-run", wait="tool")
    _no_error(browser)
    assert _text(browser, "equilibria-text").startswith("24 relative equilibria")
    # a pitch wheel (the linear analysis takes a wheel along z only) goes where the served spec takes it
    _fill(browser, {"hz": "0.5"})
    _analyse(browser)
    _no_error(browser)
    sent = browser.execute_script("return page.sent")
    spec = httpx.get(server + "/openapi.json").json()["components"]["schemas"]
    for path, schema in (("/v1/stability", "StabilityRequest"), ("/v1/simulate", "SimulateRequest")):
        takes = "wheel_momentum_n_m_s" in spec[schema]["properties"]
        assert ("wheel_momentum_n_m_s" in sent[path]) == takes, (path, sent[path])
    assert "wheel_momentum_n_m_s" not in sent["/v1/orientations"]
    _click(browser, "equilibria-run", wait="tool")
    assert browser.execute_script("return page.sent")["/v1/equilibria"]["wheel_momentum_n_m_s"] == [0, 0, 0.5]
    # it moves the regions: no region, the API's reason, the diagram drawn with the wheel parameter
    wheeled = httpx.post(server + "/v1/stability", json={**DESIGN, "wheel_momentum_n_m_s": [0, 0, 0.5]}).json()
    assert wheeled["region"] is None and _text(browser, "region") == f"none: {wheeled['region_reason']}"
    assert float(_text(browser, "wheel-parameter")) == pytest.approx(wheeled["wheel_parameter"], rel=SHOWN_RTOL)
    assert f"wheel_parameter={wheeled['wheel_parameter']!r}" in browser.find_element(
        By.ID, "diagram-png").get_attribute("data-url")
    assert _picture_size(browser, "diagram") == [600, 600]
    # the simulation took every disturbance filled in
    assert [d["kind"] for d in browser.execute_script("return page.sent")["/v1/simulate"]["disturbances"]] == [
        "constant_body", "harmonic_body"]
    browser.find_element(By.ID, "hz").clear()

    # a damped design: the settling time shown is the API's for the same body and damper
    Select(browser.find_element(By.ID, "damper-kind")).select_by_value("spherical")
    _fill(browser, {"ds-inertia": "1", "ds-coef": "0.05"})
    _analyse(browser)
    _no_error(browser)
    damped = httpx.post(server + "/v1/stability", json={
        **DESIGN, "damper": {"kind": "spherical", "inertia_kg_m2": 1, "coefficient_n_m_s": 0.05}}).json()
    assert damped["asymptotically_stable"] and _text(browser, "asymptotic").startswith("yes")
    shown_settling = float(_text(browser, "settling-time").split(" s")[0])
    assert shown_settling == pytest.approx(damped["settling_time_s"], rel=SHOWN_RTOL)
    shown_decay = float(_text(browser, "slowest-decay").split(" 1/s")[0])
    assert shown_decay == pytest.approx(damped["slowest_decay_rate_1_s"], rel=SHOWN_RTOL)
    damped_rows = browser.find_elements(By.CSS_SELECTOR, "#damped-modes tbody tr")
    assert [r.find_elements(By.TAG_NAME, "td")[0].text for r in damped_rows] == [
        m["dominant_state"] for m in damped["damped_modes"]]
    shown_ratio = float(damped_rows[0].find_elements(By.TAG_NAME, "td")[2].text)
    assert shown_ratio == pytest.approx(damped["damped_modes"][0]["damping_ratio"], rel=SHOWN_RTOL)
    _shot(browser, tmp_path, "stability-panel", "panel-stability-damped")
    # the budget takes the design's damper with its disturbances
    _click(browser, "budget-run", wait="tool")
    _no_error(browser)
    spherical = {"kind": "spherical", "inertia_kg_m2": 1, "coefficient_n_m_s": 0.05}
    assert browser.execute_script("return page.sent")["/v1/pointing-budget"]["damper"] == spherical
    budget = httpx.post(server + "/v1/pointing-budget", json={
        **DESIGN, "disturbances": disturbances, "damper": spherical}).json()
    assert f"{_as_shown(budget['total']['max_angle_deg'], 4)} deg" in _text(browser, "budget-text")
    # a refused disturbance: the message sits under its group (disturbances[2], the third one sent)
    _fill(browser, {"aero-rho": "-1"})
    _click(browser, "budget-run", wait="tool")
    refused = httpx.post(server + "/v1/pointing-budget", json={**DESIGN, "disturbances": [
        *disturbances, {"kind": "aerodynamic", "density_kg_m3": -1, "drag_coefficient": 2.2,
                        "projected_areas_m2": [1, 1, 1], "cp_offset_m": [0.1, 0, 0]}]}).json()["errors"][0]
    assert refused["field"].startswith("disturbances[2].")
    assert browser.find_element(By.CSS_SELECTOR, "#dist-aero + .field-error").text == refused["message"]
    browser.find_element(By.ID, "aero-rho").clear()
    Select(browser.find_element(By.ID, "damper-kind")).select_by_value("")
    for box in ("hm-cy", "hm-k"):
        browser.find_element(By.ID, box).clear()
    _click(browser, "eccentric-run", wait="tool")
    _no_error(browser)
    assert _picture_size(browser, "eccentric-chart") is not None
    _shot(browser, tmp_path, "more-panel", "panel-damper-budget-equilibria-eccentric")

    # the link holds the form: a reload finds the same state (and answers it again)
    url = browser.current_url
    assert "ix=100" in url and "swn=16" in url and "tqx=1e-6" in url
    ids = ["ix", "iy", "iz", "label", "orbit-value", "orbits", "samples", "sw-runs", "tq-x"]
    before = {i: browser.find_element(By.ID, i).get_attribute("value") for i in ids}
    browser.refresh()
    _wait_done(browser)
    assert browser.current_url == url
    assert {i: browser.find_element(By.ID, i).get_attribute("value") for i in ids} == before
    assert _text(browser, "verdict") == "stable"

    # the page talked to nothing but this server, and logged no errors but the refusals it showed
    _only_loopback(browser, server)
    severe = [e for e in browser.get_log("browser") if e["level"] == "SEVERE" and "status of 422" not in e["message"]]
    assert not severe, severe
    print(f"browser walk {time.monotonic() - t0:.1f} s; screenshots in {tmp_path}")


ECCENTRIC = {"inertia_kg_m2": [100, 300, 350], "orbit": {"perigee_altitude_km": 500.0, "eccentricity": 0.05}}
"""A Lagrange design with a periodic pitch libration at e = 0.05 (Kz = 0.57: the API's example); the worked example
(Kz = 0.4) has none there, on the branch from the circular orbit."""


def _motion_title(driver):
    return driver.find_element(By.CSS_SELECTOR, "#motion-chart svg text").text


@pytest.mark.slow
def test_an_eccentric_orbit_is_answered_in_each_panel_and_no_stale_answer_is_shown(server, browser, tmp_path):
    _open(browser, server + "/")
    circular_title = _motion_title(browser)
    assert "e = " not in circular_title and _displayed(browser, "summary")

    # changing the design marks both panels' answers as of the previous design, in their own places
    _fill(browser, {"ecc": "0.05"})
    for panel in ("stability", "motion"):
        assert browser.find_element(By.ID, f"{panel}-panel").get_attribute("data-stale") == "true"
        assert "Out of date" in _text(browser, f"{panel}-message")

    # e = 0.05 with a libration: the verdict from the Floquet multipliers of the eccentric linear model
    _design(browser, [str(m) for m in ECCENTRIC["inertia_kg_m2"]], "eccentric")
    lm = httpx.post(server + "/v1/eccentric/linear-model", json=ECCENTRIC, timeout=WAIT_S).json()
    assert lm["stable"] is True
    assert _displayed(browser, "eccentric-summary") and not _displayed(browser, "summary")
    assert not _displayed(browser, "diagram-figure") and not _displayed(browser, "stability-message")
    assert _text(browser, "ecc-verdict") == "stable"
    shown = [float(r.find_elements(By.TAG_NAME, "td")[1].text)
             for r in browser.find_elements(By.CSS_SELECTOR, "#ecc-multipliers tbody tr")]
    assert shown == pytest.approx([abs(complex(z["re"], z["im"])) for z in lm["floquet_multipliers"]], rel=5e-6)
    # 6 digits shown: half a unit in the 6th is 5e-6 relative
    assert "e = 0.05" in _motion_title(browser) and not _displayed(browser, "motion-message")
    assert len(browser.find_elements(By.CSS_SELECTOR, "#motion-chart path")) == 6  # nonlinear and linear angles
    sent = browser.execute_script("return page.sent")
    assert sent["/v1/simulate"]["orbit"] == ECCENTRIC["orbit"]
    assert "eccentricity" not in sent["/v1/stability"]["orbit"]  # the circular analysis is not asked (it refuses)
    for panel in ("stability", "motion"):
        assert browser.find_element(By.ID, f"{panel}-panel").get_attribute("data-stale") is None
    _shot(browser, tmp_path, "stability-panel", "panel-stability-eccentric")

    # the worked example at e = 0.05: no libration on the branch; each panel says so in its own place
    _design(browser, LAGRANGE, "worked example")
    assert not _displayed(browser, "eccentric-summary") and not _displayed(browser, "summary")
    assert "no periodic pitch libration" in _text(browser, "stability-message")
    assert "Kz = 0.4" in _text(browser, "stability-message")
    _shot(browser, tmp_path, "stability-panel", "panel-stability-no-libration")
    assert len(browser.find_elements(By.CSS_SELECTOR, "#motion-chart path")) == 3  # the nonlinear history only
    assert "e = 0.05" in _motion_title(browser)
    linear_refusal = httpx.post(server + "/v1/simulate", json={**ECCENTRIC, "inertia_kg_m2": [100, 200, 250],
                                                               "model": "linear"}).json()["detail"]
    assert linear_refusal in _text(browser, "motion-message")
    paragraphs = browser.find_elements(By.CSS_SELECTOR, "#stability-message p, #motion-message p")
    assert len(paragraphs) >= 2 and all(p.is_displayed() for p in paragraphs)  # one message per paragraph
    _shot(browser, tmp_path, "motion-panel", "panel-motion-eccentric")

    # back to a circular orbit: the circular answers again, nothing eccentric left on screen
    _fill(browser, {"ecc": "0"})
    _analyse(browser)
    _no_error(browser)
    assert _displayed(browser, "summary") and not _displayed(browser, "eccentric-summary")
    assert _text(browser, "verdict") == "stable" and _text(browser, "region") == "1: Lagrange"
    assert not _displayed(browser, "stability-message") and not _displayed(browser, "motion-message")
    assert "e = " not in _motion_title(browser)

    # an answer for an older request is dropped: an eccentric analysis whose answers arrive late, then a
    # circular one answered first; the late answers must not land beside the circular ones
    browser.execute_script("""
        window.lateDone = 0;
        const real = window.fetch;
        window.fetch = (...a) => new Promise((ok) => setTimeout(ok, 1500)).then(() => real(...a))
            .finally(() => window.lateDone++);
        $("ecc").value = "0.05";
        analyse();
        window.fetch = real;
        $("ecc").value = "0";
        document.body.dataset.state = "clicked";
        analyse();  // as a preset chosen while an analysis runs
    """)
    _wait_done(browser)
    WebDriverWait(browser, WAIT_S).until(lambda d: d.execute_script("return window.lateDone") >= 3)
    time.sleep(1.0)  # the late answers' handlers have run
    assert browser.execute_script("return page.sent['/v1/eccentric/pitch-libration'].orbit.eccentricity") == 0.05
    assert _displayed(browser, "summary") and not _displayed(browser, "eccentric-summary")
    assert not _displayed(browser, "stability-message")
    assert "e = " not in _motion_title(browser)
    assert _state(browser) == "done"


def test_the_workbench_fits_a_600_px_window_and_works_from_the_keyboard(server, browser, tmp_path):
    browser.set_window_size(600, 3200)
    _open(browser, server + "/")
    browser.find_element(By.ID, "mode-tensor").click()
    assert browser.find_element(By.ID, "j01").is_displayed() and not browser.find_element(By.ID, "ix").is_displayed()
    _fill(browser, {"j00": "100", "j01": "5", "j11": "200", "j22": "250", "label": "tensor", "orbits": "1"})
    assert browser.find_element(By.ID, "j10").get_attribute("value") == "5"  # the lower triangle mirrors
    browser.execute_script("document.body.dataset.state = 'typed'")
    browser.find_element(By.ID, "j22").send_keys(Keys.ENTER)  # Enter in a field analyses
    _wait_done(browser)
    _no_error(browser)
    assert _text(browser, "verdict") == "stable" and _text(browser, "region") == "1: Lagrange"
    assert _picture_size(browser, "diagram") == [600, 600]
    width = browser.execute_script("return [document.documentElement.scrollWidth, window.innerWidth]")
    assert width[0] <= width[1], f"the page scrolls sideways at 600 px: {width}"
    browser.save_screenshot(str(tmp_path / "dashboard-600px.png"))


@pytest.mark.slow
def test_the_workbench_asks_for_the_api_key_once_and_sends_it_everywhere(browser, tmp_path):
    with uvicorn_server(tmp_path, api_keys="s3cret-key", warm_up="false") as server:
        base = server.base
        _open(browser, base + "/?mode=principal&orbits=1&samples=101")  # the page is public; /v1 needs the key
        assert "needs an API key (HTTP 401" in browser.find_element(By.ID, "error").text
        key = browser.find_element(By.ID, "api-key")
        assert key.is_displayed() and browser.switch_to.active_element == key  # asked, with the focus there
        key.send_keys("s3cret-key")
        _analyse(browser)
        _no_error(browser)
        assert _text(browser, "verdict") == "stable"
        assert _picture_size(browser, "diagram") == [600, 600]  # pictures come with the key too
        assert len(browser.find_elements(By.CSS_SELECTOR, "#motion-chart path")) == 6
        assert "s3cret" not in browser.current_url  # never in the link
        WebDriverWait(browser, WAIT_S).until(  # /v1/info answers once the key is in: every central body offered
            lambda d: "moon" in [o.get_attribute("value") for o in d.find_elements(By.CSS_SELECTOR, "#body option")])
        assert len(browser.find_elements(By.CSS_SELECTOR, "#preset option")) == 4  # presets added once
        browser.refresh()  # asked once: the tab keeps the key
        _wait_done(browser)
        _no_error(browser)
        assert _text(browser, "verdict") == "stable"
        _fill(browser, {"sw-runs": "8", "sw-orbits": "0.5", "sw-samples": "51"})
        _click(browser, "sweep-run", wait="sweep")
        assert _text(browser, "sweep-percent").startswith("100 %")
        browser.save_screenshot(str(tmp_path / "dashboard-api-key.png"))


def test_the_workbench_works_without_internet(server, offline_browser, tmp_path):
    _open(offline_browser, server + "/")
    _no_error(offline_browser)
    assert _text(offline_browser, "verdict") == "stable"
    assert _picture_size(offline_browser, "diagram") == [600, 600]
    _only_loopback(offline_browser, server)
    offline_browser.save_screenshot(str(tmp_path / "dashboard-offline.png"))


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

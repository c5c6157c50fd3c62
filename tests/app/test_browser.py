"""The dashboard in a real browser: headless Chromium (Debian's chromium + chromium-driver) via
selenium, against a real uvicorn server.

Skipped, with the reason, where chromium or chromedriver is missing; install them with
``apt-get install -y chromium chromium-driver`` (.ci/run does).
"""

import math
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


def _sent(driver):
    """The last body the page sent to each endpoint (its test hook, window.ggDashboard)."""
    return driver.execute_script("return ggDashboard.page.sent")


def _motion_title(driver):
    return _text(driver, "motion-heading")


def _motion_models(driver):
    """The models the Motion picture draws: the `models` of the last /v1/plots/time-history body sent."""
    return driver.execute_script("return ggDashboard.page.sent['/v1/plots/time-history'].models")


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
    """x as the page writes it (fmt in app/static/js/dom.js, for 1e-3 <= |x| < 1e6): rounded to `digits` digits,
    no trailing 0."""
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

    # Motion: both models drawn together in the server's picture, the design and orbit in the heading
    assert _motion_models(browser) == ["nonlinear", "linear"]
    assert _picture_size(browser, "motion-chart") == [600, 450]  # the SVG states its size in px
    title = _motion_title(browser)
    assert "Lagrange" in title and "100, 200, 250 kg m²" in title and "500 km" in title
    assert not _displayed(browser, "motion-peaks")  # no rates or torques asked for
    _shot(browser, tmp_path, "motion-panel", "panel-motion")

    # a pitch-unstable design (Ix > Iy): unstable, region 6; rates on request
    browser.find_element(By.ID, "show-rates").click()
    _design(browser, PITCH_UNSTABLE, "pitch unstable")
    assert _text(browser, "verdict") == "unstable"
    assert _text(browser, "verdict-pitch") == "unstable" and _text(browser, "verdict-roll-yaw") == "stable"
    assert _text(browser, "region") == "6: pitch unstable (Kx > Ky > 0)"
    assert "pitch (Kz > 0)" in _text(browser, "failed")
    assert _motion_models(browser) == ["nonlinear", "linear"] and _picture_size(browser, "motion-chart") == [600, 450]
    # the rates the picture does not draw: their peaks, the API's for the same body
    peaks = [[td.text for td in r.find_elements(By.TAG_NAME, "td")]
             for r in browser.find_elements(By.CSS_SELECTOR, "#motion-peaks tbody tr")]
    assert [row[:2] for row in peaks] == [["nonlinear", "rate ω (deg/s)"], ["linear", "rate ω (deg/s)"]]
    sent = _sent(browser)
    history = httpx.post(server + "/v1/simulate", json={**sent["/v1/simulate"], "model": "nonlinear"},
                         timeout=WAIT_S).json()
    peak_x = max(abs(w) for w in history["series"]["omega_x_rad_s"]) * 180 / math.pi
    assert float(peaks[0][2]) == pytest.approx(peak_x, rel=5e-4)  # 4 digits shown

    # CSV and PNG downloads of the time history
    browser.find_element(By.ID, "download-csv").click()
    csv = _download(tmp_path, "simulation-nonlinear.csv")
    assert csv.startswith("time_s,alpha_x_rad,alpha_y_rad,alpha_z_rad") and len(csv.splitlines()) == 402
    browser.find_element(By.ID, "diagram-png").click()
    assert _download(tmp_path, "stability-diagram.png", binary=True)[:8] == b"\x89PNG\r\n\x1a\n"
    browser.find_element(By.ID, "download-png").click()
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
    sent = _sent(browser)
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
    assert _motion_models(browser) == ["nonlinear"]  # the linear model unticked
    assert "e = 0.05" in _motion_title(browser)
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
    parts = browser.execute_script("return ggDashboard.partsValue()")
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
    bars = browser.find_elements(By.CSS_SELECTOR, "#sweep-histogram tbody tr[data-count]")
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
    assert f"sweep run {run_id}" in _motion_title(browser)
    browser.find_element(By.ID, "sweep-csv").click()
    job = browser.execute_script("return ggDashboard.page.sweepId")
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
    sent = _sent(browser)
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
    sent = _sent(browser)
    spec = httpx.get(server + "/openapi.json").json()["components"]["schemas"]
    for path, schema in (("/v1/stability", "StabilityRequest"), ("/v1/simulate", "SimulateRequest")):
        takes = "wheel_momentum_n_m_s" in spec[schema]["properties"]
        assert ("wheel_momentum_n_m_s" in sent[path]) == takes, (path, sent[path])
    assert "wheel_momentum_n_m_s" not in sent["/v1/orientations"]
    _click(browser, "equilibria-run", wait="tool")
    assert _sent(browser)["/v1/equilibria"]["wheel_momentum_n_m_s"] == [0, 0, 0.5]
    # it moves the regions: no region, the API's reason, the diagram drawn with the wheel parameter
    wheeled = httpx.post(server + "/v1/stability", json={**DESIGN, "wheel_momentum_n_m_s": [0, 0, 0.5]}).json()
    assert wheeled["region"] is None and _text(browser, "region") == f"none: {wheeled['region_reason']}"
    assert float(_text(browser, "wheel-parameter")) == pytest.approx(wheeled["wheel_parameter"], rel=SHOWN_RTOL)
    assert f"wheel_parameter={wheeled['wheel_parameter']!r}" in browser.find_element(
        By.ID, "diagram-png").get_attribute("data-url")
    assert _picture_size(browser, "diagram") == [600, 600]
    # the simulation took every disturbance filled in
    assert [d["kind"] for d in _sent(browser)["/v1/simulate"]["disturbances"]] == [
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
    assert _sent(browser)["/v1/pointing-budget"]["damper"] == spherical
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
    assert _motion_models(browser) == ["nonlinear", "linear"]
    sent = _sent(browser)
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
    assert _motion_models(browser) == ["nonlinear"]  # the nonlinear history only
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
        const ecc = document.getElementById("ecc");
        ecc.value = "0.05";
        ggDashboard.analyse();
        window.fetch = real;
        ecc.value = "0";
        document.body.dataset.state = "clicked";
        ggDashboard.analyse();  // as a preset chosen while an analysis runs
    """)
    _wait_done(browser)
    WebDriverWait(browser, WAIT_S).until(lambda d: d.execute_script("return window.lateDone") >= 3)
    time.sleep(1.0)  # the late answers' handlers have run
    assert _sent(browser)["/v1/eccentric/pitch-libration"]["orbit"]["eccentricity"] == 0.05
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
        assert _motion_models(browser) == ["nonlinear", "linear"] and _picture_size(browser, "motion-chart")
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


# --- the panels of operations other branches add: an answer where the server has them, a message where not ---


def _served(server):
    spec = httpx.get(server + "/openapi.json", timeout=WAIT_S).json()
    schemas = spec["components"]["schemas"]
    return set(spec["paths"]), {name: set(s.get("properties", {})) for name, s in schemas.items()}


def test_the_new_panels_answer_or_say_that_the_server_lacks_their_operations(server, browser, tmp_path):
    paths, fields = _served(server)
    _open(browser, server + "/")
    browser.find_element(By.CSS_SELECTOR, "#options summary").click()
    _fill(browser, {"tq-x": "1e-6"})
    _click(browser, "budget-run", wait="tool")
    _no_error(browser)
    sent = _sent(browser)
    if "statistics" in fields["PointingBudgetRequest"]:
        assert sent["/v1/pointing-budget"]["statistics"]["indices"][0] == {"index": "ape"}
        assert _displayed(browser, "budget-indices")
    else:
        assert "statistics" not in sent["/v1/pointing-budget"]
        assert "takes no ECSS statistics yet" in _text(browser, "budget-message")
        assert not _displayed(browser, "budget-indices")
    assert _picture_size(browser, "budget-chart") is not None

    _click(browser, "loop-run", wait="tool")
    _no_error(browser)
    if "/v1/magnetics/hysteresis-loop" in paths:
        assert _picture_size(browser, "loop-chart") is not None and "J/m³ per cycle" in _text(browser, "loop-text")
    else:
        assert "this server has no /v1/magnetics/hysteresis-loop (HTTP 404)" in _text(browser, "magnetics-message")
        assert not _displayed(browser, "loop-out")
    _click(browser, "settling-run", wait="tool")
    _no_error(browser)
    if "magnetics" in fields["SimulateRequest"]:
        assert _text(browser, "settling-text").startswith(("Settled within", "Not settled within"))
    else:
        assert "takes no magnetics yet" in _text(browser, "magnetics-message")
        assert not _displayed(browser, "settling-out")

    _fill(browser, {"op-population": "8", "op-generations": "2"})
    browser.find_element(By.ID, "opt-run").click()
    WebDriverWait(browser, WAIT_S).until(lambda d: _state(d, "optimise") in ("done", "failed", "unavailable"))
    _no_error(browser)
    if "/v1/design/optimize" in paths:
        assert _state(browser, "optimise") == "done" and _displayed(browser, "opt-results")
        loads = browser.find_elements(By.CSS_SELECTOR, "#opt-front button.load-design")
        assert loads and _picture_size(browser, "pareto-chart") is not None
        browser.execute_script("document.body.dataset.state = 'clicked'")
        loads[0].click()
        _wait_done(browser)
        _no_error(browser)
        assert browser.find_element(By.ID, "mode-parts").is_selected() and _text(browser, "verdict") == "stable"
    else:
        assert _state(browser, "optimise") == "unavailable"
        assert "this server has no /v1/design/optimize (HTTP 404)" in _text(browser, "optimisation-message")
    _shot(browser, tmp_path, "magnetics-panel", "panel-magnetics")
    _shot(browser, tmp_path, "optimisation-panel", "panel-optimisation")


FAKE_SERVER = """
// The answers of the operations other branches add, in the shapes of their schemas; every other request goes
// to the real server. The served spec gains the operations and fields, as it will when they are merged.
const [fixtures, done] = [arguments[0], arguments[arguments.length - 1]];
const real = window.fetch;
const spec = ggDashboard.page.spec;
for (const p of ["/v1/magnetics/hysteresis-loop", "/v1/plots/hysteresis-loop", "/v1/design/optimize",
                 "/v1/plots/pareto-front"]) spec.paths[p] = {};
spec.components.schemas.PointingBudgetRequest.properties.statistics = {};
spec.components.schemas.SimulateRequest.properties.magnetics = {};
spec.components.schemas.SimulateRequest.properties.settling = {};
const json = (body, status = 200, headers = {}) => new Response(JSON.stringify(body),
  { status, headers: { "Content-Type": "application/json", ...headers } });
const svg = () => new Response('<svg xmlns="http://www.w3.org/2000/svg" width="320" height="200"></svg>',
  { headers: { "Content-Type": "image/svg+xml" } });
let polls = 0;
window.fetch = async (path, init = {}) => {
  const p = String(path).split("?")[0];
  const body = init.body ? JSON.parse(init.body) : null;
  if (p === "/v1/pointing-budget" && body.statistics) {
    delete body.statistics;
    const answer = await (await real(path, { ...init, body: JSON.stringify(body) })).json();
    return json({ ...answer, statistics: fixtures.statistics });
  }
  if (p === "/v1/magnetics/hysteresis-loop") return json(fixtures.loop);
  if (p === "/v1/simulate" && body.magnetics) return json(fixtures.settling);
  if (["/v1/plots/hysteresis-loop", "/v1/plots/pareto-front"].includes(p)) return svg();
  if (p === "/v1/plots/time-history" && body.magnetics) return svg();
  if (p === "/v1/design/optimize") return json(fixtures.queued, 202, { Location: "/v1/design/optimize/j1" });
  if (p === "/v1/design/optimize/j1") return json(++polls < 2 ? fixtures.running : fixtures.done);
  return real(path, init);
};
done();
"""


@pytest.mark.slow
def test_the_new_panels_send_the_requests_and_show_the_answers_their_schemas_define(server, browser, tmp_path):
    """The budget's statistics, the magnetics and the optimisation panels against answers shaped as the schemas
    of the branches that add them (app/schemas/pointing_statistics.py, magnetics.py, optimize.py there)."""
    deg = math.pi / 180
    boom = httpx.post(server + "/v1/design/boom-length", json={
        "bus_mass_kg": 100, "bus_size_m": [1, 1, 1], "boom_mass_per_length_kg_m": 0.1, "tip_mass_kg": 5,
        "boom_axis": "x", "orbit": {"altitude_km": 500}, "target_pitch_period_s": 4000}, timeout=WAIT_S).json()
    index = {"window_s": None, "separation_s": None, "line_of_sight_rad": None, "monte_carlo": None}
    point = {"evaluation": 7, "generation": 1, "constraints": {},
             "certificate": {"verdict": "stable", "region": {"id": 1, "name": "Lagrange"}, "stability_margin": 0.1,
                             "settling_time_s": None, "principal_moments_kg_m2": boom["moments_kg_m2"],
                             "wheel_momentum_n_m_s": [0, 0, 0], "damper": None, "mass_model": boom["mass_model"]}}
    job = {"id": "j1", "links": {}, "error": None}
    fixtures = {
        "statistics": {
            "probability": 0.9973, "interpretation": "mixed", "method": "advanced", "line_of_sight": None,
            "bounded": True, "reason": None, "source": None, "mode": None, "monte_carlo": None,
            "notes": ["the noise is stationary"],
            "indices": [
                {**index, "index": "ape", "total_rad": [1e-3, 2e-3, 3e-3], "requirement_rad": [0.5 * deg] * 3,
                 "compliant": True, "margin_rad": [0.5 * deg - 1e-3, 0.5 * deg - 2e-3, 0.5 * deg - 3e-3],
                 "sources": [{"name": "constant_body", "mean_rad": [1e-3, 0, 0], "std_rad": [0, 0, 0]}]},
                {**index, "index": "rpe", "window_s": 60.0, "total_rad": [4e-3, 5e-3, None],
                 "requirement_rad": [0.1 * deg] * 3, "compliant": False, "margin_rad": [-2e-3, -3e-3, None],
                 "sources": []}]},
        "loop": {"coercivity_a_m": 12.0, "remanence_t": 0.004, "saturation_t": 0.027, "loop_area_j_m3": 50.5,
                 "loop_energy_j": 3.79e-6},
        "settling": {"message": "The integration reached the end.", "settling": {
            "reference": "field", "angle_deg": 10.0, "axis": [0, 0, 1], "settled": True, "settling_time_s": 561600.0,
            "settling_time_days": 6.5, "settling_time_orbits": 99.2, "final_angle_deg": 4.2}},
        "queued": {**job, "state": "queued", "progress": {"fraction": 0.0}, "result": None},
        "running": {**job, "state": "running", "progress": {"fraction": 0.5}, "result": None},
        "done": {**job, "state": "done", "progress": {"fraction": 1.0}, "result": {
            "objectives": ["added_mass_kg", "pointing_rad"], "front": [
                {**point, "variables": {"boom_length_m": 2.0, "tip_mass_kg": 1.0},
                 "objectives": {"added_mass_kg": 1.2, "pointing_rad": 0.02}},
                {**point, "variables": {"boom_length_m": boom["boom_length_m"], "tip_mass_kg": 5.0},
                 "objectives": {"added_mass_kg": 5.0 + 0.1 * boom["boom_length_m"], "pointing_rad": 0.001}}]}},
    }
    _open(browser, server + "/")
    browser.execute_async_script(FAKE_SERVER, fixtures)

    # the budget: the statistics sent as the schema takes them, the indices shown in degrees
    browser.find_element(By.CSS_SELECTOR, "#options summary").click()
    _fill(browser, {"tq-x": "1e-6"})
    _click(browser, "budget-run", wait="tool")
    _no_error(browser)
    sent = _sent(browser)
    assert sent["/v1/pointing-budget"]["statistics"] == {
        "indices": [{"index": "ape"}, {"index": "rpe", "window_s": 60}], "probability": 0.9973,
        "interpretation": "mixed", "method": "advanced", "requirements_deg": {"ape": [0.5] * 3, "rpe": [0.1] * 3}}
    rows = [[td.text for td in r.find_elements(By.TAG_NAME, "td")]
            for r in browser.find_elements(By.CSS_SELECTOR, "#budget-indices tbody tr")]
    assert [r[0] for r in rows] == ["APE", "RPE"] and rows[1][1] == "60"
    assert [float(x) for x in rows[0][2:5]] == pytest.approx([1e-3 / deg, 2e-3 / deg, 3e-3 / deg], rel=5e-4)
    assert rows[1][4] == "–" and rows[0][7] == "yes" and rows[1][7] == "no"  # an axis with no number: a dash
    assert "the noise is stationary" in _text(browser, "budget-message")
    sources = browser.find_elements(By.CSS_SELECTOR, "#budget-sources tbody tr")
    assert [r.find_elements(By.TAG_NAME, "td")[1].text for r in sources] == ["constant_body"]

    # magnetics: the loop and the settling, the magnet and one rod per ticked axis
    _click(browser, "loop-run", wait="tool")
    _no_error(browser)
    assert _sent(browser)["/v1/magnetics/hysteresis-loop"] == {
        "rod": {"coercivity_a_m": 12, "remanence_t": 0.004, "saturation_t": 0.027}, "h_max_a_m": 600,
        "samples": 2001, "volume_m3": 7.5e-8}
    assert "50.5 J/m³ per cycle" in _text(browser, "loop-text") and _picture_size(browser, "loop-chart") == [320, 200]
    _click(browser, "settling-run", wait="tool")
    _no_error(browser)
    simulate = _sent(browser)["/v1/simulate"]
    rod = {"volume_m3": 7.5e-8, "coercivity_a_m": 12, "remanence_t": 0.004, "saturation_t": 0.027}
    assert simulate["magnetics"] == {"field": "aligned_dipole", "inclination_deg": 51.6, "magnet_a_m2": [0, 0, 0.3],
                                     "rods": [{"axis": [1, 0, 0], **rod}, {"axis": [0, 1, 0], **rod}]}
    assert simulate["settling"] == {"reference": "field", "angle_deg": 10} and simulate["model"] == "nonlinear"
    assert _text(browser, "settling-text").startswith("Settled within 10° of the field line after 6.5 days")
    assert _picture_size(browser, "settling-chart") == [320, 200]

    # optimisation: the job followed to its front; a front point's mass model becomes the design
    _fill(browser, {"op-population": "8", "op-generations": "2"})
    browser.find_element(By.ID, "opt-run").click()
    WebDriverWait(browser, WAIT_S).until(lambda d: _state(d, "optimise") in ("done", "failed", "unavailable"))
    _no_error(browser)
    assert _state(browser, "optimise") == "done" and _text(browser, "opt-percent").startswith("100 %")
    request = _sent(browser)["/v1/design/optimize"]
    assert request["bus"] == {"mass_kg": 100, "size_m": [0.5, 1.5, 1]}
    assert request["variables"] == {"boom_length_m": {"low": 1, "high": 20}, "tip_mass_kg": {"low": 0.5, "high": 20}}
    assert request["objectives"] == ["added_mass_kg", "pointing_rad"] and request["pointing"] == {"index": "ape"}
    assert request["disturbances"] == [{"kind": "constant_body", "torque_n_m": [1e-6, 0, 0]}]
    assert _sent(browser)["/v1/plots/pareto-front"]["front"][0][
        "variables"] == {"boom_length_m": 2.0, "tip_mass_kg": 1.0}
    assert _picture_size(browser, "pareto-chart") == [320, 200]
    loads = browser.find_elements(By.CSS_SELECTOR, "#opt-front button.load-design")
    assert len(loads) == 2
    browser.execute_script("document.body.dataset.state = 'clicked'")
    loads[1].click()
    _wait_done(browser)
    _no_error(browser)
    assert browser.find_element(By.ID, "mode-parts").is_selected()
    assert len(browser.find_elements(By.CSS_SELECTOR, "#parts tbody tr")) == len(boom["mass_model"]["parts"])
    shown = _text(browser, "inertia-result")
    for moment in boom["moments_kg_m2"]:
        assert _as_shown(moment) in shown, (moment, shown)

"""The replay page in a real browser: headless Chromium driven by Selenium.

Screenshots go to the test's folder; with DES_ROBOT_SCREENSHOTS=1 also to docs/view-*.png.
"""

import itertools
import math
import os
import shutil
import time
from pathlib import Path

import pytest

from des_robot.experiments.run import run_scenario
from des_robot.geometry.kinematics import Motion, Pose, pose_at
from des_robot.trace.records import initial_state, read_trace

ROOT = Path(__file__).resolve().parent.parent
CHROMIUM, DRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"

webdriver = pytest.importorskip("selenium.webdriver", reason="selenium is not installed")
if not (Path(CHROMIUM).is_file() and Path(DRIVER).is_file()):
    pytest.skip(f"no {CHROMIUM} or {DRIVER} (make setup installs chromium and "
                f"chromium-driver)", allow_module_level=True)


@pytest.fixture(scope="module")
def browser():
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1400,900",
                "--disable-dev-shm-usage"):
        opts.add_argument(arg)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(DRIVER), options=opts)
    yield driver
    driver.quit()


def open_page(browser, path, fragment=""):
    browser.get(Path(path).resolve().as_uri() + fragment)
    for _ in range(100):
        if browser.execute_script("return !!(window.replay && window.replay.ready)"):
            break
        time.sleep(0.05)
    errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    assert errors == [], errors
    return browser


def screenshot(browser, tmp_path, name):
    path = tmp_path / f"view-{name}.png"
    browser.save_screenshot(str(path))
    if os.environ.get("DES_ROBOT_SCREENSHOTS") == "1":
        shutil.copy(path, ROOT / "docs" / path.name)


def trace_pose(records, t):
    """The pose at ``t`` from the trace's motion records (the simulator's own closed form)."""
    last = None
    for r in records:
        if r["kind"] in ("motion", "end") and r["t"] <= t:
            last = r
    motion = Motion(v=last.get("v", 0.0), w=last.get("w", 0.0)) if last["kind"] == "motion" \
        else Motion(v=0.0, w=0.0)
    return pose_at(Pose(last["x"], last["y"], last["heading"]), motion, t - last["t"])


def trace_state(records, t):
    state = initial_state(records)
    for r in records:
        if r["kind"] == "state" and r["t"] <= t:
            state = r["to"]
    return state


def scrub(browser, t):
    """Move the scrubber to ``t`` as a user's drag does (its value, then an input event)."""
    browser.execute_script(
        "const s = document.getElementById('scrub'); s.value = arguments[0];"
        "s.dispatchEvent(new Event('input'));", t)
    return browser.execute_script("return window.replay.drawn")


def check_moments(browser, records, times):
    view = browser.execute_script("return window.replay.view")
    for t in times:
        drawn = scrub(browser, t)
        assert drawn["t"] == pytest.approx(t, abs=1e-3)
        p = trace_pose(records, drawn["t"])
        assert math.hypot(drawn["x"] - p.x, drawn["y"] - p.y) < 0.01, (t, drawn, p)
        assert math.remainder(drawn["heading"] - p.heading, 2 * math.pi) == \
            pytest.approx(0.0, abs=1e-3)
        px, py = view["ox"] + view["scale"] * p.x, view["oy"] - view["scale"] * p.y
        assert math.hypot(drawn["px"] - px, drawn["py"] - py) <= 1.0
        assert drawn["state"] == trace_state(records, drawn["t"])
        shown = browser.find_element("id", "state").get_attribute("data-state")
        assert shown == drawn["state"]


@pytest.fixture(scope="module")
def hall_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("browser") / "e1-hall"
    run_scenario(ROOT / "sim" / "experiment1.py", out, world="hallway", seed=3, until=40.0,
                 plots=False, view=True)
    return out, list(read_trace(out / "trace.jsonl"))


def test_replay_pose_state_and_window_panel(browser, hall_run, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains

    out, records = hall_run
    open_page(browser, out / "view.html")
    motions = [r for r in records if r["kind"] == "motion"]
    times = [(a["t"] + b["t"]) / 2 for a, b in itertools.pairwise(motions)
             if b["t"] - a["t"] > 0.01][::5][:12]
    assert times
    check_moments(browser, records, times)
    # the URL fragment keeps the time: reload at it
    browser.execute_script("window.replay.setTime(arguments[0])", times[-1])
    assert browser.execute_script("return location.hash") == f"#t={times[-1]:.3f}"
    browser.refresh()
    open_page(browser, out / "view.html", f"#t={times[-1]:.3f}")
    assert browser.execute_script("return window.replay.t") == pytest.approx(times[-1], abs=1e-3)
    # click a contested window on the timeline: the panel names its winner and losers
    selects = [r for r in records if r["kind"] == "select" and r["losers"]]
    assert selects, "the run has no contested window"
    sel = selects[len(selects) // 2]
    tl = browser.find_element("id", "timeline")
    x = browser.execute_script("return window.replay.timelineX(arguments[0])", sel["t"])
    size = tl.size
    ActionChains(browser).move_to_element_with_offset(
        tl, round(x - size["width"] / 2), round(51 - size["height"] / 2)).click().perform()
    shown = browser.execute_script("return window.replay.windowShown")
    assert shown["t"] == pytest.approx(sel["t"], abs=1e-6)
    winner = browser.find_element("id", "window-winner")
    assert winner.get_attribute("data-client") == sel["client"]
    assert sel["command"] in winner.text
    losers = browser.find_elements("css selector", "#window-losers li")
    assert [li.get_attribute("data-client") for li in losers] == [
        c["client"] for c in sel["losers"]]
    # the next-window button steps to the window after it
    after = [r for r in records if r["kind"] in ("select", "held") and r["t"] > sel["t"]]
    browser.find_element("id", "next").click()
    assert browser.execute_script("return window.replay.windowShown.t") == \
        pytest.approx(after[0]["t"], abs=1e-6)
    errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    assert errors == []
    screenshot(browser, tmp_path, "hallway")
    check_bands(browser, records)


def check_bands(browser, records):
    """At scrubbed times, the drawn bands are the embedded ones of the last scan before."""
    scans = [r["t"] for r in records if r["kind"] == "scan"]
    rob = browser.execute_script("return window.replay.data.robots[0]")
    names = [s["name"] for s in rob["ls"]]
    # scans where some band differs from the scan before, and one where none does
    changed = [k for k in range(1, len(scans)) if rob["band"][k] != rob["band"][k - 1]]
    assert changed, "no band changes in the run"
    picks = [*changed[:3], changed[-1], 0]
    for k in picks:
        t = scans[k] + 0.4 * ((scans[k + 1] if k + 1 < len(scans) else scans[k] + 0.5)
                              - scans[k])
        drawn = scrub(browser, t)["bands"]
        assert [b["scan"] for b in drawn] == [k] * len(names), (t, drawn)
        assert [b["name"] for b in drawn] == names
        assert [b["label"] for b in drawn] == [
            rob["ls"][j]["labels"][rob["band"][k][j]] for j in range(len(names))]


@pytest.mark.slow
@pytest.mark.parametrize("experiment", ["experiment1", "experiment2"])
def test_experiment_pages(browser, tmp_path, experiment):
    out = tmp_path / experiment
    run_scenario(ROOT / "sim" / f"{experiment}.py", out, seed=3, plots=False, view=True)
    records = list(read_trace(out / "trace.jsonl"))
    open_page(browser, out / "view.html")
    end = records[-1]["t"]
    check_moments(browser, records, [end * k / 7 + 0.0123 for k in range(7)])
    scrub(browser, end * 0.4)
    screenshot(browser, tmp_path, experiment)


@pytest.mark.slow
def test_fleet_of_100_plays_at_30_fps(browser, tmp_path):
    out = tmp_path / "fleet"
    from des_robot.experiments.run import run_scenario as run
    from des_robot.experiments.scenario import load_scenario

    assert load_scenario(ROOT / "sim" / "fleet.py", {"robots": 100}).robots
    run(ROOT / "sim" / "fleet.py", out, until=120.0, plots=False, view=True,
        params={"robots": 100})
    records = list(read_trace(out / "trace.jsonl"))
    open_page(browser, out / "view.html")
    assert browser.execute_script("return window.replay.data.robots.length") == 100
    pick = browser.execute_script("return window.replay.data.robots[37].name")
    browser.execute_script("window.replay.setRobot(37)")
    mine = [r for r in records if r.get("robot") == pick]
    check_moments(browser, mine, [13.3, 57.7, 101.1])
    browser.execute_script("window.replay.setTime(0); window.replay.speed = 4;"
                           "window.replay.frames = 0; window.replay.play()")
    t0 = time.perf_counter()
    time.sleep(4.0)
    frames = browser.execute_script("window.replay.pause(); return window.replay.frames")
    fps = frames / (time.perf_counter() - t0)
    print(f"fleet of 100: {fps:.1f} frames per second")
    assert fps >= 30
    screenshot(browser, tmp_path, "fleet")

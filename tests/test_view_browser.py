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


def read_last(records, schedule, t):
    """The firing the ring read last by ``t``, from the trace's scans by brute force.

    Each ``scan`` record at ``T`` ends a cycle that began at ``T - cycle``; its slot ``s``
    fired at ``T - cycle + s t_m`` and was read ``t_m`` later. Returns ``(slot, scan index,
    fired)`` of the latest read at or before ``t``, or ``None``.
    """
    best = None
    scans = [r for r in records if r["kind"] == "scan"]
    for k, r in enumerate(scans):
        for s in range(len(schedule.groups)):
            fired = r["t"] - schedule.cycle + s * schedule.t_m
            read = fired + schedule.t_m
            if read <= t and (best is None or read > best[3]):
                best = (s, k, fired, read)
    return None if best is None else best[:3]


def test_the_sonar_group_read_last_is_drawn_at_its_firing_pose(browser, hall_run, tmp_path):
    from des_robot.core.loader import load_model
    from des_robot.geometry.robot import ring_for
    from des_robot.geometry.sonar.firing import FiringSchedule
    from des_robot.runtime.params import Timing

    out, records = hall_run
    model = load_model(ROOT / "models" / "labmate.py")
    timing = Timing.for_robot(model.robot)
    schedule = FiringSchedule.for_ring(ring_for(model), n_groups=timing.n_groups,
                                       v_s=timing.v_s)
    scans = [r for r in records if r["kind"] == "scan"]
    open_page(browser, out / "view.html")
    # before the first echo nothing was read; then, in each slot of a few cycles (the last
    # slot's time lies after the scan record, so the next cycle's first groups come from the
    # record after), the group read last
    assert scrub(browser, 0.5 * schedule.t_m)["sonar"] is None
    times = [scans[k]["t"] - schedule.cycle + (s + 1.5) * schedule.t_m
             for k in (0, 5, len(scans) // 2, len(scans) - 2)
             for s in range(len(schedule.groups))]
    seen = set()
    for t in times:
        slot, k, fired = read_last(records, schedule, t)
        sonar = scrub(browser, t)["sonar"]
        assert sonar["group"] == slot, (t, sonar)
        assert sonar["sensors"] == list(schedule.groups[slot])
        assert sonar["scan"] == k
        assert sonar["ranges"] == [scans[k]["ranges"][i] for i in schedule.groups[slot]]
        assert sonar["fired"] == pytest.approx(fired, abs=2e-6)
        p = trace_pose(records, max(fired, 0.0))
        assert math.hypot(sonar["x"] - p.x, sonar["y"] - p.y) < 0.01
        seen.add(slot)
    assert seen == set(range(len(schedule.groups)))
    screenshot(browser, tmp_path, "sonar")


@pytest.fixture(scope="module")
def bumped_run(tmp_path_factory):
    """sim/restless.py (seed 0) bumps its back into the lab's wall at 61.87 s."""
    out = tmp_path_factory.mktemp("browser") / "restless"
    run_scenario(ROOT / "sim" / "restless.py", out, until=64.0, plots=False, view=True)
    return out, list(read_trace(out / "trace.jsonl"))


def test_clicking_a_bumper_emergency_names_it_and_no_window(browser, bumped_run, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains

    out, records = bumped_run
    ems = [r for r in records if r["kind"] == "emergency"]
    assert ems, "the run has no emergency"
    em = ems[0]
    after = [r for r in records if r["kind"] == "state" and r["t"] == em["t"]]
    open_page(browser, out / "view.html")
    tl = browser.find_element("id", "timeline")
    x = browser.execute_script("return window.replay.timelineX(arguments[0])", em["t"])
    size = tl.size
    ActionChains(browser).move_to_element_with_offset(
        tl, round(x - size["width"] / 2), round(121 - size["height"] / 2)).click().perform()
    shown = browser.execute_script("return window.replay.windowShown")
    assert shown["kind"] == "emergency"
    assert shown["t"] == pytest.approx(em["t"], abs=1e-6)
    panel = browser.find_element("id", "window-emergency")
    assert panel.get_attribute("data-source") == em["source"]
    assert f"{em['source']} \u2192 controller, no window" in panel.text
    assert em["command"] in panel.text
    assert browser.find_element("id", "window-transition").text == (
        f"automaton: {after[0]['from']} \u2192 {after[0]['to']} on {after[0]['cause']}")
    state = browser.find_element("id", "state")
    assert state.get_attribute("data-state") == after[0]["to"]
    assert state.get_attribute("data-emergency") == em["source"]
    errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    assert errors == []
    screenshot(browser, tmp_path, "bumper")
    # selecting a server window deselects the emergency; the panel is the window's again
    browser.find_element("id", "prev").click()
    assert browser.execute_script("return window.replay.emergency") == -1
    assert browser.execute_script("return window.replay.windowShown.kind") == "select"
    assert not browser.find_elements("id", "window-emergency")


@pytest.fixture(scope="module")
def moved_run(tmp_path_factory):
    """sim/deadlock.py: the crate ahead (a mover) stands until 30 s, then is pushed north."""
    out = tmp_path_factory.mktemp("browser") / "deadlock"
    run_scenario(ROOT / "sim" / "deadlock.py", out, seed=0, until=40.0, plots=False,
                 view=True)
    return out, list(read_trace(out / "trace.jsonl"))


def test_a_mover_is_drawn_where_its_records_put_it(browser, moved_run, tmp_path):
    out, records = moved_run
    stretches = [r for r in records if r["kind"] == "mover"]
    assert {r["mover"] for r in stretches} == {"helper"}
    open_page(browser, out / "view.html")
    shape = browser.execute_script("return window.replay.data.world.movers[0]")
    assert shape["name"] == "helper"
    assert shape["pts"]  # the world's outline of it, not a placeholder circle
    for t in (0.0, 20.0, 31.5, 33.0, 38.0):
        scrub(browser, t)
        drawn = browser.execute_script("return window.replay.movers")
        last = [r for r in stretches if r["t"] <= t][-1]
        d = last["v"] * (t - last["t"])
        x, y = last["x"] + d * math.cos(last["heading"]), last["y"] + d * math.sin(last["heading"])
        assert len(drawn) == 1
        assert drawn[0]["name"] == "helper"
        assert math.hypot(drawn[0]["x"] - x, drawn[0]["y"] - y) < 1e-3, (t, drawn, x, y)
    assert drawn[0]["y"] > 4.0  # pushed out of the way by then (it starts at y = 3)
    screenshot(browser, tmp_path, "mover")

"""The studies on a robot that is not the LABMATE (issue 21, findings 5 and 6).

The tug (``tests/data/tug.py``) is a rectangle with eight sonars in an uneven fan declared
with ``angles=`` (a front fan of four 20 degrees apart, flank transducers 40 degrees further
out, one to each side, none behind), its own command and state names, three logical sensors
and its own reaction table; its timing study (``tests/data/tug_timing.py``) is a scenario
function. ``des-robot timing`` used to refuse all of it, and ``des-robot tolerance ring``
analysed a ring of 24 even sensors whatever the model declared.
"""

from __future__ import annotations

import contextlib
import json
import math
import re
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from helpers import assert_one_line_error

import des_robot.studies.timing.sweep as sweep_module
from des_robot.analysis.tolerance import SonarParams
from des_robot.analysis.tolerance.ring import ring_pairs
from des_robot.cli import main
from des_robot.runtime.params import Timing
from des_robot.studies.timing import SensorCosts, reaction_bound
from des_robot.studies.timing.claim import NO_INTERVAL, claim_lines
from des_robot.studies.timing.grid import Grid
from des_robot.studies.timing.runner import load_study
from des_robot.studies.timing.summary import summarize, summary_markdown
from des_robot.studies.timing.sweep import sweep

DATA = Path(__file__).resolve().parent / "data"
TUG, STUDY = DATA / "tug.py", DATA / "tug_timing.py"


@pytest.fixture
def in_process(monkeypatch):
    """Sweeps run on one thread of this process (no worker processes to start)."""

    @contextlib.contextmanager
    def one_thread(given, workers, jobs):
        with ThreadPoolExecutor(1) as ex:
            yield ex

    monkeypatch.setattr(sweep_module, "_executor", one_thread)


def _cli(capsys, *args) -> tuple[int, str, str]:
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


# -- timing -------------------------------------------------------------------------------


def test_a_scenario_function_is_a_study():
    study = load_study(STUDY)
    assert study.scenario.name == "tug-timing"
    assert study.scenario.until == 10.0  # the function's default
    assert study.model.name == "tug"


def test_timing_compares_both_schemes_on_the_tug(capsys, tmp_path, in_process):
    out = tmp_path / "o"
    code, text, err = _cli(capsys, "timing", STUDY, "--replications", "2", "--until", "2",
                           "--out", out)
    assert code == 0, err
    rows = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    assert sorted((r["params"]["scheme"], r["replication"]) for r in rows) == [
        ("centralized", 0), ("centralized", 1), ("distributed", 0), ("distributed", 1)]
    assert {r["params"]["sensors"] for r in rows} == {8}  # the ring as declared
    assert all(r["response_time"]["n"] > 0 for r in rows)  # both schemes commanded the tug
    md = (out / "summary.md").read_text(encoding="utf-8")
    assert "| centralized |" in md
    assert "| distributed |" in md
    # the distributed scheme is the model's three logical sensors, not four of N/4
    assert "in 3 logical sensors: SEE-AHEAD (4), SEE-PORT (2), SEE-STBD (2)" in md
    assert "the distributed one five (3 logical sensors, decider, navigator)" in md
    bound = next(r["bound"] for r in rows if r["params"]["scheme"] == "distributed")
    assert bound == reaction_bound("distributed", 8, Timing(**rows[0]["timing"]),
                                   SensorCosts(**rows[0]["costs"]), y_max=5.0,
                                   logical=[4, 2, 2]).as_dict()
    assert "a ± b: the mean over 2 replications" in text


def test_one_replication_gives_means_and_no_claim(tmp_path):
    # the library path of the CLI's summary (no plots: they cost more than the runs)
    grid = Grid(STUDY, {"scheme": ["centralized", "distributed"], "sensors": [8],
                        "processors": [0]}, replications=1, until=2.0)
    with ThreadPoolExecutor(1) as ex:
        result = sweep(grid, tmp_path / "o", executor=ex)
    md = summary_markdown(summarize(result.rows, grid.axes), grid.axes)
    assert "| centralized |" in md
    assert "| distributed |" in md
    assert "±" not in md
    assert "no confidence interval and no verdict" in md
    assert "--replications 2 or more" in md


def _entry(scheme: str, n: int, response: float, reaction: float, ci: float | None) -> dict:
    def stat(mean: float) -> dict:
        return {"mean": mean, "ci95": ci, "worst": mean, "runs": 1}

    return {"params": {"scheme": scheme, "sensors": n}, "replications": 1 if ci is None else 2,
            "response_time": {"mean": stat(response), "p95": stat(response),
                              "max": stat(response)},
            "reaction_latency": {"mean": stat(reaction), "p95": stat(reaction),
                                 "max": stat(reaction)},
            "reactions": 1, "max_exposure": reaction, "bound": None, "utilisation": 0.3,
            "collisions": 0, "runs_with_collisions": 0}


@pytest.mark.parametrize("ci", [None, 0.001])
def test_the_claim_needs_intervals(ci):
    axes = {"scheme": ["centralized", "distributed"], "sensors": [8, 48]}
    entries = [_entry("centralized", 8, 0.14, 0.56, ci), _entry("distributed", 8, 0.10, 0.54, ci),
               _entry("centralized", 48, 0.36, 0.75, ci),
               _entry("distributed", 48, 0.21, 0.50, ci)]
    [line] = claim_lines(entries, axes)
    md = summary_markdown(entries, axes)
    if ci is None:  # one run per point: the means, no interval, no verdict
        assert NO_INTERVAL in line
        assert "holds" not in line
        assert "intervals apart" not in line
        assert "±" not in md
        assert "0.750 s, distributed 0.500 s" in line
    else:
        assert "(a) holds" in line
        assert "(b) holds" in line
        assert "distributed lower, the intervals apart" in line


def test_varying_the_sensors_of_an_uneven_ring_is_one_line_naming_the_file(capsys, tmp_path):
    code, _, err = _cli(capsys, "timing", STUDY, "--vary", "sensors=8,12",
                        "--replications", "2", "--out", tmp_path / "o")
    assert code == 2
    assert_one_line_error(err, r"tug_timing\.py: --vary sensors=12 \(model 'tug' has 8\): "
                               r"varying the number of sensors re-spaces an evenly spaced "
                               r"ring, and the model's SonarRing declares angles")
    assert "with_sensors" not in err
    assert not (tmp_path / "o" / "results.jsonl").exists()


def test_what_the_model_lacks_is_one_line_naming_the_scenario_file(capsys, tmp_path):
    model = tmp_path / "tug.py"
    model.write_text(TUG.read_text(encoding="utf-8").replace(
        '"PING-POSE": "get-position"', ''), encoding="utf-8")
    study = tmp_path / "lacking.py"
    study.write_text(STUDY.read_text(encoding="utf-8"), encoding="utf-8")
    code, _, err = _cli(capsys, "timing", study, "--replications", "2", "--out",
                        tmp_path / "o")
    assert code == 2
    assert_one_line_error(err, r"lacking\.py: model 'tug': the timing study's navigation "
                               r"needs commands bound to \['get-position'\] \(Robot\.bindings\)")


# -- tolerance ----------------------------------------------------------------------------


def test_tolerance_ring_reports_the_pairs_the_tug_has(capsys):
    code, out, err = _cli(capsys, "tolerance", "ring", "2.0", "--model", TUG, "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["robot"] == "tug"
    pairs = [(tuple(p["sensors"]), round(math.degrees(p["phi_rad"]), 6), p["combines"])
             for p in data["pairs"]]
    assert pairs == [((0, 1), 40, False), ((1, 2), 20, True), ((2, 3), 20, True),
                     ((3, 4), 20, True), ((4, 5), 20, True), ((5, 6), 20, True),
                     ((6, 7), 40, False), ((7, 0), 180, False)]
    fan = data["pairs"][2]
    assert fan["r_m"] == pytest.approx(0.36)  # the tug's mount radius, not 0.38
    # the paper's even-ring formula at the pair's own angle (20 degrees, theta 12.5)
    theta, half = math.radians(12.5), math.radians(10)
    assert fan["d_o_m"] == pytest.approx(0.36 * math.cos(theta) * math.sin(half)
                                         / math.sin(theta - half))
    code, text, _ = _cli(capsys, "tolerance", "ring", "2.0", "--model", TUG)
    assert re.search(r"^robot +tug$", text, re.M)
    assert re.search(r"^pair 2-3: phi +20 +deg$", text, re.M)
    assert "15  deg" not in text  # not an even ring of 24


def test_an_even_ring_of_n_is_still_asked_for_with_sensors(capsys):
    code, out, _ = _cli(capsys, "tolerance", "ring", "2.0", "--model", TUG, "--sensors", "24",
                        "--json")
    data = json.loads(out)
    assert code == 0
    assert data["robot"] == "tug"
    assert data["n_sensors"] == 24
    assert math.degrees(data["phi_rad"]) == pytest.approx(15.0)


def test_every_tolerance_output_names_its_robot(capsys):
    for args in (["region", "2.0"], ["approach", "2.0", "0.5"], ["rotate", "2.0", "5"],
                 ["sideways", "2.0", "0.1"], ["ring", "2.0"],
                 ["plan", "2.0", "--tolerance", "0.3"]):
        for model, name in ((None, "labmate"), (TUG, "tug")):
            extra = [] if model is None else ["--model", str(model)]
            code, out, err = _cli(capsys, "tolerance", *args, *extra, "--json")
            assert code == 0, (args, err)
            assert json.loads(out)["robot"] == name, args


def test_plan_combines_with_the_tugs_closest_neighbour(capsys):
    code, out, err = _cli(capsys, "tolerance", "plan", "2.0", "--model", TUG, "--deadline",
                          "3", "--min-probability", "0.01", "--strategies", "neighbour",
                          "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["neighbour"]["sensors"] == [1, 2]
    assert math.degrees(data["neighbour"]["phi_rad"]) == pytest.approx(20.0)
    assert data["steps"][-1] == {"step": "read", "sensor": 1}


def test_pairs_of_transducers_off_the_mount_circle_take_their_own_distance():
    # two radial transducers 20 degrees apart at 0.3 m and 0.5 m from the centre, one behind
    mounts = [(0.3 * math.cos(a), 0.3 * math.sin(a), a) for a in (math.radians(-10),)]
    mounts += [(0.5 * math.cos(math.radians(10)), 0.5 * math.sin(math.radians(10)),
                math.radians(10)), (-0.2, 0.0, math.pi)]
    pairs = ring_pairs(SonarParams(theta=math.radians(12.5)), 2.0, mounts)
    assert [(p.first, p.second) for p in pairs] == [(0, 1), (1, 2), (2, 0)]
    assert pairs[0].r == pytest.approx(0.4)
    assert pairs[0].result is not None
    assert pairs[1].result is None
    assert "never overlap" in pairs[1].reason

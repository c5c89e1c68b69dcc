"""Timing metrics: the N-sensor model variant, decisions, response times, the server's load,
close onsets from the world geometry, and their pairing with avoiding commands."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from des_robot.geometry import SonarRing, World
from des_robot.geometry.kinematics import wrap_angle
from des_robot.runtime import Timing
from des_robot.studies.timing import SensorCosts, with_sensors
from des_robot.studies.timing.metrics import avoiding
from des_robot.studies.timing.onsets import Onset, close_onsets
from des_robot.studies.timing.onsets import Path as RobotPath
from des_robot.studies.timing.runner import RunSpec, run
from des_robot.studies.timing.sensing import close_entry, ring_layout
from des_robot.studies.timing.stats import describe, mean_ci, t_quantile
from des_robot.trace.metrics import (
    decisions,
    execution_intervals,
    onset_to_reaction,
    server_metrics,
)

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = str(ROOT / "sim" / "timing.py")


# -- the model variant with N transducers ---------------------------------------------------


def test_24_transducers_give_the_models_own_logical_sensors(labmate):
    variant = with_sensors(labmate, 24)
    for name, ls in labmate.sensors.items():
        assert set(variant.sensors[name].sensors) == set(ls.sensors), name
    assert math.isclose(variant.parameters["first_angle"], labmate.parameters["first_angle"])


@pytest.mark.parametrize("n", [4, 8, 12, 16, 24, 48])
def test_each_side_gets_a_quarter_of_the_ring_symmetric_about_its_axis(labmate, n):
    variant = with_sensors(labmate, n)
    groups = [variant.sensors[s].sensors for s in ("LS-FRWD", "LS-LEFT", "LS-BKWD", "LS-RIGHT")]
    assert sorted(i for g in groups for i in g) == list(range(n))
    first = variant.parameters["first_angle"]
    for side, g in enumerate(groups):
        a = first + 2 * math.pi * np.asarray(g) / n
        mean = math.atan2(np.sin(a).sum(), np.cos(a).sum())
        assert len(g) == n // 4
        assert abs(wrap_angle(mean - side * math.pi / 2)) < 1e-9


@pytest.mark.parametrize("n", [6, 0, -4, 10])
def test_a_ring_that_cannot_be_split_in_four_is_refused(n):
    with pytest.raises(ValueError, match=rf"positive multiple of 4 .* got {n}"):
        ring_layout(n)


def test_sensor_costs_are_validated():
    with pytest.raises(ValueError, match=r"\['interpret'\]"):
        SensorCosts(interpret=math.nan)


def test_close_entry_is_the_band_edge_minus_the_hysteresis(labmate):
    assert close_entry(labmate.interpretations["close-far"]) == pytest.approx(0.55)


# -- decisions, response times, server load ---------------------------------------------------

T = Timing()


def rec(t, kind, **fields):
    return {"t": t, "kind": kind, **fields}


TRACE = [
    rec(0.0, "start"),
    rec(0.5, "command", client="nav"),
    rec(0.527, "select", client="nav", command="GO-FRWD", losers=[]),
    rec(0.532, "state", **{"from": "IDLE", "to": "FORWARD", "cause": "GO-FRWD"}),
    rec(0.537, "broadcast", command="GO-FRWD", state="FORWARD", sender="nav"),
    rec(1.0, "command", client="ca"),
    rec(1.001, "command", client="nav"),
    rec(1.027, "select", client="ca", command="TURN-LEFT", losers=[{"client": "nav"}]),
    rec(1.027, "notice", client="nav"),
    rec(1.032, "state", **{"from": "FORWARD", "to": "IDLE", "cause": "TURN-LEFT"}),
    rec(1.332, "state", **{"from": "IDLE", "to": "LEFT", "cause": "TURN-LEFT"}),
    rec(1.337, "broadcast", command="TURN-LEFT", state="LEFT", sender="ca"),
    rec(2.0, "state", **{"from": "LEFT", "to": "IDLE", "cause": "DONE"}),
    rec(2.0, "broadcast", command="DONE", state="IDLE", sender="robot"),
    rec(2.5, "command", client="nav"),
    rec(2.527, "select", client="nav", command="GET-POSITION", losers=[]),
    rec(2.537, "broadcast", command="GET-POSITION", state="IDLE", sender="nav"),
    rec(3.0, "command", client="nav"),
    rec(3.027, "select", client="nav", command="RESET", losers=[]),
    rec(3.032, "reject", client="nav", command="RESET", state="IDLE", reason="no"),
    rec(3.9, "command", client="nav"),
    rec(3.927, "select", client="nav", command="GO-FRWD", losers=[]),
    rec(4.0, "end", state="IDLE"),
]


def test_decisions_follow_each_select_to_its_broadcast_or_refusal():
    d = decisions(TRACE)
    assert [(x.client, x.command, x.outcome) for x in d] == [
        ("nav", "GO-FRWD", "executed"), ("ca", "TURN-LEFT", "executed"),
        ("nav", "GET-POSITION", "executed"), ("nav", "RESET", "refused"),
        ("nav", "GO-FRWD", "pending")]
    assert [x.state for x in d[:3]] == ["IDLE", "FORWARD", "IDLE"]
    assert [x.changed for x in d[:3]] == [True, True, False]
    assert d[1].queue == 2
    assert d[1].t_end == 1.337  # the DONE broadcast from the robot closes no decision


def test_response_time_is_the_time_between_executed_commands():
    assert execution_intervals(decisions(TRACE)) == [0.8, 1.2]


def test_server_metrics_from_the_trace():
    m = server_metrics(TRACE, decisions(TRACE), T, 4.0)
    assert m["selections"] == 5
    assert m["cleared"] == 1
    assert m["refused"] == 1
    assert m["queue_max"] == 2
    assert m["selected_share"] == {"ca": 0.2, "nav": 0.8}
    assert m["commands_sent"] == {"ca": 1, "nav": 5}
    # busy from W + L before each select to its broadcast (+ c after a refusal; the last
    # decision to the end of the run)
    busy = (0.537 - 0.505) + (1.337 - 1.005) + (2.537 - 2.505) + (3.032 + 0.005 - 3.005) \
        + (4.0 - 3.905)
    assert m["utilisation"] == pytest.approx(busy / 4.0)


def test_avoiding_commands_by_role():
    d = decisions(TRACE)
    assert [x.command for x in avoiding(d, {"ca": "avoidance"}, ("FORWARD", "BACKWARD"))] == [
        "TURN-LEFT"]
    # a central client's command counts when it changed a FORWARD/BACKWARD state
    central = avoiding(d, {"ca": "central", "nav": "central"}, ("FORWARD", "BACKWARD"))
    assert [x.command for x in central] == ["TURN-LEFT"]
    assert avoiding(d, {"nav": "navigation"}, ("FORWARD",)) == []


def test_reaction_latency_pairs_onsets_with_the_next_avoiding_command():
    reactions = avoiding(decisions(TRACE), {"ca": "avoidance"}, ("FORWARD",))
    onsets = [Onset(0.9, 1.032, "FORWARD"),   # answered by the TURN (selected at 1.027)
              Onset(0.6, 0.7, "FORWARD"),     # over before any reaction: lapsed
              Onset(3.5, None, "FORWARD")]    # still on at the end, nothing came
    out = onset_to_reaction(sorted(onsets, key=lambda o: o.t), reactions, 4.0)
    assert out["n"] == 1
    assert out["max"] == pytest.approx(1.337 - 0.9)
    assert out["lapsed"] == 2
    assert out["max_exposure"] == pytest.approx(4.0 - 3.5)
    assert out["worst"]["answered"] is False


# -- close onsets from the geometry ------------------------------------------------------------


def test_the_onset_of_a_wall_ahead_is_found_where_the_geometry_puts_it():
    world = World("box", shapely.box(0.0, -5.0, 10.0, 5.0))
    ring = SonarRing(n=24, first_angle=math.radians(7.5))
    front = (21, 22, 23, 0, 1, 2)
    v, t0, x0 = 0.3, 1.0, 5.0
    records = [rec(0.0, "motion", x=x0, y=0.0, heading=0.0, v=0.0, w=0.0),
               rec(t0, "motion", x=x0, y=0.0, heading=0.0, v=v, w=0.0),
               rec(t0, "state", **{"from": "IDLE", "to": "FORWARD", "cause": "GO-FRWD"})]
    onsets = close_onsets(records, world, ring, {"FORWARD": front}, 0.55, horizon=30.0)
    # transducer 0 (7.5 degrees off the heading, 11 degree cone) sees the wall square on
    apex = 0.38 * math.cos(math.radians(7.5))
    expected = t0 + (10.0 - 0.55 - apex - x0) / v
    assert len(onsets) == 1
    assert onsets[0].t == pytest.approx(expected, abs=1e-4)
    assert onsets[0].state == "FORWARD"
    path = RobotPath(records)
    assert float(np.min(ring.ranges(world, path.pose(onsets[0].t + 1e-3), front))) < 0.55
    assert float(np.min(ring.ranges(world, path.pose(onsets[0].t - 1e-3), front))) > 0.55


def test_no_onset_while_the_state_is_not_one_table_1_reacts_in():
    world = World("box", shapely.box(0.0, -5.0, 10.0, 5.0))
    ring = SonarRing(n=24, first_angle=math.radians(7.5))
    records = [rec(0.0, "motion", x=9.2, y=0.0, heading=0.0, v=0.0, w=0.0)]
    assert close_onsets(records, world, ring, {"FORWARD": (0,)}, 0.55, horizon=5.0) == []
    # in FORWARD while already close: the onset is the state change
    records.append(rec(2.0, "state", **{"from": "IDLE", "to": "FORWARD", "cause": "GO-FRWD"}))
    out = close_onsets(records, world, ring, {"FORWARD": (0,)}, 0.55, horizon=5.0)
    assert [(o.t, o.end) for o in out] == [(2.0, None)]


# -- the two schemes, run -------------------------------------------------------------------


@pytest.fixture(scope="module")
def central_runs():
    return {n: run(RunSpec(SCENARIO, "centralized", n, 1, 0, 40.0)) for n in (8, 48)}


def test_the_central_controller_issues_one_command_per_serial_pass(central_runs):
    t, c = T, SensorCosts(read=0.002, interpret=0.003)
    for n, r in central_runs.items():
        floor = n * c.per_sensor + t.decision_time + 4 * t.message_latency \
            + t.server_window + t.server_latency
        rt = r["response_time"]
        assert rt["n"] > 50
        assert min(rt["p50"], rt["mean"]) >= floor - 1e-9, n
        assert r["server"]["selected_share"] == {"central": 1.0}
        assert r["server"]["cleared"] == 0  # one client: nothing ever competes
    assert central_runs[48]["response_time"]["p50"] > central_runs[8]["response_time"]["p50"]


def test_the_distributed_schemes_clients_share_the_server():
    r = run(RunSpec(SCENARIO, "distributed", 24, 0, 0, 40.0))
    share = r["server"]["selected_share"]
    assert set(share) == {"collision-avoidance", "navigator"}
    assert r["reaction_latency"]["onsets"] > 0
    assert r["reaction_latency"]["n"] > 0
    # the navigator's cycle: its decision and a server round trip, whatever N
    assert r["response_time"]["p50"] >= T.decision_time + 4 * T.message_latency - 1e-9
    assert r["response_time"]["p50"] < 0.2
    assert 0 < r["server"]["utilisation"] < 1


# -- statistics --------------------------------------------------------------------------------


def test_statistics():
    assert describe([]) == {"n": 0, "mean": None, "p50": None, "p95": None, "max": None}
    m, half = mean_ci([2.0, 4.0])
    assert m == 3.0
    assert half == pytest.approx(12.706 * math.sqrt(2.0) / math.sqrt(2))
    assert t_quantile(35) == t_quantile(30)  # between table rows: the wider one
    with pytest.raises(ValueError, match="degrees of freedom"):
        t_quantile(0)

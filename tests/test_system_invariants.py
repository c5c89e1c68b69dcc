"""Invariants every trace must keep, checked on runs of experiments 1 and 2 and on random clients.

Nothing here depends on a particular trajectory: each check reconstructs what the server and
the controller must have done from the trace's own records and compares.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from des_robot.core.sensors import ClientKind, ClientSpec
from des_robot.experiments.build import prepare
from des_robot.experiments.run import run_scenario
from des_robot.experiments.scenario import load_scenario
from des_robot.geometry import Pose, World
from des_robot.runtime import ClientDef, Simulation, Timing
from des_robot.runtime.options import RunOptions
from des_robot.trace import read_trace

ROOT = Path(__file__).resolve().parent.parent
EXPERIMENTS = {name: load_scenario(ROOT / "sim" / f"{name}.py")
               for name in ("experiment1", "experiment2")}
WORLDS = ("lab", "hallway")
EPS = 1e-7  # the trace rounds times to 1e-9 s


def run(name: str, world: str, seed: int, until: float):
    prep = prepare(EXPERIMENTS[name], world=world, seed=seed)
    prep.sim.run(until)
    return prep


# -- the checks ----------------------------------------------------------------------------


def entry(r: dict) -> tuple:
    return (r["client"], r["command"], r["arg"])


def check_selections(records: list[dict], timing: Timing, *, static: bool = True) -> int:
    """Every select took exactly the window's commands and a highest-priority one among them.

    The window of a select at time t closed at t - server_latency; it holds every command
    that had reached the server by then (sent + message_latency) and was not yet selected
    or cleared. Returns the number of selects checked.
    """
    c, lat = timing.message_latency, timing.server_latency
    pending: list[dict] = []
    n = 0
    for r in records:
        if r["kind"] == "command":
            pending.append(r)
        elif r["kind"] == "held":
            # a window's commands of a lower priority than the running motion's, cleared
            # when the window closed (the rest of the window is selected after the latency)
            for x in r["losers"]:
                match = next((p for p in pending if entry(p) == entry(x)), None)
                assert match is not None, f"held at {r['t']} names {entry(x)}, never sent"
                assert match["t"] + c <= r["t"] + EPS, f"{entry(x)} held before it arrived"
                assert x["priority"] > r["priority"], r
                pending.remove(match)
        elif r["kind"] == "select":
            n += 1
            close = r["t"] - lat
            competing = [(entry(r), r["priority"])] + [(entry(x), x["priority"])
                                                       for x in r["losers"]]
            taken = []
            for key, prio in competing:  # each client's commands arrive in order: oldest first
                match = next((p for p in pending if entry(p) == key), None)
                assert match is not None, f"select at {r['t']} names {key}, never sent"
                assert match["t"] + c <= close + EPS, f"{key} selected before it arrived"
                if static:
                    assert prio == match["priority"]
                pending.remove(match)
                taken.append(match)
            left_behind = [p for p in pending if p["t"] + c < close - EPS]
            assert left_behind == [], f"select at {r['t']} ignored {left_behind}"
            assert r["priority"] == min(p for _, p in competing), r
            if static:
                assert r["priority"] == min(p["priority"] for p in taken)
    return n


def check_notices(records: list[dict]) -> None:
    """Right after each select or hold, one notice per loser, naming the winning command."""
    for i, r in enumerate(records):
        if r["kind"] not in ("select", "held"):
            continue
        after = records[i + 1:i + 1 + len(r["losers"])]
        assert all(x["kind"] == "notice" and x["t"] == r["t"] for x in after), after
        assert Counter(x["client"] for x in after) == Counter(x["client"] for x in r["losers"])
        assert all((x["command"], x["arg"]) == (r["command"], r["arg"]) for x in after)
    assert sum(r["kind"] == "notice" for r in records) == sum(
        len(r["losers"]) for r in records if r["kind"] in ("select", "held"))


def check_controller_inputs(records: list[dict], automaton, motions: set[str]) -> None:
    """Only the selected command, an emergency's BUMP or DONE changes the state, and only
    along the automaton's transitions, never from one motion straight into another."""
    state = automaton.initial
    selected = None  # the command the controller is executing
    emergency_at = None
    for r in records:
        kind = r["kind"]
        if kind == "select":
            selected = r["command"]
        elif kind == "emergency":
            emergency_at = r["t"]
        elif kind == "reject":
            assert r["command"] == selected, r
            assert r["state"] == state
        elif kind == "state":
            assert r["from"] == state, r
            cause = r["cause"]
            if cause == "BUMP":
                assert emergency_at == r["t"], r
            elif cause != "DONE":
                assert cause == selected, r
            assert automaton.step(r["from"], cause) == r["to"], r
            assert not (r["from"] in motions and r["to"] in motions), r
            state = r["to"]
        elif kind == "end":
            assert r["state"] == state


def check_all(records, timing, automaton, motions) -> int:
    assert [r["kind"] for r in records[:1]] == ["start"]
    assert records[-1]["kind"] == "end"
    assert all(list(r)[:2] == ["t", "kind"] for r in records)
    times = [r["t"] for r in records]
    assert times == sorted(times)
    n = check_selections(records, timing)
    check_notices(records)
    check_controller_inputs(records, automaton, motions)
    return n


@pytest.fixture(scope="module")
def motions(labmate_module) -> set[str]:
    return set(labmate_module.MOTION)


# -- the experiments -----------------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("world", WORLDS)
@pytest.mark.parametrize("name", sorted(EXPERIMENTS))
def test_experiment_traces_keep_every_invariant(name, world, seed, motions):
    prep = run(name, world, seed, until=90.0)
    n = check_all(prep.sim.trace.records, prep.sim.timing, prep.model.automaton, motions)
    assert n == prep.sim.server.selections > 0


@pytest.mark.parametrize("seed", range(10))
@pytest.mark.parametrize("world", WORLDS)
@pytest.mark.parametrize("name", sorted(EXPERIMENTS))
def test_long_experiment_traces_keep_every_invariant(name, world, seed, motions):
    # With the default parameters experiments 1 and 2 in both worlds over ten seeds have no
    # collision (docs/simulation.md); how often experiment 2 reaches its goal is
    # tests/test_seeds.py's business (not every seed does in the hallway). The paper's
    # all-close deadlock does occur, briefly, beside the hallway's cart: the report counts it.
    prep = run(name, world, seed, until=600.0)
    records = prep.sim.trace.records
    n = check_all(records, prep.sim.timing, prep.model.automaton, motions)
    assert n == prep.sim.server.selections > 0
    assert [r for r in records if r["kind"] == "collision"] == []


def test_the_checks_catch_a_wrong_selection(labmate, motions):
    """The checker is not vacuous: a doctored trace fails it."""
    records = [
        {"t": 0.0, "kind": "start"},
        {"t": 1.0, "kind": "command", "client": "a", "priority": 5, "command": "STOP",
         "arg": None},
        {"t": 1.0, "kind": "command", "client": "b", "priority": 2, "command": "STOP",
         "arg": None},
        {"t": 1.027, "kind": "select", "client": "a", "priority": 5, "command": "STOP",
         "arg": None, "seq": 1, "losers": [{"client": "b", "priority": 2, "command": "STOP",
                                             "arg": None}]},
        {"t": 1.027, "kind": "notice", "client": "b", "command": "STOP", "arg": None},
        {"t": 2.0, "kind": "end", "state": "IDLE"},
    ]
    with pytest.raises(AssertionError):
        check_selections(records, Timing())
    records[3]["losers"] = []  # b silently dropped from the window
    records[3]["priority"] = 5
    with pytest.raises(AssertionError, match="ignored"):
        check_selections(records, Timing())
    bad_state = [{"t": 0.0, "kind": "start"},
                 {"t": 1.0, "kind": "state", "from": "FORWARD", "to": "LEFT",
                  "cause": "TURN-LEFT"}]
    with pytest.raises(AssertionError):
        check_controller_inputs(bad_state, labmate.automaton, motions)


# -- random clients --------------------------------------------------------------------------

ROOM = World("room", shapely.box(0.0, 0.0, 20.0, 20.0))
QUERIES = ("STOP", "GET-POSITION", "READ-SONAR", "RESET")  # none moves the robot


def timed_sender(plan):
    def process(ctx):
        for t, cmd in plan:
            if t > ctx.env.now:
                yield ctx.env.timeout(t - ctx.env.now)
            ctx.send(cmd)
        yield ctx.env.timeout(0)

    return process


# send times on a 5 ms grid, so that arrivals often fall on a window's edges
plans = st.lists(st.tuples(st.integers(0, 200).map(lambda k: k * 0.005),
                           st.sampled_from(QUERIES)), max_size=8).map(sorted)
clients = st.lists(st.tuples(st.integers(1, 10), plans), min_size=1, max_size=4)


@settings(max_examples=25, deadline=None)
@given(clients=clients, seed=st.integers(0, 2**16))
def test_random_clients_always_get_highest_priority_selection(labmate, motions, clients, seed):
    defs = [ClientDef(ClientSpec(f"c{i}", ClientKind.GENERAL_CONTROLLER, prio),
                      timed_sender(plan)) for i, (prio, plan) in enumerate(clients)]
    sim = Simulation(labmate, ROOM, Pose(10.0, 10.0, 0.0), defs, seed=seed,
                     options=RunOptions(record_scans=False))
    sim.run(2.0)
    records = sim.trace.records
    n = check_all(records, sim.timing, labmate.automaton, motions)
    sent = sum(len(plan) for _, plan in clients)
    decided = n + sum(r["kind"] == "notice" for r in records)
    assert decided == sent  # every command was selected or cleared, none lost


# -- reproducibility ----------------------------------------------------------------------------


@pytest.mark.parametrize("world", WORLDS)
@pytest.mark.parametrize("name", sorted(EXPERIMENTS))
def test_same_seed_gives_a_byte_identical_trace(tmp_path, name, world):
    path = ROOT / "sim" / f"{name}.py"
    for out in ("a", "b"):
        run_scenario(path, tmp_path / out, world=world, seed=7, until=60.0, plots=False)
    for name in ("trace.jsonl", "server.log", "summary.json"):
        first = (tmp_path / "a" / name).read_bytes()
        assert first == (tmp_path / "b" / name).read_bytes(), name
        assert len(first) > 0


TIE_SCENARIO = '''
from des_robot import Scenario, custom


def twin(ctx):
    for k in range(12):
        yield ctx.env.timeout(1.0 + k - ctx.env.now)
        ctx.send("GET-POSITION")


scenario = Scenario(
    name="ties", model={model!r}, world={world!r},
    clients=[custom("left", twin, priority=4), custom("right", twin, priority=4)],
    until=14.0,
)
'''


def test_a_different_seed_changes_the_tie_breaks(tmp_path):
    """Experiments 1 and 2 give every client its own priority, so they never tie; two
    equal-priority clients sending at the same instants do, and the seed decides."""
    scenario = tmp_path / "ties.py"
    scenario.write_text(TIE_SCENARIO.format(model=str(ROOT / "models" / "labmate.py"),
                                            world=str(ROOT / "sim" / "worlds" / "lab.json")),
                        encoding="utf-8")
    winners = {}
    for seed in range(3):
        out = tmp_path / f"s{seed}"
        run_scenario(scenario, out, seed=seed, plots=False)
        sels = [r for r in read_trace(out / "trace.jsonl") if r["kind"] == "select"]
        assert len(sels) == 12
        assert all(len(s["losers"]) == 1 and s["losers"][0]["priority"] == 4 for s in sels)
        winners[seed] = tuple(s["client"] for s in sels)
    assert len(set(winners.values())) > 1  # the seed changes who wins
    assert all(set(w) == {"left", "right"} for w in winners.values())
    run_scenario(scenario, tmp_path / "again", seed=1, plots=False)
    again = [r["client"] for r in read_trace(tmp_path / "again" / "trace.jsonl")
             if r["kind"] == "select"]
    assert tuple(again) == winners[1]

"""The runtime's fast paths give exactly what the plain code they stand for gives."""

from __future__ import annotations

import json
import math
import re
from collections import deque

import pytest
import shapely

from des_robot.core.sensors import ClientKind, ClientSpec
from des_robot.errors import SimulationError
from des_robot.geometry import Pose, World
from des_robot.runtime import ClientDef, Simulation, Timing
from des_robot.runtime.context import _made_key
from des_robot.runtime.messages import Broadcast, CommandMsg, broadcast, command_msg
from des_robot.trace import Trace
from des_robot.trace.records import _ROUNDED, _clean, _dumps, _round, _rounded

ROOM = World("room", shapely.box(0.0, 0.0, 20.0, 20.0))
CENTRE = Pose(10.0, 10.0, 0.0)


def spec(name: str, priority: int) -> ClientSpec:
    return ClientSpec(name, ClientKind.GENERAL_CONTROLLER, priority)


def pusher(command, arg, period):
    def process(ctx):
        while True:
            yield ctx.decide()
            ctx.send(command, arg)
            yield ctx.env.any_of([ctx.env.timeout(period), ctx.next_broadcast()])

    return process


def competing(model, *, trace=None, **timing):
    clients = [ClientDef(spec("turner", 3), pusher("TURN-LEFT", 10, 1.3)),
               ClientDef(spec("walker", 5), pusher("GO-FRWD", 2, 0.9)),
               ClientDef(spec("asker", 5), pusher("GET-POSITION", None, 0.9))]
    sim = Simulation(model, ROOM, CENTRE, clients, seed=3, trace=trace,
                     timing=Timing().with_(**timing), record_scans=False)
    sim.run(8.0)
    return sim


# -- the trace ------------------------------------------------------------------------------


@pytest.mark.parametrize("value", [0.0, -0.0, 1e-10, -1e-10, 0.1 + 0.2, 2.5e-9, 1e300, -7.0,
                                   math.pi, math.nan, math.inf, -math.inf])
def test_cached_rounding_is_the_rounding(value):
    _ROUNDED.clear()
    first, again = _rounded(value), _rounded(value)
    expected = _round(value)
    for got in (first, again):
        assert repr(got) == repr(expected)  # also the sign of zero and None


def test_zero_and_minus_zero_share_a_cache_entry_and_both_round_to_plus_zero():
    _ROUNDED.clear()
    assert repr(_rounded(-0.0)) == repr(_rounded(0.0)) == "0.0"


def test_the_prebuilt_encoder_writes_what_json_dumps_writes():
    recs = [{"t": 0.5, "kind": "select", "client": "a", "arg": None, "losers": []},
            {"t": 1.0, "kind": "x", "v": math.nan, "w": -math.inf, "nested": {"a": [1, 2.5]},
             "s": "é\n\"", "b": True, 3: "int key"}]
    for rec in recs:
        assert _dumps(rec) == json.dumps(rec, separators=(",", ":"))


def test_the_encoder_fails_as_json_dumps_fails():
    with pytest.raises(TypeError, match="not JSON serializable"):
        _dumps({"t": 0.0, "kind": "x", "obj": object()})
    loop: dict = {}
    loop["self"] = loop
    with pytest.raises(ValueError, match="Circular reference"):
        _dumps({"t": 0.0, "kind": "x", "loop": loop})


class Flo(float):
    pass


def test_emit_treats_every_type_as_before():
    tr = Trace()
    rec = tr.emit(1, "k", f=Flo(0.30000000004), i=3, b=False, s="x", n=None, lst=[1.0000000001],
                  neg=-0.0, nan=math.nan)
    assert rec == {"t": 1.0, "kind": "k", "f": _round(Flo(0.30000000004)), "i": 3, "b": False,
                   "s": "x", "n": None, "lst": _clean([1.0000000001]), "neg": 0.0, "nan": None}
    assert repr(rec["neg"]) == "0.0"


def test_a_trace_records_only_when_it_keeps_or_writes(tmp_path):
    assert Trace().recording
    written = Trace(tmp_path / "t.jsonl", keep=False)
    assert written.recording
    written.close()
    quiet = Trace(keep=False)
    assert not quiet.recording
    quiet.count("select")
    assert quiet.counts == {"select": 1}
    assert quiet.records == []

    class Loud(Trace):
        def emit(self, t, kind, **fields):
            return super().emit(t, kind, **fields)

    assert Loud(keep=False).recording  # an overridden emit is always called


def test_a_quiet_trace_counts_what_a_recording_trace_records(labmate):
    loud = competing(labmate, trace=Trace())
    quiet = competing(labmate, trace=Trace(keep=False))
    assert quiet.trace.counts == loud.trace.counts
    assert quiet.server.selections == loud.server.selections
    assert sum(c.notices for c in quiet.contexts.values()) == \
        sum(c.notices for c in loud.contexts.values()) > 0


# -- messages and commands ----------------------------------------------------------------


def test_fast_messages_equal_the_dataclasses(labmate):
    sig = spec("a", 5)
    cmd = labmate.commands.make("GO-FRWD", 2)
    from des_robot.runtime.messages import Signature

    s = Signature(sig.name, sig.kind, sig.priority)
    assert command_msg(s, cmd, 1.5, 7) == CommandMsg(s, cmd, 1.5, 7)
    assert repr(command_msg(s, cmd, 1.5, 7)) == repr(CommandMsg(s, cmd, 1.5, 7))
    assert broadcast(cmd, "a", "IDLE", 2.0) == Broadcast(cmd, "a", "IDLE", 2.0)
    assert hash(broadcast(cmd, "a", "IDLE", 2.0)) == hash(Broadcast(cmd, "a", "IDLE", 2.0))


def test_only_arguments_that_make_equal_commands_share_a_key():
    assert _made_key("GO-FRWD", 2) == _made_key("GO-FRWD", 2.0)
    assert _made_key("STOP", None) == ("STOP", None)
    for arg in (0.0, -0.0, True, "2", Flo(2.0)):
        assert _made_key("GO-FRWD", arg) is None
    assert _made_key("GO-FRWD", 0) == ("GO-FRWD", 0)


def test_remembered_commands_are_the_commands_made_and_errors_stay(labmate):
    made = []

    def process(ctx):
        yield ctx.env.timeout(0.1)
        for _ in range(2):
            for name, arg in (("GO-FRWD", 2), ("GO-FRWD", 2.0), ("GO-FRWD", -0.0),
                              ("GO-FRWD", 0), ("TURN-LEFT", 45), ("STOP", None)):
                made.append((name, arg, ctx.send(name, arg).command))
        for bad in (("GO-FRWD", -1), ("GO-FRWD", True), ("NOPE", None), ("STOP", 1.0)):
            with pytest.raises((ValueError, TypeError)) as err:
                ctx.send(*bad)
            with pytest.raises(err.type, match=re.escape(str(err.value))):
                ctx.send(*bad)  # the same error the second time

    Simulation(labmate, ROOM, CENTRE, [ClientDef(spec("a", 5), process)],
               record_scans=False).run(0.5)
    assert len(made) == 12
    for name, arg, cmd in made:
        fresh = labmate.commands.make(name, arg)
        assert cmd == fresh
        assert repr(cmd) == repr(fresh)
        assert str(cmd) == str(fresh)


# -- the inbox and the sensors ---------------------------------------------------------------


def test_the_inbox_look_back_takes_the_deliveries_after_the_mark(labmate):
    sim = Simulation(labmate, ROOM, CENTRE, [], record_scans=False)
    sim.add_client(ClientDef(spec("a", 5), pusher("STOP", None, 0.5)))
    ctx = sim.contexts["a"]
    for n in range(300):
        ctx._received = 0
        ctx._log = deque(maxlen=256)
        for i in range(n):
            ctx._received += 1
            ctx._log.append((ctx._received, i))
        for mark in (-5, 0, 1, n // 2, n - 1, n, n + 3):
            assert ctx._since(mark) == [m for k, m in ctx._log if k > mark]


def test_reading_all_sensors_at_once_is_reading_them_one_by_one(labmate):
    inputs = {"r": "LS-RIGHT", "l": "LS-LEFT", "f": "LS-FRWD", "b": "LS-BKWD"}

    def run(batch):
        seen = []

        def process(ctx):
            while True:
                yield ctx.next_scan()
                seen.append(ctx.events(inputs) if batch else
                            {k: ctx.event(s) for k, s in inputs.items()})
                if len(seen) % 7 == 0:
                    ctx.send("TURN-LEFT", 90)

        Simulation(labmate, ROOM, Pose(0.8, 10.0, 0.0),
                   [ClientDef(spec("a", 5), process)]).run(20.0)
        return seen

    together, apart = run(True), run(False)
    assert len(together) > 50
    assert together == apart
    assert {v for e in together for v in e.values()} == {"c", "f"}
    sim = Simulation(labmate, ROOM, CENTRE, [], record_scans=False)
    sim.add_client(ClientDef(spec("b", 5), pusher("STOP", None, 0.5)))
    ctx = sim.contexts["b"]
    with pytest.raises(ValueError, match="unknown logical sensor 'LS-NOPE'"):
        ctx.events({"x": "LS-FRWD", "y": "LS-NOPE"})
    with pytest.raises(ValueError, match="unknown logical sensor 'LS-NOPE'"):
        ctx.event("LS-NOPE")


# -- the server ------------------------------------------------------------------------------


@pytest.mark.parametrize("timing", [{}, {"server_latency": 0.0}, {"message_latency": 0.0},
                                    {"server_window": 0.0, "server_latency": 0.0,
                                     "message_latency": 0.0}, {"start_time": 0.1}])
def test_decisions_follow_the_documented_timeline(labmate, timing):
    sim = competing(labmate, **timing)
    t = Timing().with_(**timing)
    c, w, lat = t.message_latency, t.server_window, t.server_latency
    commands, selects = sim.trace.of("command"), sim.trace.of("select")
    assert len(selects) > 5
    assert any(s["losers"] for s in selects)
    # the first window opens when the first command arrives, and is decided W + L later
    assert selects[0]["t"] == pytest.approx(commands[0]["t"] + c + w + lat)
    # each executed command is broadcast two message latencies (plus the start time of a
    # motion) after its selection
    broadcasts = [b for b in sim.trace.of("broadcast") if b["sender"] != "robot"]
    for b in broadcasts:
        gaps = [b["t"] - s["t"] for s in selects if s["t"] <= b["t"]]
        assert min(gaps) == pytest.approx(2 * c) or min(gaps) == pytest.approx(
            2 * c + t.start_time) or min(gaps) == pytest.approx(2 * c + t.stop_time)


def test_a_failing_priority_function_stops_the_run_naming_it_and_the_server_stays_down(labmate):
    calls = []

    def f(msg, state):
        calls.append(state)
        if len(calls) == 3:
            raise KeyError("boom")
        return 4

    clients = [ClientDef(spec("walker", 5), pusher("GO-FRWD", 2, 0.9)),
               ClientDef(spec("back", 4), pusher("STOP", None, 0.7))]
    sim = Simulation(labmate, ROOM, CENTRE, clients, seed=3, priorities={"walker": f},
                     record_scans=False)
    # the user's function raised: the run stops naming it and its line (SimPy hands the
    # server's failure on one event later, as for a failed process)
    line = f.__code__.co_firstlineno + 3
    with pytest.raises(SimulationError, match=rf"a process raised KeyError: 'boom' \(in f, "
                                              rf".*test_runtime_fastpaths\.py:{line}\)"):
        sim.run(10.0)
    selections = sim.server.selections
    sim.env.run(until=sim.env.now + 3.0)  # the server stays down: no more decisions
    assert sim.server.selections == selections
    assert sim.server.pending

"""The runtime's fast paths give exactly what the plain code they stand for gives."""

from __future__ import annotations

import json
import math
import re
from collections import deque

import pytest
import shapely
from hypothesis import example, given, settings
from hypothesis import strategies as st

from des_robot.core.sensors import ClientKind, ClientSpec
from des_robot.errors import SimulationError
from des_robot.geometry import Pose, World
from des_robot.runtime import ClientDef, Simulation, Timing
from des_robot.runtime.context import _made_key
from des_robot.runtime.messages import Broadcast, CommandMsg, broadcast, command_msg
from des_robot.runtime.options import RunOptions
from des_robot.trace import Trace
from des_robot.trace.records import _clean, _dumps, _line, _plain, _round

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
                     timing=Timing().with_(**timing), options=RunOptions(record_scans=False))
    sim.run(8.0)
    return sim


# -- the trace ------------------------------------------------------------------------------


@pytest.mark.parametrize("value", [0.0, -0.0, 1e-10, -1e-10, 0.1 + 0.2, 2.5e-9, 1e300, -7.0,
                                   math.pi, math.nan, math.inf, -math.inf])
def test_cached_rounding_is_the_rounding(value):
    tr = Trace()
    first, again = tr._rounded(value), tr._rounded(value)
    expected = _round(value)
    for got in (first, again):
        assert repr(got) == repr(expected)  # also the sign of zero and None
    assert repr(tr.emit(value, "k", v=value)["v"]) == repr(expected)


def test_zero_and_minus_zero_share_a_cache_entry_and_both_round_to_plus_zero():
    tr = Trace()
    assert repr(tr._rounded(-0.0)) == repr(tr._rounded(0.0)) == "0.0"
    assert len(tr._memo) == 1


def test_the_prebuilt_encoder_writes_what_json_dumps_writes():
    recs = [{"t": 0.5, "kind": "select", "client": "a", "arg": None, "losers": []},
            {"t": 1.0, "kind": "x", "v": math.nan, "w": -math.inf, "nested": {"a": [1, 2.5]},
             "s": "é\n\"", "b": True, 3: "int key"}]
    for rec in recs:
        assert _dumps(rec) == json.dumps(rec, separators=(",", ":"))


FLOATS = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False),
    st.floats(min_value=-1e-3, max_value=1e-3),  # around and below 1e-4: repr's exponents
    st.floats(min_value=1e15, max_value=1e17) | st.floats(min_value=-1e17, max_value=-1e15),
    st.sampled_from([0.0, -0.0, 5e-324, 1e-9, 2.5e-9, 1e-4, 9.999999999999999e-05, 1e16,
                     9999999999999998.0, 1e300, -1.7976931348623157e308, 0.1 + 0.2]),
    st.floats(allow_nan=False, allow_infinity=False).map(lambda x: round(x, 9)),
)
LEAVES = st.one_of(
    st.none(), st.booleans(), FLOATS,
    st.integers(min_value=-(2 ** 70), max_value=2 ** 70),  # past orjson's 64 bits too
    st.text(),  # any code point: non-ASCII, control characters, DEL, lone surrogates
    st.text(alphabet=st.characters(min_codepoint=32, max_codepoint=126)),  # printable ASCII
    st.text(alphabet="0123456789.e+-E\"\\\x7f\x00"),
)
RECORDS = st.recursive(
    LEAVES, lambda inner: st.lists(inner, max_size=5) | st.tuples(inner, inner)
    | st.dictionaries(st.text(max_size=6), inner, max_size=5), max_leaves=30)


ASCII = st.text(alphabet=st.characters(min_codepoint=32, max_codepoint=126), max_size=8)
TYPICAL = st.recursive(  # what the simulator writes: ASCII names, rounded moderate floats
    st.one_of(st.none(), st.booleans(), st.integers(min_value=-(2 ** 63), max_value=2 ** 64 - 1),
              ASCII, st.floats(min_value=-1e6, max_value=1e6).map(lambda x: round(x, 9))),
    lambda inner: st.lists(inner, max_size=5) | st.dictionaries(ASCII, inner, max_size=4),
    max_leaves=20)


@settings(max_examples=400, deadline=None)
@given(st.dictionaries(ASCII, TYPICAL, max_size=8))
def test_the_encoder_writes_what_json_dumps_writes_on_typical_records(rec):
    expected = json.dumps(rec, separators=(",", ":"))
    assert _plain(rec)
    assert _dumps(rec) == expected
    assert _line(rec) == expected + "\n"


@settings(max_examples=400, deadline=None)
@given(st.dictionaries(st.text(max_size=6), RECORDS, max_size=8))
@example({"t": 1e-05, "kind": "x", "big": 1e16, "s": "\u00e9\x7f", "n": 2 ** 64})
@example({"v": [0.00009999, 1e22, -0.0, "e-", "0.0000"], "k": {"é": None}})
def test_the_encoder_writes_what_json_dumps_writes_on_random_records(rec):
    expected = json.dumps(rec, separators=(",", ":"))
    assert _dumps(rec) == expected
    if _plain(rec):
        assert _line(rec) == expected + "\n"


@settings(max_examples=300, deadline=None)
@given(st.dictionaries(st.text(max_size=6).map("f_".__add__),  # not t or kind
                       st.one_of(LEAVES, st.lists(LEAVES, max_size=4)), max_size=6))
def test_a_written_trace_is_json_dumps_of_its_records(tmp_path_factory, fields):
    path = tmp_path_factory.mktemp("trace") / "t.jsonl"
    tr = Trace(path)
    try:
        rec = tr.emit(0.5, "kind", **fields)
        tr.write_raw(1.0, "scan", "ranges", [0.5, 1e-9, 2.0])
    finally:
        tr.close()
    assert path.read_text(encoding="utf-8") == \
        "".join(json.dumps(r, separators=(",", ":")) + "\n" for r in tr.records)
    assert tr.records[0] is rec


def test_only_exact_json_types_are_plain():
    import enum
    import uuid

    class E(enum.Enum):
        A = 1

    class S(str):
        pass

    assert _plain({"a": [1, 2.5, None, True, "x", (1, {"b": []})]})
    for value in (E.A, uuid.uuid4(), S("x"), Flo(1.0), {1: 2}, object(), [[[]]] * 0 + [E.A]):
        assert not _plain({"v": value})
    loop: list = []
    loop.append(loop)
    assert not _plain(loop)
    with pytest.raises(TypeError, match="not JSON serializable"):
        _dumps({"e": E.A})  # orjson would write 1: json.dumps refuses, so does the encoder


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
    s = sig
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
               options=RunOptions(record_scans=False)).run(0.5)
    assert len(made) == 12
    for name, arg, cmd in made:
        fresh = labmate.commands.make(name, arg)
        assert cmd == fresh
        assert repr(cmd) == repr(fresh)
        assert str(cmd) == str(fresh)


# -- the inbox and the sensors ---------------------------------------------------------------


def test_the_inbox_look_back_takes_the_deliveries_after_the_mark(labmate):
    sim = Simulation(labmate, ROOM, CENTRE, [], options=RunOptions(record_scans=False))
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
    sim = Simulation(labmate, ROOM, CENTRE, [], options=RunOptions(record_scans=False))
    sim.add_client(ClientDef(spec("b", 5), pusher("STOP", None, 0.5)))
    ctx = sim.contexts["b"]
    with pytest.raises(ValueError, match="logical sensor 'LS-NOPE' must be one of"):
        ctx.events({"x": "LS-FRWD", "y": "LS-NOPE"})
    with pytest.raises(ValueError, match="logical sensor 'LS-NOPE' must be one of"):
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
    sim = Simulation(labmate, ROOM, CENTRE, clients, seed=3,
                     options=RunOptions(priorities={"walker": f}, record_scans=False))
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

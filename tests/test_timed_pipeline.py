"""The reaction pipeline as a timed network: structure, figures, and its worst case vs the bound.

The zone and digital-clock checkers are written in other branches; the tests that need them
import them with ``pytest.importorskip``. Until then a small explorer of this file's own
(:func:`explore`, integer time, breadth first) answers the centralized scheme's sup, which
is cheap: four clocks and deterministic figures. For a closed network (every guard and
invariant non-strict, integer constants) integer time reaches the same locations and the
same integer suprema as dense time (Henzinger, Manna and Pnueli, "What good are digital
clocks?", ICALP 1992).

**The centralized worst case, by hand** (whole-unit figures, start time 0). An onset just
after group G fired is first seen by G's next firing, 4 t_m later, readable t_m after
that. A pass that read G's transducer just before may miss it; it has read one
transducer (r) at least by then, so what is left of it is at most R - r + I
(interpretation and decision), its navigation query's way to the broadcast (c, W, L, c,
the query's 0, c) and the broadcast's way back (c). The next pass starts at once (a pass
outlasts a firing, so an echo always came since), reads R, thinks I, sends (c); the idle
server takes W + L + c + (S + s0) + c to the broadcast. That is ``reaction_bound``'s L_c
term for term but for the r: the network's sup is the bound minus one read, r. (The
bound's "pass under way" counts the whole pass; the pass that missed the reading had read
at least that one transducer.)

**The distributed worst case, by hand.** Every term of L_d bounds a stage of the network
(the first-come-first-served waits, the passes, the decider's decision under way, its own,
the server), but one: an avoiding command that arrives while the navigator's window is
open joins that window and wins it at once, so the navigator's decision holds it at most
L + 2c after its window closed, not W + L + 2c; and, as in the centralized case, the
logical sensor's pass under way had read one transducer before it missed the reading. So
the network's sup is at most the bound minus W + r (and it may be less: the bound takes
every processor and link wait at its longest).
"""

from __future__ import annotations

import dataclasses
from collections import deque
from fractions import Fraction
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from des_robot.analysis.timed.model import Network
from des_robot.analysis.timed.pipeline import Span, pipeline_network
from des_robot.analysis.timed.query import Answer, Step, parse_query
from des_robot.errors import DeclarationError
from des_robot.runtime.params import Timing
from des_robot.studies.timing.bound import reaction_bound
from des_robot.studies.timing.sensing import SensorCosts
from des_robot.studies.timing.timed import (
    figures,
    reaction_network,
    rounded_bound,
    span,
    witness_timing,
)

Y_MAX = 10.7  # the LABMATE's range: t_m = 62.39 ms


# -- a small integer-time explorer (centralized scheme only: cheap there) ------------------

def _holds(constraints: Any, v: list[int]) -> bool:
    for i, j, b, strict in constraints:
        d = v[i] - v[j]
        if (d >= b) if strict else (d > b):
            return False
    return True


def explore(net: Network, *, track: str = "r", observer: str = "obs",
            live: tuple[str, ...] = ("seen", "done"), target: str = "done",
            limit: int = 400_000) -> tuple[int | None, list[Step], int, int]:
    """Max of clock ``track`` over reachable states with ``observer`` in ``target``.

    Integer time, one unit per delay step; every clock is capped one above the largest
    constant it meets, except ``track``, which counts exactly while the observer is in
    ``live`` and is 0 otherwise. Returns the max (``None``: not reached), a witness
    schedule reaching it, the number of states explored and the number of them with no
    successor at all (time stopped and no step: a modelling error that would hide runs).
    """
    auts = net.automata
    names = net.var_names
    vix = {n: k for k, n in enumerate(names)}
    ranges = [net.variables[n] for n in names]
    tr = net.clock(track)
    obs = [a.name for a in auts].index(observer)
    live_ix = {auts[obs].location(n) for n in live}
    goal = auts[obs].location(target)
    cap = [m + 1 for m in net.max_constants()]
    ops = {"<": int.__lt__, "<=": int.__le__, ">": int.__gt__, ">=": int.__ge__,
           "==": int.__eq__, "!=": int.__ne__}
    compiled = []
    for a in auts:
        per = []
        for s in range(len(a.locations)):
            per.append([(e, tuple((vix[g.var], ops[g.op], g.value) for g in e.var_guard))
                        for e in (a.edges[k] for k in a.out[s])])
        compiled.append(per)

    def ok_vars(guards: Any, vals: tuple[int, ...]) -> bool:
        return all(op(vals[k], c) for k, op, c in guards)

    def enabled(ai: int, locs: Any, vals: Any, clocks: list[int]) -> list[Any]:
        return [e for e, vg in compiled[ai][locs[ai]]
                if _holds(e.guard, clocks) and ok_vars(vg, vals)]

    def fire(locs: Any, vals: Any, clocks: list[int], moves: list[tuple[int, Any]]) -> Any:
        new_locs, new_vals, new_clocks = list(locs), list(vals), list(clocks)
        for ai, e in moves:  # sender first, then receivers in automaton order
            for u in e.updates:
                k = vix[u.var]
                v = (new_vals[vix[u.source]] if u.source is not None else 0) + u.offset
                lo, hi, _ = ranges[k]
                if not lo <= v <= hi:
                    raise ValueError(f"{u.var} = {v} outside [{lo}, {hi}] on "
                                     f"{auts[ai].name}: {e.label}")
                new_vals[k] = v
            for c in e.resets:
                new_clocks[c] = 0
            new_locs[ai] = e.target
        for ai, _ in moves:
            if not _holds(auts[ai].locations[new_locs[ai]].invariant, new_clocks):
                return None
        if new_locs[obs] not in live_ix:
            new_clocks[tr] = 0
        return tuple(new_locs), tuple(new_vals), tuple(new_clocks)

    def successors(state: Any) -> list[tuple[Any, tuple[str, ...]]]:
        locs, vals, clocks_t = state
        clocks = list(clocks_t)
        committed = [ai for ai, a in enumerate(auts) if a.locations[locs[ai]].committed]
        out = []
        for ai in range(len(auts)):
            for e in enabled(ai, locs, vals, clocks):
                if e.channel is not None and not e.send:
                    continue
                choices: list[list[tuple[int, Any]]] = [[(ai, e)]]
                if e.channel is not None:
                    kind = net.channels[e.channel]
                    partners = []
                    for bi in range(len(auts)):
                        if bi == ai:
                            continue
                        rec = [f for f in enabled(bi, locs, vals, clocks)
                               if f.channel == e.channel and not f.send]
                        if kind == "binary":
                            partners += [[(bi, f)] for f in rec]
                        elif rec:
                            choices = [[*c, (bi, f)] for c in choices for f in rec]
                    if kind == "binary":
                        choices = [[(ai, e), *p] for p in partners]
                for moves in choices:
                    if committed and not any(m[0] in committed for m in moves):
                        continue
                    nxt = fire(locs, vals, clocks, sorted(moves, key=lambda m: m[0] != ai))
                    if nxt is not None:
                        out.append((nxt, tuple(f"{auts[m].name}: {f.label}" for m, f in moves)))
        if not committed and not any(a.locations[locs[k]].urgent for k, a in enumerate(auts)):
            later = [c + 1 if k == tr or c < cap[k] else c for k, c in enumerate(clocks)]
            later[0] = 0
            if all(_holds(a.locations[locs[k]].invariant, later) for k, a in enumerate(auts)):
                out.append(((locs, vals, tuple(later)), ()))
        return out

    start = (tuple(a.initial for a in auts), net.initial_vars(), (0,) * (net.n_clocks + 1))
    parent: dict[Any, Any] = {start: None}
    queue = deque([start])
    best: tuple[int, Any] | None = None
    stuck = 0
    while queue:
        state = queue.popleft()
        if state[0][obs] == goal and (best is None or state[2][tr] > best[0]):
            best = (state[2][tr], state)
        following = successors(state)
        stuck += not following
        for nxt, labels in following:
            if nxt not in parent:
                parent[nxt] = (state, labels)
                queue.append(nxt)
        if len(parent) > limit:
            raise RuntimeError(f"more than {limit} states")
    if best is None:
        return None, [], len(parent), stuck
    path = []
    node: Any = best[1]
    while parent[node] is not None:
        prev, labels = parent[node]
        path.append((node, labels))
        node = prev
    path.reverse()
    steps, t = [_step(net, start, (), Fraction(0))], Fraction(0)
    for node, labels in path:
        if not labels:
            t += 1
        else:
            steps.append(_step(net, node, labels, t))
    return best[0], steps, len(parent), stuck


def _step(net: Network, state: Any, labels: tuple[str, ...], t: Fraction) -> Step:
    locs, vals, clocks = state
    return Step(t, labels, tuple(a.locations[k].name for a, k in zip(net.automata, locs,
                                                                    strict=True)),
                vals, tuple(Fraction(c) for c in clocks[1:]))


# -- whole-centisecond figures, so that the network's spans are points ----------------------

CS = 0.01
WHOLE = Timing(message_latency=0.01, server_window=0.02, server_latency=0.01,
               decision_time=0.05, stop_time=0.3)
WHOLE_COSTS = SensorCosts(read=0.01, interpret=0.01)
WHOLE_Y = 0.06 * 343.0 / 2  # t_m = 60 ms


def _units(seconds: float, unit: float) -> int:
    q = seconds / unit
    assert abs(q - round(q)) < 1e-9, f"{seconds} s is not whole units of {unit}"
    return round(q)


# -- structure ------------------------------------------------------------------------------

@pytest.mark.parametrize("scheme", ["centralized", "distributed"])
@pytest.mark.parametrize("sensors", [8, 24, 48])
@pytest.mark.parametrize("processors", [0, 1, 2, 3, 4])
@pytest.mark.parametrize("io", ["serial", "parallel"])
def test_network_validates_and_has_every_client(scheme: str, sensors: int, processors: int,
                                                io: str) -> None:
    net, queries = reaction_network(scheme, sensors, Timing(processors=processors),
                                    SensorCosts(io=io), y_max=Y_MAX)
    names = [a.name for a in net.automata]
    clients = ["central"] if scheme == "centralized" else \
        ["ls0", "ls1", "ls2", "ls3", "decider", "nav", "board"]
    assert names == ["ring", "obs", "server", *clients]
    assert net.n_clocks == len(names)  # one clock per automaton, no more
    for text in queries.values():
        parse_query(net, text)
    cpu = {"cpu_busy", "cpu_wait"} <= set(net.variables)
    assert cpu == (scheme == "distributed" and processors > 0)
    link = "link_busy" in net.variables
    assert link == (scheme == "distributed" and io == "serial")
    if cpu:
        assert net.variables["cpu_busy"] == (0, processors, 0)
        assert all(f"cpu_q_{u}" in net.variables for u in clients[:-1])


def test_constants_are_the_timings_figures_in_units() -> None:
    t = Timing(processors=2)
    costs = SensorCosts()
    net, _ = reaction_network("distributed", 48, t, costs, y_max=Y_MAX)
    c = net.constants
    t_m = t.t_m(Y_MAX) * 1000  # 62.39 ms: rounded outward
    assert (c["TM_LO"], c["TM_HI"]) == (int(t_m), int(t_m) + 1)
    for key, seconds in (("C", t.message_latency), ("W", t.server_window),
                         ("L", t.server_latency), ("TD", t.decision_time),
                         ("X", t.stop_time + t.start_time)):
        assert c[f"{key}_LO"] == c[f"{key}_HI"] == _units(seconds, 1e-3)
    for k in range(4):  # 12 transducers each: read 12 x 2 ms, interpret 12 x 3 ms
        assert (c[f"R{k}_LO"], c[f"R{k}_HI"]) == (24, 24)
        assert (c[f"I{k}_LO"], c[f"I{k}_HI"]) == (36, 36)
    assert c["B"] == 4 * c["TM_HI"]
    assert c["NB"] == 5
    central, _ = reaction_network("centralized", 48, t, SensorCosts(io="parallel"),
                                  y_max=Y_MAX)
    cc = central.constants
    assert (cc["R0_LO"], cc["R0_HI"]) == (2, 2)  # one parallel read
    assert (cc["I0_LO"], cc["I0_HI"]) == (48 * 3 + 50, 48 * 3 + 50)


@pytest.mark.parametrize("io", ["serial", "parallel"])
def test_logical_sensors_as_declared(io: str) -> None:
    net, _ = reaction_network("distributed", 8, Timing(processors=1), SensorCosts(io=io),
                              y_max=Y_MAX, logical=[2, 4, 2])
    assert [a.name for a in net.automata][3:6] == ["ls0", "ls1", "ls2"]
    assert net.constants["R1_HI"] == (8 if io == "serial" else 2)
    assert net.constants["I2_HI"] == 6
    # the largest logical sensor is the one ahead: only it reads "close"
    readers = [a.name for a in net.automata
               if any(e.label == "see" for e in a.edges)]
    assert readers == ["ls1"]


def test_observer_resets_r_exactly_at_onset() -> None:
    for scheme in ("centralized", "distributed"):
        net, _ = reaction_network(scheme, 24, Timing(processors=1), SensorCosts(), y_max=Y_MAX)
        r = net.clock("r")
        resets = [(a.name, e.label) for a in net.automata for e in a.edges if r in e.resets]
        assert resets == [("obs", "onset")]
        obs = net.automaton("obs")
        onset = next(e for e in obs.edges if e.label == "onset")
        assert [u.var for u in onset.updates] == ["onset"]
        assert obs.locations[obs.location("done")].urgent  # r stops at the reaction
        # the only way into done is the avoiding command's broadcast
        assert [(e.label, e.channel) for e in obs.edges if obs.locations[e.target].name ==
                "done"] == [("react", "react")]
        server = net.automaton("server")
        assert [e.label for e in server.edges if e.channel == "react"] == ["broadcast"]


def test_decision_support_is_an_interval() -> None:
    net, q = reaction_network("distributed", 24, Timing(), SensorCosts(), y_max=Y_MAX,
                              decision=(0.03, 0.0705))
    assert (net.constants["TD_LO"], net.constants["TD_HI"]) == (30, 71)
    # the response's T is the bound of the network's figures: t_d at 71 ms, t_m at 63
    y_up = 0.063 * Timing().v_s / 2
    worst = reaction_bound("distributed", 24, Timing(decision_time=0.071), SensorCosts(),
                           y_max=y_up)
    assert q["respond"].endswith(f"within {span(worst.total, worst.total, 1e-3).hi}")
    exact = reaction_bound("distributed", 24, Timing(decision_time=0.0705), SensorCosts(),
                           y_max=Y_MAX)
    assert rounded_bound("distributed", 24, Timing(), SensorCosts(), y_max=Y_MAX,
                         decision=(0.03, 0.0705)) > exact.total * 1000


@given(st.floats(0, 2.0, allow_nan=False), st.sampled_from([1e-3, 1e-2, 2e-2, 0.1]))
def test_rounding_is_outward(seconds: float, unit: float) -> None:
    s = span(seconds, seconds, unit)
    slack = 1e-9 * max(unit, seconds)  # a quotient this close to a whole number is whole
    assert s.lo * unit <= seconds + slack
    assert s.hi * unit >= seconds - slack
    assert 0 <= s.hi - s.lo <= 1


def test_bad_inputs_are_named() -> None:
    with pytest.raises(ValueError, match="pipeline scheme 'ring' must be one of"):
        pipeline_network("ring", figures("centralized", 8, Timing(), SensorCosts(), y_max=1.0))
    f = figures("centralized", 8, Timing(), SensorCosts(), y_max=1.0)
    with pytest.raises(DeclarationError, match=r"window: a span needs whole 0 <= lo <= hi"):
        pipeline_network("centralized", dataclasses.replace(f, window=Span(3, 2)))
    with pytest.raises(DeclarationError, match="group 4 is not one of the ring's 4"):
        pipeline_network("centralized", f, group=4)
    with pytest.raises(DeclarationError, match="the centralized scheme has one reading"):
        pipeline_network("centralized", dataclasses.replace(f, reads=f.reads * 2,
                                                            works=f.works * 2))
    with pytest.raises(ValueError, match="unit must be a positive number of seconds"):
        figures("centralized", 8, Timing(), SensorCosts(), y_max=1.0, unit=0)
    with pytest.raises(ValueError, match=r"decision must be \(low, high\) seconds"):
        figures("centralized", 8, Timing(), SensorCosts(), y_max=1.0, decision=(0.2, 0.1))


# -- the worst case: the explorer (centralized) and the checkers (both schemes) ------------

@pytest.mark.parametrize("io", ["serial", "parallel"])
def test_centralized_sup_is_the_bound_less_one_read(io: str) -> None:
    costs = dataclasses.replace(WHOLE_COSTS, io=io)
    net, _ = reaction_network("centralized", 8, WHOLE, costs, y_max=WHOLE_Y, unit=CS)
    worst, witness, _, stuck = explore(net)
    assert stuck == 0
    bound = reaction_bound("centralized", 8, WHOLE, costs, y_max=WHOLE_Y)
    assert worst == _units(bound.total - costs.read, CS)
    timing = witness_timing(Answer(parse_query(net, "sup{obs.done}: r"), True,
                                   Fraction(worst), True, witness), unit=CS)
    assert timing["latency"] == pytest.approx(bound.total - costs.read)
    assert set(timing["begins"]) == {"central"}
    stays = timing["stays"]["central"]
    assert {f for f, _, _ in stays} == {"read", "decide", "message"}
    # the pass that reacts reads, thinks and sends with the figures of the run
    read, think, send = stays[-3:]
    assert read[0] == "read"
    assert read[2] == pytest.approx(costs.read_span(8))
    assert think[0] == "decide"
    assert think[2] == pytest.approx(8 * 0.01 + 0.05)
    assert send[0] == "message"
    assert send[2] == pytest.approx(0.01)


def test_witness_timing_needs_a_witness() -> None:
    net, q = reaction_network("centralized", 8, WHOLE, WHOLE_COSTS, y_max=WHOLE_Y, unit=CS)
    with pytest.raises(ValueError, match="the answer has no witness schedule"):
        witness_timing(Answer(parse_query(net, q["worst"]), True))


def _checkers() -> list[Any]:
    out = []
    for name in ("zones", "digital"):
        try:
            module = __import__(f"des_robot.analysis.timed.{name}", fromlist=["check"])
        except ImportError:
            continue
        out.append(module.check)
    if not out:
        pytest.skip("no checker of des_robot.analysis.timed yet (zones, digital)")
    return out


def test_checkers_centralized_sup_is_the_bound_less_one_read() -> None:
    for check in _checkers():
        net, q = reaction_network("centralized", 8, WHOLE, WHOLE_COSTS, y_max=WHOLE_Y,
                                  unit=CS)
        answer = check(net, parse_query(net, q["worst"]))
        bound = reaction_bound("centralized", 8, WHOLE, WHOLE_COSTS, y_max=WHOLE_Y)
        assert answer.value == _units(bound.total - WHOLE_COSTS.read, CS)
        assert check(net, parse_query(net, q["respond"])).holds


@pytest.mark.slow
@pytest.mark.heavy  # the zone checker ran past 10 minutes on the first of these here
@pytest.mark.parametrize(("processors", "io"), [(0, "parallel"), (1, "serial"), (2, "serial")])
def test_checkers_distributed_sup_within_the_bound_less_w_and_r(processors: int,
                                                                io: str) -> None:
    t = SMALL.with_(processors=processors)
    costs = dataclasses.replace(SMALL_COSTS, io=io)
    for check in _checkers():
        net, q = reaction_network("distributed", 8, t, costs, y_max=SMALL_Y, unit=U20,
                                  logical=[1, 1])
        answer = check(net, parse_query(net, q["worst"]))
        bound = reaction_bound("distributed", 8, t, costs, y_max=SMALL_Y, logical=[1, 1])
        slack = _units(bound.total - t.server_window - costs.read, U20)
        assert answer.value is not None
        if processors == 0 and io == "parallel":  # every other term is reached at once
            assert answer.value == slack
        else:
            assert answer.value <= slack
        assert check(net, parse_query(net, q["respond"])).holds


@pytest.mark.slow
def test_checkers_labmate_centralized_in_milliseconds() -> None:
    """The LABMATE's own figures: t_m = 62.39 ms is the span [62, 63], so the sup is the
    bound with t_m = 63 ms, less one read. In milliseconds the integer-time state space is
    past millions of states: the zone checker alone. Each sup takes a few seconds; the
    bounded response runs under ``Extra_M`` (no ``Extra+_LU`` for response) and takes most
    of the time, so slow."""
    check = pytest.importorskip("des_robot.analysis.timed.zones").check
    for io in ("serial", "parallel"):
        costs = SensorCosts(io=io)
        net, q = reaction_network("centralized", 24, Timing(), costs, y_max=Y_MAX)
        y_up = net.constants["TM_HI"] * 1e-3 * Timing().v_s / 2
        bound = reaction_bound("centralized", 24, Timing(), costs, y_max=y_up)
        answer = check(net, parse_query(net, q["worst"]))
        assert answer.value == _units(bound.total - costs.read, 1e-3)
        assert check(net, parse_query(net, q["respond"])).holds


# whole units of 20 ms, two logical sensors of one transducer: small enough for the explorer
U20 = 0.02
SMALL = Timing(message_latency=0.02, server_window=0.02, server_latency=0.02,
               decision_time=0.04, stop_time=0.1)
SMALL_COSTS = SensorCosts(read=0.02, interpret=0.02, io="parallel")
SMALL_Y = 0.04 * 343.0 / 2  # t_m = 40 ms


@pytest.mark.slow
def test_distributed_sup_is_the_bound_less_w_and_r_without_contention() -> None:
    """No processor contention, parallel reads: every other term of L_d is reached at once
    (about 1.6 million integer states, 90 s)."""
    net, _ = reaction_network("distributed", 8, SMALL, SMALL_COSTS, y_max=SMALL_Y, unit=U20,
                              logical=[1, 1])
    worst, _, _, stuck = explore(net, limit=3_000_000)
    assert stuck == 0
    bound = reaction_bound("distributed", 8, SMALL, SMALL_COSTS, y_max=SMALL_Y,
                           logical=[1, 1])
    assert worst == _units(bound.total - SMALL.server_window - SMALL_COSTS.read, U20)


@pytest.mark.slow
def test_distributed_sup_within_the_bound_on_one_processor() -> None:
    """One processor, the serial link: the bound is safe (and loose: 41 units of 20 ms were
    measured against a bound of 59; the bound takes four processor waits at their longest)."""
    t = SMALL.with_(processors=1)
    costs = dataclasses.replace(SMALL_COSTS, io="serial")
    net, _ = reaction_network("distributed", 8, t, costs, y_max=SMALL_Y, unit=U20,
                              logical=[1, 1])
    worst, _, _, stuck = explore(net, limit=3_000_000)
    assert stuck == 0
    bound = reaction_bound("distributed", 8, t, costs, y_max=SMALL_Y, logical=[1, 1])
    assert worst is not None
    assert worst <= _units(bound.total - t.server_window - costs.read, U20)


def test_no_reader_takes_the_serial_link_inside_the_rings_broadcast() -> None:
    """One echo wakes every idle reader in one broadcast step whose guards all read the state
    before it, so a reader that took the link there would take it beside another (the
    checkers stopped at ``link_busy`` 2 on the LABMATE's figures in 20 ms units). Every
    request of a shared unit is its own step: no edge receiving on a broadcast channel
    counts a unit of the link or a processor taken."""
    net, _ = reaction_network("distributed", 8, Timing(processors=1), SensorCosts(),
                              y_max=4.0, unit=0.02, logical=[1, 1])
    assert SensorCosts().io == "serial"
    takers: dict[tuple[str, str], set[str]] = {}
    for a in net.automata:
        for e in a.edges:
            if e.channel is None or e.send or net.channels[e.channel] != "broadcast":
                continue
            if any("_q_" in g.var and g.op == "==" and g.value == 1 for g in e.var_guard):
                continue  # the queue's head: one user at a time is first
            for u in e.updates:
                if u.var in ("link_busy", "cpu_busy") and u.source == u.var and u.offset > 0:
                    takers.setdefault((e.channel, u.var), set()).add(a.name)
    assert ("echo", "link_busy") not in takers, takers
    assert all(len(who) == 1 for who in takers.values()), takers
    woken = [a.name for a in net.automata
             for e in a.edges if e.channel == "echo" and not e.send]
    assert {"ls0", "ls1"} <= set(woken)


def test_the_onset_waits_for_the_robot_to_move_whose_first_command_takes_the_start() -> None:
    """``moving``: the onset comes after the first navigation command's broadcast (the robot
    starts at rest); that command takes the drive's start time, the later ones none. Neither
    changes the worst case (the loop's steady state holds every phase), but a witness's
    first pass is then one the simulator can run (tests/test_timed_replay.py)."""
    slow_start = WHOLE.with_(start_time=0.1)
    fig = figures("centralized", 8, slow_start, WHOLE_COSTS, y_max=WHOLE_Y, unit=CS)
    assert fig.start == Span(10, 10)
    results = {}
    for moving in (False, True):
        net = pipeline_network("centralized", dataclasses.replace(fig, moving=moving))
        results[moving] = explore(net)
    (free, _, _, stuck_free), (waits, witness, _, stuck) = results[False], results[True]
    assert stuck == stuck_free == 0
    assert waits == free
    labels = [(s.time, e) for s in witness for e in s.edges]
    first_bcast = min(t for t, e in labels if e == "server: broadcast")
    onset = min(t for t, e in labels if e == "obs: onset")
    assert onset >= first_bcast
    executed = [t for t, e in labels if e in ("server: execute", "server: executed")]
    # the first navigation command: execute, then executed after the start time (10 units)
    assert executed[1] - executed[0] == 10
    # a later one takes no time (the query)
    assert executed[3] - executed[2] == 0
    instant = dataclasses.replace(fig, start=Span(0, 0))  # the avoiding command's start stays
    assert explore(pipeline_network("centralized", instant))[0] == waits

"""The zone checker on hand-made networks whose answers are derived by hand in comments."""

from __future__ import annotations

import time
from fractions import Fraction

import pytest

from des_robot.analysis.timed.model import Edge, Location, Network, TimedAutomaton
from des_robot.analysis.timed.query import Answer, Step, parse_query
from des_robot.analysis.timed.zones import check, replay


def ask(net: Network, text: str, **kw: int) -> Answer:
    answer = check(net, parse_query(net, text), **kw)
    if answer.witness is not None:
        replay(net, answer.witness)
        assert answer.symbolic is not None
        assert len(answer.symbolic) == sum(1 for s in answer.witness if s.edges) + 1
    return answer


def fischer(n: int, a: int, b: int) -> Network:
    """Fischer's protocol: ``req`` lasts at most ``a`` before writing id, ``wait`` more than ``b``.

    Mutual exclusion holds iff b >= a: a process that writes id and then waits more than b
    >= a outlasts every other process that had seen id == 0 (each of them writes within a of
    its read, which came before our write), so when it finds its own id nobody overwrites it
    later. With b < a, P1 can write, wait b + e and enter while P2, having read id == 0 at
    the same time, still sits in req; P2 then writes, waits and enters too.
    """
    procs = []
    for i in range(1, n + 1):
        procs.append(TimedAutomaton(
            f"P{i}", clocks=["x"], initial="idle",
            locations=[Location("idle"), Location("req", invariant=f"x <= {a}"),
                       Location("wait"), Location("cs")],
            edges=[Edge("idle", "req", guard="id == 0", reset=["x"]),
                   Edge("req", "wait", guard=f"x <= {a}", reset=["x"], update=f"id = {i}"),
                   Edge("wait", "req", guard="id == 0", reset=["x"]),
                   Edge("wait", "cs", guard=f"x > {b} && id == {i}"),
                   Edge("cs", "idle", update="id = 0")]))
    return Network(procs, variables={"id": (0, n, 0)})


@pytest.mark.parametrize(("n", "a", "b", "holds"), [
    (2, 2, 2, True), (2, 2, 3, True), (2, 3, 2, False), (3, 1, 1, True), (3, 2, 1, False)])
def test_fischer_mutual_exclusion_iff_wait_outlasts_request(n, a, b, holds):
    net = fischer(n, a, b)
    both = " || ".join(f"P{i}.cs && P{j}.cs" for i in range(1, n + 1)
                       for j in range(i + 1, n + 1))
    reach = ask(net, f"E<> {both}")
    assert reach.holds is not holds
    if n == 2:
        inv = ask(net, "A[] !P1.cs || !P2.cs")
        assert inv.holds is holds
        assert inv.states > 0
    if not holds:
        last = reach.witness[-1]
        assert last.locations.count("cs") >= 2
        # the run is timed: somebody waited strictly more than b before entering
        assert last.time > b


def test_fischer_four_processes_timing():
    net = fischer(4, 2, 2)
    start = time.perf_counter()
    answer = ask(net, "E<> " + " || ".join(f"P{i}.cs && P{j}.cs" for i in range(1, 5)
                                           for j in range(i + 1, 5)))
    elapsed = time.perf_counter() - start
    assert not answer.holds
    assert answer.states > 100
    print(f"fischer-4: {answer.states} symbolic states, {elapsed:.2f} s")


def lamp() -> Network:
    lamp = TimedAutomaton(
        "lamp", clocks=["x"], initial="off",
        locations=[Location("off"), Location("on", invariant="x <= 10")],
        edges=[Edge("off", "on", sync="press?", reset=["x"]),
               Edge("on", "off", guard="x >= 2", sync="press?", label="press off"),
               Edge("on", "off", guard="x == 10", label="timeout")])
    user = TimedAutomaton("user", locations=[Location("idle")], initial="idle",
                          edges=[Edge("idle", "idle", sync="press!")])
    return Network([lamp, user], channels={"press": "binary"})


def test_lamp_stays_on_at_most_ten():
    net = lamp()
    # x is reset on switching on and the invariant caps it at 10; the timeout reaches it
    sup = ask(net, "sup{lamp.on}: x")
    assert (sup.value, sup.attained) == (10, True)
    assert sup.witness[-1].clocks == (Fraction(10),)
    assert sup.witness[-1].locations == ("on", "idle")
    assert ask(net, "A[] !lamp.on || x <= 10").holds
    assert not ask(net, "E<> lamp.on && x > 10").holds
    # x only grows in off (nothing resets it there), so off at x < 2 is the initial state only
    assert ask(net, "E<> lamp.off && x < 2 && x > 0").symbolic == [(("off", "idle"), "true")]
    off = ask(net, "E<> lamp.off && x >= 2")
    assert off.holds
    assert off.witness[-1].locations[0] == "off"


def chain(last_urgent: bool) -> Network:
    a = TimedAutomaton(
        "A", clocks=["x"], initial="l0",
        locations=[Location("l0", invariant="x <= 3"), Location("l1", invariant="x <= 5"),
                   Location("l2", invariant="x <= 4"), Location("end", urgent=last_urgent)],
        edges=[Edge("l0", "l1", guard="x >= 1", reset=["x"]),
               Edge("l1", "l2", guard="x >= 2", reset=["x"]),
               Edge("l2", "end", guard="x >= 1")])
    return Network([a], clocks=["t"])


def test_chain_sup_is_sum_of_upper_bounds():
    # t is never reset: at most 3 + 5 + 4 time units pass before end, none in urgent end
    net = chain(True)
    sup = ask(net, "sup{A.end}: t")
    assert (sup.value, sup.attained) == (12, True)
    assert sup.witness[-1].clocks[0] == 12  # clocks: shared t, then x
    low = ask(net, "E<> A.end && t < 4")
    assert not low.holds  # at least 1 + 2 + 1
    assert ask(net, "E<> A.end && t == 4").holds
    # end not urgent: t grows without bound there
    unb = ask(chain(False), "sup{A.end}: t", sup_bound=1000)
    assert unb.holds
    assert unb.value is None
    assert "sup_bound=1000" in unb.notes[0]
    assert unb.witness[-1].clocks[0] > 1000


def test_strict_sup_not_attained():
    a = TimedAutomaton("A", clocks=["x"], initial="l0",
                       locations=[Location("l0", invariant="x < 5"), Location("l1")],
                       edges=[Edge("l0", "l1")])
    net = Network([a])
    sup = ask(net, "sup{A.l0}: x")
    assert (sup.value, sup.attained) == (5, False)
    assert str(sup) == "sup{A.l0}: x: sup (not attained) = 5"
    x = sup.witness[-1].clocks[0]
    assert Fraction(5) - Fraction(1, 1000) <= x < 5
    none = ask(net, "sup{A.l1 && x > 3 && x < 2}: x")
    assert (none.holds, none.value) == (False, None)


def committed_net(committed: bool) -> Network:
    a = TimedAutomaton("A", clocks=["x"], initial="l0",
                       locations=[Location("l0"), Location("c", committed=committed),
                                  Location("l1")],
                       edges=[Edge("l0", "c", reset=["x"], update="go = 1"), Edge("c", "l1")])
    b = TimedAutomaton("B", locations=[Location("b0"), Location("b1")], initial="b0",
                       edges=[Edge("b0", "b1", guard="go == 1")])
    return Network([a, b], variables={"go": (0, 1, 0)})


def test_committed_location_blocks_delay_and_other_automata():
    # entering c resets x and enables B, but nothing else may happen until A leaves c
    net = committed_net(True)
    assert not ask(net, "E<> A.c && x > 0").holds
    assert not ask(net, "E<> A.c && B.b1").holds
    assert ask(net, "E<> A.l1 && B.b1").holds
    plain = committed_net(False)
    assert ask(plain, "E<> A.c && x > 0").holds
    both = ask(plain, "E<> A.c && B.b1")
    assert both.holds


def test_urgent_location_blocks_delay_only():
    a = TimedAutomaton("A", clocks=["x"], initial="l0",
                       locations=[Location("l0", urgent=True), Location("l1")],
                       edges=[Edge("l0", "l1")])
    b = TimedAutomaton("B", locations=[Location("b0"), Location("b1")], initial="b0",
                       edges=[Edge("b0", "b1")])
    net = Network([a, b])
    assert not ask(net, "E<> A.l0 && x > 0").holds
    assert ask(net, "E<> A.l0 && B.b1").holds


def broadcast(en1: int, en2: int, kind: str = "broadcast") -> Network:
    s = TimedAutomaton("S", locations=[Location("s0"), Location("s1")], initial="s0",
                       edges=[Edge("s0", "s1", sync="b!")])
    rs = [TimedAutomaton(f"R{k}", locations=[Location("r0"), Location("r1")], initial="r0",
                         edges=[Edge("r0", "r1", sync="b?", guard=f"en{k} == 1")])
          for k in (1, 2)]
    return Network([s, *rs], channels={"b": kind},
                   variables={"en1": (0, 1, en1), "en2": (0, 1, en2)})


@pytest.mark.parametrize(("en1", "en2", "after"), [
    (0, 0, "R1.r0 && R2.r0"), (1, 0, "R1.r1 && R2.r0"), (1, 1, "R1.r1 && R2.r1")])
def test_broadcast_takes_every_able_receiver(en1, en2, after):
    net = broadcast(en1, en2)
    # the sender may go with no receiver; every enabled receiver must take part
    sent = ask(net, "E<> S.s1")
    assert sent.holds
    assert len(sent.witness[-1 if sent.witness[-1].edges else -2].edges) == 1 + en1 + en2
    assert ask(net, f"A[] !S.s1 || {after}").holds


def test_binary_channel_needs_exactly_one_receiver():
    net = broadcast(1, 1, "binary")
    assert not ask(net, "E<> S.s1 && R1.r1 && R2.r1").holds
    assert not ask(net, "E<> S.s1 && R1.r0 && R2.r0").holds
    assert ask(net, "E<> S.s1 && R2.r1").holds
    assert not ask(broadcast(0, 0, "binary"), "E<> S.s1").holds


def test_variable_leaving_its_range_is_an_error():
    a = TimedAutomaton("A", locations=[Location("l")], initial="l",
                       edges=[Edge("l", "l", update="n += 1", label="tick")])
    net = Network([a], variables={"n": (0, 2, 0)})
    with pytest.raises(ValueError, match=r"variable 'n' would become 3, outside its range "
                                         r"\[0, 2\], on edge A: tick"):
        check(net, parse_query(net, "A[] n <= 2"))


def server(deadline_edge: bool) -> Network:
    a = TimedAutomaton(
        "A", clocks=["x"], initial="idle",
        locations=[Location("idle"), Location("busy", invariant="x <= 4"), Location("done")],
        edges=[Edge("idle", "busy", reset=["x"]),
               *([Edge("busy", "done", guard="x >= 1")] if deadline_edge else []),
               Edge("done", "idle")])
    return Network([a])


def test_response_holds_at_the_boundary_and_fails_just_below():
    # busy lasts at most 4 (the invariant) and then must move to done
    net = server(True)
    assert ask(net, "A.busy --> A.done within 4").holds
    late = ask(net, "A.busy --> A.done within 3")
    assert not late.holds
    last = late.witness[-1]
    assert last.locations == ("busy",)
    assert last.clocks[0] > 3  # x was reset when busy started: it measures the wait
    # the requests from idle: idle is left at any time, so idle --> done is unbounded
    assert not ask(net, "A.idle --> A.done within 100").holds


def test_response_fails_on_a_deadlock_while_pending():
    # without the edge, busy is a time-lock at x == 4: pending forever with no step
    net = server(False)
    stuck = ask(net, "A.busy --> A.done within 10")
    assert not stuck.holds
    assert "deadlock" in stuck.notes[0]
    assert ask(net, "E<> A.busy && deadlock").holds
    assert not ask(net, "E<> A.idle && deadlock").holds


def test_response_refuses_clock_atoms_in_p():
    net = server(True)
    with pytest.raises(ValueError, match="p may hold only location and variable atoms"):
        check(net, parse_query(net, "A.busy && x > 1 --> A.done within 4"))


def test_replay_rejects_a_tampered_witness():
    net = lamp()
    answer = ask(net, "sup{lamp.on}: x")
    steps = answer.witness
    bad = [*steps[:-1], steps[-1]._replace(clocks=(Fraction(11),))]
    with pytest.raises(ValueError, match="row"):
        replay(net, bad)
    early = [steps[0], Step(Fraction(1), ("lamp: press off", "user: idle->idle"), ("off", "idle"),
                            (), (Fraction(1),))]
    with pytest.raises(ValueError, match=r"row 1: \['lamp: press off', 'user: idle->idle'\] "
                                         r"is not a step"):
        replay(net, early)


def test_witness_delays_past_an_open_guard():
    # l0 -> l1 needs x < 1; asking for x == 1 in l1 forces a delay strictly after the step,
    # so the backward pass must read the strict bound d > 0 over the non-strict d >= 0
    a = TimedAutomaton("A", clocks=["x"], initial="l0",
                       locations=[Location("l0"), Location("l1")],
                       edges=[Edge("l0", "l1", guard="x < 1")])
    net = Network([a])
    answer = ask(net, "E<> A.l1 && x == 1")
    step, last = answer.witness[1], answer.witness[-1]
    assert step.clocks[0] < 1
    assert last.clocks == (Fraction(1),)
    assert last.edges == ()


def test_deadlock_is_read_per_point_of_the_zone():
    # l0 has no invariant and its only edge needs x <= 5: the points x > 5 of l0 are stuck,
    # though the symbolic state l0 has a successor
    a = TimedAutomaton("A", clocks=["x"], initial="l0",
                       locations=[Location("l0"), Location("l1", invariant="x <= 7")],
                       edges=[Edge("l0", "l1", guard="x <= 5"),
                              Edge("l1", "l0", guard="x >= 7", reset=["x"])])
    net = Network([a])
    dead = ask(net, "E<> A.l0 && deadlock")
    assert dead.holds
    assert dead.witness[-1].clocks[0] > 5
    assert not ask(net, "E<> A.l0 && deadlock && x <= 5").holds
    # l1 always reaches x == 7 and goes back: never stuck
    assert not ask(net, "E<> A.l1 && deadlock").holds
    # A[] with deadlock: its negation asks for points that are not stuck
    moving = ask(net, "A[] deadlock || A.l1")
    assert not moving.holds
    assert moving.witness[-1].locations == ("l0",)
    assert moving.witness[-1].clocks[0] <= 5
    assert ask(net, "A[] deadlock || A.l1 || x <= 5").holds


def test_deadlock_between_integer_guards():
    # b is urgent and is left only at x <= 2 or x >= 3; a waits any real time first, so
    # entering b at x == 5/2 is stuck (integer time never sees it)
    a = TimedAutomaton("A", clocks=["x"], initial="a",
                       locations=[Location("a"), Location("b", urgent=True)],
                       edges=[Edge("a", "b"), Edge("b", "a", guard="x <= 2"),
                              Edge("b", "a", guard="x >= 3")])
    net = Network([a])
    dead = ask(net, "E<> A.b && deadlock")
    assert dead.holds
    assert 2 < dead.witness[-1].clocks[0] < 3


def test_constants_beyond_the_encoding_are_refused():
    net = chain(False)
    with pytest.raises(ValueError, match=r"a clock constant 10000000000000 \(model, query or "
                                         r"sup_bound\) is above 1099511627776"):
        check(net, parse_query(net, "sup{A.end}: t"), sup_bound=10**13)


def test_a_clock_reset_before_any_read_is_forgotten_and_the_answers_stay():
    """Active-clock reduction: the lamp's x is read in ``on`` only and reset on the way in,
    so in ``off`` it is forgotten (states that differ only there are one), unless a query
    reads it; the answers are those of the full zones (sup, reach, response)."""
    from des_robot.analysis.timed.zonegraph import ZoneGraph

    net = lamp()
    graph = ZoneGraph(net)
    x = net.clock_names.index("x") + 1
    off, on = (net.automata[0].location(n) for n in ("off", "on"))
    idle = net.automata[1].location("idle")
    assert graph.inactive((off, idle)) == (x,)
    assert graph.inactive((on, idle)) == ()
    assert graph.inactive((off, idle), keep=frozenset({x})) == ()
    assert ask(net, "sup{lamp.on}: x").value == 10
    assert ask(net, "sup{lamp.off}: x").value is None  # unbounded: the query keeps x
    assert ask(net, "E<> lamp.off && x > 12").holds
    assert ask(net, "lamp.on --> lamp.off within 10").holds
    assert not ask(net, "lamp.on --> lamp.off within 9").holds
    # one symbolic state per discrete state when nothing reads x in off: 2 (off, on)
    assert ask(net, "E<> lamp.on && lamp.off").states == 2


def test_a_point_that_can_wait_for_its_guard_is_not_deadlocked_under_a_clock_atom():
    """``x <= 0 && deadlock``: at x = 0 the loop needs x >= 1, which waiting reaches, so no
    point is deadlocked; the clock atom picks points, it does not forbid the delay (the
    checker read the deadlock inside the restricted zone and answered holds; the
    integer-time checker of the crosscheck said no)."""
    a = TimedAutomaton("A", initial="l0", locations=[Location("l0")],
                       edges=[Edge("l0", "l0", guard="x >= 1")])
    net = Network([a], clocks=["x"])
    assert not ask(net, "E<> x <= 0 && deadlock").holds
    assert ask(net, "E<> x >= 1").holds


def test_lu_bounds_are_per_location():
    """Static guard analysis: Fischer's clock is read from above in ``req`` only (``a``) and
    from below in ``wait`` only (``b``), nowhere else before a reset; the bounds at a state
    are the automata's at their locations, and the answers stay those of ``Extra_M`` with
    fewer symbolic states."""
    from des_robot.analysis.timed.zonegraph import ZoneGraph

    net = fischer(3, 2, 5)
    graph = ZoneGraph(net)
    p1 = net.automata[0]
    idle, req, wait, cs = (p1.location(n) for n in ("idle", "req", "wait", "cs"))
    x1, x2, x3 = (net.clock_names.index(f"P{i}.x") + 1 for i in (1, 2, 3))
    low, high = graph.lu_bounds((req, wait, cs))
    assert (low[x1], high[x1]) == (-1, 2)
    assert (low[x2], high[x2]) == (5, -1)
    assert (low[x3], high[x3]) == (-1, -1)
    assert graph.lu_bounds((idle, idle, idle)) == ([0, -1, -1, -1], [0, -1, -1, -1])
    both = " || ".join(f"P{i}.cs && P{j}.cs" for i in range(1, 4) for j in range(i + 1, 4))
    for b in (1, 2, 5):
        net = fischer(3, 2, b)
        lu = check(net, parse_query(net, f"E<> {both}"))
        m = check(net, parse_query(net, f"E<> {both}"), extrapolation="m")
        assert lu.holds is m.holds is (b < 2)
        if not lu.holds:
            assert lu.states < m.states


def test_progress_is_told_the_states_kept_and_waiting(monkeypatch):
    from des_robot.analysis.timed import search

    monkeypatch.setattr(search, "PROGRESS_EVERY", 50)
    net = fischer(4, 2, 2)
    told: list[tuple[int, int]] = []
    answer = check(net, parse_query(net, "E<> P1.cs && P2.cs"),
                   progress=lambda states, waiting: told.append((states, waiting)))
    assert not answer.holds
    assert [s for s, _ in told] == list(range(50, answer.states + 1, 50))
    assert all(0 < w <= s for s, w in told)

"""The digital-clock checker on hand-made networks whose answers are derived by hand in the
comments; every witness is replayed by tests/timed_replay.py."""

from __future__ import annotations

import pytest

from des_robot.analysis.timed.digital import check
from des_robot.analysis.timed.model import Edge, Location, Network, TimedAutomaton
from tests.timed_replay import answer


def lamp() -> Network:
    """The UPPAAL tutorial's lamp: press to switch on; press again within [2, 10] or it
    switches itself off at 10."""
    lamp = TimedAutomaton(
        "lamp", clocks=["x"], initial="off",
        locations=[Location("off"), Location("on", invariant="x <= 10")],
        edges=[Edge("off", "on", sync="press?", reset=["x"]),
               Edge("on", "off", guard="x >= 2", sync="press?", label="press off"),
               Edge("on", "off", guard="x == 10", label="timeout")])
    user = TimedAutomaton("user", locations=[Location("idle")], initial="idle",
                          edges=[Edge("idle", "idle", sync="press!")])
    return Network([lamp, user], channels={"press": "binary"})


def test_lamp_answers() -> None:
    net = lamp()
    # on: x runs from 0 and the invariant stops it at 10, where the timeout edge is enabled
    assert answer(net, "sup{lamp.on}: x").value == 10
    assert answer(net, "A[] lamp.off || x <= 10").holds
    # pressing off needs x >= 2, so on and x == 1 is reachable but off is not entered then
    ans = answer(net, "E<> lamp.on && x == 10")
    assert ans.holds
    assert ans.witness is not None
    assert ans.witness[-1].time == 10
    assert ans.witness[-1].clocks == (10,)
    # off: x keeps growing without bound (no invariant)
    ans = answer(net, "sup{lamp.off}: x")
    assert ans.holds
    assert ans.value is None
    assert "grow for ever" in ans.notes[0]
    assert str(ans) == "sup{lamp.off}: x: unbounded"
    # the user can always press: never a deadlock
    assert not answer(net, "E<> deadlock").holds


def chain() -> Network:
    """l0 -> l1 -> l2 -> l3 with stays in [1, 2], [0, 3], [0, 4]; t is never reset, and
    time stops in l3 (urgent, no way out)."""
    a = TimedAutomaton(
        "A", clocks=["x"], initial="l0",
        locations=[Location("l0", invariant="x <= 2"), Location("l1", invariant="x <= 3"),
                   Location("l2", invariant="x <= 4"), Location("l3", urgent=True)],
        edges=[Edge("l0", "l1", guard="x >= 1", reset=["x"]),
               Edge("l1", "l2", reset=["x"]), Edge("l2", "l3")])
    return Network([a], clocks=["t"])


def test_chain_of_delays_sums_the_bounds() -> None:
    net = chain()
    # latest arrival at l3: 2 + 3 + 4 = 9; earliest: 1 + 0 + 0 = 1
    ans = answer(net, "sup{A.l3}: t")
    assert ans.value == 9
    assert ans.attained
    assert [int(s.time) for s in ans.witness or []] == [0, 2, 5, 9]
    # a maximum past sup_bound is reported as unbounded
    over = answer(net, "sup{A.l3}: t", sup_bound=8)
    assert over.holds
    assert over.value is None
    assert "its maximum 9 is past sup_bound=8" in over.notes[0]
    assert answer(net, "E<> A.l3 && t <= 1").holds
    assert not answer(net, "E<> A.l3 && t <= 0").holds
    # a constant of the query beyond the network's (t has none): caps must include it
    assert answer(net, "E<> A.l3 && t >= 9").holds
    assert not answer(net, "E<> A.l3 && t >= 10").holds
    # time stops in l3, so the latest time anywhere is the arrival there
    assert answer(net, "sup{true}: t").value == 9
    # l3 implies deadlock, and the deadlock is nowhere else
    assert answer(net, "A[] !A.l3 || deadlock").holds
    assert not answer(net, "E<> !A.l3 && deadlock").holds


def test_committed_location_blocks_delay_and_other_steps() -> None:
    # A starts committed and leaves at once; B could move at any time, but only a step
    # of A may come first, so (A.c, B.l1) is unreachable; no time passes in c, so y is 0
    a = TimedAutomaton("A", locations=[Location("c", committed=True), Location("d")],
                       initial="c", edges=[Edge("c", "d")])
    b = TimedAutomaton("B", locations=[Location("l0"), Location("l1")], initial="l0",
                       edges=[Edge("l0", "l1")])
    net = Network([a, b], clocks=["y"])
    assert not answer(net, "E<> A.c && B.l1").holds
    assert answer(net, "sup{A.c}: y").value == 0
    assert answer(net, "E<> A.d && B.l1 && y >= 3").holds
    # with no way out of c the whole network is stuck at time 0: a deadlock
    stuck = Network([TimedAutomaton("A", locations=[Location("c", committed=True)],
                                    initial="c"), b], clocks=["y"])
    assert answer(stuck, "E<> deadlock").holds
    assert not answer(stuck, "E<> B.l1").holds


def broadcast(n0: int, receivers: int) -> Network:
    s = TimedAutomaton("S", locations=[Location("s0"), Location("s1")], initial="s0",
                       edges=[Edge("s0", "s1", sync="go!")])
    rs = [TimedAutomaton(f"R{k}", locations=[Location("r0"), Location("r1")], initial="r0",
                         edges=[Edge("r0", "r1", guard=f"n == {k}", sync="go?")])
          for k in range(1, receivers + 1)]
    return Network([s, *rs], channels={"go": "broadcast"}, variables={"n": (0, 2, n0)})


def test_broadcast_with_zero_one_two_receivers() -> None:
    # no receiver at all: the sender still goes
    assert answer(broadcast(0, 0), "E<> S.s1").holds
    # R1 listens only when n == 1: with n = 0 the sender goes alone
    net = broadcast(0, 1)
    assert answer(net, "E<> S.s1 && R1.r0").holds
    assert not answer(net, "E<> R1.r1").holds
    # n = 1: R1 is enabled so must take part; it cannot be left behind
    net = broadcast(1, 2)
    ans = answer(net, "E<> S.s1")
    assert ans.witness is not None
    assert ans.witness[-1].edges == ("S: s0->s1", "R1: r0->r1")
    assert not answer(net, "E<> S.s1 && R1.r0").holds
    assert not answer(net, "E<> R2.r1").holds
    # two receivers enabled (both guards n >= 1): both move with the sender
    s = TimedAutomaton("S", locations=[Location("s0"), Location("s1")], initial="s0",
                       edges=[Edge("s0", "s1", sync="go!")])
    rs = [TimedAutomaton(f"R{k}", locations=[Location("r0"), Location("r1")], initial="r0",
                         edges=[Edge("r0", "r1", guard="n >= 1", sync="go?")])
          for k in (1, 2)]
    two = Network([s, *rs], channels={"go": "broadcast"}, variables={"n": (0, 2, 1)})
    ans = answer(two, "E<> S.s1")
    assert ans.witness is not None
    assert ans.witness[-1].edges == ("S: s0->s1", "R1: r0->r1", "R2: r0->r1")
    assert answer(two, "A[] S.s0 || (R1.r1 && R2.r1)").holds


def test_binary_channel_needs_a_receiver() -> None:
    s = TimedAutomaton("S", locations=[Location("s0"), Location("s1")], initial="s0",
                       edges=[Edge("s0", "s1", sync="go!")])
    net = Network([s], channels={"go": "binary"})
    assert not answer(net, "E<> S.s1").holds
    assert answer(net, "E<> deadlock").holds


def test_target_invariant_must_hold_after_the_step() -> None:
    # l1 may be entered only while x <= 1 (x is not reset), so x never exceeds 1 there
    a = TimedAutomaton("A", clocks=["x"], initial="l0",
                       locations=[Location("l0"), Location("l1", invariant="x <= 1")],
                       edges=[Edge("l0", "l1")])
    net = Network([a])
    assert answer(net, "sup{A.l1}: x").value == 1
    assert not answer(net, "E<> A.l1 && x >= 2").holds
    # past x = 1 in l0 the edge is blocked for good
    assert answer(net, "E<> A.l0 && x >= 2 && deadlock").holds


def test_updates_run_in_order_sender_first() -> None:
    # the sender's n = 2 is done before the receiver copies n, and within one edge the
    # second update sees the first: k = n - 1 after n = 2 is 1
    s = TimedAutomaton("S", locations=[Location("s0"), Location("s1")], initial="s0",
                       edges=[Edge("s0", "s1", sync="go!", update="n = 2, k = n - 1")])
    r = TimedAutomaton("R", locations=[Location("r0"), Location("r1")], initial="r0",
                       edges=[Edge("r0", "r1", sync="go?", update="m = n")])
    net = Network([s, r], channels={"go": "binary"},
                  variables={"n": (0, 2, 0), "m": (0, 2, 0), "k": (0, 2, 0)})
    ans = answer(net, "E<> R.r1")
    assert ans.witness is not None
    assert ans.witness[-1].variables == (2, 2, 1)
    assert answer(net, "A[] R.r0 || (m == 2 && k == 1)").holds


def test_variable_leaving_its_range_is_an_error() -> None:
    # n counts up every time unit; the third increment would make it 3
    a = TimedAutomaton("A", clocks=["x"], initial="l",
                       locations=[Location("l", invariant="x <= 1")],
                       edges=[Edge("l", "l", guard="x == 1", reset=["x"], update="n += 1",
                                   label="count")])
    net = Network([a], variables={"n": (0, 2, 0)})
    with pytest.raises(ValueError, match=r"variable 'n' would be 3, outside its range "
                                         r"\[0, 2\], on edge A: count"):
        check(net, "A[] n <= 2")


def server(deadline: int) -> Network:
    """A request is served after [2, 3] time units in busy, whose way out needs
    x >= ``deadline``."""
    a = TimedAutomaton(
        "A", clocks=["x"], initial="idle",
        locations=[Location("idle"), Location("busy", invariant="x <= 3"), Location("done")],
        edges=[Edge("idle", "busy", reset=["x"]),
               Edge("busy", "done", guard=f"x >= {deadline}"), Edge("done", "idle")])
    return Network([a])


def test_response_holds_and_fails_at_t() -> None:
    net = server(2)
    # busy lasts at most 3, and done follows: within 3 holds, within 2 does not (x = 3)
    assert answer(net, "A.busy --> A.done within 3").holds
    ans = answer(net, "A.busy --> A.done within 2")
    assert not ans.holds
    assert ans.witness is not None
    assert ans.witness[-1].locations == ("busy",)
    assert ans.witness[-1].clocks == (3,)
    # p true in the initial state starts the watch at time 0
    assert not answer(net, "A.idle --> A.done within 5").holds
    # the way out needs x >= 5 but busy ends at 3: a time-lock while pending
    locked = server(5)
    ans = answer(locked, "A.busy --> A.done within 10")
    assert not ans.holds
    assert ans.witness is not None
    assert ans.witness[-1].clocks == (3,)


@pytest.mark.parametrize(("guard", "inv", "query", "message"), [
    ("x < 3", "", "E<> A.l1",
     r"automaton 'A': edge l0->l1: guard 'x < 3' has the strict constraint x < 3"),
    ("x > 1", "", "E<> A.l1",
     r"automaton 'A': edge l0->l1: guard 'x > 1' has the strict constraint x > 1"),
    ("", "x < 2", "E<> A.l1",
     r"automaton 'A': location 'l0': invariant 'x < 2' has the strict constraint x < 2"),
    ("", "", "sup{A.l1 && x > 0}: x",
     r"the query 'sup\{A.l1 && x > 0\}: x' has the strict constraint x > 0"),
    ("x - y <= 1", "", "E<> A.l1", r"diagonal constraint x - y <= 1"),
])
def test_open_network_or_query_refused(guard: str, inv: str, query: str, message: str
                                       ) -> None:
    a = TimedAutomaton("A", initial="l0",
                       locations=[Location("l0", invariant=inv), Location("l1")],
                       edges=[Edge("l0", "l1", guard=guard)])
    net = Network([a], clocks=["x", "y"])
    with pytest.raises(ValueError, match=message):
        check(net, query)


def test_state_budget_and_arguments() -> None:
    with pytest.raises(ValueError, match=r"more than max_states=5 states"):
        check(lamp(), "A[] true", max_states=5)
    with pytest.raises(ValueError, match=r"max_states must be >= 1, got 0"):
        check(lamp(), "A[] true", max_states=0)
    with pytest.raises(ValueError, match=r"sup_bound must be >= 0, got -1"):
        check(lamp(), "sup{true}: x", sup_bound=-1)


def test_deadlock_after_delay_is_not_now() -> None:
    # l0 may be left while x <= 2; at x = 3 nothing is ever possible again
    a = TimedAutomaton("A", clocks=["x"], initial="l0",
                       locations=[Location("l0"), Location("l1", invariant="x <= 0")],
                       edges=[Edge("l0", "l1", guard="x <= 2", reset=["x"]),
                              Edge("l1", "l0")])
    net = Network([a])
    assert answer(net, "sup{deadlock}: x", sup_bound=20).value is None
    assert not answer(net, "E<> deadlock && x <= 2").holds
    ans = answer(net, "E<> deadlock")
    assert ans.witness is not None
    assert ans.witness[-1].clocks == (3,)


def fischer(n: int, k: int = 2) -> Network:
    """Fischer's mutual exclusion, closed: wait at most k in req, at least k + 1 in wait."""
    procs = []
    for i in range(1, n + 1):
        procs.append(TimedAutomaton(
            f"P{i}", clocks=["x"], initial="A",
            locations=[Location("A"), Location("req", invariant=f"x <= {k}"),
                       Location("wait"), Location("cs")],
            edges=[Edge("A", "req", guard="id == 0", reset=["x"]),
                   Edge("req", "wait", guard=f"x <= {k}", update=f"id = {i}", reset=["x"]),
                   Edge("wait", "req", guard="id == 0", reset=["x"]),
                   Edge("wait", "cs", guard=f"x >= {k + 1} && id == {i}"),
                   Edge("cs", "A", update="id = 0")]))
    return Network(procs, variables={"id": (0, n, 0)})


def test_fischer_mutual_exclusion() -> None:
    net = fischer(2)
    assert answer(net, "A[] !P1.cs || !P2.cs").holds
    four = fischer(4)
    pairs = " || ".join(f"P{i}.cs && P{j}.cs" for i in range(1, 5) for j in range(i + 1, 5))
    assert not answer(four, f"E<> {pairs}").holds
    # a process may wait in wait for ever while another holds id
    assert answer(four, "sup{P1.wait}: P1.x").value is None
    # waiting only k (not k + 1) breaks it: both can be in cs
    bad = Network([TimedAutomaton(
        a.name, clocks=a.clocks, initial=a.initial, locations=a.locations,
        edges=[Edge(e.source, e.target, guard=e.guard.replace(">= 3", ">= 2"),
                    update=e.update, reset=e.reset) for e in a.edges])
        for a in net.declared], variables={"id": (0, 2, 0)})
    assert not answer(bad, "A[] !P1.cs || !P2.cs").holds


def test_a_time_lock_at_fractional_times_only_is_missed() -> None:
    # enter l at x = 0.75 (y reset), wait to y = 1 (x = 1.75): 'early' needs x <= 1, 'late'
    # needs x >= 2 with y <= 1, and the invariant y <= 1 stops time: a dense-time time-lock
    # in l. Integer runs enter l at x = 0 or 1, where 'early' or 'late' (at x = 2, y = 1)
    # stays possible, so the digital checker cannot see it: the documented limit, noted
    a = TimedAutomaton("A", initial="l0",
                       locations=[Location("l0", invariant="x <= 1"),
                                  Location("l", invariant="y <= 1"), Location("done")],
                       edges=[Edge("l0", "l", reset=["y"]),
                              Edge("l", "done", guard="x <= 1", label="early"),
                              Edge("l", "done", guard="y <= 1 && x >= 2", label="late")])
    net = Network([a], clocks=["x", "y"])
    missed = answer(net, "E<> A.l && deadlock")
    assert not missed.holds
    assert "fractional times is missed" in missed.notes[0]
    assert answer(net, "A.l --> A.done within 5").holds
    # a deadlock the checker does find is real: done has no way out
    assert answer(net, "E<> A.done && deadlock").holds
    assert answer(net, "E<> A.l").notes == []

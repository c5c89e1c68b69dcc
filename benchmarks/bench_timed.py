"""Timed verification speed: the zone checker against the digital-clock checker in the same run.

Run from the repository root: ``python benchmarks/bench_timed.py [--repeat 3] [--cap 30]``.

(a) Fischer's mutual exclusion (closed, k = 2) for 3 and 4 processes, ``E<>`` two in the
    critical section (false, so both checkers explore the whole space): medians over the
    repeats, states, and the ratio digital / zones.
(b) The issue's target: the LABMATE's distributed reaction pipeline (24 sonars in 4 logical
    sensors, one processor, the serial link, server, controller, observer; constants in
    milliseconds, ``des_robot.studies.timing.timed.reaction_network``), ``sup{obs.done}: r``.
    Target: under 10 s, and the zone checker at least 10x faster than the digital one. Each
    checker runs until it answers or passes ``--cap`` seconds' worth of states (a state cap
    from its own rate in a short probe); a checker that hits its cap is printed as not
    finished with its states and rate, never as a time.
(c) The same pipeline in 20 ms units (fewer distinct phases), the same way.
(d) The LABMATE's centralized pipeline (ring, observer, server, central controller) in
    milliseconds, where the zone checker answers: ``sup{obs.done}: r`` by zones with
    ``Extra+_LU`` (the default) and with ``Extra_M``, then the digital checker capped at
    ``--dig-factor`` times the zone checker's time in the same run (a digital checker still
    exploring at its cap is printed as not finished, so the ratio is at least that factor).

Inputs are built before the clocks start.
"""

from __future__ import annotations

import argparse
import functools
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from des_robot.analysis.timed import digital, zones  # noqa: E402
from des_robot.analysis.timed.model import Edge, Location, Network, TimedAutomaton  # noqa: E402
from des_robot.analysis.timed.query import Answer, Query, parse_query  # noqa: E402
from des_robot.runtime.params import Timing  # noqa: E402
from des_robot.studies.timing.sensing import SensorCosts  # noqa: E402
from des_robot.studies.timing.timed import reaction_network  # noqa: E402

Checker = Callable[..., Answer]


def fischer(n: int, k: int = 2) -> Network:
    """Fischer's protocol, closed: at most k in req, at least k + 1 in wait."""
    procs = [TimedAutomaton(
        f"P{i}", clocks=["x"], initial="A",
        locations=[Location("A"), Location("req", invariant=f"x <= {k}"), Location("wait"),
                   Location("cs")],
        edges=[Edge("A", "req", guard="id == 0", reset=["x"]),
               Edge("req", "wait", guard=f"x <= {k}", update=f"id = {i}", reset=["x"]),
               Edge("wait", "req", guard="id == 0", reset=["x"]),
               Edge("wait", "cs", guard=f"x >= {k + 1} && id == {i}"),
               Edge("cs", "A", update="id = 0")]) for i in range(1, n + 1)]
    return Network(procs, variables={"id": (0, n, 0)})


def timed(check: Checker, net: Network, query: Query, max_states: int
          ) -> tuple[float, Answer | None, str]:
    """Seconds, the answer (None if the cap was hit) and a note."""
    start = time.perf_counter()
    try:
        answer = check(net, query, max_states=max_states)
    except ValueError as e:
        if "max_states" not in str(e):
            raise
        return time.perf_counter() - start, None, f"> {max_states:,} states"
    return time.perf_counter() - start, answer, f"{answer.states:,} states"


def part_a(repeat: int) -> None:
    print("(a) Fischer, E<> two in cs (false: the whole space)")
    print(f"{'n':>3} {'zones s':>9} {'states':>14} {'digital s':>10} {'states':>14} "
          f"{'dig/zones':>10}")
    for n in (3, 4):
        net = fischer(n)
        pairs = " || ".join(f"P{i}.cs && P{j}.cs" for i in range(1, n + 1)
                            for j in range(i + 1, n + 1))
        q = parse_query(net, f"E<> {pairs}")
        rows = {}
        for name, chk in (("zones", zones.check), ("digital", digital.check)):
            runs = [timed(chk, net, q, 2_000_000) for _ in range(repeat)]
            rows[name] = (statistics.median(r[0] for r in runs), runs[0][2])
        z, d = rows["zones"], rows["digital"]
        print(f"{n:>3} {z[0]:>9.3f} {z[1]:>14} {d[0]:>10.3f} {d[1]:>14} {d[0] / z[0]:>9.2f}x")


def capped(name: str, check: Checker, net: Network, q: Query, cap_s: float
           ) -> tuple[float, Answer | None]:
    probe = 2_000
    t, answer, note = timed(check, net, q, probe)
    if answer is None:
        rate = probe / t
        limit = max(probe, int(rate * cap_s))
        t, answer, note = timed(check, net, q, limit)
    rate_now = (answer.states if answer is not None and answer.states else 0) / t
    if answer is None:
        print(f"  {name:8} not finished: {note} in {t:.1f} s "
              f"({int(note.split()[1].replace(',', '')) / t:,.0f} states/s)")
    else:
        print(f"  {name:8} sup = {answer.value} ms in {t:.2f} s, {note} "
              f"({rate_now:,.0f} states/s)")
    return t, answer


def part_bc(unit: float, cap_s: float) -> None:
    net, qs = reaction_network("distributed", 24, Timing(processors=1), SensorCosts(),
                               y_max=10.7, unit=unit)
    q = parse_query(net, qs["worst"])
    print(f"LABMATE distributed pipeline, {len(net.automata)} automata, {net.n_clocks} clocks, "
          f"{len(net.variables)} variables, unit {unit * 1e3:g} ms; target under 10 s")
    for name, chk in (("zones", zones.check), ("digital", digital.check)):
        capped(name, chk, net, q, cap_s)


def part_d(dig_factor: float) -> None:
    net, qs = reaction_network("centralized", 24, Timing(), SensorCosts(), y_max=10.7)
    q = parse_query(net, qs["worst"])
    print(f"(d) LABMATE centralized pipeline, {len(net.automata)} automata, {net.n_clocks} "
          f"clocks, unit 1 ms")
    t_lu, lu, note = timed(zones.check, net, q, 2_000_000)
    print(f"  zones LU sup = {lu.value if lu else None} ms in {t_lu:.2f} s, {note}")
    t_m, m, note = timed(functools.partial(zones.check, extrapolation="m"), net, q, 2_000_000)
    print(f"  zones M  sup = {m.value if m else None} ms in {t_m:.2f} s, {note} "
          f"({t_m / t_lu:.1f}x the LU time)")
    t_dig, answer = capped("digital", digital.check, net, q, dig_factor * t_lu)
    ratio = f"{t_dig / t_lu:.1f}x" if answer is not None else f"at least {t_dig / t_lu:.1f}x"
    print(f"  digital / zones (LU): {ratio} (digital capped at about {dig_factor:g}x the zone "
          f"time)")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="repeats of (a), median taken")
    ap.add_argument("--cap", type=float, default=30.0,
                    help="seconds' worth of states a checker may explore in (b) and (c)")
    ap.add_argument("--dig-factor", type=float, default=12.0,
                    help="(d): the digital checker's cap, in multiples of the zone time")
    ap.add_argument("--only", choices=["a", "b", "c", "d"], help="run one part only")
    args = ap.parse_args(argv)
    if args.repeat < 1 or not args.cap > 0:
        ap.error("--repeat must be at least 1 and --cap positive")
    if args.only in (None, "a"):
        part_a(args.repeat)
    if args.only in (None, "b"):
        print("(b)", end=" ")
        part_bc(1e-3, args.cap)
    if args.only in (None, "c"):
        print("(c)", end=" ")
        part_bc(0.02, args.cap)
    if args.only in (None, "d"):
        part_d(args.dig_factor)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""The report's proved worst case: the zone checker's supremum of the reaction latency.

Beside the timing sweep's simulated reactions, :func:`proved_entry` asks the zone checker
(:mod:`des_robot.analysis.timed.zones`) for ``sup{obs.done}: r`` on the reaction pipeline
built from each centralized grid point's own figures (its run's ``Timing`` and
``SensorCosts``, the ring's range), in whole milliseconds rounded outward
(:mod:`des_robot.studies.timing.timed`): the worst reaction over every interleaving of the
network, which no simulated reaction may exceed. The distributed scheme is not proved here:
its network (ten automata) is past the checker's reach (docs/verify.md).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from des_robot.analysis.timed import zones
from des_robot.analysis.timed.query import parse_query
from des_robot.geometry.robot import ring_for
from des_robot.paper.entry import Entry
from des_robot.runtime.params import Timing
from des_robot.studies.timing.replay import replay_worst_case
from des_robot.studies.timing.runner import load_study
from des_robot.studies.timing.sensing import SensorCosts, with_sensors
from des_robot.studies.timing.timed import reaction_network, rounded_bound

__all__ = ["proved_entry", "proved_rows"]

MAX_STATES = 200_000
"""Symbolic states the checker may keep per grid point (the LABMATE's take under 10,000)."""


def proved_rows(scenario: str | Path, rows: Sequence[dict[str, Any]], *,
                replay: bool = False) -> list[dict[str, Any]]:
    """Per centralized grid point of ``rows`` (a sweep's runs): the proof and the runs.

    Each result has ``sensors``, ``io``, ``sup`` (ms, the checker's), ``bound`` (ms,
    ``reaction_bound`` of the rounded figures), ``simulated`` (s, the longest answered
    reaction over the point's runs, ``None`` if none), ``replayed`` (s, the longest reaction
    of the witness replayed in the simulator, :func:`.replay.replay_worst_case`, ``None``
    with ``replay_note`` saying why; only with ``replay``), ``runs``, ``states`` and
    ``seconds``.
    """
    study = load_study(scenario)
    points: dict[tuple[int, str], list[dict[str, Any]]] = {}
    for r in rows:
        p = r["params"]
        if p["scheme"] == "centralized":
            points.setdefault((int(p["sensors"]), str(p.get("io", r["costs"]["io"]))),
                              []).append(r)
    out = []
    for (n, io), runs in sorted(points.items()):
        timing = Timing(**runs[0]["timing"])
        costs = SensorCosts(**runs[0]["costs"])
        y_max = ring_for(with_sensors(study.model, n)).y_max
        net, qs = reaction_network("centralized", n, timing, costs, y_max=y_max)
        start = time.perf_counter()
        answer = zones.check(net, parse_query(net, qs["worst"]), max_states=MAX_STATES)
        seconds = time.perf_counter() - start
        lats = [r["reaction_latency"]["max"] for r in runs
                if r["reaction_latency"].get("max") is not None]
        replayed, why = None, "not asked"
        if replay:
            try:
                replayed = replay_worst_case(scenario, sensors=n, io=io).latency
                why = "" if replayed is not None else "no run answered the onset"
            except ValueError as exc:
                why = str(exc)
        out.append({"sensors": n, "io": io, "runs": len(runs),
                    "sup": None if answer.value is None else float(answer.value),
                    "bound": rounded_bound("centralized", n, timing, costs, y_max=y_max),
                    "simulated": max(lats) if lats else None,
                    "replayed": replayed, "replay_note": why,
                    "states": answer.states, "seconds": seconds})
    return out


def _why(note: str) -> str:
    return "- (cones overlap)" if "cones overlap" in note else "-"


def _ms(seconds: float | None) -> str:
    return "-" if seconds is None else f"{seconds * 1e3:.1f}"


def proved_entry(scenario: str | Path, rows: Sequence[dict[str, Any]]) -> Entry:
    """The report's entry: the proved worst case beside the bound and the simulated worst."""
    found = proved_rows(scenario, rows, replay=True)
    table = ["| transducers | I/O | proved worst (ms) | bound (ms) | witness replayed (ms) "
             "| simulated longest (ms) | runs | symbolic states | check (s) |",
             "|---:|---|---:|---:|---:|---:|---:|---:|---:|"]
    table += [f"| {f['sensors']} | {f['io']} | "
              f"{'unbounded' if f['sup'] is None else format(f['sup'], 'g')} | {f['bound']} | "
              f"{_ms(f['replayed']) if f['replayed'] is not None else _why(f['replay_note'])} | "
              f"{_ms(f['simulated'])} | {f['runs']} | {f['states']:,} | {f['seconds']:.1f} |"
              for f in found]
    above = [f for f in found if f["sup"] is not None and f["simulated"] is not None
             and f["simulated"] * 1e3 > f["sup"] + 1e-6]
    verdict = ("No simulated reaction exceeds the proved worst case." if not above else
               f"{len(above)} grid points have a simulated reaction above the proved worst "
               f"case: the network does not model something the simulator does "
               f"(docs/verify.md).")
    return Entry(
        "Proved worst-case reaction time (timed verification)", "Sections 1 and 5",
        "The paper argues the reaction time from the scheme's structure; here the zone "
        "checker proves it for the centralized scheme over every interleaving of the sonar "
        "ring's firings, the controller's passes and the server's windows: the supremum of "
        "the time from a close onset ahead to the avoiding command's broadcast, on each grid "
        "point's own figures in whole milliseconds rounded outward (t_m = 62.39 ms is any "
        "firing between 62 and 63 ms), beside `reaction_bound` of the same rounded figures "
        "and the longest reaction the sweep's runs measured. The witness of each proof, "
        "replayed in the simulator (the controller's first pass and the onset at the "
        "witness's instants, a plank only the witness's transducer sees, t_m made 63 ms), "
        "gives a reaction within 1 ms of the proof where a transducer can see an obstacle "
        "alone; on 48 transducers the cones overlap, so none can, and the proof is safe but "
        "not reached by any geometry. " + verdict + " The central "
        "controller is one process, so 1 to 4 processors give the same network. "
        "Not proved yet: the distributed scheme's worst case. Its network (ring, "
        "observer, server, four logical sensors, decider, navigator, the post of \"close\") "
        "passes millions of symbolic states here without an answer "
        "(benchmarks/bench_timed.py, docs/verify.md).",
        markdown="\n".join(table) + "\n")

"""The report's supervisory-control section: the LABMATE's supervisors, supervised runs.

Not in the paper (it predates supervisory control on this robot): the two specifications of
``models/labmate.py``, the supervisors synthesised from them, and ten seeds of the restless
client (``sim/restless.py``) run with and without them, each trace monitored against both
specifications.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

from des_robot.analysis.supervisory.supervisor import monitor, trace_events
from des_robot.core.loader import load_model
from des_robot.diagram import have_dot, write
from des_robot.experiments.build import prepare
from des_robot.experiments.scenario import load_scenario
from des_robot.paper.entries import Entry
from des_robot.paper.inputs import input_file

__all__ = ["supervisor_entries"]

SEEDS = range(10)


def supervisor_entries(out: Path, seed: int = 0, *, seeds: range = SEEDS) -> list[Entry]:
    """One entry per LABMATE supervisor, and one for the supervised runs over ``seeds``.

    ``seed`` is the report's seed; the runs use ``seeds`` (ten by default), so that the
    section always shows the same ten.
    """
    model = load_model(input_file("models", "labmate.py"))
    entries = []
    fmt = "svg" if have_dot() else "dot"
    for sup in model.supervisors.values():
        a = sup.automaton
        diagram = write(a, out, fmt)
        results = [c.run() for c in sup.checks()]
        checks = "; ".join(f"{r.check}: {'pass' if r.passed else 'FAIL ' + r.detail}"
                           for r in results)
        rows = [f"| {s} | {', '.join(sup.disabled(s)) or '-'} |" for s in a.states]
        entries.append(Entry(
            f"Supervisor: {sup.name}", "Supervisory control (ours)",
            f"Specification: {sup.description}. It has {len(sup.spec.states)} states; the "
            f"supremal controllable and nonblocking supervisor on the LABMATE automaton has "
            f"{len(a.states)} states and {len(list(a.transitions()))} transitions (BUMP and "
            f"DONE are uncontrollable and never disabled). Checks: {checks}. A state is "
            f"named plant|specification; the commands it disables:",
            images=[diagram.name] if fmt == "svg" and diagram is not None else [],
            markdown="| state | disabled |\n|---|---|\n" + "\n".join(rows) + "\n"))
    entries.append(_runs_entry(model, seeds))
    return entries


def _run(model: Any, seed: int, supervised: bool) -> dict[str, Any]:
    p = prepare(load_scenario(input_file("sim", "restless.py")), seed=seed)
    if supervised:
        for sup in p.model.supervisors.values():
            p.sim.server.supervise(sup)
    p.sim.run(p.scenario.until)
    records = p.sim.trace.records
    events = list(trace_events(records, model.automaton.events))
    names = [e for _, _, e in events]
    verdicts = {}
    for name, sup in model.supervisors.items():
        v = monitor(sup.spec, names)
        verdicts[name] = "-" if v is None else f"{events[v.index][1]['t']:.1f} s ({v.event})"
    disabled = Counter(r["supervisor"] for r in records if r["kind"] == "disabled")
    return {"bumps": names.count("BUMP"), "events": len(names), "verdicts": verdicts,
            "disabled": disabled}


def _runs_entry(model: Any, seeds: range) -> Entry:
    sups = list(model.supervisors)
    head = ("| seed | supervised | events | bumps | "
            + " | ".join(f"disabled by {s}" for s in sups) + " | "
            + " | ".join(f"first violation of {s}" for s in sups) + " |")
    rows = [head, "|" + "---|" * (4 + 2 * len(sups))]
    left = {True: 0, False: 0}
    for seed in seeds:
        for supervised in (False, True):
            r = _run(model, seed, supervised)
            left[supervised] += any(v != "-" for v in r["verdicts"].values())
            rows.append(f"| {seed} | {'yes' if supervised else 'no'} | {r['events']} | "
                        f"{r['bumps']} | "
                        + " | ".join(str(r["disabled"][s]) for s in sups) + " | "
                        + " | ".join(r["verdicts"][s] for s in sups) + " |")
    return Entry(
        f"Supervised runs: the restless client on {len(seeds)} seeds", "Supervisory control (ours)",
        f"`sim/restless.py` sends random motions and a RESET after each bump, with no "
        f"collision avoidance, for 200 simulated seconds. The server enforces both "
        f"supervisors in the supervised runs: a disabled command is refused before selection "
        f"(a `disabled` trace record). Each trace's executed commands and uncontrollable "
        f"events are then monitored against both specifications (as `des-robot monitor` "
        f"does). Unsupervised, {left[False]} of {len(seeds)} runs leave a specification; "
        f"supervised, {left[True]} of {len(seeds)}.",
        markdown="\n".join(rows) + "\n")

"""The stated assumptions of a timing sweep, written beside its table and its plots."""

from __future__ import annotations

from typing import Any

from des_robot.geometry.robot import ring_for
from des_robot.runtime.params import Timing
from des_robot.studies.timing.grid import Grid
from des_robot.studies.timing.models import study_table
from des_robot.studies.timing.runner import Study

__all__ = ["assumptions"]

_WORDS = {3: "three", 4: "four", 5: "five", 6: "six", 7: "seven", 8: "eight"}


def assumptions(study: Study, grid: Grid) -> list[str]:
    """Short sentences stating what the sweep's numbers assume (one per line).

    The values are those of the study's scenario and sensor costs, with the sweep's own
    varied parameters left to the axes.
    """
    sc = study.scenario
    t = Timing.for_robot(study.model.robot, **dict(sc.timing))
    ring = ring_for(study.model)
    t_m = t.t_m(ring.y_max)
    c = study.costs
    axes: dict[str, list[Any]] = grid.axes
    worlds = ", ".join(axes.get("world", [sc.world]))
    io = axes.get("io", [c.io])
    links = {"serial": "one serial link shared by every reader of the run",
             "parallel": "one link per transducer, a pass reads all its transducers at once"}
    io_text = "; ".join(f"{m}: {links[m]}" for m in io)
    model = study.model
    fed = list(dict.fromkeys(model.inputs_of(study_table(model)).values()))
    sizes = [len(model.sensors[ls].sensors) for ls in fed]
    if len(fed) == 4 and sizes == [ring.n // 4] * 4 and ring.n % 4 == 0:
        logical = "four logical sensors of N/4."
    else:
        logical = (f"model {model.name!r}'s {ring.n} transducers as declared, in "
                   f"{len(fed)} logical sensors: "
                   + ", ".join(f"{ls} ({k})" for ls, k in zip(fed, sizes, strict=True)) + ".")
    users = len(fed) + 2
    return [
        f"{sc.name}: world {worlds}, {grid.until:g} simulated s per run, "
        f"{grid.replications} replication(s), seed = replication index; sonar without noise.",
        f"Sonar: {t.n_groups} firing groups of t_m = 2 y_max / v_s = {t_m * 1000:.1f} ms, "
        f"cycle {t.n_groups * t_m * 1000:.1f} ms, whatever the number N of transducers; "
        + logical,
        f"I/O, the same for both schemes ({io_text}); both read in the ring's firing order "
        f"after a fresh echo.",
        f"Per transducer: read {c.read * 1000:g} ms (I/O, no processor), interpret "
        f"{c.interpret * 1000:g} ms (on a processor); decision t_d {t.decision_time * 1000:g} "
        f"ms per decision (on a processor).",
        f"Messages {t.message_latency * 1000:g} ms, server window {t.server_window * 1000:g} "
        f"ms + {t.server_latency * 1000:g} ms to select, stop before a change of direction "
        f"{t.stop_time * 1000:g} ms, robot {t.v_r:g} m/s.",
        "Processors: a shared first-come-first-served pool (0 = one per process); the "
        f"centralized scheme is one process, the distributed one {_WORDS.get(users, users)} "
        f"({len(fed)} logical sensors, decider, navigator).",
        "Response time: between consecutive executed commands; reaction latency: from the "
        "true distance ahead falling below the close-entry threshold to the broadcast of "
        "the avoiding command.",
    ]

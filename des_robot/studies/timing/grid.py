"""The grid of a sweep: which parameters vary, over which values, and the runs it makes."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from des_robot.runtime.params import Timing
from des_robot.studies.timing.runner import RunSpec

__all__ = ["TIMING_AXES", "VARIABLES", "Grid"]

TIMING_AXES = tuple(f.name for f in fields(Timing) if f.name != "processors")
"""The :class:`Timing` parameters a grid can vary (``processors`` is an axis of its own)."""
VARIABLES = ("sensors", "processors", "scheme", "io", "world", "read_time", "interpret_time",
             *TIMING_AXES)
"""The axes a grid can vary: the study's own and every :class:`Timing` parameter."""


@dataclass(frozen=True)
class Grid:
    """Every combination of the varied values, ``replications`` times each (seed = index)."""

    scenario: Path
    axes: dict[str, list[Any]]
    replications: int
    until: float

    def __post_init__(self) -> None:
        if isinstance(self.replications, bool) or not isinstance(self.replications, int) \
                or self.replications < 1:
            raise ValueError(f"--replications must be a whole number >= 1, got "
                             f"{self.replications!r}")
        if not (self.until > 0 and math.isfinite(self.until)):
            raise ValueError(f"--until must be a positive number of seconds, got "
                             f"{self.until!r}")
        missing = [k for k in ("scheme", "sensors", "processors") if k not in self.axes]
        if missing:
            raise ValueError(f"the grid needs values for {missing!r}")

    @property
    def varied(self) -> list[str]:
        """The axes with more than one value, in order."""
        return [k for k, v in self.axes.items() if len(v) > 1]

    def points(self) -> list[dict[str, Any]]:
        """Every grid point as ``{axis: value}``."""
        names = list(self.axes)
        return [dict(zip(names, combo, strict=True))
                for combo in itertools.product(*(self.axes[n] for n in names))]

    def specs(self) -> list[RunSpec]:
        """Every run: each point with each replication, replications innermost."""
        out = []
        for p in self.points():
            timing = tuple(sorted((k, float(p[k])) for k in TIMING_AXES if k in p))
            for rep in range(self.replications):
                out.append(RunSpec(str(self.scenario), p["scheme"], int(p["sensors"]),
                                   int(p["processors"]), rep, float(self.until),
                                   world=p.get("world"), io=p.get("io"),
                                   read_time=p.get("read_time"),
                                   interpret_time=p.get("interpret_time"), timing=timing))
        return out

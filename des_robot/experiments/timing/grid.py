"""The grid of a sweep: which parameters vary, over which values, and the runs it makes."""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from des_robot.errors import one_of
from des_robot.experiments.timing.runner import RunSpec
from des_robot.experiments.timing.sensing import IO_MODES, ring_layout
from des_robot.runtime.params import Timing

__all__ = ["VARIABLES", "Grid", "parse_vary"]

_TIMING = tuple(f.name for f in fields(Timing) if f.name != "processors")
VARIABLES = ("sensors", "processors", "scheme", "io", "world", "read_time", "interpret_time",
             *_TIMING)
"""Names ``--vary`` accepts: the study's axes and every :class:`Timing` parameter."""


def _whole(name: str, text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise ValueError(f"--vary {name}: {text!r} is not a whole number") from None
    if name == "sensors":
        try:
            ring_layout(value)
        except ValueError as exc:
            raise ValueError(f"--vary sensors={value}: {exc}") from None
    elif value < 0:
        raise ValueError(f"--vary {name}={value}: must be >= 0 (0 = one processor per "
                         f"process)")
    return value


def _seconds(name: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"--vary {name}: {text!r} is not a number") from None
    if not math.isfinite(value) or value < 0:
        raise ValueError(f"--vary {name}={text}: must be a finite number >= 0")
    return value


def parse_vary(items: Iterable[str], *, schemes: Sequence[str]) -> dict[str, list[Any]]:
    """Parse ``--vary NAME=V1,V2,...`` options into ``{name: values}``, in the order given.

    Raises
    ------
    ValueError
        Naming the option: an unknown name, a value of the wrong kind, a number of sensors
        that is not a multiple of 4, an unknown scheme, a name given twice, or no values.

    Examples
    --------
    >>> parse_vary(["sensors=8,24", "scheme=centralized"], schemes=["centralized"])
    {'sensors': [8, 24], 'scheme': ['centralized']}
    >>> parse_vary(["sensors=6"], schemes=[])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: --vary sensors=6: the number of sensors must be a positive multiple of 4 ...
    """
    out: dict[str, list[Any]] = {}
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip().replace("-", "_")
        if not sep or not name:
            raise ValueError(f"--vary {item!r}: expected NAME=V1,V2,... (e.g. sensors=8,24)")
        if name not in VARIABLES:
            raise ValueError(one_of("--vary parameter", name, VARIABLES))
        if name in out:
            raise ValueError(f"--vary {name} is given twice; give all its values in one option")
        raw = [v.strip() for v in text.split(",") if v.strip()]
        if not raw:
            raise ValueError(f"--vary {name}: no values given")
        values: list[Any]
        if name in ("sensors", "processors"):
            values = [_whole(name, v) for v in raw]
        elif name == "scheme":
            values = _one_of(name, "scheme", raw, sorted(schemes))
        elif name == "io":
            values = _one_of(name, "I/O mode", raw, list(IO_MODES))
        elif name == "world":
            values = raw
        else:
            values = [_seconds(name, v) for v in raw]
            if name in _TIMING:
                for v in values:  # Timing's own validation, with its wording
                    Timing().with_(**{name: int(v) if name == "n_groups" else v})
        out[name] = list(dict.fromkeys(values))
    return out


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
            timing = tuple(sorted((k, float(p[k])) for k in _TIMING if k in p))
            for rep in range(self.replications):
                out.append(RunSpec(str(self.scenario), p["scheme"], int(p["sensors"]),
                                   int(p["processors"]), rep, float(self.until),
                                   world=p.get("world"), io=p.get("io"),
                                   read_time=p.get("read_time"),
                                   interpret_time=p.get("interpret_time"), timing=timing))
        return out


def _one_of(name: str, what: str, raw: list[str], allowed: list[str]) -> list[Any]:
    """``raw`` if every value is in ``allowed``, else a ValueError naming the first that is not."""
    bad = [v for v in raw if v not in allowed]
    if bad:
        raise ValueError(one_of(f"--vary {name}: {what}", bad[0], allowed))
    return list(raw)

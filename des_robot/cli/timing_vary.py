"""The timing subcommand's ``--vary NAME=V1,V2,...`` options, parsed into a grid's axes."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

from des_robot.errors import one_of
from des_robot.runtime.params import Timing
from des_robot.studies.timing.grid import TIMING_AXES, VARIABLES
from des_robot.studies.timing.sensing import IO_MODES, ring_layout

__all__ = ["parse_vary"]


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
            if name in TIMING_AXES:
                for v in values:  # Timing's own validation, with its wording
                    Timing().with_(**{name: int(v) if name == "n_groups" else v})
        out[name] = list(dict.fromkeys(values))
    return out




def _one_of(name: str, what: str, raw: list[str], allowed: list[str]) -> list[Any]:
    """``raw`` if every value is in ``allowed``, else a ValueError naming the first that is not."""
    bad = [v for v in raw if v not in allowed]
    if bad:
        raise ValueError(one_of(f"--vary {name}: {what}", bad[0], allowed))
    return list(raw)

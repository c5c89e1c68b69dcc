"""The knobs of one run as one validated object: server policy, faults, noise, what is watched.

Every front end (a single run, a fleet, a live run, the studies) builds its run from one
:class:`RunOptions`, so a knob added here reaches all of them, and none can forget one on
the way (the copies that each threaded ``stale``, ``hold``, ``faults`` and ``noise`` through
their own signatures had drifted: the timing study dropped ``hold``, fleets dropped the
supervisors).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from des_robot.errors import one_of
from des_robot.geometry.sonar.noise import NoiseModel
from des_robot.runtime.faults import FaultOptions
from des_robot.runtime.messages import CommandMsg

__all__ = ["HOLD_POLICIES", "STALE_POLICIES", "PriorityFunction", "RunOptions", "StuckRule"]

STALE_POLICIES = ("keep", "clear")
"""Commands that arrive while a decision is under way: ``"keep"`` them for the next window
(the default), or ``"clear"`` them with a notice once the decision is broadcast, since they
were decided on before the state changed (the paper's reason for clearing the losers)."""

HOLD_POLICIES = ("motion", "reaction", "none")
"""``"motion"``: a running motion's priority is held until it ends; ``"reaction"``: only a
commanding sensor's running motion is held; ``"none"``: no hold."""

PriorityFunction = Callable[[CommandMsg, str], int]
"""``f(message, state) -> priority`` for clients whose priority depends on the system state."""


@dataclass(frozen=True)
class StuckRule:
    """When the robot counts as stuck: its centre stays in a small box for too long.

    The centre is sampled every ``sample`` seconds; once the samples of the last ``window``
    seconds all fit in a box whose diagonal is below ``diagonal`` metres, a ``stuck`` record
    is written (once per episode, with the box), and a ``unstuck`` record when the robot
    leaves it again. Nothing is judged before ``after + window`` seconds, so the first
    ``after`` seconds (getting going) never count. A robot that wanders but never gets
    anywhere (a limit cycle) is caught this way, whatever distance it covers.
    """

    window: float = 120.0
    diagonal: float = 2.0
    after: float = 60.0
    sample: float = 1.0

    def __post_init__(self) -> None:
        for name in ("window", "diagonal", "sample"):
            value = getattr(self, name)
            if not _number(value) or not value > 0:
                raise ValueError(f"StuckRule.{name} must be a finite number > 0, got {value!r}")
        if not _number(self.after) or self.after < 0:
            raise ValueError(f"StuckRule.after must be a finite number >= 0, got "
                             f"{self.after!r}")


def _number(value: Any) -> bool:
    return (not isinstance(value, bool) and isinstance(value, (int, float))
            and math.isfinite(value))


@dataclass(frozen=True)
class RunOptions:
    """The options of one run, whatever runs it (simulator, fleet, live, a study).

    Parameters
    ----------
    stale : {"keep", "clear"}
        Commands arriving during a server decision (see :data:`STALE_POLICIES`).
    hold : {"motion", "reaction", "none"}
        Whether a running motion's priority is held against lower ones (see
        :data:`HOLD_POLICIES`).
    faults : FaultOptions
        The server's fault tolerance, the message faults and the watchdog
        (:class:`~des_robot.runtime.faults.FaultOptions`; the default is the paper's server).
    noise : sequence of NoiseModel
        Sonar noise models (:mod:`des_robot.geometry.sonar.noise`), applied in order to each
        firing with the run's seeded generator.
    priorities : mapping client -> PriorityFunction
        Dynamic priorities; other clients keep the priority of their signature.
    supervisors : sequence of Supervisor
        Supervisors the server enforces (:class:`des_robot.supervisory.Supervisor`, as the
        model declares them in ``Model.supervisors``).
    record_scans : bool
        Whether every complete scan is written to the trace (``scan`` records).
    stuck : StuckRule or None
        When to write ``stuck`` records (``None``: never watch).

    Raises
    ------
    ValueError
        Naming every option that is wrong, in one message.

    Examples
    --------
    >>> RunOptions(hold="none").hold
    'none'
    >>> RunOptions(stale="drop")
    Traceback (most recent call last):
    ...
    ValueError: stale 'drop' must be one of ['keep', 'clear']
    """

    stale: str = "keep"
    hold: str = "motion"
    faults: FaultOptions = field(default_factory=FaultOptions)
    noise: Sequence[NoiseModel] = ()
    priorities: Mapping[str, PriorityFunction] = field(default_factory=dict)
    supervisors: Sequence[Any] = ()
    record_scans: bool = True
    stuck: StuckRule | None = field(default_factory=StuckRule)

    def __post_init__(self) -> None:
        object.__setattr__(self, "noise", tuple(self.noise))
        object.__setattr__(self, "supervisors", tuple(self.supervisors))
        object.__setattr__(self, "priorities", dict(self.priorities))
        problems = [one_of(what, value, allowed) for what, value, allowed in
                    (("stale", self.stale, STALE_POLICIES), ("hold", self.hold, HOLD_POLICIES))
                    if value not in allowed]
        if not isinstance(self.faults, FaultOptions):
            problems.append(f"faults must be FaultOptions, got {self.faults!r}")
        problems += [f"noise model {nm!r} has no apply(readings, scan, ring, rng)"
                     for nm in self.noise if not isinstance(nm, NoiseModel)]
        problems += [f"priorities[{k!r}] is {f!r}, not a function" for k, f in
                     self.priorities.items() if not callable(f)]
        problems += [f"supervisor {s!r} is not a Supervisor" for s in self.supervisors
                     if not callable(getattr(s, "tracker", None))]
        if not isinstance(self.record_scans, bool):
            problems.append(f"record_scans must be True or False, got {self.record_scans!r}")
        if self.stuck is not None and not isinstance(self.stuck, StuckRule):
            problems.append(f"stuck must be a StuckRule or None, got {self.stuck!r}")
        if problems:
            raise ValueError("; ".join(problems))

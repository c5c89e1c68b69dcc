"""What rank 0 of a live run hands to the outputs: the merged records and the measurements."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from des_robot.live.roles import Setup

__all__ = ["LiveOutcome"]


@dataclass(frozen=True)
class LiveOutcome:
    """The outcome of a live run, as rank 0 saw it (see ``docs/live.md``, Outputs).

    Parameters
    ----------
    records : list of dict
        Every process's trace records, unsorted (rank 0's own last).
    stats : dict
        Per rank, what it measured (``Node.stats``: name, host, real-time slip, passes,
        CPU seconds, latency per channel); a rank that sent nothing at the end is absent.
    baseline : list of float
        Half of each ping-pong round trip between ranks 0 and 1 before the start (wall
        seconds): the transport's own one-way latency.
    reason : str
        How the run ended: ``"until"``, ``"goal"``, ``"client-failed"``, ``"SIGTERM"``,
        ``"SIGINT"``, ``"error"``.
    setup : Setup
        The resolved scenario and the ranks' names.
    failed : dict
        Rank -> error word (``"exception"``, ``"watchdog"``, ``"lost"``...) of each client
        process that failed.
    until : float
        The simulated seconds the run was to last.
    message : str or None
        Why the run stopped early, in one line (``None`` when it did not, or on a signal).
    transport : str
        ``"mpi"`` or ``"local"``.
    speed : float
        Simulated seconds per wall second.
    wall : float or None
        Wall seconds of rank 0's part, loading included (``None``: not measured).
    """

    records: list[dict[str, Any]]
    stats: dict[int, dict[str, Any]]
    baseline: list[float]
    reason: str
    setup: Setup
    failed: dict[int, str]
    until: float
    message: str | None
    transport: str
    speed: float
    wall: float | None = None

    @property
    def hosts(self) -> list[str]:
        """The hosts the ranks ran on, sorted."""
        return sorted({st.get("host", "?") for st in self.stats.values()})

"""The server timeline: commands, selection windows, broadcasts and robot states over time."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from des_robot.trace.figures import new_figure, save_figure
from des_robot.trace.records import initial_state

__all__ = ["plot_timeline", "state_colours"]

REST_COLOUR, FAULT_COLOUR, OTHER_COLOUR = "#dddddd", "#e34a33", "#bbbbbb"
MOTION_COLOURS = ("#9ecae1", "#c6dbef", "#fdae6b", "#fdd0a2", "#a1d99b", "#c7e9c0",
                  "#bcbddc", "#dadaeb")
"""The robot lane's colours: the rest state grey, fault states red, the others in turn."""


def state_colours(states: Sequence[str], rest: str | None,
                  faults: Sequence[str] = ()) -> dict[str, str]:
    """A colour per state: ``rest`` grey, ``faults`` red, the others in the order given.

    For the LABMATE (its states in declaration order) ``FORWARD`` and ``BACKWARD`` are
    blues, ``RIGHT`` and ``LEFT`` oranges.
    """
    out: dict[str, str] = {}
    others = [s for s in states if s != rest and s not in faults]
    for k, s in enumerate(others):
        out[s] = MOTION_COLOURS[k % len(MOTION_COLOURS)]
    out.update(dict.fromkeys(faults, FAULT_COLOUR))
    if rest is not None:
        out[rest] = REST_COLOUR
    return out


def plot_timeline(records: Sequence[dict[str, Any]], paths: Iterable[Path], *, t0: float,
                  t1: float, title: str = "", states: Sequence[str] = (),
                  faults: Sequence[str] = ()) -> list[Path]:
    """Draw what happened between ``t0`` and ``t1`` into each of ``paths``.

    One lane per client shows when it sent a command (circles) and whether that command won
    (filled) or was cleared (open); the server lane shows each decision from the first
    competing command to its broadcast; the robot lane shows its states, coloured by
    :func:`state_colours` (``states``: the automaton's, in declaration order, else in the
    order the trace shows them; ``faults``: its fault states).
    """
    from matplotlib.patches import Rectangle

    recs = [r for r in records if t0 <= r["t"] <= t1]
    clients = sorted({r["client"] for r in recs if r["kind"] == "command"})
    lanes = {c: i for i, c in enumerate(clients)}
    server_y, robot_y = len(clients), len(clients) + 1
    fig = new_figure(11, 1.0 + 0.55 * (len(clients) + 2))
    ax = fig.add_subplot()
    pending: list[dict[str, Any]] = []
    for r in recs:
        if r["kind"] == "command":
            pending.append(r)
        elif r["kind"] == "select":
            start = min((p["t"] for p in pending), default=r["t"])
            winner = next((p for p in reversed(pending) if p["client"] == r["client"]
                           and p["command"] == r["command"]), None)
            for p in pending:
                y = lanes[p["client"]]
                won = p is winner
                ax.plot([p["t"]], [y], "o", ms=6, mfc="black" if won else "white",
                        mec="black", zorder=3)
                if won:
                    ax.annotate(p["command"], (p["t"], y), xytext=(2, 6), rotation=25,
                                textcoords="offset points", fontsize=7)
            ax.add_patch(Rectangle((start, server_y - 0.3), max(r["t"] - start, 1e-3), 0.6,
                                       color="#6a51a3", alpha=0.8))
            pending = []
        elif r["kind"] == "broadcast":
            ax.plot([r["t"], r["t"]], [server_y - 0.35, -0.5], color="#6a51a3", lw=0.6,
                    alpha=0.5, zorder=1)
    for p in pending:
        ax.plot([p["t"]], [lanes[p["client"]]], "o", ms=6, mfc="white", mec="grey")
    states_seen = [r for r in records if r["kind"] == "state"]
    rest = initial_state(records)
    order = list(states) or list(dict.fromkeys(r["to"] for r in states_seen))
    colours = state_colours(order, rest, faults)
    current = rest or ""
    for r in states_seen:
        if r["t"] < t0:
            current = r["to"]
    edges = [t0] + [r["t"] for r in states_seen if t0 <= r["t"] <= t1] + [t1]
    names = [current] + [r["to"] for r in states_seen if t0 <= r["t"] <= t1]
    for a, b, name in zip(edges, edges[1:], names, strict=False):
        ax.add_patch(Rectangle((a, robot_y - 0.3), max(b - a, 1e-4), 0.6,
                                   color=colours.get(name, OTHER_COLOUR)))
        if b - a > (t1 - t0) / 40:
            ax.text((a + b) / 2, robot_y, name, ha="center", va="center", fontsize=7)
    ax.set_yticks(range(len(clients) + 2), [*clients, "server", "robot state"])
    ax.set_ylim(-0.7, robot_y + 0.7)
    ax.set_xlim(t0, t1)
    ax.set_xlabel("simulated time (s)")
    ax.set_title(title or "server timeline: filled = selected, open = cleared; bars = "
                 "decisions (window, selection, execution)", fontsize=9)
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, paths)

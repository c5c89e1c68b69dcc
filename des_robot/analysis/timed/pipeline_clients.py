"""The client automata of the reaction pipeline: central controller, logical sensors, decider.

Each mirrors a process of ``des_robot/studies/timing/clients.py`` step for step (see
:mod:`.pipeline` for the network they join). Shared names: ``close`` (group G's
transducer reads close), ``fresh_<reader>`` (an echo came since the pass started),
``booted`` (clients that have begun their loop), the channels ``echo`` (the ring's),
``arrive_av`` / ``arrive_nav`` (a command reaches the server) and ``bcast_nav`` (the
navigation command's broadcast).

A pass that reads over the serial link reads the transducer of group G one read (``F``)
after it began at the earliest, and by its end: ``snap`` keeps ``close`` as it was then, so
that a pass sees "close" if it was readable then, may miss it if it became readable later
in the read, and misses it if it came after the read. A parallel read takes every reading
at its end.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from des_robot.analysis.timed.model import Edge, Location, TimedAutomaton
from des_robot.analysis.timed.resources import Pool

__all__ = ["Built", "board", "central", "decider", "logical_sensor", "navigator"]


@dataclass
class Built:
    """One client automaton and what it adds to the network."""

    automaton: TimedAutomaton
    variables: dict[str, tuple[int, int, int]] = field(default_factory=dict)
    channels: dict[str, str] = field(default_factory=dict)
    reader: str = ""
    """The name of its ``fresh_*`` variable, if it reads the ring."""
    boots: int = 0
    """1 if it begins its loop at a chosen instant (and counts in ``booted``)."""


def _seen(serial: bool, snap: str) -> tuple[str, str]:
    """Guards of a pass's outcomes at its read's end: it saw close, it missed it."""
    return "close == 1", (f"{snap} == 0" if serial else "close == 0")


def central(serial: bool) -> Built:
    """The central controller: read the ring, interpret and decide, command, await.

    Its pass reads every transducer (``R0``), interprets them all and decides (``I0``),
    and sends either the avoiding command (it saw close) or the navigation query, whose
    broadcast it hears one message latency later before its next pass.
    """
    start = "fresh_central = 0"
    first = "first" if serial else "read"
    see, miss = _seen(serial, "snap")
    locs = [Location("boot", invariant="x <= B"), Location("idle"),
            Location("read", invariant="x <= R0_HI"),
            *([Location("first", invariant="x <= F_HI")] if serial else []),
            Location("think_av", invariant="x <= I0_HI"),
            Location("think_nav", invariant="x <= I0_HI"),
            Location("send_av", invariant="x <= C_HI"),
            Location("send_nav", invariant="x <= C_HI"),
            Location("sent"), Location("await"), Location("hear", invariant="x <= C_HI")]
    edges = [
        Edge("boot", first, update="booted += 1, " + start, reset=["x"], label="boot"),
        Edge("idle", first, sync="echo?", update=start, reset=["x"], label="pass"),
        Edge("read", "think_av", guard=f"x >= R0_LO && {see}", reset=["x"], label="see"),
        Edge("read", "think_nav", guard=f"x >= R0_LO && {miss}", reset=["x"], label="miss"),
        Edge("think_av", "send_av", guard="x >= I0_LO", reset=["x"], label="decided"),
        Edge("think_nav", "send_nav", guard="x >= I0_LO", reset=["x"], label="decided"),
        Edge("send_av", "sent", guard="x >= C_LO", sync="arrive_av!", label="arrive"),
        Edge("send_nav", "await", guard="x >= C_LO", sync="arrive_nav!", label="arrive"),
        Edge("await", "hear", sync="bcast_nav?", reset=["x"], label="answered"),
        Edge("hear", first, guard="x >= C_LO && fresh_central == 1", update=start,
             reset=["x"], label="pass"),
        Edge("hear", "idle", guard="x >= C_LO && fresh_central == 0", label="wait"),
    ]
    if serial:
        edges.append(Edge("first", "read", guard="x >= F_LO", update="snap = close",
                          label="first"))
    variables = {"snap": (0, 1, 0)} if serial else {}
    return Built(TimedAutomaton("central", clocks=["x"], initial="boot", locations=locs,
                                edges=edges), variables, reader="central", boots=1)


def logical_sensor(k: int, cpu: Pool, link: Pool, *, ahead: bool) -> Built:
    """Logical sensor ``k``: read its transducers (``Rk``), interpret them (``Ik``), loop.

    Over the serial link it queues for the link first; it interprets on a processor of
    ``cpu``. The one ``ahead`` posts "close" to the decider once a pass has seen it.
    """
    me = f"ls{k}"
    snap = f"snap{k}"
    begin = f"fresh_{me} = 0"
    split = ahead and link.shared
    first = "first" if split else "read"
    locs = [Location("boot", invariant="x <= B"), Location("idle"),
            Location("read", invariant=f"x <= R{k}_HI"),
            *([Location("first", invariant="x <= F_HI")] if split else []),
            Location("work", invariant=f"x <= I{k}_HI"), Location("next", committed=True)]
    if link.shared:
        # the echo wakes every idle reader in one broadcast step, whose guards all read the
        # state before it: taking the link there would let two readers take it at once, so
        # each wakes into a committed location and requests from there, one after another
        locs += [Location("link_queue"), Location("wake", committed=True)]
    if cpu.shared:
        locs.append(Location("cpu_queue"))
    if ahead:
        locs.append(Location("post", committed=True))

    def start(source: str, *, guard: str = "", sync: str | None = None,
              update: str = "", label: str = "pass") -> list[Edge]:
        up = ", ".join(p for p in (update, begin) if p)
        if not link.shared:
            return [Edge(source, "read", guard=guard, sync=sync, update=up, reset=["x"],
                         label=label)]
        return link.request(me, source, first, "link_queue", guard=guard, sync=sync,
                            update=up, reset=("x",), label=label)

    edges = start("boot", update="booted += 1", label="boot")
    if link.shared:
        edges.append(Edge("idle", "wake", sync="echo?", label="echo"))
        edges += start("wake")
    else:
        edges += start("idle", sync="echo?")
    edges += start("next", guard=f"fresh_{me} == 1")
    edges.append(Edge("next", "idle", guard=f"fresh_{me} == 0", label="wait"))
    edges += link.queued(me, "link_queue", first, reset=("x",), label="pass")
    if split:
        edges.append(Edge("first", "read", guard="x >= F_LO", update=f"{snap} = close",
                          label="first"))
    link_sync, link_up = link.release()
    see, miss = _seen(link.shared, snap)
    outcomes = [("see", see, "saw = 1"), ("miss", miss, "saw = 0")] if ahead else \
        [("read", "", "")]
    for name, guard, up in outcomes:
        edges += cpu.request(me, "read", "work", "cpu_queue",
                             guard=" && ".join(p for p in (f"x >= R{k}_LO", guard) if p),
                             sync=link_sync, update=", ".join(p for p in (link_up, up) if p),
                             reset=("x",), label=name)
    edges += cpu.queued(me, "cpu_queue", "work", reset=("x",), label="interpret")
    cpu_sync, cpu_up = cpu.release()
    if ahead:
        edges += [Edge("work", "post", guard=f"x >= I{k}_LO && saw == 1", sync=cpu_sync,
                       update=cpu_up, label="interpreted"),
                  Edge("work", "next", guard=f"x >= I{k}_LO && saw == 0", sync=cpu_sync,
                       update=cpu_up, label="interpreted"),
                  Edge("post", "next", sync="post!", label="post")]
    else:
        edges.append(Edge("work", "next", guard=f"x >= I{k}_LO", sync=cpu_sync, update=cpu_up,
                          label="interpreted"))
    variables: dict[str, tuple[int, int, int]] = {}
    if ahead:
        variables["saw"] = (0, 1, 0)
        if link.shared:
            variables[snap] = (0, 1, 0)
    channels = {"post": "broadcast"}
    channels.update({p.channel: "broadcast" for p in (cpu, link) if p.shared})
    return Built(TimedAutomaton(me, clocks=["x"], initial="boot", locations=locs, edges=edges),
                 variables, channels, reader=me, boots=1)


def board() -> Built:
    """The post of "close" from the logical sensor ahead to the decider, one latency long."""
    return Built(TimedAutomaton(
        "board", clocks=["z"], initial="empty",
        locations=[Location("empty"), Location("flying", invariant="z <= C_HI"),
                   Location("arrived")],
        edges=[Edge("empty", "flying", sync="post?", reset=["z"], label="posted"),
               Edge("flying", "arrived", guard="z >= C_LO", sync="board!", update="posted = 1",
                    label="arrive")]), channels={"board": "broadcast"})


def decider(cpu: Pool, side_news: bool) -> Built:
    """The avoidance decider: on "close", decide (``TD``, on a processor) and send.

    With ``side_news`` it may, before "close" has arrived, be deciding on another side's
    news (which Table 1 answers with nothing); it looks at the board again when done.
    """
    me = "decider"
    locs = [Location("idle"), Location("decide", invariant="x <= TD_HI"),
            Location("send", invariant="x <= C_HI"), Location("sent")]
    if cpu.shared:
        locs += [Location("queue"), Location("old_queue")]
    edges = cpu.request(me, "idle", "decide", "queue", sync="board?", reset=("x",),
                        label="decide")
    edges += cpu.queued(me, "queue", "decide", reset=("x",), label="decide")
    sync, up = cpu.release()
    edges.append(Edge("decide", "send", guard="x >= TD_LO", sync=sync, update=up, reset=["x"],
                      label="decided"))
    edges.append(Edge("send", "sent", guard="x >= C_LO", sync="arrive_av!", label="arrive"))
    if side_news:
        locs += [Location("old", invariant="x <= TD_HI"), Location("look", committed=True)]
        edges += cpu.request(me, "idle", "old", "old_queue", guard="posted == 0",
                             reset=("x",), label="side-news")
        edges += cpu.queued(me, "old_queue", "old", reset=("x",), label="side-news")
        edges.append(Edge("old", "look", guard="x >= TD_LO", sync=sync, update=up,
                          label="decided"))
        edges += cpu.request(me, "look", "decide", "queue", guard="posted == 1",
                             reset=("x",), label="decide")
        edges.append(Edge("look", "idle", guard="posted == 0", label="wait"))
    elif cpu.shared:
        locs = [loc for loc in locs if loc.name != "old_queue"]
    channels = {cpu.channel: "broadcast"} if cpu.shared else {}
    return Built(TimedAutomaton(me, clocks=["x"], initial="idle", locations=locs, edges=edges),
                 channels=channels)


def navigator(cpu: Pool) -> Built:
    """The navigator: decide (``TD``, on a processor), send the query, hear its broadcast."""
    me = "nav"
    locs = [Location("boot", invariant="x <= B"), Location("decide", invariant="x <= TD_HI"),
            Location("send", invariant="x <= C_HI"), Location("await"),
            Location("hear", invariant="x <= C_HI")]
    if cpu.shared:
        locs.append(Location("queue"))
    edges = cpu.request(me, "boot", "decide", "queue", update="booted += 1", reset=("x",),
                        label="boot")
    edges += cpu.queued(me, "queue", "decide", reset=("x",), label="decide")
    sync, up = cpu.release()
    edges += [Edge("decide", "send", guard="x >= TD_LO", sync=sync, update=up, reset=["x"],
                   label="decided"),
              Edge("send", "await", guard="x >= C_LO", sync="arrive_nav!", label="arrive"),
              Edge("await", "hear", sync="bcast_nav?", reset=["x"], label="answered")]
    edges += cpu.request(me, "hear", "decide", "queue", guard="x >= C_LO", reset=("x",),
                         label="decide")
    channels = {cpu.channel: "broadcast"} if cpu.shared else {}
    return Built(TimedAutomaton(me, clocks=["x"], initial="boot", locations=locs, edges=edges),
                 channels=channels, boots=1)

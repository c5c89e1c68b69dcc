"""The reaction pipeline (sonar, logical sensors, server, controller) as a timed network.

From plain integer figures (:class:`Figures`, in some time unit; the studies' adapter,
:mod:`des_robot.studies.timing.timed`, derives them from a run's ``Timing`` in
milliseconds) :func:`pipeline_network` builds the network of the paper's centralized or
distributed scheme as ``des-robot timing`` simulates it (``docs/timing.md``), with an
observer for "a close onset ahead, seen by the transducer of firing group G, until the
avoiding command's broadcast":

- ``ring`` fires its groups in turn, each firing lasting ``firing``; at the end of each
  firing (the echo) every reader's ``fresh_*`` is set (a pass starts only after an echo
  newer than its previous start) and, at the end of group G's firing, ``close`` becomes
  what the firing saw (``armed``: whether the onset preceded its start);
- ``obs`` picks the onset at any instant once every client has begun its loop and the
  robot moves (the first navigation command's broadcast, ``moving``; see
  :attr:`Figures.moving`), its clock ``r`` reset then, ``onset`` set; waits in ``seen``
  and enters the urgent ``done`` when the server broadcasts the avoiding command (so
  ``sup{obs.done}: r`` is the reaction latency);
- the clients (:mod:`.pipeline_clients`): the central controller, or the logical sensors,
  the avoidance decider (with ``board``, the post of "close" in flight) and the navigator;
  each begins its loop at any instant of the first ``boot`` units, so that every phase
  between the ring and the clients is covered;
- ``server``: a window from the first arrival, the selection, the message to the
  controller, the execution (the stop and the start of the avoiding command; the drive's
  start for the first navigation command, which starts the robot from rest, and the
  navigation query's own time for the later ones), the message back and the broadcast;
  commands arriving while it decides wait for the next window, which opens at once.

Every duration is a :class:`Span` ``[lo, hi]``: a step is possible from ``lo`` and taken by
``hi``.

Examples
--------
>>> f = Figures(firing=Span(62, 63), groups=4, message=Span(5, 5), window=Span(20, 20),
...             select=Span(2, 2), execute=Span(300, 300), reads=(Span(48, 48),),
...             works=(Span(122, 122),), boot=252)
>>> net = pipeline_network("centralized", f)
>>> [a.name for a in net.automata]
['ring', 'obs', 'server', 'central']
>>> net.constants["TM_HI"], net.clock_names
(63, ('s', 'r', 'y', 'x'))
"""

from __future__ import annotations

from dataclasses import dataclass

from des_robot.analysis.timed.model import Edge, Location, Network, TimedAutomaton
from des_robot.analysis.timed.pipeline_clients import (
    Built,
    board,
    central,
    decider,
    logical_sensor,
    navigator,
)
from des_robot.analysis.timed.resources import Pool
from des_robot.errors import DeclarationError, one_of

__all__ = ["PIPELINE_SCHEMES", "Figures", "Span", "pipeline_network"]

PIPELINE_SCHEMES = ("centralized", "distributed")


@dataclass(frozen=True)
class Span:
    """A duration between ``lo`` and ``hi`` time units (whole, ``0 <= lo <= hi``)."""

    lo: int
    hi: int

    def problems(self, name: str) -> list[str]:
        """What is wrong with the span, named ``name`` (empty: nothing)."""
        ok = all(isinstance(v, int) and not isinstance(v, bool) for v in (self.lo, self.hi))
        if not ok or not 0 <= self.lo <= self.hi:
            return [f"{name}: a span needs whole 0 <= lo <= hi, got [{self.lo!r}, {self.hi!r}]"]
        return []


@dataclass(frozen=True)
class Figures:
    """The pipeline's durations in whole time units, and its shape.

    ``reads`` and ``works`` hold one span per reading process: the central controller's
    one (its whole ring's read, then interpretation plus decision) or each logical
    sensor's (its read, then its interpretation). ``decision`` is the decider's and the
    navigator's t_d, ``query`` the navigation command's execution, ``execute`` the
    avoiding command's (stop, then start). ``serial``: one link for every reader, else
    each reads on its own. ``processors``: 0 for one each, else the shared pool's size.
    ``ahead``: the logical sensor whose transducer sees the onset (default: the one with
    the longest read and interpretation, the first of those).
    """

    firing: Span
    groups: int
    message: Span
    window: Span
    select: Span
    execute: Span
    reads: tuple[Span, ...]
    works: tuple[Span, ...]
    boot: int
    decision: Span = Span(0, 0)
    query: Span = Span(0, 0)
    first: Span = Span(0, 0)
    """One transducer's read over the serial link: the earliest a pass has read any."""
    start: Span = Span(0, 0)
    """The first navigation command's execution: the robot starts from rest (the drive's
    start time); later navigation commands take ``query``."""
    serial: bool = True
    processors: int = 0
    ahead: int | None = None
    side_news: bool = True
    """Whether the decider may be deciding on other sides' news when "close" arrives."""
    moving: bool = True
    """Whether the onset waits for the robot to move: for the first navigation command's
    broadcast (the study's robot starts at rest, and its first navigation command is the one
    that starts it; an onset ahead counts in a motion state only). Else any instant once
    every client has begun."""
    cycles: int = 0
    """The onset comes no earlier than the end of this many whole cycles of the ring (group
    G's echoes, counted up to it): a replay's, whose robot must have come from afar
    (:mod:`des_robot.studies.timing.replay`). 0: no such wait."""

    def problems(self) -> list[str]:
        """Every problem of the figures, named."""
        out: list[str] = []
        for name in ("firing", "message", "window", "select", "execute", "decision", "query",
                     "first", "start"):
            out += getattr(self, name).problems(name)
        for name in ("reads", "works"):
            for k, s in enumerate(getattr(self, name)):
                out += s.problems(f"{name}[{k}]")
        if len(self.reads) != len(self.works) or not self.reads:
            out.append(f"reads and works need one span per reading process each, got "
                       f"{len(self.reads)} and {len(self.works)}")
        for name in ("groups", "boot", "processors", "cycles"):
            v = getattr(self, name)
            low = 1 if name == "groups" else 0
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                out.append(f"{name} must be a whole number >= {low}, got {v!r}")
        if self.firing.lo < 1:
            out.append(f"firing: a firing lasts at least one unit, got [{self.firing.lo}, "
                       f"{self.firing.hi}]")
        return out

    def ahead_index(self) -> int:
        """The reading process that sees the onset (see ``ahead``)."""
        if self.ahead is not None:
            return self.ahead
        return max(range(len(self.reads)),
                   key=lambda k: (self.reads[k].hi + self.works[k].hi, -k))


def _constants(f: Figures, scheme: str) -> dict[str, int]:
    c = {"B": f.boot}
    for key, s in (("TM", f.firing), ("C", f.message), ("W", f.window), ("L", f.select),
                   ("X", f.execute), ("Q", f.query), ("F", f.first), ("S", f.start)):
        c[f"{key}_LO"], c[f"{key}_HI"] = s.lo, s.hi
    if scheme == "distributed":
        c["TD_LO"], c["TD_HI"] = f.decision.lo, f.decision.hi
    for k, (rd, wk) in enumerate(zip(f.reads, f.works, strict=True)):
        c[f"R{k}_LO"], c[f"R{k}_HI"] = rd.lo, rd.hi
        c[f"I{k}_LO"], c[f"I{k}_HI"] = wk.lo, wk.hi
    return c


def _ring(groups: int, group: int, readers: list[str], cycles: int) -> TimedAutomaton:
    edges = []
    for k in range(groups):
        nxt = (k + 1) % groups
        ups = [f"fresh_{u} = 1" for u in readers]
        if k == group:  # the echo of group G: what its firing saw becomes readable
            ups.append("close = armed")
        if nxt == group:  # group G fires: it sees the obstacle if the onset came first
            ups.append("armed = onset")
        if k == group and cycles:  # one more whole cycle, counted up to ``cycles``
            edges.append(Edge(f"g{k}", f"g{nxt}", guard=f"s >= TM_LO && cycles < {cycles}",
                              sync="echo!", reset=["s"],
                              update=", ".join([*ups, "cycles += 1"]), label=f"echo{k}"))
            edges.append(Edge(f"g{k}", f"g{nxt}", guard=f"s >= TM_LO && cycles == {cycles}",
                              sync="echo!", reset=["s"], update=", ".join(ups),
                              label=f"echo{k}"))
            continue
        edges.append(Edge(f"g{k}", f"g{nxt}", guard="s >= TM_LO", sync="echo!", reset=["s"],
                          update=", ".join(ups), label=f"echo{k}"))
    return TimedAutomaton("ring", clocks=["s"], initial="g0", edges=edges,
                          locations=[Location(f"g{k}", invariant="s <= TM_HI")
                                     for k in range(groups)])


def _observer(moving: bool, cycles: int) -> TimedAutomaton:
    guard = "booted == NB && moving == 1" if moving else "booted == NB"
    if cycles:
        guard += f" && cycles == {cycles}"
    return TimedAutomaton(
        "obs", clocks=["r"], initial="before",
        locations=[Location("before"), Location("seen"), Location("done", urgent=True),
                   Location("after")],
        edges=[Edge("before", "seen", guard=guard, update="onset = 1", reset=["r"],
                    label="onset"),
               Edge("seen", "done", sync="react?", label="react"),
               Edge("done", "after", label="after")])


def _server() -> TimedAutomaton:
    busy = ["window", "select", "to_av", "exec_av", "back_av", "to_nav", "exec_go",
            "exec_nav", "back_nav", "reacted"]
    inv = {"window": "y <= W_HI", "select": "y <= L_HI", "to_av": "y <= C_HI",
           "exec_av": "y <= X_HI", "back_av": "y <= C_HI", "to_nav": "y <= C_HI",
           "exec_go": "y <= S_HI", "exec_nav": "y <= Q_HI", "back_nav": "y <= C_HI"}
    edges = [Edge("idle", "window", sync="arrive_av?", update="av = 1", reset=["y"],
                  label="open"),
             Edge("idle", "window", sync="arrive_nav?", update="nav = 1", reset=["y"],
                  label="open")]
    # commands that arrive while a decision is under way wait for the next window
    edges += [Edge(loc, loc, sync=f"arrive_{k}?", update=f"{k} = 1", label="arrive")
              for loc in busy for k in ("av", "nav")]
    edges += [
        Edge("window", "select", guard="y >= W_LO", reset=["y"], label="close",
             update="wav = av, wnav = nav, av = 0, nav = 0"),
        Edge("select", "to_av", guard="y >= L_LO && wav == 1", reset=["y"], label="select"),
        Edge("select", "to_nav", guard="y >= L_LO && wav == 0 && wnav == 1", reset=["y"],
             label="select"),
        Edge("to_av", "exec_av", guard="y >= C_LO", reset=["y"], label="execute"),
        Edge("exec_av", "back_av", guard="y >= X_LO", reset=["y"], label="executed"),
        Edge("back_av", "reacted", guard="y >= C_LO", sync="react!", label="broadcast"),
        # the first navigation command starts the robot from rest; the later ones query
        Edge("to_nav", "exec_go", guard="y >= C_LO && moving == 0", reset=["y"],
             label="execute"),
        Edge("exec_go", "back_nav", guard="y >= S_LO", reset=["y"], label="executed"),
        Edge("to_nav", "exec_nav", guard="y >= C_LO && moving == 1", reset=["y"],
             label="execute"),
        Edge("exec_nav", "back_nav", guard="y >= Q_LO", reset=["y"], label="executed"),
        Edge("back_nav", "window", guard="y >= C_LO && av == 1", sync="bcast_nav!",
             update="moving = 1", reset=["y"], label="broadcast"),
        Edge("back_nav", "window", guard="y >= C_LO && av == 0 && nav == 1",
             sync="bcast_nav!", update="moving = 1", reset=["y"], label="broadcast"),
        Edge("back_nav", "idle", guard="y >= C_LO && av == 0 && nav == 0", sync="bcast_nav!",
             update="moving = 1", label="broadcast"),
    ]
    return TimedAutomaton("server", clocks=["y"], initial="idle", edges=edges,
                          locations=[Location("idle")]
                          + [Location(n, invariant=inv.get(n, "")) for n in busy])


def pipeline_network(scheme: str, figures: Figures, *, group: int = 0) -> Network:
    """The network of ``scheme``'s reaction pipeline with ``figures`` (see the module).

    Parameters
    ----------
    scheme : str
        ``"centralized"`` or ``"distributed"``.
    figures : Figures
        The durations in whole units; for ``"centralized"`` one reading process.
    group : int
        The firing group of the transducer that sees the onset.

    Raises
    ------
    ValueError
        For an unknown scheme.
    DeclarationError
        Every problem of the figures (subject ``"pipeline"``).
    """
    if scheme not in PIPELINE_SCHEMES:
        raise ValueError(one_of("pipeline scheme", scheme, PIPELINE_SCHEMES))
    problems = figures.problems()
    if scheme == "centralized" and len(figures.reads) != 1:
        problems.append(f"the centralized scheme has one reading process, got "
                        f"{len(figures.reads)}")
    if isinstance(group, bool) or not isinstance(group, int) \
            or not 0 <= group < max(1, figures.groups):
        problems.append(f"group {group!r} is not one of the ring's {figures.groups} firing "
                        f"groups")
    if scheme == "distributed" and not 0 <= figures.ahead_index() < len(figures.reads):
        problems.append(f"ahead {figures.ahead!r} is not one of the {len(figures.reads)} "
                        f"logical sensors")
    if problems:
        raise DeclarationError(problems, subject="pipeline")
    flags = ("onset", "armed", "close", "av", "nav", "wav", "wnav", "moving")
    variables: dict[str, tuple[int, int, int]] = dict.fromkeys(flags, (0, 1, 0))
    parts: list[Built]
    if scheme == "centralized":
        parts = [central(figures.serial)]
    else:
        n = len(figures.reads)
        users = [f"ls{k}" for k in range(n)] + ["decider", "nav"]
        cpu = Pool("cpu", figures.processors, users)
        link = Pool("link", 1 if figures.serial else 0, users[:n])
        ahead = figures.ahead_index()
        parts = [logical_sensor(k, cpu, link, ahead=k == ahead) for k in range(n)]
        parts += [decider(cpu, figures.side_news), navigator(cpu), board()]
        variables.update(cpu.variables())
        variables.update(link.variables())
        variables["posted"] = (0, 1, 0)
    readers = [p.reader for p in parts if p.reader]
    booting = sum(p.boots for p in parts)
    for p in parts:
        variables.update(p.variables)
    variables.update({f"fresh_{u}": (0, 1, 0) for u in readers})
    variables["booted"] = (0, booting, 0)
    constants = _constants(figures, scheme)
    constants["NB"] = booting
    if figures.cycles:
        variables["cycles"] = (0, figures.cycles, 0)
    automata = [_ring(figures.groups, group, readers, figures.cycles),
                _observer(figures.moving, figures.cycles), _server()]
    automata += [p.automaton for p in parts]
    channels = {"echo": "broadcast", "react": "broadcast", "bcast_nav": "broadcast",
                "arrive_av": "binary", "arrive_nav": "binary"}
    for p in parts:
        channels.update(p.channels)
    return Network(automata, channels=channels, variables=variables, constants=constants)

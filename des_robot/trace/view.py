"""The replay page of a trace: one self-contained HTML file that plays a run back.

:func:`view_data` turns a run's records (one robot or a fleet) into the page's compact data:
each robot's stretches of exact motion (the ``motion`` records and the ``end`` pose), its
automaton states, its server windows (``select`` and ``held``), the events worth a mark
(collisions, emergencies, disabled commands, rejects, stuck, deadlock, goal), its emergency
exits with the contact that pressed them and the transition they caused (the bumper lane)
and, for one robot, its scans, the ring's firing schedule the scans keep
(:func:`firing_schedule`: which group was read last at any time) and each logical sensor's
band at every scan (the model's own fusion and interpretation T, :func:`sensor_bands`);
with the world's outline and obstacles, each
robot's body and sonar ring from its model, and the model's state diagram (Graphviz SVG
when ``dot`` is installed).
:func:`view_html` inlines that data and the page's script (``view_page.html``, plain
JavaScript, no network) into one string; :func:`write_view` writes it. docs/view.md
describes the page.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping
from importlib.resources import files
from pathlib import Path
from typing import Any

import numpy as np

from des_robot.core.model import Model
from des_robot.errors import writing
from des_robot.geometry.kinematics import Pose
from des_robot.geometry.sonar.firing import FiringSchedule
from des_robot.geometry.world import World
from des_robot.trace import kinds
from des_robot.trace.records import initial_state

__all__ = ["EVENT_KINDS", "firing_schedule", "sensor_bands", "view_data", "view_html",
           "write_view"]

EVENT_KINDS = ("collision", "emergency", "disabled", "reject", "refused", "stuck", "unstuck",
               "deadlock", "goal", "client_failed", "stale", "masked")
"""The record kinds the page marks on its timeline's event row (with one line of text)."""

_T = 6
"""Decimals kept for times (microseconds): fine enough to order every record of a window."""
_XY = 5
"""Decimals kept for lengths and angles (10 micrometres, 10 microradians)."""


def _r(value: Any, digits: int) -> Any:
    return None if value is None else round(float(value), digits)


def _event_text(r: Mapping[str, Any]) -> str:
    """One line naming what a marked record says."""
    k = r["kind"]
    if k == "collision":
        where = f" with {r['other']}" if r.get("other") else ""
        return f"collision{where}, {r.get('side')} side, bumper {r.get('bumper')}"
    if k == "emergency":
        return f"emergency {r.get('command')} from {r.get('source')} (bypasses the server)"
    if k == "disabled":
        return (f"{r.get('supervisor')} disabled {r.get('command')} of {r.get('client')} "
                f"(state {r.get('state')})")
    if k == "reject":
        return f"rejected {r.get('command')} of {r.get('client')}: {r.get('reason')}"
    if k == "refused":
        return f"refused {r.get('command')} of {r.get('client')}: {r.get('reason')}"
    if k == "stuck":
        return f"stuck since {r.get('since')} s"
    if k == "unstuck":
        return "unstuck"
    if k == "deadlock":
        return f"deadlock seen by {r.get('client')} in {r.get('state')}"
    if k == "goal":
        return "goal reached"
    if k in ("stale", "masked"):
        return f"{k} {r.get('command')} of {r.get('client')}"
    return f"{k} {r.get('client', '')}".strip()


def _contender(c: Mapping[str, Any]) -> list[Any]:
    return [c.get("client"), c.get("priority"), c.get("command"), c.get("arg")]


class _Robot:
    """One robot's records gathered into the page's columns."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.model: str | None = None
        self.seg: dict[str, list[Any]] = {k: [] for k in ("t", "x", "y", "h", "v", "w", "c")}
        self.state_t: list[float] = []
        self.state_s: list[str] = []
        self.state_cause: list[str] = []
        self.windows: list[list[Any]] = []
        self.events: list[list[Any]] = []
        self.scan_t: list[float] = []
        self.scans: list[list[float]] = []
        self.first: list[dict[str, Any]] = []
        self.end: float | None = None
        self.emergencies: list[dict[str, Any]] = []
        self._contact: dict[str, Any] | None = None

    def add(self, r: dict[str, Any], clients: dict[str, int]) -> None:
        k, t = r["kind"], _r(r["t"], _T)
        if len(self.first) < 400:
            self.first.append(r)
        if k == "start":
            self.model = r.get("model")
        elif k in ("motion", "end"):
            self._segment(t, r, clients)
            if k == "end":
                self.end = t
        elif k == "state":
            self.state_t.append(t)
            self.state_s.append(r["to"])
            self.state_cause.append(r["cause"])
            em = self.emergencies[-1] if self.emergencies else None
            if em is not None and em["t"] == t and em["to"] is None:
                em["from"], em["to"], em["cause"] = r["from"], r["to"], r["cause"]
        elif k == "collision":
            self._contact = r
        elif k == "emergency":
            self.emergencies.append(self._emergency(t, r))
        elif k == "select":
            self.windows.append([t, "select", _contender(r),
                                 [_contender(c) for c in r.get("losers", [])]])
        elif k == "held":
            self.windows.append([t, "held", _contender(r),
                                 [_contender(c) for c in r.get("losers", [])]])
        elif k == "scan":
            self.scan_t.append(t)
            self.scans.append(r["ranges"])
        if k in EVENT_KINDS:
            x, y = r.get("x"), r.get("y")
            self.events.append([t, k, _event_text(r), _r(x, _XY), _r(y, _XY)])

    def _emergency(self, t: float, r: Mapping[str, Any]) -> dict[str, Any]:
        """An emergency exit's entry for the page's bumper lane.

        Its source and command, the contact that pressed it (the ``collision`` record at the
        same time, if any) and the transition it caused (the next ``state`` record at the same
        time, filled in when it comes).
        """
        c = self._contact if (self._contact is not None
                              and _r(self._contact["t"], _T) == t) else None
        return {"t": t, "source": r.get("source"), "command": r.get("command"),
                "side": c.get("side") if c else None, "other": c.get("other") if c else None,
                "x": _r(c.get("x"), _XY) if c else None, "y": _r(c.get("y"), _XY) if c else None,
                "from": None, "to": None, "cause": None}

    def _segment(self, t: float, r: Mapping[str, Any], clients: dict[str, int]) -> None:
        c = r.get("client")
        s = self.seg
        s["t"].append(t)
        s["x"].append(_r(r["x"], _XY))
        s["y"].append(_r(r["y"], _XY))
        s["h"].append(_r(r["heading"], _XY))
        s["v"].append(_r(r.get("v", 0.0), _XY))
        s["w"].append(_r(r.get("w", 0.0), _XY))
        s["c"].append(-1 if c is None else clients.setdefault(c, len(clients)))

    def data(self, states: dict[str, int], scans: bool) -> dict[str, Any]:
        init = initial_state(self.first) or (self.state_s[0] if self.state_s else "?")
        st = [0.0, *self.state_t]
        ss = [states.setdefault(s, len(states)) for s in (init, *self.state_s)]
        out: dict[str, Any] = {"name": self.name, "model": self.model, "seg": self.seg,
                               "st": st, "ss": ss, "cause": [None, *self.state_cause],
                               "win": self.windows, "ev": self.events, "em": self.emergencies,
                               "end": self.end}
        if scans and self.scans:
            out["scan_t"] = self.scan_t
            out["scans"] = self.scans
        return out


def _polygon(poly: Any) -> list[list[float]]:
    return [[_r(x, _XY), _r(y, _XY)] for x, y in list(poly.exterior.coords)[:-1]]


def _world(world: World) -> dict[str, Any]:
    return {"name": world.name, "bounds": [_r(v, _XY) for v in world.bounds],
            "boundary": _polygon(world.boundary),
            "obstacles": [{"name": o.name, "kind": o.kind, "pts": _polygon(o.polygon)}
                          for o in world.obstacles]}


def _robot_shape(model: Model) -> dict[str, Any]:
    """The body outline and sonar ring (apex, axis, beam angle) of a model's robot."""
    from des_robot.geometry.robot import body_for, ring_for

    out: dict[str, Any] = {"model": model.name,
                           "body": [[_r(x, _XY), _r(y, _XY)] for x, y in body_for(model).polygon]}
    try:
        ring = ring_for(model)
    except Exception:  # a robot without a ring: no cones on the page
        return out
    xy, axes = ring.apexes(Pose(0.0, 0.0, 0.0))
    out["ring"] = {"x": [_r(v, _XY) for v in xy[:, 0]], "y": [_r(v, _XY) for v in xy[:, 1]],
                   "a": [_r(v, _XY) for v in axes], "theta": _r(ring.theta, _XY),
                   "y_max": _r(ring.y_max, _XY)}
    return out


def sensor_bands(model: Model, scans: Iterable[Iterable[float | None]]
                 ) -> tuple[list[dict[str, Any]], list[list[int]]]:
    """Each logical sensor's band at every scan, through the model's own fusion and T.

    Each logical sensor of ``model`` that has an interpretation (its own, the one the wiring
    names for it, else the model's default: what a client's ``ctx.event`` reads it through)
    is read out of every scan by :meth:`LogicalSensor.read <des_robot.core.sensors.
    LogicalSensor.read>` and classified by one :class:`~des_robot.core.interpretation.
    BandTracker` per sensor fed the scans in order, so the hysteresis applies as it does to a
    client reading after every scan. A lost reading (``null`` in the trace) reads as NaN.

    Parameters
    ----------
    model : Model
        The robot's model: ``sensors`` and ``interpretations``.
    scans : iterable of sequences of float
        The ``ranges`` of the trace's ``scan`` records, in order.

    Returns
    -------
    sensors : list of dict
        Per logical sensor: ``name``, ``sensors`` (transducer indices), ``interpretation``
        (its name) and ``labels`` (the band labels, low to high).
    bands : list of list of int
        Per scan, per sensor (in the order of ``sensors``): the band, as an index into that
        sensor's ``labels`` (0: the lowest band, e.g. close).

    Examples
    --------
    >>> from des_robot.core.loader import load_model
    >>> m = load_model("models/labmate.py")
    >>> far = [5.0] * 24
    >>> near = far[:1] + [0.3] + far[2:]  # transducer 1 is in LS-FRWD
    >>> ls, b = sensor_bands(m, [far, near])
    >>> [s["name"] for s in ls], ls[0]["labels"], b
    (['LS-FRWD', 'LS-LEFT', 'LS-BKWD', 'LS-RIGHT'], ['c', 'f'], [[1, 1, 1, 1], [0, 1, 1, 1]])
    """
    chosen = []
    for name, logical in model.sensors.items():
        bands = model.reading_bands(name)
        if bands is not None:
            chosen.append((name, logical, bands, bands.tracker(), bands.labels))
    out = [{"name": name, "sensors": list(logical.sensors), "interpretation": bands.name,
            "labels": list(labels)} for name, logical, bands, _, labels in chosen]
    rows: list[list[int]] = []
    for ranges in scans:
        values = np.array(list(ranges), dtype=float)  # None -> NaN
        rows.append([labels.index(tracker.update(logical.read(values)))
                     for _, logical, _, tracker, labels in chosen])
    return out, rows


def firing_schedule(model: Model, scan_times: Iterable[float]) -> FiringSchedule | None:
    """The ring's firing schedule, as the trace's ``scan`` records confirm it, or ``None``.

    The trace records one ``scan`` per completed cycle, not its groups; but the ring fires on
    a fixed schedule (:meth:`Plant.sonar <des_robot.runtime.plant.Plant.sonar>`): a cycle
    that ends at a scan's ``t`` began one ``cycle`` earlier, and its group in slot ``k``
    fired ``k t_m`` after that and read ``t_m`` later. The schedule is the model's (its
    robot's firing groups and speed of sound, :meth:`Timing.for_robot`, and its ring's
    ``y_max``), kept only if every scan lies a whole number of cycles after the start (within
    a microsecond): a run whose timing changed the groups is matched by the number of
    groups its scans' spacing gives, and one whose scans do not keep time (a changed speed
    of sound, a trace written by other means) gets ``None``: its page draws whole scans.

    Parameters
    ----------
    model : Model
        The robot's model (its robot's ``sonar``).
    scan_times : iterable of float
        The ``t`` of the trace's ``scan`` records, in order.

    Returns
    -------
    FiringSchedule or None
        ``groups`` (transducers per slot, in firing order), ``t_m`` and ``cycle``.

    Examples
    --------
    >>> from des_robot.core.loader import load_model
    >>> m = load_model("models/labmate.py")
    >>> fs = firing_schedule(m, [0.249562682 * k for k in range(1, 5)])
    >>> fs.groups[0], round(fs.t_m, 6)
    ((0, 4, 8, 12, 16, 20), 0.062391)
    >>> firing_schedule(m, [0.3, 0.6]) is None
    True
    """
    from des_robot.geometry.robot import ring_for

    times = np.asarray(list(scan_times), dtype=float)
    try:
        ring = ring_for(model)
    except Exception:  # no robot or no ring: nothing fired
        return None
    if times.size == 0:
        return None
    # the robot's own firing figures, as the run's Timing.for_robot reads them (the trace
    # layer may not import the runtime's); a model that declares no ring: nothing to derive
    sonar = model.robot.sonar if model.robot is not None else None
    if sonar is None:
        return None
    v_s, n_declared = sonar.speed_of_sound, sonar.firing_groups
    tm = 2.0 * ring.y_max / v_s  # one firing, 2 y_max / v_s (paper Section 3.4)
    counts = [n_declared]
    spacing = float(np.median(np.diff(times))) if times.size > 1 else float(times[0])
    guess = round(spacing / tm)
    if guess != n_declared and guess >= 1 and ring.n % guess == 0:
        counts.append(guess)
    for n_groups in counts:
        sched = FiringSchedule.for_ring(ring, n_groups=n_groups, v_s=v_s)
        cycles = times / sched.cycle
        if np.all(np.abs(cycles - np.round(cycles)) * sched.cycle < 1e-6) and \
                np.all(np.round(cycles) >= 1):
            return sched
    return None


def _sectors(shape: Mapping[str, Any], sensors: list[dict[str, Any]],
             model: Model) -> None:
    """Add to each logical sensor its sector: the span of its cones, out to its lowest band.

    ``a0``/``a1`` are the sector's start and end angles (radians, robot frame, counter-
    clockwise), ``r`` its radius: the farthest apex of its transducers plus the upper edge
    of its lowest band (the LABMATE's close, 0.6 m).
    """
    ring = shape.get("ring")
    if ring is None:
        return
    for s in sensors:
        idx = s["sensors"]
        base = ring["a"][idx[0]]
        rel = [math.remainder(ring["a"][i] - base, 2 * math.pi) for i in idx]
        half = ring["theta"] / 2
        bands = model.reading_bands(s["name"])
        low = bands.bands[0].high if bands is not None else ring["y_max"]
        reach = max(math.hypot(ring["x"][i], ring["y"][i]) for i in idx)
        mid = base + (min(rel) + max(rel)) / 2
        shift = math.remainder(mid, 2 * math.pi) - mid  # the sector's middle in [-pi, pi]
        s["a0"] = _r(base + shift + min(rel) - half, _XY)
        s["a1"] = _r(base + shift + max(rel) + half, _XY)
        s["r"] = _r(reach + min(low, ring["y_max"]), _XY)


def _diagram(model: Model) -> str | None:
    """The automaton's Graphviz SVG (the ``render`` diagram), or ``None`` without ``dot``."""
    from des_robot.diagram.dot import render_svg

    svg = render_svg(model.automaton)
    if svg is None:
        return None
    start = svg.find("<svg")
    return svg[start:] if start >= 0 else svg


def view_data(records: Iterable[dict[str, Any]], *, world: World | None = None,
              models: Model | Mapping[str, Model] | None = None, title: str = "",
              diagram: bool = True) -> dict[str, Any]:
    """The replay page's data, computed from a run's records.

    Parameters
    ----------
    records : iterable of dict
        The trace's records in order (one robot's, or a fleet's: each naming its ``robot``).
    world : World, optional
        The world the run used; without it the page draws no walls.
    models : Model or mapping of robot name to Model, optional
        The model of every robot (one model for all, or one per robot name); gives the body,
        the sonar ring and the state diagram. Without it robots are drawn as a circle.
    title : str
        The page's title.
    diagram : bool
        Render the state diagram with Graphviz (when ``dot`` is installed).

    Returns
    -------
    dict
        ``robots`` (one entry per robot, in the order they first appear), ``clients`` and
        ``states`` (the names the robots' columns index), ``shapes`` (per model name: body
        and ring), ``world``, ``diagram`` (SVG text or ``None``), ``transitions`` and
        ``title``. A robot's ``seg`` holds its motion stretches as columns ``t, x, y, h, v,
        w, c`` (``c`` indexes ``clients``, -1 at rest), the last one the ``end`` pose. A
        robot with scans and a model with logical sensors also has ``ls`` (per logical
        sensor: name, transducers, band labels and its sector ``a0``, ``a1``, ``r``) and
        ``band`` (per scan, per sensor: the band's index into its labels), from
        :func:`sensor_bands`, and ``fire`` (``tm``, ``cycle`` and ``groups`` in firing
        order) when :func:`firing_schedule` finds the scans on the ring's schedule. ``em``
        lists a robot's emergency exits: ``t``, ``source``, ``command``, the contact's
        ``side``, ``other`` robot, ``x``, ``y`` and the transition ``from``, ``to``,
        ``cause`` (``None`` where the trace has none). With a world, ``world["movers"]``
        lists the movers the trace's ``mover`` records move: ``name``, ``kind``, ``pts``
        (the outline around its reference point, world axes; ``None`` if the world has no
        such mover) and ``seg`` (columns ``t, x, y, h, v``: each stretch's start, heading
        of travel and speed).

    Examples
    --------
    >>> recs = [{"t": 0.0, "kind": "start", "seed": 0, "world": "w", "x": 0.0, "y": 0.0,
    ...          "heading": 0.0, "model": "m"},
    ...         {"t": 0.0, "kind": "motion", "x": 0.0, "y": 0.0, "heading": 0.0, "v": 0.3,
    ...          "w": 0.0, "client": "nav"},
    ...         {"t": 2.0, "kind": "end", "state": "IDLE", "x": 0.6, "y": 0.0,
    ...          "heading": 0.0}]
    >>> d = view_data(recs)
    >>> d["robots"][0]["seg"]["x"], d["clients"], d["states"]
    ([0.0, 0.6], ['nav'], ['IDLE'])
    """
    robots: dict[str, _Robot] = {}
    clients: dict[str, int] = {}
    movers: dict[str, dict[str, list[float]]] = {}
    for r in records:
        if r["kind"] == kinds.MOVER:  # a moving obstacle's stretch: no robot's record
            cols = movers.setdefault(r["mover"], {"t": [], "x": [], "y": [], "h": [], "v": []})
            for key, field, digits in (("t", "t", 9), ("x", "x", _XY), ("y", "y", _XY),
                                       ("h", "heading", 6), ("v", "v", 6)):
                cols[key].append(_r(r[field], digits))
            continue
        name = r.get("robot", "")
        rob = robots.get(name)
        if rob is None:
            rob = robots[name] = _Robot(name)
        rob.add(r, clients)
    states: dict[str, int] = {}
    one = len(robots) == 1
    robot_data = [rob.data(states, scans=one) for rob in robots.values()]
    by_name: dict[str, Model] = {}
    if isinstance(models, Model):
        by_name = dict.fromkeys(robots, models)
    elif models is not None:
        by_name = dict(models)
    shapes: dict[str, Any] = {}
    for rd in robot_data:
        m = by_name.get(rd["name"])
        if m is not None:
            rd["model"] = m.name
            if m.name not in shapes:
                shapes[m.name] = _robot_shape(m)
            if "scans" in rd:
                sched = firing_schedule(m, rd["scan_t"])
                if sched is not None:
                    rd["fire"] = {"tm": _r(sched.t_m, 9), "cycle": _r(sched.cycle, 9),
                                  "groups": [list(g) for g in sched.groups]}
            if "scans" in rd and m.sensors:
                sensors, rows = sensor_bands(m, rd["scans"])
                if sensors:
                    _sectors(shapes[m.name], sensors, m)
                    rd["ls"], rd["band"] = sensors, rows
    first = next(iter(by_name.values()), None)
    svg = _diagram(first) if (diagram and first is not None) else None
    transitions: list[list[str]] = []
    if first is not None:
        for s in first.automaton.states:
            states.setdefault(s, len(states))
        transitions = [list(tr) for tr in first.automaton.transitions()]
    drawn = _world(world) if world is not None else None
    if drawn is not None:
        outlines = {m.name: m for m in getattr(world, "movers", ())}
        drawn["movers"] = [{"name": n, "kind": outlines[n].kind if n in outlines else "",
                            "pts": [[_r(x, _XY), _r(y, _XY)]
                                    for x, y in outlines[n].body.polygon]
                            if n in outlines else None, "seg": cols}
                           for n, cols in movers.items()]
    return {"title": title, "robots": robot_data, "clients": list(clients),
            "states": list(states), "shapes": shapes, "world": drawn,
            "diagram": svg, "transitions": transitions}



def view_html(records: Iterable[dict[str, Any]], *, world: World | None = None,
              models: Model | Mapping[str, Model] | None = None, title: str = "",
              diagram: bool = True) -> str:
    """The replay page as one HTML string: the data of :func:`view_data` and the script inlined.

    Examples
    --------
    >>> page = view_html([{"t": 0.0, "kind": "end", "state": "IDLE", "x": 0.0, "y": 0.0,
    ...                    "heading": 0.0}], title="empty")
    >>> page.startswith("<!DOCTYPE html>"), "http" in page.split("<script")[1]
    (True, False)
    """
    data = view_data(records, world=world, models=models, title=title, diagram=diagram)
    text = json.dumps(data, separators=(",", ":"), allow_nan=False)
    text = text.replace("</", "<\\/")  # no "</script>" inside the data block
    page = files("des_robot.trace").joinpath("view_page.html").read_text(encoding="utf-8")
    safe_title = (title or "replay").replace("&", "&amp;").replace("<", "&lt;")
    return page.replace("@TITLE@", safe_title).replace("@DATA@", text)


def write_view(path: str | Path, records: Iterable[dict[str, Any]], *,
               world: World | None = None,
               models: Model | Mapping[str, Model] | None = None, title: str = "",
               diagram: bool = True) -> Path:
    """Write the replay page of ``records`` to ``path`` (see :func:`view_html`); return it."""
    path = Path(path)
    text = view_html(records, world=world, models=models, title=title, diagram=diagram)
    with writing(path):
        path.write_text(text, encoding="utf-8")
    return path

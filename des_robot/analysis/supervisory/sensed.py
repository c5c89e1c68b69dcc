"""Sensor events in the plant: a logical sensor's interpretation as an uncontrollable automaton.

The paper's intelligent sensor maps readings to events through its interpretation T
(:class:`~des_robot.core.interpretation.Bands`). Here each change of band is an
uncontrollable event of the discrete-event model, named ``"<sensor>-<band>"`` after the
model's own sensor and band names (``LS-FRWD-c`` for the LABMATE's front reading close):
:class:`SensorEvents` is the automaton of those events (one state per band), a plant that
knows the sensors is the robot's automaton in parallel with them, and a specification over
commands and sensor events (:func:`no_motion_while`: no forward motion while the front is
close) is synthesised with :func:`~des_robot.analysis.supervisory.compose.supcon` like any
other. The runtime emits the events at the instant a band changes (``docs/supervisory.md``,
"Sensor events").

Examples
--------
>>> from des_robot import Band, Bands
>>> front = SensorEvents("front", Bands("T", [("close", 0.0, 0.5), ("clear", 0.5, 5.0)],
...                                     range=(0.0, 5.0)))
>>> front.events, front.initial
(('front-close', 'front-clear'), 'clear')
>>> a = front.automaton()
>>> sorted(a.transitions())
[('clear', 'front-close', 'close'), ('close', 'front-clear', 'clear')]
>>> a.events["front-close"].controllable
False
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from des_robot.core.automaton import Automaton, Event
from des_robot.core.interpretation import Bands
from des_robot.core.model import Model
from des_robot.errors import DeclarationError, one_of

__all__ = ["SensorEvents", "no_motion_while", "sensor_events"]


@dataclass(frozen=True)
class SensorEvents:
    """The uncontrollable events one logical sensor's interpretation emits at band changes.

    Parameters
    ----------
    sensor : str
        The logical sensor's name in the model (``"LS-FRWD"``).
    bands : Bands
        The interpretation it is read through (the model's, :meth:`Model.reading_bands`).
    initial : str, optional
        The band before the first reading; by default the band of the range's top, which is
        what the ring reads before its first echo (the bus starts at ``y_max``).
    """

    sensor: str
    bands: Bands
    initial: str = ""

    def __post_init__(self) -> None:
        if not self.initial:
            object.__setattr__(self, "initial", self.bands.classify(self.bands.range[1]))
        elif self.initial not in self.bands.labels:
            raise DeclarationError([one_of("initial band", self.initial, self.bands.labels)],
                                   subject=f"sensor events of {self.sensor}")

    def event(self, label: str) -> str:
        """The event emitted when the reading enters band ``label``."""
        return f"{self.sensor}-{label}"

    @property
    def events(self) -> tuple[str, ...]:
        """Every event, in the bands' order (low to high)."""
        return tuple(self.event(b) for b in self.bands.labels)

    @property
    def lowest(self) -> str:
        """The lowest band's label (the LABMATE's ``c``: close)."""
        return self.bands.labels[0]

    def alphabet(self) -> list[Event]:
        """The events as uncontrollable :class:`Event` objects."""
        return [Event(self.event(b), controllable=False,
                      description=f"{self.sensor} enters band {b!r} of {self.bands.name}")
                for b in self.bands.labels]

    def automaton(self) -> Automaton:
        """One state per band (all marked); entering a band is that band's event."""
        labels = self.bands.labels
        return Automaton(f"{self.sensor}-bands",
                         description=f"the bands of {self.sensor} through {self.bands.name}",
                         states={b: {"initial": b == self.initial, "marked": True}
                                 for b in labels},
                         events=self.alphabet(),
                         transitions=[(a, self.event(b), b) for a in labels for b in labels
                                      if a != b])


def sensor_events(model: Model, sensor: str, bands: Bands | None = None) -> SensorEvents:
    """The sensor events of ``model``'s logical ``sensor`` (read through its own bands).

    Raises
    ------
    DeclarationError
        If the model has no such logical sensor or no interpretation for it.
    """
    if sensor not in model.sensors:
        raise DeclarationError([one_of("logical sensor", sensor, sorted(model.sensors))],
                               subject=f"sensor events of model {model.name}")
    bands = bands if bands is not None else model.reading_bands(sensor)
    if bands is None:
        raise DeclarationError([f"logical sensor {sensor!r} has no interpretation (declare "
                                f"Model(interpretations=...))"],
                               subject=f"sensor events of model {model.name}")
    return SensorEvents(sensor, bands)


def no_motion_while(model: Model, name: str, blocks: Mapping[str, str], *,
                    when: Sequence[str] | None = None, band: str | None = None,
                    description: str = "") -> Any:
    """A supervisor: no command of a drive action while a sensor reads its lowest band.

    The plant is the model's automaton in parallel with the :class:`SensorEvents` of every
    sensor named; the specification follows their bands and, while the condition holds,
    has no transition on the commands the robot binds to the blocked action
    (``robot.bindings``), so that :func:`supcon` disables them there. No robot's names are
    assumed: sensors, bands and commands are the model's.

    Parameters
    ----------
    model : Model
        The robot model (its automaton, logical sensors, interpretations and bindings).
    name : str
        The supervisor's name.
    blocks : mapping sensor -> action
        For each logical sensor, the drive action (``"forward"``, ``"backward"``, ...) it
        blocks while close: ``{"LS-FRWD": "forward"}``.
    when : sequence of str, optional
        Block only while *every* one of these sensors reads the band (the paper's deadlock:
        all four sides close); by default each action is blocked while its own sensor does.
    band : str, optional
        The band that blocks (default: each sensor's lowest).
    description : str
        One line for reports (default: said from ``blocks``).

    Returns
    -------
    Supervisor
        Synthesised, with its ``sensors`` set, so that a run enforcing it emits the sensor
        events.

    Raises
    ------
    DeclarationError
        Listing every problem: an unknown sensor, a sensor with no interpretation, an
        action the robot binds no command to, a band the interpretation lacks.

    Examples
    --------
    >>> from des_robot.core.loader import load_model
    >>> m = load_model("models/labmate.py")  # doctest: +SKIP
    >>> no_motion_while(m, "hold-stop", {"LS-FRWD": "forward"}).disabled("IDLE|c|c")
    ... # doctest: +SKIP
    ['GO-FRWD']
    """
    from des_robot.analysis.supervisory import parallel
    from des_robot.analysis.supervisory.supervisor import Supervisor

    problems: list[str] = []
    bindings = dict(getattr(model.robot, "bindings", None) or {})
    if not isinstance(blocks, Mapping) or not blocks:
        problems.append(f"blocks must map a logical sensor to a drive action, got {blocks!r}")
        blocks = {}
    if when is not None and (isinstance(when, str) or not isinstance(when, Sequence)):
        problems.append(f"when must be a list of logical sensors, got {when!r}")
        when = None
    involved = list(dict.fromkeys([*blocks, *(when or ())]))
    ses: dict[str, SensorEvents] = {}
    for sensor in involved:
        try:
            ses[sensor] = sensor_events(model, sensor)
        except DeclarationError as exc:
            problems += list(exc.problems)
    which: dict[str, str] = {}
    for sensor, se in ses.items():
        which[sensor] = band if band is not None else se.lowest
        if which[sensor] not in se.bands.labels:
            problems.append(one_of(f"sensor {sensor!r}: band", which[sensor], se.bands.labels))
    commands: dict[str, list[str]] = {}
    for sensor, action in blocks.items():
        commands[sensor] = [c for c, a in bindings.items()
                            if a == action and c in model.automaton.events]
        if not commands[sensor]:
            problems.append(f"blocks[{sensor!r}]: the robot binds no command to action "
                            f"{action!r} (bindings: {sorted(set(bindings.values()))!r})")
    if problems:
        raise DeclarationError(problems, subject=f"supervisor {name}")
    parts = [ses[s] for s in involved]
    plant = parallel(model.automaton, *(se.automaton() for se in parts),
                     name=f"{model.automaton.name}+sensors")
    # the specification: the sensors' bands together, the blocked commands looping where free
    ev = dict(model.automaton.events)
    spec_states = list(itertools.product(*(se.bands.labels for se in parts)))
    transitions = []
    for st in spec_states:
        here = dict(zip(involved, st, strict=True))
        src = "|".join(st)
        for i, se in enumerate(parts):
            for b in se.bands.labels:
                if b != st[i]:
                    transitions.append((src, se.event(b), "|".join((*st[:i], b, *st[i + 1:]))))
        for sensor, cmds in commands.items():
            if not all(here[w] == which[w] for w in (when or [sensor])):
                transitions += [(src, c, src) for c in cmds]
    initial = tuple(se.initial for se in parts)
    spec = Automaton(f"{name}-spec",
                     states={"|".join(st): {"initial": st == initial, "marked": True}
                             for st in spec_states},
                     events=[*(e for se in parts for e in se.alphabet()),
                             *(ev[c] for cmds in commands.values() for c in cmds)],
                     transitions=transitions)
    if when:
        said = (f"no {', '.join(c for s in blocks for c in commands[s])} while "
                f"{', '.join(when)} all read {'/'.join(sorted({which[w] for w in when}))!r}")
    else:
        said = "; ".join(f"no {', '.join(commands[s])} while {s} reads {which[s]!r}"
                         for s in blocks)
    return Supervisor(name, plant, spec, description or said, sensors=tuple(parts))

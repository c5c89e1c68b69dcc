"""Timing and motion parameters of a run, with their defaults and where each comes from."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from des_robot.core.robot import Robot

__all__ = ["Timing"]


@dataclass(frozen=True)
class Timing:
    """Every time constant of the process network and the robot (SI units).

    The paper gives the cone half-angle (11 degrees), the 24-transducer ring and the form
    t_m = 2 y_max / v_s; it gives no figures for latencies or speeds, so the defaults below
    are ours, chosen to be plausible for a LABMATE driven over a LAN, and documented in
    ``docs/simulation.md``. A scenario's ``timing`` overrides them by name.

    Parameters
    ----------
    message_latency : float, default 0.005
        Seconds a message takes on any channel.
    server_window : float, default 0.02
        Selection window (s): commands arriving within it of the first one compete.
    server_latency : float, default 0.002
        Seconds the server needs to select, after the window closes.
    decision_time : float, default 0.05
        t_d: default seconds a client takes to decide after reading its sensors.
    v_s : float, default 343.0
        Speed of sound (m/s), > 0.
    n_groups : int, default 4
        Groups the ring fires in, one after another; whole, > 0.
    v_r : float, default 0.3
        Robot linear speed (m/s), > 0.
    w_r : float, default pi / 4
        Robot angular speed (rad/s), > 0.
    stop_time : float, default 0.3
        Seconds to come to rest before a change of direction.
    start_time : float, default 0.0
        Seconds before a new motion starts moving.
    navigator_period : float, default 1.0
        Seconds between the simple navigator's commands, > 0.
    processors : int, default 0
        Processors the clients share for their decisions; 0: one each (no contention).

    Raises
    ------
    ValueError
        If a parameter is not a finite number >= 0, or one that must be positive (or
        whole) is not.

    Examples
    --------
    >>> t = Timing(v_r=0.5)
    >>> t.v_r, round(t.t_m(10.7), 4)
    (0.5, 0.0624)
    >>> Timing(v_r=0)
    Traceback (most recent call last):
    ...
    ValueError: timing parameters must be > 0 (and whole for counts): ['v_r']
    """

    message_latency: float = 0.005
    """Seconds a message takes on any channel (MPI over a LAN: a few ms)."""
    server_window: float = 0.02
    """Selection window: commands arriving within this time of the first one compete."""
    server_latency: float = 0.002
    """Seconds the server needs to select, after the window closes."""
    decision_time: float = 0.05
    """t_d: default seconds a client takes to decide after reading its sensors."""
    v_s: float = 343.0
    """Speed of sound in m/s (dry air at 20 degrees C)."""
    n_groups: int = 4
    """The ring fires in this many groups, one after another (crosstalk avoidance)."""
    v_r: float = 0.3
    """Robot linear speed in m/s."""
    w_r: float = math.radians(45.0)
    """Robot angular speed in rad/s."""
    stop_time: float = 0.3
    """Seconds to come to rest before a change of direction (LABMATE must stop first)."""
    start_time: float = 0.0
    """Seconds before a new motion starts moving (dead time after the command)."""
    navigator_period: float = 1.0
    """Seconds between the simple navigator's GO-FRWD commands (it sends one every period)."""
    processors: int = 0
    """Processors the clients share for their decisions; 0 = one each (no contention)."""

    def __post_init__(self) -> None:
        bad = [f.name for f in fields(self)
               if isinstance(getattr(self, f.name), bool)
               or not isinstance(getattr(self, f.name), (int, float))
               or not math.isfinite(getattr(self, f.name)) or getattr(self, f.name) < 0]
        if bad:
            raise ValueError(f"timing parameters must be finite numbers >= 0: {bad!r}")
        positive = [n for n in ("v_s", "v_r", "w_r", "navigator_period", "n_groups")
                    if getattr(self, n) <= 0]
        if not float(self.processors).is_integer() or not float(self.n_groups).is_integer():
            positive += [n for n in ("processors", "n_groups")
                         if not float(getattr(self, n)).is_integer()]
        if positive:
            raise ValueError(f"timing parameters must be > 0 (and whole for counts): "
                             f"{positive!r}")

    @classmethod
    def for_robot(cls, robot: Robot | None, **changes: Any) -> Timing:
        """The time constants with the robot's own figures (drive, ring), then ``changes``.

        A run reads the robot's speed, turn rate, stop and start times, firing groups and
        speed of sound from the model; the defaults above stand only where a model declares
        no robot (or no ring).

        Parameters
        ----------
        robot : Robot or None
            The model's robot (:class:`~des_robot.core.robot.Robot`); ``None``: the defaults.
        **changes
            Parameters to set after the robot's figures, as for :meth:`with_`.

        Returns
        -------
        Timing
            The time constants of a run of the robot.

        Raises
        ------
        ValueError
            If a change names no parameter or gives an invalid value.
        """
        base = cls()
        if robot is not None and robot.drive is not None:
            d = robot.drive
            base = replace(base, v_r=d.speed, w_r=d.turn_rate, stop_time=d.stop_time,
                           start_time=d.start_time)
        if robot is not None and robot.sonar is not None:
            base = replace(base, v_s=robot.sonar.speed_of_sound,
                           n_groups=robot.sonar.firing_groups)
        return base.with_(**changes)

    def t_m(self, y_max: float) -> float:
        """Time of one sonar firing, 2 y_max / v_s (paper Section 3.4).

        Parameters
        ----------
        y_max : float
            The longest measurable distance (m).

        Returns
        -------
        float
            Seconds one firing listens for its echo.
        """
        return 2.0 * y_max / self.v_s

    def with_(self, **changes: Any) -> Timing:
        """A copy with some parameters changed (validated).

        Parameters
        ----------
        **changes
            New values by parameter name.

        Returns
        -------
        Timing
            The copy.

        Raises
        ------
        ValueError
            If a name is not a parameter (the message lists them) or a value is invalid.

        Examples
        --------
        >>> Timing().with_(decision_time=0.1).decision_time
        0.1
        >>> Timing().with_(latency=0.1)  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        ValueError: unknown timing parameters ['latency']; must be among [...]
        """
        unknown = sorted(set(changes) - {f.name for f in fields(self)})
        if unknown:
            raise ValueError(f"unknown timing parameters {unknown!r}; must be among "
                             f"{sorted(f.name for f in fields(self))!r}")
        return replace(self, **changes)

    def as_dict(self) -> dict[str, Any]:
        """All parameters by name."""
        return asdict(self)

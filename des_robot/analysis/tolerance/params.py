"""Sonar and robot parameters of the tolerance analysis, with their defaults and checks."""

from __future__ import annotations

import math
from dataclasses import InitVar, dataclass, field
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from des_robot.core.robot import Robot

__all__ = ["DEFAULT_TEMPERATURE_C", "SonarParams", "speed_of_sound"]

DEFAULT_TEMPERATURE_C = 20.0
"""Room temperature (deg C) used for the default speed of sound."""

_ZERO_CELSIUS_K = 273.15


def speed_of_sound(temperature_c: float = DEFAULT_TEMPERATURE_C) -> float:
    """Speed of sound in dry air, ``331.3 * sqrt(1 + T / 273.15)`` m/s.

    Parameters
    ----------
    temperature_c : float, default 20.0
        Air temperature in degrees Celsius; must be above absolute zero (-273.15).

    Returns
    -------
    float
        Speed of sound in m/s.

    Raises
    ------
    ValueError
        If the temperature is not above -273.15 deg C (or is not finite).

    Examples
    --------
    >>> round(speed_of_sound(0.0), 1)
    331.3
    >>> round(speed_of_sound(20.0), 1)
    343.2
    """
    if not math.isfinite(temperature_c) or temperature_c <= -_ZERO_CELSIUS_K:
        raise ValueError(
            f"temperature must be above absolute zero (-273.15 deg C), got {temperature_c!r}"
        )
    return 331.3 * math.sqrt(1.0 + temperature_c / _ZERO_CELSIUS_K)


@dataclass(frozen=True)
class SonarParams:
    """Physical parameters of one sonar sensor on a ring and of the robot that carries it.

    All values are SI: metres, seconds, radians. The defaults model a Polaroid 6500
    ranging module on a LABMATE-like robot; ``docs/tolerance.md`` gives the source of
    each one. Every value is checked on construction and all problems are reported in
    one :class:`ValueError`.

    Parameters
    ----------
    theta : float, default radians(11)
        Half-angle of the sonar cone (the paper's 11 degrees); must lie in (0, 90) degrees.
    y_min, y_max : float, default 0.15, 10.7
        Shortest and longest range the sensor can measure (Polaroid 6500: 6 in to 35 ft).
    v_s : float, default speed_of_sound(20)
        Speed of sound in m/s.
    v_r : float, default 0.3
        Linear speed of the robot in m/s.
    w_r : float, default 0.5
        Angular speed of the robot in rad/s.
    t_d : float, default 0.05
        Decision time in s: deciding the next action from the current reading.
    r : float, default 0.3
        Radius of the sonar ring: distance from the rotation centre to each sensor (m).
    temperature_c : float, optional
        Air temperature in deg C. When given, ``v_s`` is computed with
        :func:`speed_of_sound` (and ``v_s`` itself must then be left at its default).

    Raises
    ------
    ValueError
        Listing every out-of-range value, each with the limit it breaks.

    Examples
    --------
    >>> p = SonarParams()
    >>> round(p.theta_deg, 6), p.y_min, p.y_max
    (11.0, 0.15, 10.7)
    >>> round(SonarParams(temperature_c=0.0).v_s, 1)
    331.3
    >>> SonarParams(theta=math.radians(95))
    Traceback (most recent call last):
    ...
    ValueError: theta must be in (0, 90) degrees, got 95 degrees
    """

    theta: float = math.radians(11.0)
    """Cone half-angle in radians."""
    y_min: float = 0.15
    """Minimum measurable range in m."""
    y_max: float = 10.7
    """Maximum measurable range in m."""
    v_s: float = field(default_factory=speed_of_sound)
    """Speed of sound in m/s."""
    v_r: float = 0.3
    """Robot linear speed in m/s."""
    w_r: float = 0.5
    """Robot angular speed in rad/s."""
    t_d: float = 0.05
    """Decision time in s."""
    r: float = 0.3
    """Sonar ring radius in m (sensor distance from the rotation centre)."""
    temperature_c: InitVar[float | None] = None

    def __post_init__(self, temperature_c: float | None) -> None:
        if temperature_c is not None:
            if self.v_s != speed_of_sound():
                raise ValueError("give either v_s or temperature_c, not both")
            object.__setattr__(self, "v_s", speed_of_sound(temperature_c))
        problems = _problems(self)
        if problems:
            raise ValueError("; ".join(problems))

    @property
    def theta_deg(self) -> float:
        """Cone half-angle in degrees."""
        return math.degrees(self.theta)

    @classmethod
    def for_robot(cls, robot: Robot, **changes: Any) -> SonarParams:
        """The parameters of a declared robot's ring and drive, then ``changes``.

        The cone, range, speed of sound and mount radius come from ``robot.sonar``, the
        speeds from ``robot.drive``; ``t_d`` stays the default unless changed.

        Raises
        ------
        ValueError
            If the robot has no sonar ring or no drive (naming the missing part), or a
            value is out of range.
        """
        s, d = robot.sonar, robot.drive
        if s is None or d is None:
            missing = [f"Robot.{n}" for n, v in (("sonar", s), ("drive", d)) if v is None]
            raise ValueError(f"robot {robot.name!r}: the tolerance analysis needs "
                             f"{' and '.join(missing)}")
        values: dict[str, Any] = {"theta": s.theta, "y_min": s.y_min,
                                  "y_max": s.y_max, "v_s": s.speed_of_sound,
                                  "v_r": d.speed, "w_r": d.turn_rate, "r": s.reach}
        return cls(**{**values, **changes})


def _problems(p: SonarParams) -> list[str]:
    """Every rule ``p`` breaks, one sentence each (empty when ``p`` is valid)."""
    problems: list[str] = []
    values = {
        "theta": p.theta,
        "y_min": p.y_min,
        "y_max": p.y_max,
        "v_s": p.v_s,
        "v_r": p.v_r,
        "w_r": p.w_r,
        "t_d": p.t_d,
        "r": p.r,
    }
    bad = [name for name, value in values.items() if not math.isfinite(value)]
    if bad:
        return [f"parameters must be finite numbers: {bad!r}"]
    if not 0.0 < p.theta < math.pi / 2:
        problems.append(f"theta must be in (0, 90) degrees, got {math.degrees(p.theta):g} degrees")
    if p.y_min <= 0.0:
        problems.append(f"y_min must be > 0 m, got {p.y_min:g} m")
    if p.y_min >= p.y_max:
        problems.append(
            f"y_min must be < y_max, got y_min = {p.y_min:g} m >= y_max = {p.y_max:g} m"
        )
    problems.extend(
        f"{name} must be > 0, got {value:g}"
        for name, value in (("v_s", p.v_s), ("v_r", p.v_r), ("w_r", p.w_r))
        if value <= 0.0
    )
    if p.t_d < 0.0:
        problems.append(f"t_d must be >= 0 s, got {p.t_d:g} s")
    if p.r < 0.0:
        problems.append(f"r must be >= 0 m, got {p.r:g} m")
    return problems

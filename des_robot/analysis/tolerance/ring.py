"""Tolerance gained by combining a reading with a neighbour's on a ring of sensors (Sec. 4.2)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from des_robot.analysis.tolerance.formulas import half_width, measurement_time
from des_robot.analysis.tolerance.params import SonarParams
from des_robot.analysis.tolerance.rotation import rotate

__all__ = ["Ring", "min_ring_sensors", "ring"]


def min_ring_sensors(params: SonarParams) -> int:
    """Fewest equally spaced sensors whose neighbours' cones overlap: ``2 pi / N < 2 theta``.

    Examples
    --------
    >>> min_ring_sensors(SonarParams())
    17
    """
    return math.floor(math.pi / params.theta) + 1


@dataclass(frozen=True)
class Ring:
    """Combining a reading with its neighbour's on a ring of ``n_sensors`` (Section 4.2)."""

    n_sensors: int
    """Number of equally spaced sensors on the ring."""
    phi: float
    """Angle between neighbours, ``2 pi / n_sensors`` (rad)."""
    d_o: float
    """Range at which neighbouring cones start to overlap (m)."""
    width_single: float
    """Width ``2 y tan(theta)`` of one sensor's region (m)."""
    overlap: float
    """Width of the overlap of the neighbours' footprints at depth ``y`` (m)."""
    probability: float
    """``overlap / union``: chance the point is in the overlap, if uniform over the union."""
    time: float
    """``2 t_m + t_d``: the two readings (fired one after the other) and the fusion (s)."""

    @property
    def gain(self) -> float:
        """How much narrower the overlap is than one sensor's region, in m."""
        return self.width_single - self.overlap


def ring(params: SonarParams, y: float, n_sensors: int) -> Ring:
    """Tolerance gained by combining a reading ``y`` with the neighbouring sensor's.

    Parameters
    ----------
    params : SonarParams
        Sensor and robot parameters (``r`` is the ring radius).
    y : float
        The reading, in m; it must exceed the overlap start ``d_o``.
    n_sensors : int
        Number of equally spaced sensors on the ring.

    Returns
    -------
    Ring
        Angle, ``d_o``, one sensor's width, the neighbours' overlap, its probability, time.

    Raises
    ------
    ValueError
        If ``2 pi / n_sensors >= 2 theta`` or ``y <= d_o`` (each limit is named).

    Examples
    --------
    >>> g = ring(SonarParams(), 2.0, 24)
    >>> round(math.degrees(g.phi), 1), round(g.d_o, 4), round(g.overlap, 3), round(g.gain, 3)
    (15.0, 0.6296, 0.171, 0.607)
    """
    if isinstance(n_sensors, bool) or not isinstance(n_sensors, int) or n_sensors < 2:
        raise ValueError(f"n_sensors must be an integer >= 2, got {n_sensors!r}")
    phi = 2.0 * math.pi / n_sensors
    if phi >= 2.0 * params.theta:
        raise ValueError(
            f"a ring of {n_sensors} sensors has phi = 360/N = {math.degrees(phi):g} degrees, "
            f"beyond the limit 2*theta = {math.degrees(2 * params.theta):g} degrees: "
            f"neighbouring cones never overlap (need N >= {min_ring_sensors(params)})"
        )
    rot = rotate(params, y, phi)
    return Ring(
        n_sensors=n_sensors,
        phi=phi,
        d_o=rot.d_o,
        width_single=2.0 * half_width(params, y),
        overlap=rot.overlap,
        probability=rot.probability,
        time=2.0 * measurement_time(params) + params.t_d,
    )

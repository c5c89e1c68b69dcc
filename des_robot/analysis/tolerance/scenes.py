"""How much the sideways promise depends on the scene: Monte Carlo under several scene models.

The sideways probability ``(2z - |dx|) / (2z + |dx|)`` (:func:`~.sideways.sideways`) is what a
reader gets if, when the two readings agree, the echoing point is uniform over the *union* of
the two footprints. That is an assumption about the scene, not a consequence of the cone
geometry. This module draws scenes from other models, fires both sensors at them under the
paper's sonar model (the axial depth of the nearest point inside the cone, no noise) and
counts how often the point the first reading measured lies in the overlap of the two
footprints when the two readings agree to within a resolution ``eps``.

Scene models (:data:`SCENES`):

``union``
    The formula's own assumption: the point is uniform over the union of the two footprints
    at depth ``y``. Its Monte Carlo only checks the formula's arithmetic.
``first-footprint``
    One point, uniform over the footprint of the first reading (all the first reading says);
    no conditioning on the second reading. The frequency is ``1 - |dx| / 2z``.
``scatterers``
    Point scatterers, a Poisson process of ``density`` points per square metre over the
    plane; each sensor reads its nearest. Conditioned on the first reading being ``y``
    (its point uniform over the first footprint, the cone empty before it) and on the two
    readings agreeing.
``plane``
    A plane wall whose normal makes an angle uniform in ``[-max_angle, max_angle]`` with the
    first sensor's axis, placed so that the first reading is ``y``; each sensor reads where
    its cone's edge first meets the wall. Conditioned on the readings agreeing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from des_robot.analysis.tolerance.formulas import half_width
from des_robot.analysis.tolerance.params import SonarParams
from des_robot.analysis.tolerance.sideways import sideways
from des_robot.errors import one_of

__all__ = ["ASSUMPTIONS", "SCENES", "SceneResult", "scene_frequency"]

SCENES = ("union", "first-footprint", "scatterers", "plane")
"""The scene models :func:`scene_frequency` draws from."""

ASSUMPTIONS = {
    "union": "the echoing point is uniform over the union of the two footprints (the "
             "formula's assumption)",
    "first-footprint": "one point, uniform over the first footprint; nothing else in view",
    "scatterers": "Poisson point scatterers over the plane, each sensor reads its nearest",
    "plane": "a plane wall at a random angle to the axis, each sensor reads its nearest "
             "point",
}
"""One sentence per scene model: what it assumes about the scene."""


@dataclass(frozen=True)
class SceneResult:
    """The frequency of the promise's event under one scene model."""

    scene: str
    y: float
    dx: float
    trials: int
    """Scenes drawn."""
    agreed: int
    """Scenes in which the two readings agreed to within ``eps`` (all, for the models that
    do not condition on the second reading)."""
    in_overlap: int
    """Of those, scenes in which the first reading's point lies in the overlap."""
    formula: float
    """``(2z - |dx|) / (2z + |dx|)``, the printed promise (corrected, see docs)."""

    @property
    def frequency(self) -> float:
        """``in_overlap / agreed`` (NaN if no scene agreed)."""
        return self.in_overlap / self.agreed if self.agreed else math.nan

    @property
    def stderr(self) -> float:
        """The binomial standard error of :attr:`frequency` (NaN if no scene agreed)."""
        if not self.agreed:
            return math.nan
        f = self.frequency
        return math.sqrt(f * (1.0 - f) / self.agreed)

    @property
    def agree_rate(self) -> float:
        """Share of the scenes in which the readings agreed."""
        return self.agreed / self.trials


def scene_frequency(params: SonarParams, y: float, dx: float, scene: str, *,
                    trials: int = 20000, seed: int = 0, eps: float = 0.01,
                    density: float = 5.0, max_angle: float = math.radians(30.0)
                    ) -> SceneResult:
    """Monte Carlo of the sideways promise at depth ``y`` and lateral move ``dx`` (m).

    Parameters
    ----------
    params : SonarParams
        The sonar (its ``theta``).
    y, dx : float
        The first reading and the sideways move, as for :func:`~.sideways.sideways`.
    scene : str
        One of :data:`SCENES`.
    trials : int
        Scenes to draw.
    seed : int
        Seed of the generator (same seed, same result).
    eps : float
        Two readings agree when they differ by at most ``eps`` (m).
    density : float
        Scatterers per square metre (``scatterers``).
    max_angle : float
        Largest angle of the wall to the perpendicular of the axis, radians (``plane``).

    Raises
    ------
    ValueError
        For an unknown scene, a move the footprints do not overlap for, or bad numbers.

    Examples
    --------
    >>> p = SonarParams()
    >>> r = scene_frequency(p, 2.0, 0.2, "first-footprint", trials=4000)
    >>> round(r.frequency, 2), round(1 - 0.2 / (2 * 2.0 * math.tan(p.theta)), 2)
    (0.74, 0.74)
    """
    if scene not in SCENES:
        raise ValueError(one_of("scene", scene, SCENES))
    formula = sideways(params, y, dx).probability  # checks y and dx
    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        raise ValueError(f"trials must be a whole number >= 1, got {trials!r}")
    if not (math.isfinite(eps) and eps >= 0):
        raise ValueError(f"eps must be a finite number >= 0 (m), got {eps!r}")
    if not (math.isfinite(density) and density > 0):
        raise ValueError(f"density must be a positive number of scatterers per m^2, got "
                         f"{density!r}")
    if not (0 <= max_angle < math.pi / 2 - params.theta):
        raise ValueError(f"max_angle must be in [0, 90 deg - theta) so that the cone meets "
                         f"the wall, got {math.degrees(max_angle):g} deg")
    rng = np.random.default_rng(seed)
    z = half_width(params, y)
    a = abs(dx)  # by symmetry, the move is to the right
    if scene == "union":
        x = rng.uniform(-z, a + z, trials)
        hits, agreed = int(np.count_nonzero((x >= a - z) & (x <= z))), trials
    elif scene == "first-footprint":
        x = rng.uniform(-z, z, trials)
        hits, agreed = int(np.count_nonzero(x >= a - z)), trials
    elif scene == "scatterers":
        hits, agreed = _scatterers(rng, math.tan(params.theta), y, a, trials, eps, density)
    else:
        hits, agreed = _plane(rng, math.tan(params.theta), y, a, trials, eps, max_angle)
    return SceneResult(scene, y, dx, trials, agreed, hits, formula)


def _scatterers(rng: np.random.Generator, tan_t: float, y: float, a: float, trials: int,
                eps: float, density: float) -> tuple[int, int]:
    """Poisson scatterers, the first cone's nearest at depth ``y``; returns (hits, agreed).

    Given that the first cone's nearest scatterer is at depth ``y``, that point is uniform
    across the first footprint, the first cone is empty before ``y``, and the rest of the
    plane is an independent Poisson process. Only scatterers at depths up to ``y + eps``
    can make the second reading agree, so only those are drawn.
    """
    top = y + eps
    x_lo, x_hi = -top * tan_t, a + top * tan_t
    area = (x_hi - x_lo) * top
    x1 = rng.uniform(-y * tan_t, y * tan_t, trials)
    counts = rng.poisson(density * area, trials)
    owner = np.repeat(np.arange(trials), counts)
    px = rng.uniform(x_lo, x_hi, owner.size)
    py = rng.uniform(0.0, top, owner.size)
    # the first cone is empty before depth y (that is what the first reading says)
    keep = ~((np.abs(px) <= py * tan_t) & (py < y))
    owner, px, py = owner[keep], px[keep], py[keep]
    second = np.full(trials, np.inf)
    in_second = np.abs(px - a) <= py * tan_t
    np.minimum.at(second, owner[in_second], py[in_second])
    first_seen = np.abs(x1 - a) <= y * tan_t  # the first point is in the second cone
    second = np.where(first_seen, np.minimum(second, y), second)
    agree = np.abs(second - y) <= eps
    hits = agree & (x1 >= a - y * tan_t)
    return int(np.count_nonzero(hits)), int(np.count_nonzero(agree))


def _edge_depth(offset: np.ndarray, tan_t: float, depth0: np.ndarray, slope: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
    """Where a cone at lateral ``offset`` first meets the wall ``d(x) = depth0 + slope x``.

    Returns the nearest depth and the lateral position of that point (on a cone edge).
    """
    # left edge x = offset - d tan_t, right edge x = offset + d tan_t
    left = (depth0 + slope * offset) / (1.0 + slope * tan_t)
    right = (depth0 + slope * offset) / (1.0 - slope * tan_t)
    near = np.minimum(left, right)
    x = np.where(left <= right, offset - left * tan_t, offset + right * tan_t)
    return near, x


def _plane(rng: np.random.Generator, tan_t: float, y: float, a: float, trials: int,
           eps: float, max_angle: float) -> tuple[int, int]:
    """A wall at a random angle, placed so that the first reading is ``y``; (hits, agreed)."""
    slope = np.tan(rng.uniform(-max_angle, max_angle, trials))
    depth0 = y * (1.0 + np.abs(slope) * tan_t)  # the wall's depth on the first axis
    y1, x1 = _edge_depth(np.zeros(trials), tan_t, depth0, slope)
    y2, _ = _edge_depth(np.full(trials, a), tan_t, depth0, slope)
    agree = np.abs(y2 - y1) <= eps
    z = y1 * tan_t
    hits = agree & (x1 >= a - z - 1e-12) & (x1 <= z + 1e-12)
    return int(np.count_nonzero(hits)), int(np.count_nonzero(agree))

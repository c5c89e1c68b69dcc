"""Tolerance analysis of sonar readings (paper, Sections 3.4 and 4) and the tolerance planner.

Pure functions, no simulation: SI units throughout (metres, seconds, radians). The
derivations, assumptions and corrections to the printed paper are in ``docs/tolerance.md``.

Examples
--------
>>> from des_robot.analysis.tolerance import SonarParams, plan, region_width
>>> p = SonarParams()
>>> round(region_width(p, 2.0), 4)
0.7775
>>> plan(p, 2.0, tolerance=0.3).strategy
'approach'
"""

from des_robot.analysis.tolerance.formulas import (
    Approach,
    approach,
    approach_regions,
    check_reading,
    footprint,
    half_width,
    measurement_time,
    min_width,
    region_width,
    x_min,
)
from des_robot.analysis.tolerance.params import SonarParams, speed_of_sound
from des_robot.analysis.tolerance.planner import plan
from des_robot.analysis.tolerance.plans import (
    STRATEGIES,
    InfeasibleRequest,
    Move,
    Plan,
    Read,
    Step,
    Turn,
)
from des_robot.analysis.tolerance.regions import Region
from des_robot.analysis.tolerance.ring import Ring, min_ring_sensors, ring
from des_robot.analysis.tolerance.rotation import (
    Rotation,
    max_rotation,
    overlap_start,
    overlap_start_printed,
    overlap_start_small_angle,
    rotate,
    rotation_footprints,
    rotation_regions,
)
from des_robot.analysis.tolerance.scenes import SCENES, SceneResult, scene_frequency
from des_robot.analysis.tolerance.sideways import Sideways, sideways, sideways_regions

__all__ = [
    "SCENES",
    "STRATEGIES",
    "Approach",
    "InfeasibleRequest",
    "Move",
    "Plan",
    "Read",
    "Region",
    "Ring",
    "Rotation",
    "SceneResult",
    "Sideways",
    "SonarParams",
    "Step",
    "Turn",
    "approach",
    "approach_regions",
    "check_reading",
    "footprint",
    "half_width",
    "max_rotation",
    "measurement_time",
    "min_ring_sensors",
    "min_width",
    "overlap_start",
    "overlap_start_printed",
    "overlap_start_small_angle",
    "plan",
    "region_width",
    "ring",
    "rotate",
    "rotation_footprints",
    "rotation_regions",
    "scene_frequency",
    "sideways",
    "sideways_regions",
    "speed_of_sound",
    "x_min",
]

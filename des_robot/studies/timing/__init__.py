"""Timing analysis: centralized vs distributed control, response time and reaction latency.

The two control schemes of the paper's Sections 1 and 5 run in the same simulation
(:mod:`~des_robot.studies.timing.models`); their response time, reaction latency and server load
are computed from the trace (:mod:`des_robot.trace.metrics`, with the study's choice of
the avoiding commands in :mod:`~des_robot.studies.timing.metrics` and the close onsets of
:mod:`~des_robot.studies.timing.onsets`) beside an analytic worst-case reaction bound
(:mod:`~des_robot.studies.timing.bound`), checked on a timed network of the same pipeline
(:mod:`~des_robot.studies.timing.timed`); sweeps over the number of sensors and
processors run on local processes or a Dask cluster
(:func:`des_robot.studies.timing.sweep.sweep`). See ``docs/timing.md``.
"""

from des_robot.studies.timing.bound import Bound, reaction_bound
from des_robot.studies.timing.grid import Grid
from des_robot.studies.timing.models import SCHEMES, Scheme, centralized, distributed
from des_robot.studies.timing.runner import RunSpec, run
from des_robot.studies.timing.sensing import IO_MODES, SensorCosts, with_sensors
from des_robot.studies.timing.sweep import SweepError, SweepResult
from des_robot.studies.timing.timed import reaction_network, rounded_bound, witness_timing

__all__ = [
    "IO_MODES",
    "SCHEMES",
    "Bound",
    "Grid",
    "RunSpec",
    "Scheme",
    "SensorCosts",
    "SweepError",
    "SweepResult",
    "centralized",
    "distributed",
    "reaction_bound",
    "reaction_network",
    "rounded_bound",
    "run",
    "with_sensors",
    "witness_timing",
]

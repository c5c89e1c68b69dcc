"""The experimental frame: scenarios, client recipes, the one simulation builder, runs.

A scenario file names a model, a world, a start (and goal) and the clients as recipes
(``scenario``, ``recipes``); :func:`build_simulation` (``build``) is the one place a run is
wired; :func:`run_scenario` (``run``) runs a scenario to its files; ``fleet`` runs several
robots in one world and ``seeds`` one scenario over several seeds. The studies built of runs
(timing, requests, mapping) are the layer above, :mod:`des_robot.studies`; the tolerance
analysis, pure functions of a robot declaration, is :mod:`des_robot.analysis.tolerance`.
"""

from des_robot.lazy import attach

_LAZY = {
    "build_simulation": "des_robot.experiments.build",
    "ClientRecipe": "des_robot.experiments.recipes",
    "Frame": "des_robot.experiments.recipes",
    "collision_avoidance": "des_robot.experiments.recipes",
    "custom": "des_robot.experiments.recipes",
    "goal_directed": "des_robot.experiments.recipes",
    "navigator": "des_robot.experiments.recipes",
    "RunResult": "des_robot.experiments.run",
    "run_scenario": "des_robot.experiments.run",
    "Prepared": "des_robot.experiments.build",
    "Scenario": "des_robot.experiments.scenario",
    "load_scenario": "des_robot.experiments.scenario",
    "prepare": "des_robot.experiments.build",
}
"""Public names, imported on first use (PEP 562): importing a study's module then loads
only what that module needs."""


__getattr__, __dir__ = attach('des_robot.experiments', _LAZY, globals())

__all__ = [
    "ClientRecipe",
    "Frame",
    "Prepared",
    "RunResult",
    "Scenario",
    "build_simulation",
    "collision_avoidance",
    "custom",
    "goal_directed",
    "load_scenario",
    "navigator",
    "prepare",
    "run_scenario",
]

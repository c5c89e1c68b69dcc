"""des-robot: discrete-event-systems modeling for sensor-based robot control.

Declare a robot's behaviour once in a Python model file (the command/state automaton, the
interpretation T, the decision tables F, logical sensors and prioritised clients), then check,
draw, simulate, time and test that one file.

The names a model file needs are imported with the package; the names a scenario file needs
(:class:`Scenario`, the client recipes, :class:`Simulation`, :class:`World`, :class:`Timing`,
:class:`Trace`) are loaded on first use, so that ``import des_robot`` stays light.
"""

from des_robot.analysis import checks
from des_robot.analysis.queries import (
    Path,
    Step,
    left_only_by,
    passes_through,
    reachable,
    shortest_path,
)
from des_robot.core.automaton import Automaton, Event, State
from des_robot.core.check import Check, CheckResult, assert_check
from des_robot.core.commands import Arg, Command, CommandSet, CommandSpec
from des_robot.core.interpretation import Band, Bands, BandTracker
from des_robot.core.model import Model
from des_robot.core.reaction import Reaction
from des_robot.core.robot import Body, Bumpers, Drive, Feed, Robot, SonarRing
from des_robot.core.sensors import (
    ClientKind,
    ClientSpec,
    ControllingSensor,
    DumbSensor,
    IntelligentSensor,
    LogicalSensor,
)
from des_robot.core.table import ANY, NO_COMMAND, DecisionTable, NoCommand, OneOf, Row
from des_robot.errors import (
    CheckFailed,
    DeclarationError,
    DesRobotError,
    InvalidModel,
    InvalidWorld,
    ModelLoadError,
    RunStopped,
    SimulationError,
)
from des_robot.lazy import attach

__version__ = "0.1.0"

_LAZY = {
    "ClientRecipe": "des_robot.experiments.recipes",
    "Scenario": "des_robot.experiments.scenario",
    "collision_avoidance": "des_robot.experiments.recipes",
    "custom": "des_robot.experiments.recipes",
    "goal_directed": "des_robot.experiments.recipes",
    "navigator": "des_robot.experiments.recipes",
    "run_scenario": "des_robot.experiments.run",
    "ClientDef": "des_robot.runtime.system",
    "Simulation": "des_robot.runtime.system",
    "Timing": "des_robot.runtime.params",
    "FaultOptions": "des_robot.runtime.faults",
    "RunOptions": "des_robot.runtime.options",
    "Member": "des_robot.experiments.scenario",
    "load_scenario": "des_robot.experiments.scenario",
    "prepare": "des_robot.experiments.build",
    "resolve": "des_robot.experiments.resolve",
    "Overrides": "des_robot.experiments.resolve",
    "Trace": "des_robot.trace.records",
    "read_trace": "des_robot.trace.records",
    "Pose": "des_robot.geometry.kinematics",
    "World": "des_robot.geometry.world",
    "load_world": "des_robot.geometry.world_io",
}
"""Names of the higher layers, imported from their modules on first use (PEP 562)."""


__getattr__, __dir__ = attach('des_robot', _LAZY, globals())

__all__ = [
    "ANY",
    "NO_COMMAND",
    "Arg",
    "Automaton",
    "Band",
    "BandTracker",
    "Bands",
    "Body",
    "Bumpers",
    "Check",
    "CheckFailed",
    "CheckResult",
    "ClientDef",
    "ClientKind",
    "ClientRecipe",
    "ClientSpec",
    "Command",
    "CommandSet",
    "CommandSpec",
    "ControllingSensor",
    "DecisionTable",
    "DeclarationError",
    "DesRobotError",
    "Drive",
    "DumbSensor",
    "Event",
    "FaultOptions",
    "Feed",
    "IntelligentSensor",
    "InvalidModel",
    "InvalidWorld",
    "LogicalSensor",
    "Member",
    "Model",
    "ModelLoadError",
    "NoCommand",
    "OneOf",
    "Overrides",
    "Path",
    "Pose",
    "Reaction",
    "Robot",
    "Row",
    "RunOptions",
    "RunStopped",
    "Scenario",
    "Simulation",
    "SimulationError",
    "SonarRing",
    "State",
    "Step",
    "Timing",
    "Trace",
    "World",
    "__version__",
    "assert_check",
    "checks",
    "collision_avoidance",
    "custom",
    "goal_directed",
    "left_only_by",
    "load_scenario",
    "load_world",
    "navigator",
    "passes_through",
    "prepare",
    "reachable",
    "read_trace",
    "resolve",
    "run_scenario",
    "shortest_path",
]

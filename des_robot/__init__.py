"""des-robot: discrete-event-systems modeling for sensor-based robot control.

Declare a robot's behaviour once in a Python model file (the command/state automaton, the
interpretation T, the decision tables F, logical sensors and prioritised clients), then check,
draw, simulate, time and test that one file.
"""

from des_robot import checks
from des_robot.automaton import Automaton, Event, State
from des_robot.checks import Check, CheckResult, assert_check
from des_robot.commands import Arg, Command, CommandSet, CommandSpec
from des_robot.errors import (
    CheckFailed,
    DeclarationError,
    DesRobotError,
    InvalidModel,
    ModelLoadError,
    SimulationError,
)
from des_robot.interpretation import Band, Bands, BandTracker
from des_robot.model import Model
from des_robot.queries import Path, Step, left_only_by, passes_through, reachable, shortest_path
from des_robot.sensors import (
    ClientKind,
    ClientSpec,
    ControllingSensor,
    DumbSensor,
    IntelligentSensor,
    LogicalSensor,
)
from des_robot.table import ANY, NO_COMMAND, DecisionTable, NoCommand, OneOf, Row

__version__ = "0.1.0"

__all__ = [
    "ANY",
    "NO_COMMAND",
    "Arg",
    "Automaton",
    "Band",
    "BandTracker",
    "Bands",
    "Check",
    "CheckFailed",
    "CheckResult",
    "ClientKind",
    "ClientSpec",
    "Command",
    "CommandSet",
    "CommandSpec",
    "ControllingSensor",
    "DecisionTable",
    "DeclarationError",
    "DesRobotError",
    "DumbSensor",
    "Event",
    "IntelligentSensor",
    "InvalidModel",
    "LogicalSensor",
    "Model",
    "ModelLoadError",
    "NoCommand",
    "OneOf",
    "Path",
    "Row",
    "SimulationError",
    "State",
    "Step",
    "__version__",
    "assert_check",
    "checks",
    "left_only_by",
    "passes_through",
    "reachable",
    "shortest_path",
]

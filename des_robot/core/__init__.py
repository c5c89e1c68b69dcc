"""The core formalism: what a model file declares, in pure Python and networkx.

Automata with controllable and observable events (``automaton``) and the structural rules
that make one well formed (``rules``); commands with units (``commands``); decision tables
F: E -> A with finite domains and don't-cares (``table``); interpretation bands T: R -> E
(``interpretation``); the abstract sensor model of the paper's Figure 2 and client
signatures (``sensors``); checks as objects (``check``); the :class:`Model` that ties one
robot's declarations together and cross-checks them (``model``); loading model files by
path (``loader``); and the registry through which the diagram layer draws the Jupyter
representations (``views``). Nothing here imports SimPy, shapely or a higher layer.
"""

from des_robot.core.automaton import Automaton, Event, State
from des_robot.core.check import Check, CheckResult, assert_check, valid
from des_robot.core.commands import Arg, Command, CommandSet, CommandSpec
from des_robot.core.interpretation import Band, Bands, BandTracker
from des_robot.core.loader import load_checks, load_file, load_model
from des_robot.core.model import Model
from des_robot.core.reaction import Reaction
from des_robot.core.sensors import (
    ClientKind,
    ClientSpec,
    ControllingSensor,
    DumbSensor,
    IntelligentSensor,
    LogicalSensor,
)
from des_robot.core.table import ANY, NO_COMMAND, DecisionTable, NoCommand, OneOf, Row

__all__ = [
    "ANY",
    "NO_COMMAND",
    "Arg",
    "Automaton",
    "Band",
    "BandTracker",
    "Bands",
    "Check",
    "CheckResult",
    "ClientKind",
    "ClientSpec",
    "Command",
    "CommandSet",
    "CommandSpec",
    "ControllingSensor",
    "DecisionTable",
    "DumbSensor",
    "Event",
    "IntelligentSensor",
    "LogicalSensor",
    "Model",
    "NoCommand",
    "OneOf",
    "Reaction",
    "Row",
    "State",
    "assert_check",
    "load_checks",
    "load_file",
    "load_model",
    "valid",
]

"""The runtime: the paper's client/server process network in SimPy, driving a robot."""

from des_robot.runtime.arbiter import Arbiter
from des_robot.runtime.avoidance import AvoidanceConfig
from des_robot.runtime.channel import Channel
from des_robot.runtime.clients import avoid_collisions, goal_directed, navigator
from des_robot.runtime.context import ClientContext, SensorBus
from des_robot.runtime.controller import Controller
from des_robot.runtime.driver import Driver, Segment, SimulatedDrive
from des_robot.runtime.faults import FaultOptions
from des_robot.runtime.messages import Broadcast, CommandMsg, Notice, Position, Reject
from des_robot.runtime.options import RunOptions, StuckRule
from des_robot.runtime.params import Timing
from des_robot.runtime.plant import Plant
from des_robot.runtime.server import Server
from des_robot.runtime.system import ClientDef, Simulation

__all__ = [
    "Arbiter",
    "AvoidanceConfig",
    "Broadcast",
    "Channel",
    "ClientContext",
    "ClientDef",
    "CommandMsg",
    "Controller",
    "Driver",
    "FaultOptions",
    "Notice",
    "Plant",
    "Position",
    "Reject",
    "RunOptions",
    "Segment",
    "SensorBus",
    "Server",
    "SimulatedDrive",
    "Simulation",
    "StuckRule",
    "Timing",
    "avoid_collisions",
    "goal_directed",
    "navigator",
]

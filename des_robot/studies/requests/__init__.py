"""Logical-sensor requests in simulation: "measure within a tolerance or within a time limit".

A :class:`Request` asks a transducer (or a logical sensor) for the point it sees, within a
tolerance or a deadline (paper, Sections 1 and 3.4). In a run it is a client of the server
(:func:`request_client`, or the recipe :func:`.recipes.requests`): the planner
(:func:`des_robot.analysis.tolerance.plan`) chooses a strategy for the first reading, its
moves go to the server as the robot's own commands (its bindings) with the request's
priority, its readings come from the ring, and the readings are combined by the paper's
case analysis (:func:`fuse`). The trace records the plan, each step and the answer beside
the truth from the world geometry.
``docs/experiments34.md`` describes the records and experiments 3 and 4.
"""

from des_robot.studies.requests.client import measure, request_client
from des_robot.studies.requests.compile import Action, command_for, compile_plan
from des_robot.studies.requests.frames import Frame, classify, reach
from des_robot.studies.requests.fusion import Claim, Reading, fuse, split_strategy
from des_robot.studies.requests.results import (
    binomial_floor,
    promise_markdown,
    promise_rows,
    promise_summary,
)
from des_robot.studies.requests.rig import Oracle, Rig
from des_robot.studies.requests.spec import Request, check_request, plan_request, sonar_params

__all__ = [
    "Action",
    "Claim",
    "Frame",
    "Oracle",
    "Reading",
    "Request",
    "Rig",
    "binomial_floor",
    "check_request",
    "classify",
    "command_for",
    "compile_plan",
    "fuse",
    "measure",
    "plan_request",
    "promise_markdown",
    "promise_rows",
    "promise_summary",
    "reach",
    "request_client",
    "sonar_params",
    "split_strategy",
]

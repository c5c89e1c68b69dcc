"""What a client learns of the robot's states from the broadcasts (``runtime.clients.StateLog``)."""

from __future__ import annotations

from pathlib import Path

from des_robot.core.loader import load_model
from des_robot.experiments.build import build_simulation
from des_robot.experiments.recipes import custom, navigator
from des_robot.geometry import Pose, load_world
from des_robot.runtime.clients import StateLog

ROOT = Path(__file__).resolve().parent.parent


def test_a_bump_teaches_the_fault_state_and_a_drive_its_motion_state():
    model = load_model(ROOT / "models" / "labmate.py")
    logs: list[StateLog] = []

    def listener(ctx):
        logs.append(StateLog(ctx))
        yield ctx.env.timeout(1e9)

    # the navigator alone drives the robot into the wall ahead of it
    sim = build_simulation(model, load_world("lab"), Pose(1.0, 1.0, 3.14159), [
        navigator(period=0.5), custom("listener", listener, priority=10)])
    sim.run(30.0)
    kinds = [r["kind"] for r in sim.trace.records]
    assert "collision" in kinds
    (log,) = logs
    assert log.faults == set(model.fault_states) == {"FAULT"}
    assert log.motions == {"FORWARD": "forward"}
    assert log.motion("FORWARD") == "forward"
    assert log.motion("FAULT") is None
    assert log.motion(model.rest_state) is None

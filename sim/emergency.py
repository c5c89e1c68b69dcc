"""An emergency exit that fires (issue 23): a cart pushed along the workshop aisle overtakes
the LABMATE from behind and runs into its back bumper. The bumper's STOP bypasses the server
(the trace's ``emergency`` record has no ``select`` window before it), the robot enters FAULT,
and a recovery client sends RESET two seconds later; the navigator then drives the robot on.

The robot runs experiment 1's clients (collision avoidance with the tuned figures, the
simple navigator) plus the recovery client; the cart is a mover of the world
(``sim/worlds/workshop.json``: a 0.8 x 0.6 m box that stops where it touches the robot).
The seed draws when the cart sets off (0.5-6 s) and its speed (0.6-1.0 m/s), so each seed
bumps the robot at another place and time. docs/emergency.md describes the run.

    des-robot run sim/emergency.py
    des-robot run sim/emergency.py --seed 7
"""

import dataclasses
from pathlib import Path

import numpy as np

from des_robot import Scenario, custom
from des_robot.experiments.scenario import load_scenario
from des_robot.geometry import World, load_world

HERE = Path(__file__).parent
WORKSHOP = load_world(HERE / "worlds" / "workshop.json")
EXPERIMENT1 = load_scenario(HERE / "experiment1.py")
"""Experiment 1 as it stands: its clients, sonar noise and server window."""
RESET_AFTER = 2.0
"""Seconds the recovery client waits in a fault state before it sends RESET."""


def recovery(ctx):
    """In a fault state, wait :data:`RESET_AFTER` s and send RESET; look again every 0.25 s."""
    while True:
        if ctx.state in ctx.fault_states:
            yield from ctx.pause(RESET_AFTER, wake_at_rest=False)
            yield from ctx.outcome(ctx.send("RESET"), timeout=1.0)
        yield from ctx.pause(0.25, wake_at_rest=False)


def scenario(seed: int = 0, until: float = 30.0) -> Scenario:
    """The workshop with the cart's start time and speed drawn from ``seed``."""
    rng = np.random.default_rng(seed)
    cart = WORKSHOP.movers[0]
    start, speed = float(rng.uniform(0.5, 6.0)), float(rng.uniform(0.6, 1.0))
    moved = dataclasses.replace(cart, start=round(start, 3), speeds=(round(speed, 3),))
    world = World(WORKSHOP.name, WORKSHOP.boundary, WORKSHOP.obstacles, WORKSHOP.poses,
                  movers=[moved])
    return Scenario(
        name="emergency",
        description=f"a cart (off at {moved.start:g} s, {moved.speeds[0]:g} m/s) runs into "
                    f"the LABMATE's back bumper; STOP bypasses the server, RESET brings it "
                    f"back",
        model="../models/labmate.py",
        world=world,
        clients=[*EXPERIMENT1.clients, custom("recovery", recovery, priority=3)],
        noise=EXPERIMENT1.noise,
        timing=EXPERIMENT1.timing,
        until=until,
        seed=seed,
    )

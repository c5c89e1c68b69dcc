"""An emergency exit that fires (issue 23): a cart pushed along the workshop aisle overtakes
the LABMATE from behind and runs into its back bumper. The bumper's STOP bypasses the server
(the trace's ``emergency`` record has no ``select`` window before it), the robot enters FAULT,
and a recovery client sends RESET two seconds later; the navigator then drives the robot on.

The robot runs experiment 1's clients (collision avoidance with the tuned figures, the
simple navigator) plus the recovery client; the cart is a mover of the world
(``sim/worlds/workshop.json``: a 0.8 x 0.6 m box walking at 0.8 m/s from 1 s on, which stops
where it touches the robot). docs/emergency.md describes the run.

    des-robot run sim/emergency.py
    des-robot run sim/emergency.py --seed 7
"""

from pathlib import Path

from des_robot import Scenario, custom
from des_robot.experiments.scenario import load_scenario

HERE = Path(__file__).parent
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


scenario = Scenario(
    name="emergency",
    description="a cart runs into the LABMATE's back bumper; STOP bypasses the server, "
                "RESET brings it back",
    model="../models/labmate.py",
    world="workshop",
    clients=[*EXPERIMENT1.clients, custom("recovery", recovery, priority=3)],
    noise=EXPERIMENT1.noise,
    timing=EXPERIMENT1.timing,
    until=30.0,
    seed=0,
)

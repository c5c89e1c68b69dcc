"""A restless client on the LABMATE (supervisory control, issue 12): random motions, and a
RESET after every bump, with nothing to avoid collisions. Without supervisors it spins in
place and backs off right after bumps; the LABMATE's two supervisors
(``models/labmate.py``, its last block) forbid both. Run it with and without them:

    des-robot run sim/restless.py
    des-robot run sim/restless.py --supervise no-back-after-bump --supervise at-most-two-turns
    des-robot monitor out/restless/trace.jsonl --spec models/labmate.py:at-most-two-turns

(a scenario may also name them itself: ``Scenario(..., supervisors=[...])``)
"""

from des_robot import Scenario, custom

MOVES = ("GO-FRWD", "GO-BKWD", "TURN-LEFT", "TURN-RIGHT", "TURN-LEFT", "TURN-RIGHT", "STOP")


def restless(ctx):
    """Random motions, a RESET in FAULT; a pause of 0.3-2 s between commands."""
    while True:
        cmd = "RESET" if ctx.state == "FAULT" else ctx.rng.choice(MOVES)
        arg = 30 if cmd.startswith("TURN") else (12 if cmd.startswith("GO") else None)
        yield from ctx.outcome(ctx.send(cmd, arg), timeout=1.0)
        yield from ctx.pause(ctx.rng.uniform(0.3, 2.0), wake_at_rest=False)


scenario = Scenario(
    name="restless",
    description="random motions and a RESET after each bump (no collision avoidance)",
    model="../models/labmate.py",
    world="lab",
    clients=[custom("restless", restless, priority=5)],
    until=200.0,
    seed=0,
)

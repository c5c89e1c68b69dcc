"""The paper's deadlock (Section 5.2, issue 23): obstacles close in on all four sides.

"When the distance is c in all sides, the robot will not be able to move anywhere ... a
deadlock which requires external help by moving at least one of the obstacles." The robot
starts boxed in by four crates (``sim/worlds/deadlock.json``), every logical sensor reading
close, with experiment 1's clients. Table 1's all-close row is STOP, but in IDLE the table is
not consulted and the navigator's next GO-FRWD creeps the robot forward a few centimetres a
period until its front touches the crate. With a supervisor on sensor events
(``sim/hold_stop.py``: ``hold-deadlock``, no forward or backward motion while all four sides
read close) the STOP holds: the robot stops and stays stopped (``deadlock`` records while all
sides read close, ``disabled`` records for every GO-FRWD), until the external help: the crate
ahead, ``helper``, is a mover that is pushed 1.9 m north at t = 30 s, the front clears (a
sensor event), the supervisor enables forward motion again and the robot travels on.

    des-robot run sim/deadlock.py                          # supervised: stays stopped
    des-robot run sim/deadlock.py --set supervised=false   # the creep, into the crate
"""

from pathlib import Path

import numpy as np

from des_robot import Scenario
from des_robot.core.loader import load_file

HERE = Path(__file__).parent
HOLD = load_file(HERE / "hold_stop.py")
EXPERIMENT1 = HOLD.EXPERIMENT1
HELPER = "helper"
"""The mover of the world pushed out of the way at 30 s (external help)."""


def scenario(supervised: bool = True, until: float = 60.0, seed: int = 0) -> Scenario:
    """Experiment 1's clients boxed in; ``supervised``: with ``hold-deadlock`` enforced.

    The seed draws the start within the box (the centre up to 3 cm from the room's, the
    heading up to 8 degrees off east), so that the ten seeds are ten different boxings-in:
    at 0.34 m the sonar's 1 % noise alone never changes a band, and a fixed start made every
    seed the same run.
    """
    rng = np.random.default_rng(seed)
    x, y = 3.0 + rng.uniform(-0.03, 0.03), 3.0 + rng.uniform(-0.03, 0.03)
    heading = rng.uniform(-8.0, 8.0)
    return Scenario(
        name="deadlock" if supervised else "deadlock_unsupervised",
        description="boxed in on all four sides"
                    + (", with the sensor-event supervisor" if supervised else ""),
        model="../models/labmate.py",
        world="deadlock",
        start=(round(x, 4), round(y, 4), round(heading, 2)),
        clients=EXPERIMENT1.clients,
        noise=EXPERIMENT1.noise,
        timing=EXPERIMENT1.timing,
        supervisors=[HOLD.HOLD_DEADLOCK] if supervised else [],
        until=until,
        seed=seed,
    )

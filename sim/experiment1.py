"""Experiment 1 of the paper (Section 5.4): collision avoidance (priority 1) and a simple
navigator that always sends GO-FRWD (priority 9). Run it in the lab and in the hallway:

    des-robot run sim/experiment1.py
    des-robot run sim/experiment1.py --world hallway

The sonar is noisy (1 % Gaussian range error, 1 % of the echoes lost), so every seed is a
different run; the free figures below were tuned under that noise on seeds 100-139
(docs/simulation.md, "How the free figures were chosen").
"""

from pathlib import Path

from des_robot import Scenario, collision_avoidance, navigator
from des_robot.core.loader import load_file
from des_robot.geometry.sonar import Dropout, ProportionalGaussian

SONAR_NOISE = [ProportionalGaussian(0.01), Dropout(0.01)]
"""The Polaroid ranging module's about 1 % range error, and 1 % of the echoes lost."""
AVOIDANCE = load_file(Path(__file__).parent / "tuned.py").EXPERIMENTS_1_2
"""Collision avoidance's tuned figures (sim/tuned.py): Table 1's turns of 20 and 35 degrees,
straight reactions bounded to 20 inches, the open-side rules, a side close below 0.5 m, and a
balancing answer given once."""
TIMING = {"server_window": 0.05}
"""The server's selection window: the clients' decision time t_d, 0.05 s."""

scenario = Scenario(
    name="experiment1",
    description="collision avoidance + simple navigator",
    model="../models/labmate.py",
    world="lab",
    clients=[collision_avoidance(**AVOIDANCE), navigator(period=0.5)],
    noise=SONAR_NOISE,
    timing=TIMING,
    until=600.0,
    seed=0,
)

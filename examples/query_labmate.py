"""Load the LABMATE model, ask it questions, and decide with Table 1 under a fixed seed.

Run from the repository root: `python examples/query_labmate.py`.
"""

import random
from pathlib import Path

from des_robot import passes_through, reachable, shortest_path
from des_robot.core.loader import load_model

model = load_model(Path(__file__).resolve().parent.parent / "models" / "labmate.py")
fsm = model.automaton

print("to FAULT:", reachable(fsm, "FAULT"))
print("FORWARD to LEFT:", shortest_path(fsm, "FORWARD", "LEFT"))
motion = ["FORWARD", "BACKWARD", "RIGHT", "LEFT"]
print("direction changes bypassing IDLE:", passes_through(fsm, motion, motion, via=["IDLE"]))

table = model.tables["table1"]
rng = random.Random(1)
for sides in [("c", "f"), ("f", "c"), ("f", "f")]:
    values = {"state": "FORWARD", "d_right": sides[0], "d_left": sides[1], "d_frwd": "c",
              "d_bkwd": "f"}
    print(values, "->", table.decide(values, rng=rng))

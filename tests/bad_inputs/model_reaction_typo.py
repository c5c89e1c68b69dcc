# A reaction whose roles name an input the table does not have and a state that is not one.
from des_robot import (Automaton, Bands, CommandSet, CommandSpec, DecisionTable, Feed,
                       LogicalSensor, Model, Reaction)

CMDS = CommandSet([CommandSpec("GO"), CommandSpec("HALT")])
aut = Automaton("bot", states={"REST": {"initial": True}, "MOVING": {}}, events=list(CMDS),
                transitions=[("REST", "GO", "MOVING"), ("MOVING", "HALT", "REST"),
                             ("REST", "HALT", "REST"), ("MOVING", "GO", "MOVING")])
table = DecisionTable("t", inputs={"state": ("MOVING",), "front": ("n", "f")}, commands=CMDS,
                      rows=[(("MOVING", "n"), "HALT"), (("MOVING", "f"), "-")])
model = Model("bot", automaton=aut, commands=CMDS, tables={"t": table},
              interpretations={"nf": Bands("nf", [("n", 0.1, 0.5), ("f", 0.5, 4.0)],
                                           range=(0.1, 4.0))},
              sensors={"ahead": LogicalSensor("ahead", (0,))},
              wiring={"t": {"front": Feed("ahead")}},
              reactions={"avoid": Reaction("t", ahead={"MOVNG": "frnt"})})

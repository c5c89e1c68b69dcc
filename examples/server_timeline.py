"""Three clients that compete for the server, and the timeline of its decisions.

Each client wakes on the same broadcasts, so their commands often land in one selection
window: the highest priority wins, ties are broken by the seeded generator, and the losers
are told what was executed. Run from the repository root:
`python examples/server_timeline.py` (writes out/server-timeline.png).
"""

from pathlib import Path

from des_robot.core.loader import load_model
from des_robot.core.sensors import ClientKind, ClientSpec
from des_robot.geometry import Pose, load_world
from des_robot.runtime import ClientDef, Simulation
from des_robot.trace.timeline import plot_timeline

ROOT = Path(__file__).resolve().parent.parent


def pusher(command, arg, period, *, on_broadcast):
    """A client that sends ``command`` every ``period`` seconds (and after broadcasts)."""

    def process(ctx):
        while True:
            yield ctx.decide()
            ctx.send(command, arg)
            waits = [ctx.env.timeout(period)]
            if on_broadcast:
                waits.append(ctx.next_broadcast())
            yield ctx.env.any_of(waits)

    return process


model = load_model(ROOT / "models" / "labmate.py")
world = load_world("lab", ROOT / "sim" / "worlds")
spec = ClientSpec
G = ClientKind.GENERAL_CONTROLLER
clients = [
    ClientDef(spec("turner", G, 3), pusher("TURN-LEFT", 10, 1.3, on_broadcast=False)),
    ClientDef(spec("walker", G, 5), pusher("GO-FRWD", 2, 0.9, on_broadcast=True)),
    ClientDef(spec("asker", G, 5), pusher("GET-POSITION", None, 0.9, on_broadcast=True)),
]
sim = Simulation(model, world, Pose(5.0, 6.0, 0.0), clients, seed=3)
sim.run(10.0)
selects = sim.trace.of("select")
print(f"{len(selects)} decisions, {sum(len(s['losers']) for s in selects)} commands cleared")
for s in selects[:6]:
    losers = ", ".join(f"{x['command']} ({x['client']})" for x in s["losers"]) or "-"
    print(f"t={s['t']:.3f}  {s['command']} from {s['client']} (priority {s['priority']}), "
          f"cleared: {losers}")
out = ROOT / "out"
out.mkdir(exist_ok=True)
plot_timeline(sim.trace.records, [out / "server-timeline.png"], t0=0.0, t1=4.0,
              states=list(model.automaton.states), faults=model.fault_states)
print(f"timeline: {out / 'server-timeline.png'}")

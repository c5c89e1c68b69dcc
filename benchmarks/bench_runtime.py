"""Runtime speed: experiment 1 against the wall clock, and the server's cost per message.

Run from the repository root: ``python benchmarks/bench_runtime.py [--repeat 5]``.

(a) Experiment 1 in the lab for 600 simulated seconds, as shipped (1 % sonar noise and
    dropouts; trace kept in memory, no files): simulated seconds per wall second, median
    over the repeats (issue 22's target: >= 2,500x), printed beside the bare SimPy round
    trip of (b) measured in the same process, and the wall time of one simulated second
    in such round trips (a figure that a loaded machine changes less than the factor).
(b) One client sends N commands through a ``Simulation``'s server, one at a time (send, wait
    for the broadcast, send the next), with commands that do not move the robot and the sonar
    slowed so that it never fires; against a bare ``simpy.Store`` put/get loop of N messages
    in the same process, and against a bare round trip through a SimPy server process (the
    same hops: request Store, server process, reply Store). Wall time per message, medians
    over the repeats, and the ratios (issue 22's target: <= 2x the round trip). The
    server's trace keeps nothing there, as the bare loops record nothing; the same run with
    the trace's records kept in memory is printed after it.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import shapely
import simpy

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from des_robot.core.loader import load_model  # noqa: E402
from des_robot.core.sensors import ClientKind, ClientSpec  # noqa: E402
from des_robot.experiments.build import prepare  # noqa: E402
from des_robot.experiments.scenario import load_scenario  # noqa: E402
from des_robot.geometry import Pose, World  # noqa: E402
from des_robot.runtime import ClientDef, Simulation, Timing  # noqa: E402
from des_robot.runtime.options import RunOptions  # noqa: E402
from des_robot.trace import Trace  # noqa: E402


def experiment1_speed(until: float) -> tuple[float, float]:
    """(simulated s per wall s of the run, wall s of prepare) for one run in the lab."""
    sc = load_scenario(ROOT / "sim" / "experiment1.py")
    t0 = time.perf_counter()
    prep = prepare(sc, world="lab")
    t1 = time.perf_counter()
    prep.sim.run(until)
    t2 = time.perf_counter()
    return prep.sim.env.now / (t2 - t1), t1 - t0


def server_per_message(model, n: int, keep: bool = False) -> float:
    """Wall seconds per command sent through the server and answered by a broadcast.

    With ``keep``, the trace keeps its records in memory (as every real run does, in memory
    or in a file); without, nothing records them and the runtime skips building them.
    """
    timing = Timing(v_s=1e-6)  # t_m = 2 y_max / v_s: the ring never completes a firing
    finished: dict[str, simpy.Event] = {}

    def client(ctx):
        for _ in range(n):
            ctx.send("STOP")  # IDLE --STOP--> IDLE: executed, the robot stays put
            yield ctx.next_broadcast()
        finished["event"].succeed()

    spec = ClientSpec("bench", ClientKind.GENERAL_CONTROLLER, 5)
    sim = Simulation(model, World("room", shapely.box(0.0, 0.0, 20.0, 20.0)),
                     Pose(10.0, 10.0, 0.0), [ClientDef(spec, client)], timing=timing,
                     trace=Trace(keep=keep), options=RunOptions(record_scans=False))
    finished["event"] = sim.env.event()
    t0 = time.perf_counter()
    sim.env.run(until=finished["event"])
    elapsed = time.perf_counter() - t0
    assert sim.server.selections == n, sim.server.selections
    return elapsed / n


def store_per_message(n: int) -> float:
    """Wall seconds per message through a bare simpy.Store (put, then get)."""
    env = simpy.Environment()
    store = simpy.Store(env)

    def producer(env):
        for i in range(n):
            yield store.put(i)

    def consumer(env):
        for _ in range(n):
            yield store.get()

    env.process(producer(env))
    env.process(consumer(env))
    t0 = time.perf_counter()
    env.run()
    return (time.perf_counter() - t0) / n


def store_round_trip(n: int) -> float:
    """Wall seconds per request through a bare SimPy server process: the same hops as a
    command and its broadcast (client -> server Store -> server process -> reply Store ->
    client), with no window, latency, selection or trace."""
    env = simpy.Environment()
    requests, replies = simpy.Store(env), simpy.Store(env)

    def server(env):
        while True:
            msg = yield requests.get()
            yield replies.put(msg)

    def client(env):
        for i in range(n):
            yield requests.put(i)
            yield replies.get()

    env.process(server(env))
    done = env.process(client(env))
    t0 = time.perf_counter()
    env.run(until=done)
    return (time.perf_counter() - t0) / n


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--until", type=float, default=600.0)
    parser.add_argument("--messages", type=int, default=20000)
    args = parser.parse_args()

    runs = [experiment1_speed(args.until) for _ in range(args.repeat)]
    speed = statistics.median(s for s, _ in runs)
    setup = statistics.median(p for _, p in runs)
    model = load_model(ROOT / "models" / "labmate.py")
    store_round_trip(200)  # warm up
    trip_a = statistics.median(store_round_trip(args.messages) for _ in range(args.repeat))
    print(f"(a) experiment 1, lab, {args.until:g} simulated s: {speed:,.0f}x real time "
          f"(median of {args.repeat}; runs {', '.join(f'{s:,.0f}x' for s, _ in runs)}; "
          f"prepare {setup * 1e3:.0f} ms) -- target >= 2500x: "
          f"{'met' if speed >= 2500 else 'NOT met'}; beside it, a bare round trip through "
          f"a SimPy server process: {trip_a * 1e6:.2f} us, so a simulated second costs "
          f"{1.0 / (speed * trip_a):,.0f} bare round trips")

    server_per_message(model, 200)  # warm up
    store_per_message(200)
    store_round_trip(200)
    server_t, kept_t, store_t, trip_t = [], [], [], []
    for _ in range(args.repeat):
        server_t.append(server_per_message(model, args.messages))
        kept_t.append(server_per_message(model, args.messages, keep=True))
        store_t.append(store_per_message(args.messages))
        trip_t.append(store_round_trip(args.messages))
    server, kept = statistics.median(server_t), statistics.median(kept_t)
    store, trip = statistics.median(store_t), statistics.median(trip_t)
    ratio, ratio_trip = server / store, server / trip
    print(f"(b) per command, N = {args.messages}: through the server {server * 1e6:.1f} us; "
          f"bare simpy.Store put/get {store * 1e6:.2f} us (ratio {ratio:.1f}x); bare round "
          f"trip through a SimPy server process {trip * 1e6:.2f} us (ratio {ratio_trip:.1f}x) "
          f"(medians of {args.repeat}) -- target <= 2x the round trip: "
          f"{'met' if ratio_trip <= 2 else 'NOT met'}")
    print(f"    with the trace's records kept in memory: {kept * 1e6:.1f} us per command "
          f"(ratio {kept / store:.1f}x against put/get, {kept / trip:.1f}x against the round "
          f"trip)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

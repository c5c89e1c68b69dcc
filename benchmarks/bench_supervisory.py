"""Supervisory control speed: our parallel + supcon against libFAUDES in the same run.

Run from the repository root: ``python benchmarks/bench_supervisory.py [--repeat 5]``.

(a) A random plant of 10,000 states, 10 events (5 controllable), out-degree 4, 20 % marked;
    a 10-state specification defining 9 of the 10 events in every state (the missing one
    controllable). ``parallel`` and ``supcon`` against libFAUDES ``Parallel`` and ``SupCon``
    on the same automata: medians over the repeats, state counts, ratios (target: ours at
    most 2x libFAUDES's time).
(b) The same at 100,000 plant states, once, with the peak memory of our calls (tracemalloc,
    which sees numpy's arrays; target under 2 GB).
(c) N LABMATE plants (events renamed per robot) sharing a doorway under mutual exclusion:
    a robot holds the doorway from its GO-FRWD until it stops, turns, backs off, finishes or
    bumps, and no other robot may GO-FRWD meanwhile (a spec of N+1 states; a GO-FRWD that
    the automaton routes through IDLE already holds it). Composition and synthesis for
    N = 2..7 (6^7 = 279,936 plant states at N = 7), libFAUDES beside ours up to
    ``--faudes-max-n`` (default 6: its SupCon at 7 takes minutes here).
Inputs are built before the clocks start, on both sides.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import statistics
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import des_robot.supervisory as sv  # noqa: E402
from des_robot.analysis.supervisory.arrays import Arrays, build  # noqa: E402
from des_robot.core.automaton import Automaton, Event  # noqa: E402
from des_robot.core.loader import load_model  # noqa: E402

with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
    import faudes


def random_plant(n: int, seed: int) -> Arrays:
    rng = np.random.default_rng(seed)
    events = [Event(f"c{i}") for i in range(5)] + [Event(f"u{i}", controllable=False)
                                                   for i in range(5)]
    ev = np.argsort(rng.random((n, 10)), axis=1)[:, :4].ravel()
    src = np.repeat(np.arange(n), 4)
    dst = rng.integers(0, n, size=4 * n)
    marked = rng.random(n) < 0.2
    return Arrays("plant", events, 0, marked, src, ev, dst)


def random_spec(seed: int) -> Arrays:
    rng = np.random.default_rng(seed + 1)
    events = [Event(f"c{i}") for i in range(5)] + [Event(f"u{i}", controllable=False)
                                                   for i in range(5)]
    src, ev, dst = [], [], []
    for s in range(10):
        missing = int(rng.integers(0, 5))  # one controllable event left out
        for e in range(10):
            if e != missing:
                src.append(s)
                ev.append(e)
                dst.append(int(rng.integers(0, 10)))
    marked = rng.random(10) < 0.5
    marked[0] = True
    return Arrays("spec", events, 0, marked, np.array(src), np.array(ev), np.array(dst))


def to_faudes(a: Arrays) -> faudes.System:
    g = faudes.System()
    g.StateNamesEnabled(False)
    idx = []
    for e in a.events:
        if e.controllable:
            g.InsControllableEvent(e.name)
        else:
            g.InsUncontrollableEvent(e.name)
        idx.append(g.EventIndex(e.name))
    states = [g.InsState() for _ in range(a.n)]
    g.SetInitState(states[a.init])
    for i in np.flatnonzero(a.marked).tolist():
        g.SetMarkedState(states[i])
    for s, e, d in zip(a.src.tolist(), a.ev.tolist(), a.dst.tolist(), strict=True):
        g.SetTransition(states[s], idx[e], states[d])
    return g


def timed(fn, repeat: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def compare(plant: Automaton, spec: Automaton, fplant, fspec, repeat: int, label: str
            ) -> None:
    t_par, par = timed(lambda: sv.parallel(plant, spec), repeat)
    t_sup, sup = timed(lambda: sv.supcon(plant, spec), repeat)
    f_par_t, f_par = timed(lambda: faudes.Parallel(fplant, fspec), repeat)
    f_sup_t, f_sup = timed(lambda: faudes.SupCon(fplant, fspec), repeat)
    n_par, n_sup = par.arrays.n, sup.arrays.n
    print(f"{label}: parallel {n_par} states (libFAUDES {f_par.Size()}), "
          f"supcon {n_sup if not sv.is_empty(sup) else 0} states (libFAUDES {f_sup.Size()})")
    print(f"  parallel  ours {t_par:7.3f} s   libFAUDES {f_par_t:7.3f} s   "
          f"ratio {t_par / f_par_t:5.2f}")
    print(f"  supcon    ours {t_sup:7.3f} s   libFAUDES {f_sup_t:7.3f} s   "
          f"ratio {t_sup / f_sup_t:5.2f}")
    ours, theirs = t_par + t_sup, f_par_t + f_sup_t
    print(f"  together  ours {ours:7.3f} s   libFAUDES {theirs:7.3f} s   "
          f"ratio {ours / theirs:5.2f}  (target <= 2)")


def random_case(n: int, repeat: int, seed: int) -> None:
    pa, ka = random_plant(n, seed), random_spec(seed)
    plant, spec = build(pa), build(ka)
    compare(plant, spec, to_faudes(pa), to_faudes(ka), repeat,
            f"random plant {n} states, seed {seed}, medians of {repeat}")


def peak_memory(n: int, seed: int) -> None:
    plant, spec = build(random_plant(n, seed)), build(random_spec(seed))
    tracemalloc.start()
    t0 = time.perf_counter()
    sup = sv.supcon(plant, spec)
    par = sv.parallel(plant, spec)
    wall = time.perf_counter() - t0
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    print(f"  peak memory of our parallel + supcon at {n} plant states: {peak / 2**20:.0f} MiB "
          f"(target < 2048), {wall:.2f} s under tracemalloc; {par.arrays.n} and "
          f"{sup.arrays.n} states")


def doorway(n_robots: int) -> tuple[list[Automaton], Automaton]:
    labmate = load_model(ROOT / "models" / "labmate.py").automaton
    plants = [sv.rename(labmate, lambda e, i=i: f"{e}.{i}", name=f"labmate{i}")
              for i in range(n_robots)]
    events: list[Event] = []
    for p in plants:
        events += list(p.events.values())
    leave = ("GO-BKWD", "TURN-RIGHT", "TURN-LEFT", "STOP", "DONE", "BUMP")
    states = {"free": {"initial": True, "marked": True},
              **{f"busy{i}": {"marked": True} for i in range(n_robots)}}
    trans = []
    for i in range(n_robots):
        trans.append(("free", f"GO-FRWD.{i}", f"busy{i}"))
        trans.append((f"busy{i}", f"GO-FRWD.{i}", f"busy{i}"))
        trans += [(f"busy{i}", f"{e}.{i}", "free") for e in leave]
        trans += [("free", f"{e}.{i}", "free") for e in labmate.events if e != "GO-FRWD"]
        for j in range(n_robots):
            if j != i:
                trans += [(f"busy{i}", f"{e}.{j}", f"busy{i}") for e in labmate.events
                          if e != "GO-FRWD"]
    spec = Automaton("doorway", states=states, events=events, transitions=trans)
    return plants, spec


def doorway_case(n_robots: int, faudes_max: int) -> None:
    plants, spec = doorway(n_robots)
    t0 = time.perf_counter()
    robots = sv.parallel(*plants, name="robots")
    t_par = time.perf_counter() - t0
    t0 = time.perf_counter()
    sup = sv.supcon(robots, spec)
    t_sup = time.perf_counter() - t0
    line = (f"doorway N={n_robots}: plants {robots.arrays.n} states "
            f"{robots.arrays.src.size} transitions in {t_par:.2f} s; supervisor "
            f"{sup.arrays.n} states in {t_sup:.2f} s")
    if n_robots <= faudes_max:
        fp = [to_faudes(p.arrays if hasattr(p, "arrays") else p) for p in plants]
        fs = _faudes_generic(spec)
        t0 = time.perf_counter()
        g = fp[0]
        for p in fp[1:]:
            g = faudes.Parallel(g, p)
        f_par = time.perf_counter() - t0
        h = faudes.System()
        h.Assign(g)
        for e in spec.events.values():
            if e.controllable:
                h.SetControllable(e.name)
        t0 = time.perf_counter()
        f_sup = faudes.SupCon(h, fs)
        f_sup_t = time.perf_counter() - t0
        line += (f"; libFAUDES {g.Size()} states in {f_par:.2f} s, supervisor {f_sup.Size()} "
                 f"in {f_sup_t:.2f} s; ratio {(t_par + t_sup) / (f_par + f_sup_t):.2f}")
    print(line)


def _faudes_generic(a: Automaton) -> faudes.System:
    from des_robot.analysis.supervisory.arrays import arrays_of

    return to_faudes(arrays_of(a))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--big", type=int, default=100_000, help="plant states of part (b)")
    ap.add_argument("--doorway-max-n", type=int, default=7)
    ap.add_argument("--faudes-max-n", type=int, default=6)
    ap.add_argument("--only", choices=("random", "doorway"), default=None)
    args = ap.parse_args()
    if args.only != "doorway":
        random_case(10_000, args.repeat, args.seed)
        random_case(args.big, 1, args.seed)
        peak_memory(args.big, args.seed)
    if args.only == "random":
        return
    for n in range(2, args.doorway_max_n + 1):
        doorway_case(n, args.faudes_max_n)


if __name__ == "__main__":
    main()

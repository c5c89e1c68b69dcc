"""How the timing study's schemes read transducers: one I/O parameter for both, firing order."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import simpy

from des_robot.cli.timing_vary import parse_vary
from des_robot.studies.timing.grid import Grid
from des_robot.studies.timing.runner import RunSpec, run
from des_robot.studies.timing.sensing import (
    SensorCosts,
    firing_order,
    io_channel,
    read_serially,
    ring_layout,
)

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = str(ROOT / "sim" / "timing.py")
READ = 0.002


class _Bus:
    """A ring whose reading of transducer j at time t is 100 t + j (to see when it was read)."""

    def __init__(self, env: simpy.Environment, n: int) -> None:
        self.env, self.n = env, n

    def current(self) -> np.ndarray:
        return 100.0 * self.env.now + np.arange(self.n)


def _passes(io: str, readers: list[tuple[int, ...]], n: int = 24
            ) -> tuple[list[float], list[np.ndarray]]:
    """Start one reading pass per reader at t = 0; return when each ended and what it read."""
    env = simpy.Environment()
    ctx = SimpleNamespace(env=env, bus=_Bus(env, n))
    ends: list[float] = [0.0] * len(readers)
    values: list[np.ndarray] = [np.empty(0)] * len(readers)

    def reader(i: int, indices: tuple[int, ...]):
        values[i] = yield from read_serially(ctx, indices, READ, io)  # type: ignore[arg-type]
        ends[i] = env.now

    for i, ix in enumerate(readers):
        env.process(reader(i, ix))
    env.run()
    return ends, values


def test_serial_io_is_one_link_for_every_reader_of_the_run():
    _, sides = ring_layout(24)
    ends, values = _passes("serial", list(sides))
    # four logical sensors of 6 share the one link: their passes follow one another
    assert sorted(ends) == pytest.approx([6 * READ, 12 * READ, 18 * READ, 24 * READ])
    # the last one ends when a central controller reading all 24 on the link would
    central, _ = _passes("serial", [tuple(range(24))])
    assert max(ends) == pytest.approx(central[0])
    # each transducer is read when its own read completes, one read time after the previous
    first = int(np.argmin(ends))
    times = [(values[first][j] - j) / 100.0 for j in sides[first]]
    assert times == pytest.approx([READ * (i + 1) for i in range(6)])


def test_parallel_io_reads_any_number_of_transducers_in_one_read_time():
    _, sides = ring_layout(24)
    ends, _ = _passes("parallel", list(sides))
    assert ends == pytest.approx([READ] * 4)
    central, values = _passes("parallel", [tuple(range(24))])
    assert central == pytest.approx([READ])
    assert values[0] == pytest.approx(100.0 * READ + np.arange(24))


def test_the_link_is_one_per_simulation():
    a, b = simpy.Environment(), simpy.Environment()
    assert io_channel(a) is io_channel(a)
    assert io_channel(a) is not io_channel(b)
    assert io_channel(a).capacity == 1


def test_both_schemes_read_in_the_rings_firing_order():
    groups = [tuple(range(g, 24, 4)) for g in (2, 0, 3, 1)]  # a schedule firing 2, 0, 3, 1
    assert firing_order(range(8), groups) == (2, 6, 0, 4, 3, 7, 1, 5)
    _, sides = ring_layout(24)
    whole = firing_order(range(24), groups)
    for side in sides:  # a side's order is the ring's order restricted to the side
        assert firing_order(side, groups) == tuple(j for j in whole if j in side)


def test_io_is_checked_and_varied_for_both_schemes_alike():
    with pytest.raises(ValueError, match=r"io 'usb' must be one of \['serial', 'parallel'\]"):
        SensorCosts(io="usb")
    with pytest.raises(ValueError, match=r"--vary io: I/O mode 'usb' must be one of"):
        parse_vary(["io=serial,usb"], schemes=["centralized"])
    axes = parse_vary(["io=serial,parallel", "scheme=centralized,distributed",
                       "sensors=8", "processors=1"], schemes=["centralized", "distributed"])
    specs = Grid(Path(SCENARIO), axes, 1, 10.0).specs()
    assert sorted((s.io, s.scheme) for s in specs) == [
        ("parallel", "centralized"), ("parallel", "distributed"),
        ("serial", "centralized"), ("serial", "distributed")]
    assert len({s.key("timing") for s in specs}) == 4
    # unvaried, the key is the one it was before the I/O parameter existed
    assert "io" not in RunSpec(SCENARIO, "centralized", 8, 1, 0, 10.0).params()


def test_the_central_controllers_pass_reads_all_n_in_one_read_time_with_parallel_io():
    # with parallel I/O the serial read N r leaves the central controller's cycle
    serial = run(RunSpec(SCENARIO, "centralized", 48, 1, 0, 30.0, io="serial"))
    parallel = run(RunSpec(SCENARIO, "centralized", 48, 1, 0, 30.0, io="parallel"))
    gap = serial["response_time"]["p50"] - parallel["response_time"]["p50"]
    assert gap == pytest.approx(47 * READ, abs=0.005)
    assert serial["costs"]["io"] == "serial"
    assert parallel["costs"]["io"] == "parallel"

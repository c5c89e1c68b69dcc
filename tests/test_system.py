"""The whole run's wiring (Simulation): the trace file, client failures, the sonar cycle and
its noise."""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers import client, sends, simulate

from des_robot.errors import SimulationError
from des_robot.geometry import load_world
from des_robot.runtime import Simulation, Timing
from des_robot.trace import Trace, read_trace

ROOT = Path(__file__).resolve().parent.parent


def test_a_simulation_streams_its_trace_to_the_file(tmp_path, labmate):
    tr = Trace(tmp_path / "trace.jsonl")
    sim = simulate(labmate, [client("a", 5, sends([(0.5, "GET-POSITION", None)]))], trace=tr)
    assert list(read_trace(tmp_path / "trace.jsonl")) == sim.trace.records
    assert sim.trace.records[0]["kind"] == "start"
    assert sim.trace.records[-1]["kind"] == "end"


def test_the_simulation_error_carries_the_failure_time(labmate):
    def boom(ctx):
        yield ctx.env.timeout(1.25)
        raise RuntimeError("boom")

    with pytest.raises(SimulationError, match=r"client 'b' raised RuntimeError: boom \(.*"
                                              r"test_system\.py:\d+\)"):
        simulate(labmate, [client("b", 5, boom)])


def test_the_simulation_error_t_is_the_time_of_the_failure(labmate):
    def boom(ctx):
        yield ctx.env.timeout(1.25)
        raise RuntimeError("boom")

    with pytest.raises(SimulationError) as info:
        simulate(labmate, [client("b", 5, boom)])
    assert info.value.t == pytest.approx(1.25)


def test_a_slow_sonar_cycle_still_gets_the_poses_of_its_firings(labmate):
    timing = Timing(v_s=100.0, n_groups=12)  # 12 firings of 2 * 10.7 / 100 s: 2.568 s a scan

    def stopper(ctx):
        while True:
            yield ctx.env.timeout(0.5)
            ctx.send("STOP")  # a new (resting) segment every half second

    sim = simulate(labmate, [client("stopper", 5, stopper)], timing=timing, until=10.0)
    assert sim.bus.scans == 3


def test_sonar_noise_is_seeded_and_changes_readings(labmate):
    from des_robot.geometry import Dropout, ProportionalGaussian

    world = load_world("hallway", ROOT / "sim" / "worlds")

    def run(noise, seed):
        sim = Simulation(labmate, world, world.pose("start"), [], seed=seed, noise=noise)
        sim.run(5.0)
        return [r["ranges"] for r in sim.trace.of("scan")]

    clean = run((), 0)
    noisy = run((ProportionalGaussian(0.05), Dropout(0.2)), 0)
    assert len(clean) == len(noisy) == 20
    assert noisy != clean
    assert noisy == run((ProportionalGaussian(0.05), Dropout(0.2)), 0)
    assert noisy != run((ProportionalGaussian(0.05), Dropout(0.2)), 1)
    # dropouts read the maximum range
    assert any(10.7 in scan for scan in noisy)
    assert not any(10.7 in scan for scan in clean)
    with pytest.raises(TypeError, match="has no apply"):
        Simulation(labmate, world, world.pose("start"), [], noise=[object()])

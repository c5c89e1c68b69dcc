"""The whole run's wiring (Simulation): the trace file, client failures, the sonar cycle and
its noise."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from helpers import client, sends, simulate

from des_robot.errors import SimulationError
from des_robot.geometry import load_world
from des_robot.runtime import Simulation, Timing
from des_robot.runtime.options import RunOptions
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
        sim = Simulation(labmate, world, world.pose("start"), [], seed=seed,
                         options=RunOptions(noise=noise))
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
    with pytest.raises(ValueError, match="has no apply"):
        RunOptions(noise=[object()])


def test_elementwise_noise_reads_only_the_group_and_agrees_with_the_full_scan(labmate):
    # a wrapper without ``elementwise`` takes the full-scan path: the same draws on the same
    # ideal readings, so the same noisy readings (to the kernels' agreement, about 1e-14 m)
    from des_robot.geometry import Dropout, ProportionalGaussian

    class Full:
        def __init__(self, inner):
            self.inner = inner

        def apply(self, readings, scan, ring, rng):
            return self.inner.apply(readings, scan, ring, rng)

    world = load_world("hallway", ROOT / "sim" / "worlds")
    models = (ProportionalGaussian(0.02), Dropout(0.1))

    def run(noise):
        sim = Simulation(labmate, world, world.pose("start"), [], seed=3,
                         options=RunOptions(noise=noise))
        sim.run(5.0)
        return np.array([r["ranges"] for r in sim.trace.of("scan")])

    light, full = run(models), run(tuple(Full(m) for m in models))
    assert np.allclose(light, full, atol=1e-9)
    assert (light == 10.7).any()


# -- the stuck watcher --------------------------------------------------------------------------

def test_a_robot_that_stays_in_a_small_box_is_recorded_stuck_once(labmate):
    from des_robot.runtime.system import StuckRule
    from des_robot.trace.summary import stuck_episodes, summarize

    def shuttle(ctx):  # back and forth by half a metre: a limit cycle that covers distance
        while True:
            for cmd in ("GO-FRWD", "GO-BKWD"):
                msg = ctx.send(cmd, 20)
                yield from ctx.outcome(msg)
                yield ctx.env.timeout(2.0)

    rule = StuckRule(window=10.0, diagonal=2.0, after=5.0, sample=0.5)
    sim = simulate(labmate, [client("shuttle", 5, shuttle)], until=40.0, stuck=rule)
    (rec,) = sim.trace.of("stuck")
    assert rec["t"] == pytest.approx(15.0)  # after + window: the first moment it can tell
    assert rec["since"] == pytest.approx(5.0)
    assert 0.4 < rec["diagonal"] < 2.0
    summary = summarize(sim.trace.records, fault_states=labmate.fault_states)
    assert summary["distance"] > 5.0  # the distance alone would not show it
    assert summary["stuck"] == 1
    assert stuck_episodes(sim.trace.records) == [(pytest.approx(5.0), pytest.approx(40.0))]


def test_a_travelling_robot_is_not_stuck_and_leaving_the_box_is_recorded(labmate):
    from des_robot.runtime.system import StuckRule

    rule = StuckRule(window=10.0, diagonal=2.0, after=0.0, sample=0.5)
    # at rest for 12 s (stuck at 10.5 s), then 0.3 m/s: 2 m from the resting point ~6.7 s later
    sim = simulate(labmate, [client("a", 5, sends([(12.0, "GO-FRWD", 0)]))], until=28.0,
                   stuck=rule)
    (stuck,) = sim.trace.of("stuck")
    (unstuck,) = sim.trace.of("unstuck")
    assert stuck["t"] == pytest.approx(10.5)  # samples from 0.5 s: a full window at 10.5 s
    assert 18.0 < unstuck["t"] < 19.5
    sim = simulate(labmate, [client("a", 5, sends([(0.0, "GO-FRWD", 0)]))], until=28.0,
                   stuck=rule)
    assert sim.trace.of("stuck") == []
    assert simulate(labmate, [], until=5.0, stuck=None).trace.of("stuck") == []

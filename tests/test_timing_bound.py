"""The analytic worst-case reaction bound: its terms, and that no simulated reaction exceeds it."""

from __future__ import annotations

import dataclasses
import itertools
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pytest

from des_robot.runtime import Timing
from des_robot.studies.timing.bound import cpu_wait, reaction_bound
from des_robot.studies.timing.runner import RunSpec, run
from des_robot.studies.timing.sensing import SensorCosts

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = str(ROOT / "sim" / "timing.py")
COSTS = SensorCosts(read=0.002, interpret=0.003)
Y_MAX = 10.7


PARALLEL = SensorCosts(read=0.002, interpret=0.003, io="parallel")


def bound(scheme: str, n: int, k: int, costs: SensorCosts = COSTS, **timing: float) -> float:
    return reaction_bound(scheme, n, Timing(processors=k, **timing), costs, y_max=Y_MAX).total


def test_the_terms_add_up_and_name_the_sonar_cycle():
    b = reaction_bound("distributed", 24, Timing(processors=2), COSTS, y_max=Y_MAX)
    assert b.total == pytest.approx(sum(b.terms.values()))
    assert b.terms["firing"] == pytest.approx(4 * 2 * Y_MAX / 343.0)
    assert b.as_dict()["scheme"] == "distributed"


def test_the_centralized_bound_grows_with_the_serial_work_on_all_n_sensors():
    # two passes over all N (the one under way and the one that sees the obstacle)
    step = bound("centralized", 28, 1) - bound("centralized", 24, 1)
    assert step == pytest.approx(4 * 2 * COSTS.per_sensor)
    assert bound("centralized", 48, 1) == bound("centralized", 48, 4) == \
        bound("centralized", 48, 0)  # one process: more processors change nothing


def test_the_centralized_bound_reads_the_ring_in_one_read_time_with_parallel_io():
    step = bound("centralized", 28, 1, PARALLEL) - bound("centralized", 24, 1, PARALLEL)
    assert step == pytest.approx(4 * 2 * PARALLEL.interpret)


def test_the_distributed_bound_grows_with_n_over_4_and_shrinks_with_processors():
    # serial I/O: a logical sensor's pass may wait for the three others' reads on the link,
    # so each of the two passes reads as long as the whole ring: 4 r + i per 4 transducers
    step = bound("distributed", 28, 0) - bound("distributed", 24, 0)
    assert step == pytest.approx(2 * (4 * COSTS.read + COSTS.interpret))
    # parallel I/O: only the interpretation of one more transducer per pass
    step = bound("distributed", 28, 0, PARALLEL) - bound("distributed", 24, 0, PARALLEL)
    assert step == pytest.approx(2 * PARALLEL.interpret)
    ks = [bound("distributed", 48, k) for k in (1, 2, 4, 6)]
    assert ks == sorted(ks, reverse=True)
    assert ks[-1] == bound("distributed", 48, 0)  # six processes on six processors: no wait


def test_cpu_wait_first_come_first_served():
    assert cpu_wait(6, 1, 0.1) == pytest.approx(0.5)
    assert cpu_wait(6, 4, 0.1) == pytest.approx(0.1)
    assert cpu_wait(6, 6, 0.1) == 0.0
    assert cpu_wait(1, 1, 5.0) == 0.0


def test_an_unknown_scheme_has_no_bound():
    with pytest.raises(ValueError, match=r"bounded scheme 'mixed' must be one of"):
        reaction_bound("mixed", 24, Timing(), COSTS, y_max=Y_MAX)


def _check(specs: list[RunSpec]) -> dict[str, int]:
    answered = {"centralized": 0, "distributed": 0}
    with ProcessPoolExecutor(2) as ex:
        for spec, r in zip(specs, ex.map(run, specs), strict=True):
            rl, b = r["reaction_latency"], r["bound"]["total"]
            assert rl["max_exposure"] <= b, (spec, rl["worst"], r["bound"])
            if rl["n"]:
                assert rl["max"] <= b
            answered[spec.scheme] += rl["n"]
    return answered


@pytest.mark.slow  # 192 runs of the timing study (about 20 s on two cores)
def test_no_simulated_reaction_exceeds_the_bound():
    specs = [RunSpec(SCENARIO, scheme, n, k, seed, 90.0, world=world, io=io)
             for scheme, world, n, k, seed, io in itertools.product(
                 ("centralized", "distributed"), ("lab", "hallway"), (8, 24, 48), (1, 4),
                 (0, 1), ("serial", "parallel"))]
    answered = _check(specs)
    assert min(answered.values()) > 100  # the test is not vacuous


@pytest.mark.slow
def test_no_simulated_reaction_exceeds_the_bound_in_long_runs():
    specs = [RunSpec(SCENARIO, scheme, n, k, seed, 300.0, world=world)
             for scheme, world, n, k, seed in itertools.product(
                 ("centralized", "distributed"), ("lab", "hallway"), (4, 8, 12, 24, 48),
                 (0, 1, 2, 4), range(4))]
    specs += [dataclasses.replace(s, io="parallel") for s in specs]
    _check(specs)

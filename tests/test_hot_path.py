"""The hot path's shortcuts give what the plain implementations give (issue 22, item 1).

Each shortcut of the single robot's per-scan path is compared with the plain computation it
stands for, on the LABMATE, the AGV and the Scout: the decision tables' precomputed answers
(``DecisionTable.answer``/``row_for``/``lookup``/``decide``) against a first-match scan of the
rows, the logical sensors' plain-float minimum against numpy's, and the client context's
batched ``events`` against one ``event`` per sensor.
"""

from __future__ import annotations

import itertools
import random
from pathlib import Path

import numpy as np
import pytest
import simpy

from des_robot.core.interpretation import Bands
from des_robot.core.loader import load_model
from des_robot.core.sensors import ClientKind, ClientSpec, LogicalSensor
from des_robot.core.table import NoCommand, OneOf
from des_robot.runtime.context import ClientContext, SensorBus
from des_robot.trace.records import Trace

ROOT = Path(__file__).resolve().parent.parent
MODELS = ["labmate", "agv", "scout"]


@pytest.fixture(scope="module", params=MODELS)
def model(request):
    return load_model(ROOT / "models" / f"{request.param}.py")


def _plain_row(table, combo):
    """The first row matching ``combo``, scanning the rows (no index)."""
    return next((i for i, row in enumerate(table.rows) if row.matches(combo)), None)


def test_table_answers_match_a_scan_of_the_rows(model):
    assert model.tables
    for table in model.tables.values():
        combos = list(itertools.product(*(table.domains[c] for c in table.columns)))
        assert combos
        for combo in combos:
            values = dict(zip(table.columns, combo, strict=True))
            want = _plain_row(table, combo)
            assert table.row_for(values) == want
            if want is None:
                with pytest.raises(LookupError, match="no row covers"):
                    table.answer(values)
                continue
            out = table.rows[want].output
            assert table.answer(values) == (want, out)
            assert table.lookup(values) is out
            # decide draws exactly as resolving the looked-up output does
            a, b = random.Random(5), random.Random(5)
            got = table.decide(values, rng=a)
            if isinstance(out, NoCommand):
                assert got is None
            elif isinstance(out, OneOf):
                assert got == out.options[b.randrange(len(out.options))]
            else:
                assert got is out
            assert a.getstate() == b.getstate()


def test_table_still_names_bad_input(model):
    for table in model.tables.values():
        good = {c: table.domains[c][0] for c in table.columns}
        col = table.columns[-1]
        with pytest.raises(ValueError, match=f"{col}='nope' is outside the domain"):
            table.row_for({**good, col: "nope"})
        with pytest.raises(ValueError, match="missing input values"):
            table.lookup({k: v for k, v in good.items() if k != col})
        with pytest.raises(ValueError, match="outside the domain"):
            table.answer({**good, col: ["unhashable"]})


def _rings(n, rng):
    yield np.full(n, 3.0)
    for _ in range(200):
        yield rng.uniform(0.0, 11.0, n)
    ring = rng.uniform(0.0, 11.0, n)
    ring[rng.integers(n)] = np.nan
    yield ring
    ring = rng.uniform(0.0, 11.0, n)
    ring[0], ring[-1] = np.inf, -np.inf
    yield ring
    yield np.zeros(n)


def test_logical_sensor_min_matches_numpy(model):
    rng = np.random.default_rng(11)
    n = 1 + max(i for s in model.sensors.values() for i in s.sensors)
    for ring in _rings(n, rng):
        for sensor in model.sensors.values():
            got = sensor.read(ring)
            want = float(np.asarray(ring, dtype=float)[list(sensor.sensors)].min())
            assert type(got) is float
            assert got == want or (np.isnan(got) and np.isnan(want)), (sensor.name, ring)
            # lists and int arrays take numpy's path and agree too
            assert sensor.read(ring.tolist()) == got or np.isnan(got)
    ints = np.arange(n, 0, -1)
    for sensor in model.sensors.values():
        assert sensor.read(ints) == float(ints[list(sensor.sensors)].min())


def test_other_fusions_and_negative_indices_unchanged():
    ring = np.array([0.5, 2.0, 4.0, 1.0])
    assert LogicalSensor("m", (0, 1, 2), fusion="mean").read(ring) == pytest.approx(6.5 / 3)
    assert LogicalSensor("w", (-1, 1)).read(ring) == 1.0
    with pytest.raises(IndexError):
        LogicalSensor("x", (9,)).read(ring)


def _context(model, env, n, name="ca"):
    """A client context on a bus whose readings the test sets (a firing carries its ring)."""
    def compute(ready, values):
        for ring, group in ready:
            values[list(group)] = ring[list(group)]

    bus = SensorBus(env, n, 5.0, compute)
    ctx = ClientContext(env, ClientSpec(name, ClientKind.COMMANDING_SENSOR, 1), model, bus,
                        None, seed=0, trace=Trace(), seq=itertools.count().__next__,
                        decision_time=0.1)
    return ctx, bus


def test_context_events_match_one_event_per_sensor(model):
    """``ClientContext.events`` (one ring fetch for all) against ``event`` per sensor, with
    the hysteresis state carried from reading to reading."""
    n = 1 + max(i for s in model.sensors.values() for i in s.sensors)
    env = simpy.Environment()
    batched, bus_a = _context(model, env, n, "a")
    single, bus_b = _context(model, env, n, "b")
    inputs = {f"in{i}": name for i, name in enumerate(model.sensors)}
    rng = np.random.default_rng(3)
    seen = set()
    for ring in _rings(n, rng):
        if np.isnan(ring).any():
            continue
        for bus in (bus_a, bus_b):
            bus.fire(ring, range(n), 0.0)
        got = batched.events(inputs)
        assert got == {k: single.event(s) for k, s in inputs.items()}
        seen.update(got.values())
    assert len(seen) >= 2  # the rings reach more than one band


def test_band_trackers_agree_across_paths(model):
    """Feeding a tracker the fast-path minimum gives the labels the numpy minimum gives."""
    rng = np.random.default_rng(7)
    n = 1 + max(i for s in model.sensors.values() for i in s.sensors)
    interp = model.sensor_interpretations()
    for name, sensor in model.sensors.items():
        bands = interp.get(name) if isinstance(interp, dict) else interp
        if not isinstance(bands, Bands):
            continue
        fast, slow = bands.tracker(), bands.tracker()
        for ring in _rings(n, rng):
            if np.isnan(ring).any() or np.isinf(ring).any():
                continue
            want = float(ring[list(sensor.sensors)].min())
            assert fast.update(sensor.read(ring)) == slow.update(want)


def test_a_scan_nobody_took_schedules_nothing_and_a_taken_one_fires():
    env = simpy.Environment()
    bus = SensorBus(env, 4, 5.0, lambda ready, values: None)
    bus.publish()  # nobody asked: no event scheduled
    assert env.peek() == float("inf")
    assert bus.scans == 1
    held = bus.next_scan()
    assert not held.triggered
    bus.publish()  # the holder is woken with the scan's count
    assert held.triggered
    assert held.value == 2
    late = bus.next_scan()
    assert late is not held
    bus.publish()
    assert late.value == 3


def test_a_broadcast_nobody_took_schedules_nothing_and_a_taken_one_fires(model):
    from des_robot.core.commands import Command
    from des_robot.runtime.messages import broadcast

    env = simpy.Environment()
    ctx, _ = _context(model, env, 4)
    state = model.rest_state
    ctx.deliver(broadcast(Command("X"), "other", state, 0.0))
    assert env.peek() == float("inf")
    assert ctx.last_broadcast is not None
    held = ctx.next_broadcast()
    msg = broadcast(Command("Y"), "other", state, 1.0)
    ctx.deliver(msg)
    assert held.triggered
    assert held.value is msg
    assert ctx.next_broadcast() is not held

"""Sensor events in the plant (issue 23): a logical sensor's band changes are uncontrollable
events of the discrete-event model, a supervisor synthesised on them is enforced by the server.

* the events emitted equal the model's own band reading (its interpretation, with its
  hysteresis) at every echo of the ring, at the echo's instant;
* with ``hold-stop`` (no forward motion while the front reads close) no forward command is
  executed while the front is close; without it, experiment 1 does so on the same seed;
* the same on the warehouse AGV, whose sensors, bands and commands have other names.
"""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path

import pytest

import des_robot.supervisory as sv
from des_robot.analysis.supervisory.sensed import (
    SensorEvents,
    no_motion_while,
    sensor_events,
)
from des_robot.core.loader import load_file, load_model
from des_robot.errors import DeclarationError
from des_robot.experiments.build import prepare
from des_robot.experiments.scenario import Scenario, load_scenario
from des_robot.runtime.sensed import SensorEventSource

ROOT = Path(__file__).resolve().parent.parent
HOLD = load_file(ROOT / "sim" / "hold_stop.py")
HOLD_STOP = load_scenario(ROOT / "sim" / "hold_stop.py")


def _watch(sim, sensor: str, action: str):
    """Record, beside the run, the model's own band of ``sensor`` at every echo and every
    step of ``action``'s commands: ``(changes, steps)``, each ``(t, label)``."""
    model = sim.model
    bands = model.reading_bands(sensor)
    logical = model.sensors[sensor]
    tracker = bands.tracker()
    tracker.label = bands.classify(bands.range[1])
    changes: list[tuple[float, str]] = []
    steps: list[tuple[float, str]] = []
    commands = {c for c, a in model.robot.bindings.items() if a == action}

    def on_echo(_event=None):
        before = tracker.label
        if tracker.update(logical.read(sim.bus.current())) != before:
            changes.append((round(sim.env.now, 9), tracker.label))  # as the trace writes t

    def on_step(event):
        if event in commands:
            steps.append((sim.env.now, tracker.label))

    sim.plant.echo_observers.append(on_echo)  # after the run's own source, at each echo
    sim.controller.event_observers.append(on_step)
    return changes, steps


def _run(sc: Scenario, seed: int, until: float, sensor: str, action: str, *, follow=None):
    prep = prepare(sc, seed=seed)
    sim = prep.sim
    if follow is not None:  # sensor records without a supervisor: the ablation's view
        src = SensorEventSource(sim.env, sim.bus, sim.model.sensors, [follow], sim.trace,
                                lambda _e: None)
        sim.plant.echo_observers.append(src.on_echo)
    changes, steps = _watch(sim, sensor, action)
    sim.run(until)
    return sim, changes, steps


@pytest.fixture(scope="module")
def supervised():
    sc = dataclasses.replace(HOLD_STOP, until=120.0)
    return _run(sc, 0, 120.0, "LS-FRWD", "forward")


def test_events_equal_the_models_band_reading_at_each_echo(supervised):
    sim, changes, _ = supervised
    recs = [r for r in sim.trace.records if r["kind"] == "sensor"]
    assert len(recs) >= 2, "the front never changed band: nothing was tested"
    assert [(r["t"], r["band"]) for r in recs] == changes
    assert all(r["event"] == f"LS-FRWD-{r['band']}" for r in recs)
    bands = sim.model.reading_bands("LS-FRWD")
    t_m = sim.schedule.t_m
    for r in recs:
        assert abs(r["t"] / t_m - round(r["t"] / t_m)) < 1e-6  # at an echo's instant
        # the reading is in (or within the hysteresis of) the band it entered
        assert bands.classify(r["reading"]) == r["band"]
    # the bands alternate, starting from the sensor automaton's initial state
    labels = [HOLD.HOLD_STOP.sensors[0].initial] + [r["band"] for r in recs]
    assert all(a != b for a, b in itertools.pairwise(labels))


def test_supervisor_is_enforced_no_forward_while_front_close(supervised):
    sim, _, steps = supervised
    assert steps, "no forward command was executed at all"
    assert [s for s in steps if s[1] == "c"] == []
    disabled = [r for r in sim.trace.records if r["kind"] == "disabled"]
    assert disabled
    assert all(r["supervisor"] == "hold-stop" for r in disabled)
    assert all(r["command"] == "GO-FRWD" for r in disabled)
    assert all(r["state"].split("|")[1] == "c" for r in disabled)
    assert not [r for r in sim.trace.records if r["kind"] == "unsupervised"]


def test_without_the_supervisor_forward_runs_while_front_close():
    """The ablation: experiment 1 itself, same seed, executes GO-FRWD with the front close."""
    sc = dataclasses.replace(HOLD.EXPERIMENT1, until=120.0)
    follow = HOLD.HOLD_STOP.sensors[0]
    sim, changes, steps = _run(sc, 0, 120.0, "LS-FRWD", "forward", follow=follow)
    recs = [(r["t"], r["band"]) for r in sim.trace.records if r["kind"] == "sensor"]
    assert recs == changes
    assert [s for s in steps if s[1] == "c"], "experiment 1 never drove with the front close"
    assert not [r for r in sim.trace.records if r["kind"] == "disabled"]


def test_supervisor_checks_pass_and_disable_only_while_close():
    sup = HOLD.HOLD_STOP
    assert [c.name for c in sup.checks()][:3] == ["nonempty", "controllable for the plant",
                                                  "nonblocking"]
    assert all(c.run().passed for c in sup.checks())
    for state in sup.automaton.states:
        front = state.split("|")[1]
        assert ("GO-FRWD" in sup.disabled(state)) == (front == "c" and
                                                      "GO-FRWD" in sup.plant.enabled(
                                                          "|".join(state.split("|")[:2])))
    # the sensor events are uncontrollable: never disabled
    assert all(not sup.plant.events[e].controllable for e in sup.sensors[0].events)
    assert bool(sv.is_controllable(sup.plant, sup.automaton))


def test_the_agv_unlike_the_labmate():
    """The AGV's front fan reads ``stop``/``go`` and drives ``AHEAD``: no LABMATE names."""
    agv = load_model(ROOT / "models" / "agv.py")
    hold = no_motion_while(agv, "agv-hold", {"LS-FAN": "forward"})
    assert hold.sensors[0].events == ("LS-FAN-stop", "LS-FAN-go")
    ahead = agv.robot.command_for("forward")
    assert any(ahead in hold.disabled(s) for s in hold.automaton.states)
    sc = dataclasses.replace(load_scenario(ROOT / "sim" / "agv.py"), supervisors=[hold],
                             until=120.0)
    sim, changes, steps = _run(sc, 0, 120.0, "LS-FAN", "forward")
    recs = [(r["t"], r["band"]) for r in sim.trace.records if r["kind"] == "sensor"]
    assert recs
    assert recs == changes
    assert steps
    assert not [s for s in steps if s[1] == "stop"]
    assert [r for r in sim.trace.records if r["kind"] == "disabled"]


def test_declaration_errors_name_every_problem():
    labmate = HOLD.LABMATE
    with pytest.raises(DeclarationError) as err:
        no_motion_while(labmate, "bad", {"LS-UP": "forward", "LS-FRWD": "fly"}, band="x")
    text = str(err.value)
    assert "'LS-UP' must be one of" in text
    assert "no command to action 'fly'" in text
    assert "band 'x' must be one of" in text
    with pytest.raises(DeclarationError, match="must be one of"):
        sensor_events(labmate, "LS-NOWHERE")
    with pytest.raises(DeclarationError, match="initial band"):
        SensorEvents("LS-FRWD", labmate.reading_bands("LS-FRWD"), initial="q")


def test_a_scenario_refuses_what_is_not_a_supervisor():
    with pytest.raises(DeclarationError, match="supervisor names or Supervisor objects"):
        dataclasses.replace(HOLD_STOP, supervisors=[42])


def test_experiment1_emits_no_sensor_events():
    """No supervisor with sensor events: nothing is scheduled at the echoes."""
    prep = prepare(dataclasses.replace(HOLD.EXPERIMENT1, until=5.0), seed=0)
    assert prep.sim.sensor_events is None
    assert prep.sim.plant.echo_observers == []

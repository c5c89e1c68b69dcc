"""The timing parameters: what they refuse, and that a refused one never reaches a run."""

from __future__ import annotations

import math

import pytest
from helpers import CENTRE, ROOM

from des_robot.runtime import Simulation, Timing


@pytest.mark.parametrize("name", ["message_latency", "server_window", "server_latency",
                                  "decision_time", "stop_time", "start_time", "v_s", "v_r",
                                  "w_r"])
@pytest.mark.parametrize("value", [-1.0, -1e-6, math.inf, math.nan])
def test_timing_refuses_negative_or_non_finite_values_naming_the_parameter(name, value):
    with pytest.raises(ValueError, match=rf"must be finite numbers >= 0: \['{name}'\]"):
        Timing(**{name: value})
    with pytest.raises(ValueError, match=rf"\['{name}'\]"):
        Timing().with_(**{name: value})


@pytest.mark.parametrize("name", ["v_s", "v_r", "w_r", "navigator_period", "n_groups"])
def test_timing_refuses_zero_speeds_naming_the_parameter(name):
    with pytest.raises(ValueError, match=rf"must be > 0.*\['{name}'\]"):
        Timing(**{name: 0})


def test_timing_refuses_unknown_parameters():
    with pytest.raises(ValueError, match=r"unknown timing parameters \['latency'\]"):
        Timing().with_(latency=0.1)


def test_a_negative_latency_never_reaches_a_simulation(labmate):
    with pytest.raises(ValueError, match="message_latency"):
        Simulation(labmate, ROOM, CENTRE, [], timing=Timing(message_latency=-0.001))


def test_timing_refuses_booleans_for_numbers():
    with pytest.raises(ValueError, match=r"\['processors'\]"):
        Timing(processors=True)

import random

import numpy as np
import pytest

from des_robot import (
    ANY,
    Bands,
    ClientKind,
    ClientSpec,
    Command,
    ControllingSensor,
    DecisionTable,
    DumbSensor,
    IntelligentSensor,
    LogicalSensor,
)

BANDS = Bands("d", [("c", 0.1, 1.0), ("f", 1.0, 5.0)], range=(0.1, 5.0))


@pytest.mark.parametrize("priority", [0, 11, -3])
def test_priority_outside_1_to_10_is_refused(priority):
    with pytest.raises(ValueError, match=f"priority {priority} is outside 1..10"):
        ClientSpec("x", ClientKind.GENERAL_CONTROLLER, priority)


def test_priority_must_be_an_int():
    with pytest.raises(TypeError, match="priority must be an int"):
        ClientSpec("x", ClientKind.GENERAL_CONTROLLER, 2.5)
    with pytest.raises(TypeError, match="kind must be a ClientKind"):
        ClientSpec("x", "controller", 2)


def test_logical_sensor_fuses_its_group():
    ring = np.arange(24, dtype=float)
    ls = LogicalSensor("LS", (22, 23, 0, 1))
    assert ls.read(ring) == 0.0
    assert LogicalSensor("LS", (1, 2), fusion="mean").read(ring) == 1.5
    assert LogicalSensor("LS", (1, 5), fusion=lambda a: float(a.sum())).read(ring) == 6.0
    with pytest.raises(ValueError, match="fusion 'avg' must be one of"):
        LogicalSensor("LS", (1,), fusion="avg")
    with pytest.raises(ValueError, match="groups no sensors"):
        LogicalSensor("LS", ())


def test_dumb_intelligent_controlling_levels():
    ring = np.full(8, 4.0)
    ring[0] = 0.5
    front = LogicalSensor("front", (7, 0, 1))
    assert DumbSensor(front).read(ring) == 0.5
    smart = IntelligentSensor(front, BANDS)
    assert smart.read(ring) == "c"
    table = DecisionTable("t", inputs={"state": ("MOVING",), "front": ("c", "f")},
                          rows=[((ANY, "c"), Command("STOP")), ((ANY, "f"), "-")])
    client = ControllingSensor(ClientSpec("ca", ClientKind.COMMANDING_SENSOR, 1),
                               inputs={"front": smart}, table=table)
    assert client.events(ring) == {"front": "c"}
    assert client.decide(ring, {"state": "MOVING"}, rng=random.Random(0)) == Command("STOP")
    ring[0] = 3.0
    assert client.decide(ring, {"state": "MOVING"}) is None


def test_controlling_sensor_checks_its_wiring():
    table = DecisionTable("t", inputs={"front": ("near", "far")}, rows=[((ANY,), "-")])
    smart = IntelligentSensor(LogicalSensor("front", (0,)), BANDS)
    with pytest.raises(ValueError, match="outside column 'front'"):
        ControllingSensor(ClientSpec("ca", ClientKind.COMMANDING_SENSOR, 1),
                          inputs={"front": smart}, table=table)
    with pytest.raises(ValueError, match="are not columns of table"):
        ControllingSensor(ClientSpec("ca", ClientKind.COMMANDING_SENSOR, 1),
                          inputs={"back": smart}, table=table)

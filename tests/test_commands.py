import math

import pytest

from des_robot import Arg, Command, CommandSet, CommandSpec, DeclarationError

GO = CommandSpec("GO-FRWD", Arg("d", "in", minimum=0, default=0))
TURN = CommandSpec("TURN-LEFT", Arg("a", "deg", minimum=0, strict=True, default=15))


def test_units_convert_to_si():
    assert GO(10).si == pytest.approx(0.254)
    assert TURN(90).si == pytest.approx(math.pi / 2)
    assert GO() == Command("GO-FRWD", 0.0, 0.0)
    assert str(TURN(30)) == "TURN-LEFT 30"


def test_negative_distance_is_refused():
    with pytest.raises(ValueError, match="GO-FRWD: d must be >= 0 in, got -2"):
        GO(-2)


@pytest.mark.parametrize("angle", [0, -5])
def test_non_positive_angle_is_refused(angle):
    with pytest.raises(ValueError, match=f"TURN-LEFT: a must be > 0 deg, got {angle}"):
        TURN(angle)


def test_argument_type_and_presence():
    with pytest.raises(TypeError, match="must be a number"):
        GO("far")
    with pytest.raises(ValueError, match="takes no argument"):
        CommandSpec("STOP")(3)
    with pytest.raises(ValueError, match="needs its argument d"):
        CommandSpec("GO", Arg("d", "m"))()
    with pytest.raises(ValueError, match="must be finite"):
        GO(float("inf"))
    with pytest.raises(ValueError, match="unit 'furlong' must be one of"):
        CommandSpec("GO", Arg("d", "furlong"))


def test_command_set():
    cs = CommandSet([GO, TURN])
    assert cs.make("GO-FRWD", 1).arg == 1.0
    assert [e.name for e in cs.events()] == ["GO-FRWD", "TURN-LEFT"]
    assert all(e.controllable for e in cs.events())
    with pytest.raises(KeyError, match="command 'FLY' must be one of"):
        cs["FLY"]
    with pytest.raises(DeclarationError, match="declared twice"):
        CommandSet([GO, GO])

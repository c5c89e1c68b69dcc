import pytest

from des_robot import Band, Bands, DeclarationError

RANGE = (0.15, 10.7)


def test_classify_and_clip():
    t = Bands("d", [("c", 0.15, 0.75), ("f", 0.75, 10.7)], range=RANGE)
    assert t.labels == ("c", "f")
    assert [t.classify(x) for x in (0.0, 0.15, 0.7499, 0.75, 10.7, 99.0)] == [
        "c", "c", "c", "f", "f", "f"]


def test_overlapping_bands_are_refused():
    with pytest.raises(DeclarationError, match=r"bands 'c' \[0.15, 1.0\) and 'f' \[0.75, 10.7\)"
                                               r" overlap"):
        Bands("d", [Band("c", 0.15, 1.0), Band("f", 0.75, 10.7)], range=RANGE)


def test_gaps_and_coverage_are_checked_together():
    with pytest.raises(DeclarationError) as info:
        Bands("d", [("c", 0.2, 0.5), ("m", 0.6, 1.0), ("f", 1.0, 5.0)], range=RANGE)
    text = str(info.value)
    assert "gap between bands 'c' and 'm'" in text
    assert "starts at 0.2" in text
    assert "ends at 5.0" in text


def test_unordered_and_inverted_bands_are_refused():
    with pytest.raises(DeclarationError, match="low 2 must be below high 1"):
        Bands("d", [("c", 0.15, 2), ("f", 2, 1)], range=RANGE)
    with pytest.raises(DeclarationError, match="labels repeat"):
        Bands("d", [("c", 0.15, 1), ("c", 1, 10.7)], range=RANGE)


def test_hysteresis_keeps_the_label_near_a_boundary():
    t = Bands("d", [("c", 0.15, 0.75), ("f", 0.75, 10.7)], range=RANGE, hysteresis=0.05)
    tr = t.tracker()
    seq = [0.5, 0.76, 0.79, 0.81, 0.74, 0.71, 0.69]
    assert [tr.update(x) for x in seq] == ["c", "c", "c", "f", "f", "f", "c"]
    plain = Bands("d", [("c", 0.15, 0.75), ("f", 0.75, 10.7)], range=RANGE).tracker()
    assert [plain.update(x) for x in seq] == ["c", "f", "f", "f", "c", "c", "c"]


def test_hysteresis_must_be_small():
    with pytest.raises(DeclarationError, match="below half of every band"):
        Bands("d", [("c", 0.15, 0.3), ("f", 0.3, 10.7)], range=RANGE, hysteresis=0.1)
    with pytest.raises(DeclarationError, match="hysteresis must be >= 0"):
        Bands("d", [("c", 0.15, 0.3), ("f", 0.3, 10.7)], range=RANGE, hysteresis=-1)

"""The typed reaction of a model (``des_robot.core.reaction``): declared, checked, kept."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from des_robot import DeclarationError, Reaction
from des_robot.core.loader import load_model
from des_robot.core.model import Reactions

LABMATE = Path(__file__).resolve().parent.parent / "models" / "labmate.py"


def test_a_reaction_checks_its_own_shape():
    with pytest.raises(DeclarationError, match="give both left and right, or neither"):
        Reaction("t", right="d_right")
    with pytest.raises(DeclarationError, match=r"unknown field 'ahaed' \(did you mean 'ahead'"):
        Reaction("t", ahaed={"FORWARD": "d_frwd"})  # type: ignore[call-arg]
    with pytest.raises(DeclarationError, match=r"Reaction\.table must be a table name"):
        Reaction("")
    with pytest.raises(DeclarationError, match=r"ahead\['FORWARD'\] must map a state name"):
        Reaction("t", ahead={"FORWARD": 3})  # type: ignore[dict-item]


def test_the_labmate_declares_its_reaction_with_roles():
    m = load_model(LABMATE)
    assert isinstance(m.reactions, Reactions)
    assert m.reactions["collision-avoidance"] == "table1"  # read as client -> table
    r = m.reactions.of("collision-avoidance")
    assert r == Reaction("table1", left="d_left", right="d_right",
                         ahead={"FORWARD": "d_frwd", "BACKWARD": "d_bkwd"}, mirror=True)
    assert r.sides == ("d_left", "d_right")
    assert "reaction_inputs" not in m.parameters
    # replace() keeps the declarations, and a bare table name is a reaction with no roles
    assert dataclasses.replace(m).reactions == m.reactions
    bare = dataclasses.replace(m, reactions={"collision-avoidance": "table1"})
    assert bare.reactions.of("collision-avoidance") == Reaction("table1")


@pytest.mark.parametrize(("reaction", "words"), [
    (Reaction("tabel1"), "reactions['ca']: no table 'tabel1'; tables: ['table1']"),
    (Reaction("table1", left="d_lft", right="d_right"),
     "reactions['ca'].left: 'd_lft' is not an input of table 'table1'"),
    (Reaction("table1", ahead={"FORWARD": "state"}),
     "reactions['ca'].ahead['FORWARD']: 'state' is not an input of table 'table1'"),
    (Reaction("table1", ahead={"FORWRD": "d_frwd"}),
     "reactions['ca'].ahead: 'FORWRD' is not a state of the automaton"),
    (Reaction("table1", ahead={"IDLE": "d_frwd"}),
     "reactions['ca'].ahead: table 'table1' does not react in 'IDLE'"),
])
def test_a_misnamed_role_is_a_declaration_problem(reaction, words):
    m = load_model(LABMATE)
    with pytest.raises(DeclarationError, match="invalid declaration in 'labmate'") as err:
        dataclasses.replace(m, reactions={"ca": reaction})
    assert words in str(err.value)


def test_every_reaction_problem_is_collected():
    m = load_model(LABMATE)
    with pytest.raises(DeclarationError) as err:
        dataclasses.replace(m, reactions={"a": Reaction("nope"), "b": 42,
                                          "c": Reaction("table1", ahead={"X": "y"})})
    problems = err.value.problems
    assert any("reactions['a']: no table 'nope'" in p for p in problems)
    assert any("reactions['b'] must be a Reaction or a table name, got 42" in p
               for p in problems)
    assert sum("reactions['c']" in p for p in problems) == 2

"""Client recipes (``des_robot.experiments.recipes``): figures the recipes derive from the model."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from des_robot.core.reaction import Reaction
from des_robot.errors import ModelLoadError
from des_robot.experiments.build import prepare
from des_robot.experiments.recipes import (
    _open_order,
    _roles,
    collision_avoidance,
    goal_directed,
    navigator,
)
from des_robot.experiments.scenario import load_scenario
from des_robot.runtime.avoidance import AvoidanceConfig

ROOT = Path(__file__).resolve().parent.parent


def _model():
    sc = load_scenario(ROOT / "sim" / "experiment2.py")
    return prepare(sc, world="lab", seed=0).model, sc


def test_open_order_lists_each_turns_transducers_outward_from_the_way_ahead():
    model, _ = _model()
    order = _open_order(model, "table1", {"FORWARD": "d_frwd", "BACKWARD": "d_bkwd"},
                        ("d_left", "d_right"))
    # transducer i at 7.5 + 15 i degrees: a left turn brings 3 (52.5 deg) ahead first
    assert order["FORWARD"] == ((3, 4, 5, 6, 7, 8), (20, 19, 18, 17, 16, 15))
    # backing up, a left (counter-clockwise) turn swings the rear towards the right side
    assert order["BACKWARD"] == ((15, 16, 17, 18, 19, 20), (8, 7, 6, 5, 4, 3))


def test_goal_directed_step_bounds_each_turn():
    _, sc = _model()
    sc = replace(sc, clients=[collision_avoidance(), goal_directed(step=25.0),
                              navigator(period=0.7)])
    prep = prepare(sc, world="hallway", seed=0)
    prep.sim.run(120.0)
    turns = [r["arg"] for r in prep.sim.trace.records
             if r["kind"] == "command" and r["client"] == "goal-directed"
             and r["command"].startswith("TURN")]
    assert turns
    assert max(turns) <= 25.0


def test_the_labmate_declares_which_inputs_are_the_sides_and_which_looks_ahead():
    model, _ = _model()
    side, ahead = _roles(model, "table1", "collision-avoidance", None, None)
    assert side == ("d_left", "d_right")
    assert ahead == {"FORWARD": "d_frwd", "BACKWARD": "d_bkwd"}
    # the recipe's arguments win over the model's declaration
    side, ahead = _roles(model, "table1", "ca", ("d_right", "d_left"), {"FORWARD": "d_bkwd"})
    assert side == ("d_right", "d_left")
    assert ahead == {"FORWARD": "d_bkwd"}


def test_misnamed_side_or_ahead_inputs_stop_the_run_before_it_starts():
    _, sc = _model()
    for kwargs, words in [({"sides": ("d_lft", "d_right")}, "left side 'd_lft' is not an input"),
                          ({"ahead": {"FORWARD": "d_front"}}, "ahead input 'd_front'"),
                          ({"ahead": {"TURNING": "d_frwd"}}, "state 'TURNING'")]:
        bad = replace(sc, clients=[collision_avoidance(**kwargs), navigator()])
        with pytest.raises(ModelLoadError,
                           match="client 'collision-avoidance', table 'table1'") as err:
            prepare(bad, world="lab", seed=0)
        assert words in str(err.value)


def test_a_model_that_declares_no_roles_gets_no_look_ahead_or_open_side_rule():
    model, _ = _model()
    bare = replace(model, reactions={"collision-avoidance": "table1"})
    assert bare.reactions.of("collision-avoidance") == Reaction("table1")
    side, ahead = _roles(bare, "table1", "collision-avoidance", None, None)
    assert side is None
    assert ahead == {}


def test_the_roles_come_from_the_reaction_that_names_the_table():
    model, _ = _model()
    assert model.reactions["collision-avoidance"] == "table1"
    # another client on the same table gets the roles the model declares for it
    side, ahead = _roles(model, "table1", "ca-2", None, None)
    assert side == ("d_left", "d_right")
    assert ahead == {"FORWARD": "d_frwd", "BACKWARD": "d_bkwd"}


@pytest.mark.parametrize(("option", "words"), [
    ({"balance_by": "rows"}, "balance_by 'rows' must be one of ['row', 'answer']"),
    ({"angle": -20.0}, "angle must be a finite number of degrees > 0"),
    ({"ahead_angle": 0}, "ahead_angle must be a finite number of degrees > 0"),
    ({"straight": float("nan")}, "straight must be a finite number"),
    ({"reply_timeout": 0.0}, "reply_timeout must be a finite number of seconds > 0"),
    ({"open_side": -0.1}, "open_side must be a finite number of metres >= 0"),
    ({"open_free": 0.0}, "open_free must be a finite number of metres > 0"),
    ({"mirror": "yes"}, "mirror must be True or False"),
])
def test_a_bad_avoidance_option_stops_the_run_before_it_starts(option, words):
    _, sc = _model()
    bad = replace(sc, clients=[collision_avoidance(**option), navigator()])
    with pytest.raises(ModelLoadError, match="client 'collision-avoidance': collision "
                                             "avoidance: ") as err:
        prepare(bad, world="lab", seed=0)
    assert words in str(err.value)


def test_the_recipe_builds_one_config_and_with_args_varies_it():
    _, sc = _model()
    prep = prepare(sc, world="lab", seed=0)
    recipe = sc.clients[0]
    config = recipe.make(_frame(prep)).keywords["config"]
    assert isinstance(config, AvoidanceConfig)
    assert (config.mirror, config.balance_by, config.sides) == (True, "answer",
                                                                ("d_left", "d_right"))
    assert config.ahead == {"FORWARD": "d_frwd", "BACKWARD": "d_bkwd"}
    varied = recipe.with_args(mirror=False).make(_frame(prep)).keywords["config"]
    # the same config but for the varied option (the moved bands are made anew each time)
    assert replace(varied, bands=config.bands) == replace(config, mirror=False)


def _frame(prep):
    from des_robot.experiments.build import frame_of

    return frame_of(prep.sim, prep.goal)

"""The ablation of the tuned extras (issue 23, item 5): Table 1 alone and each extra added back.

The ``only:`` variants of :func:`des_robot.experiments.seeds.ablation` reset collision
avoidance's tuned options to the recipe's defaults except those named; the report's entry
(:mod:`des_robot.paper.ablations`) runs them through the seeds runner. The ten-seed batch
itself is the report's (docs/ablations.md gives its numbers); the suite runs a short one.
"""

from __future__ import annotations

import inspect
from pathlib import Path

import pytest

from des_robot import collision_avoidance
from des_robot.core.loader import load_file
from des_robot.experiments.scenario import load_scenario
from des_robot.experiments.seeds import STRUCTURAL, ablation, run_seeds
from des_robot.paper.ablations import ablation_entries, variants

ROOT = Path(__file__).resolve().parent.parent
TUNED = load_file(ROOT / "sim" / "tuned.py")


def _clients(name="experiment1"):
    return load_scenario(ROOT / "sim" / f"{name}.py").clients


def test_table_alone_is_the_recipe_with_every_option_at_its_default():
    clients = _clients("experiment2")
    alone = ablation("only:", clients).clients
    defaults = collision_avoidance().args
    assert clients[0].args["straight"] == 20.0  # the scenario is tuned ...
    assert alone[0].args == defaults  # ... the variant is not, in every option
    assert alone[1:] == list(clients[1:])  # the other clients are the scenario's


@pytest.mark.parametrize("label", list(TUNED.EXTRAS))
def test_each_extra_keeps_only_its_own_figures(label):
    keys = TUNED.EXTRAS[label]
    ca = _clients()[0]
    varied = ablation("only:" + ",".join(keys), _clients()).clients[0]
    params = inspect.signature(collision_avoidance).parameters
    for k, v in varied.args.items():
        if k in keys or k in STRUCTURAL:
            assert v == ca.args[k]
        else:
            assert v == params[k].default, k
    # the extra is a real change from the table alone
    assert any(ca.args[k] != params[k].default for k in keys)


def test_extras_cover_every_tuned_figure():
    grouped = {k for keys in TUNED.EXTRAS.values() for k in keys}
    assert grouped == set(TUNED.EXPERIMENTS_1_2)


def test_an_unknown_option_is_named_with_the_allowed_ones():
    with pytest.raises(ValueError, match=r"bogus is not an option .*'straight'"):
        ablation("only:straight,bogus", _clients())


def test_table_alone_runs_differently_from_the_tuned_scenario():
    path = ROOT / "sim" / "experiment1.py"
    tuned = run_seeds(path, "lab", [0], until=40.0)[0]
    alone = run_seeds(path, "lab", [0], until=40.0,
                      variant=ablation("only:", _clients()))[0]
    assert alone != tuned


def test_the_report_entry_has_a_row_per_variant_experiment_and_world():
    entries = ablation_entries(seeds=(0,), workers=1, until=2.0)
    assert len(entries) == 1
    lines = entries[0].markdown.splitlines()
    assert len(lines) == 2 + len(variants()) * 2 * 2
    assert "Table 1 alone" in entries[0].text
    assert "2 simulated s" in entries[0].text
    hall = [ln for ln in lines if "| experiment2 | hallway |" in ln]
    assert all(ln.endswith(" of 1 |") for ln in hall)  # goal reached: a count

import random

import networkx as nx
import pytest

from des_robot import (
    ANY,
    NO_COMMAND,
    Arg,
    Command,
    CommandSet,
    CommandSpec,
    DecisionTable,
    DeclarationError,
    InvalidModel,
    OneOf,
)
from des_robot.diagram import table_html, table_markdown

CMDS = CommandSet([CommandSpec("STOP"), CommandSpec("GO", Arg("d", "in", minimum=0, default=0)),
                   CommandSpec("LEFT"), CommandSpec("RIGHT")])
IN = {"front": ("c", "f"), "side": ("c", "f")}


def table(rows, **kw):
    return DecisionTable("t", inputs=IN, rows=rows, commands=CMDS, **kw)


def test_total_table_validates_and_looks_up():
    t = table([(("c", "c"), "STOP"), (("c", "f"), "LEFT"), (("f", ANY), "GO 12")])
    t.validate()
    assert t.lookup(front="f", side="c") == Command("GO", 12.0, 12 * 0.0254)
    assert t.row_for({"front": "c", "side": "f"}) == 1
    assert t.decide(front="c", side="c") == Command("STOP")


def test_mapping_rows_default_to_dont_care():
    t = table([({"front": "c"}, "STOP"), ({}, "-")])
    assert t.lookup(front="c", side="f") == Command("STOP")
    assert t.lookup(front="f", side="f") is NO_COMMAND
    assert t.decide(front="f", side="c") is None


def test_missing_combinations_are_listed():
    t = table([(("c", "c"), "STOP"), (("f", "f"), "GO")])
    assert t.missing() == [{"front": "c", "side": "f"}, {"front": "f", "side": "c"}]
    with pytest.raises(InvalidModel, match=r"Combinations no row covers \(2\): "
                                           r"\(front=c, side=f\), \(front=f, side=c\)"):
        t.validate()
    with pytest.raises(LookupError, match="no row covers"):
        t.lookup(front="c", side="f")


def test_conflicting_overlaps_are_listed_as_pairs():
    t = table([(("c", ANY), "STOP"), ((ANY, "c"), "LEFT"), (("f", "f"), "GO"),
               (("f", "f"), "GO")])
    assert t.conflicts() == [(1, 2)]
    with pytest.raises(InvalidModel, match=r"Overlapping rows with different outputs: "
                                           r"\[\(1, 2\)\]"):
        t.validate()


def test_shadowed_rows_are_listed():
    t = table([((ANY, ANY), "STOP"), (("c", "c"), "STOP")])
    assert t.shadowed() == [2]
    assert t.conflicts() == []
    with pytest.raises(InvalidModel, match=r"Rows shadowed by earlier rows: \[2\]"):
        t.validate()


def test_value_outside_domain_is_refused():
    with pytest.raises(DeclarationError, match=r"row 1: side='near' is outside the domain "
                                               r"\['c', 'f'\]"):
        table([(("c", "near"), "STOP")])


def test_undeclared_output_command_is_refused():
    with pytest.raises(DeclarationError, match="output command 'JUMP' must be one of"):
        table([((ANY, ANY), "JUMP")])
    with pytest.raises(DeclarationError, match="output command 'JUMP' must be one of"):
        table([((ANY, ANY), Command("JUMP"))])


def test_bad_argument_in_output_is_refused():
    with pytest.raises(DeclarationError, match="GO: d must be >= 0 in, got -1"):
        table([((ANY, ANY), "GO -1")])


def test_all_declaration_problems_at_once():
    with pytest.raises(DeclarationError) as info:
        DecisionTable("t", inputs={"a": "cf", "b": ("x", "x")},
                      rows=[(("c",), "STOP"), "junk"], choice="best")
    assert len(info.value.problems) == 5


def test_lookup_refuses_bad_values():
    t = table([((ANY, ANY), "STOP")])
    with pytest.raises(ValueError, match="missing input values for \\['side'\\]"):
        t.lookup(front="c")
    with pytest.raises(ValueError, match="front='x' is outside the domain"):
        t.lookup(front="x", side="c")


def test_alternatives_random_is_seeded_and_first_is_fixed():
    rows = [((ANY, ANY), "LEFT|RIGHT")]
    t = table(rows)
    out = t.lookup(front="c", side="c")
    assert isinstance(out, OneOf)
    assert [c.name for c in out.options] == ["LEFT", "RIGHT"]
    picks = [t.decide(front="c", side="c", rng=random.Random(7)).name for _ in range(3)]
    assert len(set(picks)) == 1  # same seed, same choice
    many = {t.decide(front="c", side="c", rng=r).name for r in [random.Random(1)] for _ in
            range(50)}
    assert many == {"LEFT", "RIGHT"}
    with pytest.raises(ValueError, match="needs a seeded rng"):
        t.decide(front="c", side="c")
    assert table(rows, choice="first").decide(front="f", side="f").name == "LEFT"


def test_wide_layout_and_markdown():
    t = DecisionTable.wide("w", inputs={"d": ("c", "f")}, split="state",
                           values=("FWD", "BWD"), commands=CMDS,
                           rows=[("c", "STOP", "GO"), ("f", "-", "-")])
    assert t.columns == ("state", "d")
    assert t.lookup(state="BWD", d="c") == Command("GO", 0.0, 0.0)
    md = table_markdown(t)
    assert md.splitlines() == ["| d | FWD | BWD |", "|---|---|---|", "| c | STOP | GO 0 |",
                               "| f | — | — |"]
    assert "<th>FWD</th>" in table_html(t)


def test_to_graph_is_a_decision_tree():
    t = table([(("c", "c"), "STOP"), (("c", "f"), "LEFT"), (("f", ANY), "GO")])
    g = t.to_graph()
    assert nx.is_tree(g)
    leaves = {n: g.nodes[n]["output"] for n in g if g.out_degree(n) == 0}
    assert leaves == {("c", "c"): "STOP", ("c", "f"): "LEFT", ("f", "c"): "GO 0",
                      ("f", "f"): "GO 0"}


def test_a_table_above_the_size_limit_is_refused_with_its_size():
    from des_robot.core.table import MAX_COMBINATIONS

    cols = {f"c{i}": ("0", "1") for i in range(32)}
    with pytest.raises(DeclarationError, match=r"4,294,967,296 input combinations") as info:
        DecisionTable("big", inputs=cols, rows=[({}, NO_COMMAND)])
    assert f"{MAX_COMBINATIONS:,}" in str(info.value)
    # at the limit itself the table builds and answers
    cols = {f"c{i}": ("0", "1") for i in range(16)}
    t = DecisionTable("edge", inputs=cols, rows=[({"c0": "1"}, Command("STOP")),
                                                ({}, NO_COMMAND)])
    assert t.lookup(dict.fromkeys(cols, "1")) == Command("STOP")
    assert t.lookup(dict.fromkeys(cols, "0")) is NO_COMMAND


def test_the_lookup_index_is_built_on_first_use_only():
    cols = {f"c{i}": ("0", "1") for i in range(16)}
    t = DecisionTable("lazy", inputs=cols, rows=[({}, NO_COMMAND)])
    assert t._index is None  # declaring a table visits no combination
    t.lookup(dict.fromkeys(cols, "0"))
    assert t._index is not None
    assert len(t._index) == 1 << 16


def test_first_match_reports_only_rows_that_never_match():
    rows = [(("c", "c"), "STOP"), ((ANY, ANY), "-")]  # an exception before the default
    plain = DecisionTable("t", inputs={"a": ("c", "f"), "b": ("c", "f")}, rows=rows,
                          commands=CMDS)
    assert "conflicts" in plain.problems()
    first = DecisionTable("t", inputs={"a": ("c", "f"), "b": ("c", "f")}, rows=rows,
                          commands=CMDS, first_match=True)
    assert first.problems() == {}
    first.validate()
    assert str(first.lookup(a="c", b="c")) == "STOP"
    assert first.lookup(a="f", b="c") == NO_COMMAND
    backwards = DecisionTable("t", inputs={"a": ("c", "f"), "b": ("c", "f")},
                              rows=rows[::-1], commands=CMDS, first_match=True)
    assert backwards.problems() == {"shadowed": "Rows that can never match (first match): [2]"}

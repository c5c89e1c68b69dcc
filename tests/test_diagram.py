import shutil
import subprocess
import sys

import pytest

from des_robot import Automaton, Event
from des_robot.diagram import describe, have_dot, render_svg, to_dot, to_mermaid, write


def test_labmate_dot_text(labmate):
    dot = to_dot(labmate.automaton)
    lines = dot.splitlines()
    assert lines[0] == 'digraph "labmate" {'
    assert '  "__start__" -> "IDLE";' in lines
    assert '  "IDLE" [shape=doublecircle];' in lines
    assert any(line.startswith('  "FAULT" [style=filled') for line in lines)
    # parallel transitions merged into one labelled edge
    assert '  "FORWARD" -> "IDLE" [label="GO-BKWD\\nTURN-RIGHT\\nTURN-LEFT\\nSTOP"];' in lines
    # uncontrollable events are dashed, and kept apart from controllable ones
    assert '  "FORWARD" -> "IDLE" [label="DONE", style=dashed];' in lines
    assert '  "FORWARD" -> "FAULT" [label="BUMP", style=dashed];' in lines
    assert '  "FAULT" -> "IDLE" [label="RESET"];' in lines
    edges = [line for line in lines if "->" in line and "__start__" not in line]
    assert len(edges) == len({(s, d, labmate.automaton.events[e].controllable)
                              for s, e, d in labmate.automaton.transitions()})
    assert dot.count("{") == dot.count("}")


def test_describe_merges_by_pair_and_controllability():
    a = Automaton("a", states={"A": {"initial": True}, "B": {}},
                  events=["x", "y", Event("u", controllable=False)],
                  transitions=[("A", "x", "B"), ("A", "y", "B"), ("A", "u", "B")])
    d = describe(a)
    assert [(e.events, e.controllable) for e in d.edges] == [(("x", "y"), True),
                                                            (("u",), False)]


def test_dot_quotes_awkward_names():
    a = Automaton('q"uote', states={'S "1"': {"initial": True}}, events=["e"],
                  transitions=[('S "1"', "e", 'S "1"')])
    assert 'digraph "q\\"uote" {' in to_dot(a)
    assert '"S \\"1\\"" -> "S \\"1\\""' in to_dot(a)


def test_labmate_mermaid(labmate):
    text = to_mermaid(labmate.automaton)
    lines = text.splitlines()
    assert lines[0] == "stateDiagram-v2"
    assert "    [*] --> IDLE" in lines
    assert "    FORWARD --> FAULT : BUMP (u)" in lines
    assert "    FAULT --> IDLE : RESET" in lines
    assert "    class FAULT fault" in lines
    assert "    class IDLE marked" in lines


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz's dot is not installed")
def test_svg_through_dot(labmate, tmp_path):
    svg = render_svg(labmate.automaton)
    assert svg is not None
    assert "<svg" in svg
    assert "FAULT" in svg
    path = write(labmate.automaton, tmp_path, "svg")
    assert path.read_text().lstrip().startswith("<?xml")
    png = write(labmate.automaton, tmp_path, "png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_write_text_formats(labmate, tmp_path):
    paths = [write(labmate.automaton, tmp_path, f) for f in ("dot", "mermaid", "md")]
    assert [p.name for p in paths] == ["labmate.dot", "labmate.mmd", "labmate.md"]
    assert write(labmate.tables["table1"], tmp_path, "svg") is None
    md = write(labmate.tables["table1"], tmp_path, "md").read_text()
    assert "| d_right | d_left | d_frwd | d_bkwd | FORWARD | BACKWARD |" in md
    with pytest.raises(ValueError, match="format 'jpeg' must be one of"):
        write(labmate.automaton, tmp_path, "jpeg")


def test_missing_dot_is_reported_clearly(labmate, tmp_path, monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    assert not have_dot()
    assert render_svg(labmate.automaton) is None
    with pytest.raises(RuntimeError, match="apt-get install graphviz"):
        write(labmate.automaton, tmp_path, "svg")
    assert write(labmate.automaton, tmp_path, "dot").exists()


def test_jupyter_reprs(labmate):
    md = labmate.automaton._repr_markdown_()
    assert md.startswith("```mermaid\nstateDiagram-v2")
    assert labmate.tables["table1"]._repr_markdown_().startswith("| d_right")
    assert "<table>" in labmate.tables["table1"]._repr_html_()


def test_reprs_load_the_diagram_layer_only_when_a_notebook_asks():
    # the core imports nothing above it: the diagram layer lends its drawings through
    # core.views, loaded by name on the first representation asked for
    code = ("import sys; from des_robot import Automaton; "
            "a = Automaton('door', states={'CLOSED': {'initial': True}, 'OPEN': {}}, "
            "events=['open'], transitions=[('CLOSED', 'open', 'OPEN')]); "
            "before = 'des_robot.diagram' in sys.modules; md = a._repr_markdown_(); "
            "print(before, 'des_robot.diagram' in sys.modules, md.splitlines()[1])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.split() == ["False", "True", "stateDiagram-v2"]


def test_views_refuse_an_unknown_kind():
    from des_robot.core import views

    with pytest.raises(ValueError, match=r"kind 'automaton-png' must be one of \['automaton-svg'"):
        views.view("automaton-png", None)
    with pytest.raises(ValueError, match=r"kind .automaton-png. must be one of"):
        views.register("automaton-png", str)


def test_import_does_not_pull_heavy_optional_packages():
    code = ("import sys, des_robot, des_robot.diagram, des_robot.cli, des_robot.geometry; "
            "heavy = [m for m in ('graphviz', 'matplotlib', 'dask', 'simpy', 'numba') "
            "if m in sys.modules]; print(heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]"


# -- Figure 13 as the paper draws it: the queries in a note ---------------------------------------


def test_the_queries_are_the_events_that_never_change_the_state(labmate):
    from des_robot.diagram import query_events

    assert set(query_events(labmate.automaton)) == {"READ-SONAR", "GET-POSITION"}
    a = Automaton("a", states={"A": {"initial": True}, "B": {}}, events=["s", "go"],
                  transitions=[("A", "s", "A"), ("B", "s", "B"), ("A", "go", "B"),
                               ("B", "go", "B")])  # go loops in B but moves A: no query
    assert query_events(a) == ("s",)


def test_folded_queries_become_a_note_not_edges(labmate):
    aut = labmate.automaton
    full, folded = describe(aut), describe(aut, fold_queries=True)
    assert full.notes == ()
    in_full = {ev for e in full.edges for ev in e.events}
    in_folded = {ev for e in folded.edges for ev in e.events}
    assert in_full - in_folded == {"READ-SONAR", "GET-POSITION"}
    (note,) = folded.notes
    assert note.startswith("READ-SONAR, GET-POSITION: accepted in every state")
    # the other self-loops (repeating a motion keeps the state) stay edges
    assert any(e.source == e.target == "FORWARD" and e.events == ("GO-FRWD",)
               for e in folded.edges)
    dot = to_dot(aut, fold_queries=True)
    assert "READ-SONAR" not in "".join(line for line in dot.splitlines() if "->" in line)
    assert '[shape=note' in dot
    assert "note right of IDLE : READ-SONAR, GET-POSITION" in to_mermaid(aut, fold_queries=True)


def test_a_query_accepted_in_some_states_names_them():
    a = Automaton("a", states={"A": {"initial": True}, "B": {}}, events=["ask", "go"],
                  transitions=[("A", "ask", "A"), ("A", "go", "B")])
    assert describe(a, fold_queries=True).notes == (
        "ask: accepted in A, the state unchanged (self-loops not drawn)",)


def test_render_draws_figure_13_as_the_paper_and_everything_with_full(tmp_path, capsys):
    from pathlib import Path

    from des_robot.cli import main

    model = str(Path(__file__).resolve().parent.parent / "models" / "labmate.py")
    assert main(["render", model, "--out", str(tmp_path / "paper"), "--format", "dot"]) == 0
    assert main(["render", model, "--out", str(tmp_path / "full"), "--format", "dot",
                 "--full"]) == 0
    capsys.readouterr()
    paper = (tmp_path / "paper" / "labmate.dot").read_text()
    full = (tmp_path / "full" / "labmate.dot").read_text()
    assert '"IDLE" -> "IDLE" [label="STOP\\nREAD-SONAR\\nGET-POSITION"]' in full
    assert '"IDLE" -> "IDLE" [label="STOP"]' in paper
    assert "shape=note" in paper
    assert "shape=note" not in full


def test_a_supervisor_is_drawn_with_the_events_it_disables(tmp_path):
    from pathlib import Path

    from des_robot.core.loader import load_model
    from des_robot.diagram import write

    model = load_model(Path(__file__).resolve().parent.parent / "models" / "labmate.py")
    sup = model.supervisors["at-most-two-turns"]
    text = write(sup, tmp_path, "dot").read_text(encoding="utf-8")
    off = {st: sup.disabled(st) for st in sup.automaton.states if sup.disabled(st)}
    assert off  # this supervisor does disable something
    for st, evs in off.items():
        assert f"{st}: {', '.join(evs)}" in text
    # the plain automaton has no such note
    assert "disabled by" not in write(sup.automaton, tmp_path / "plain", "dot").read_text(
        encoding="utf-8")

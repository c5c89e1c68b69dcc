"""Conversions between des-robot automata and libFAUDES generators, for the oracle tests."""

from __future__ import annotations

import contextlib
import io
import os
import tempfile

from des_robot import Automaton, Event


def _quiet_import():
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        import faudes
    return faudes


faudes = _quiet_import()


def to_faudes(a: Automaton):
    g = faudes.System()
    g.Name(a.name)
    for e in a.events.values():
        if e.controllable:
            g.InsControllableEvent(e.name)
        else:
            g.InsUncontrollableEvent(e.name)
    for s in a.states:
        g.InsState(s)
    g.SetInitState(a.initial)
    for s in a.by_flag("marked"):
        g.SetMarkedState(s)
    for s, e, d in a.transitions():
        g.SetTransition(s, e, d)
    return g


def from_faudes(g, name: str = "g", events: dict[str, Event] | None = None) -> Automaton:
    lists = g.ToLists()
    if len(lists) == 6:
        states, alphabet, controllable, trans, inits, marks = lists
    else:  # a plain Generator: no controllability
        (states, alphabet, trans, inits, marks), controllable = lists, []
    ctrl = set(controllable)
    evs = [events[e] if events and e in events else Event(e, controllable=e in ctrl)
           for e in alphabet]
    if not states:
        return Automaton(name, states={"empty": {"initial": True}}, events=evs, transitions=[])
    assert len(inits) == 1
    opts = {s: {"initial": s in inits, "marked": s in marks} for s in states}
    return Automaton(name, states=opts, events=evs, transitions=list(trans))


def as_system(g, controllable: list[str]):
    """A System copy of a generator, with the given events controllable."""
    h = faudes.System()
    h.Assign(g)
    for e in controllable:
        h.SetControllable(e)
    return h


def copy(g):
    h = faudes.System()
    h.Assign(g)
    return h


def lang_equal(g, h) -> bool:
    """Same marked and same closed language (two empty generators are equal)."""
    if g.Size() == 0 or h.Size() == 0:
        return faudes.IsEmptyLanguage(g) and faudes.IsEmptyLanguage(h)
    if not faudes.LanguageEquality(g, h):
        return False
    gc, hc = copy(g), copy(h)
    faudes.PrefixClosure(gc)
    faudes.PrefixClosure(hc)
    return bool(faudes.LanguageEquality(gc, hc))


def read_gen_text(text: str):
    fd, path = tempfile.mkstemp(suffix=".gen")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        g = faudes.System()
        g.Read(path)
        return g
    finally:
        os.unlink(path)


def write_gen_text(g) -> str:
    fd, path = tempfile.mkstemp(suffix=".gen")
    os.close(fd)
    try:
        g.Write(path)
        with open(path) as fh:
            return fh.read()
    finally:
        os.unlink(path)

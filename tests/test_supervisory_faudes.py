"""Differential tests of des_robot.supervisory against libFAUDES (PyPI ``faudes``).

Hypothesis generates deterministic plants and specifications (2-30 states, 2-6 events, random
controllability and marking); each operation must give the same marked and closed languages
as libFAUDES's, and the same state count where the algorithms fix it (parallel, trim,
minimize). libFAUDES is the oracle only: it is never called by the package.
"""

from __future__ import annotations

import random

import pytest

pytest.importorskip("faudes")
from faudes_bridge import (
    as_system,
    copy,
    faudes,
    from_faudes,
    lang_equal,
    read_gen_text,
    to_faudes,
    write_gen_text,
)
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import des_robot.supervisory as sv
from des_robot import Automaton, Event

CASES = settings(max_examples=60, deadline=None,
                 suppress_health_check=[HealthCheck.too_slow])


def _random_automaton(rng: random.Random, name: str, events: list[Event], n: int,
                      density: float, p_marked: float) -> Automaton:
    trans = [(f"s{i}", e.name, f"s{rng.randrange(n)}")
             for i in range(n) for e in events if rng.random() < density]
    states = {f"s{i}": {"initial": i == 0, "marked": rng.random() < p_marked}
              for i in range(n)}
    return Automaton(name, states=states, events=events, transitions=trans)


@st.composite
def alphabets(draw: st.DrawFn) -> list[Event]:
    k = draw(st.integers(2, 6))
    ctrl = draw(st.lists(st.booleans(), min_size=k, max_size=k))
    return [Event(f"e{i}", controllable=c) for i, c in enumerate(ctrl)]


@st.composite
def automata(draw: st.DrawFn, name: str = "G", events: list[Event] | None = None,
             max_states: int = 30) -> Automaton:
    evs = events if events is not None else draw(alphabets())
    n = draw(st.integers(2, max_states))
    density = draw(st.sampled_from([0.25, 0.5, 0.75, 1.0]))
    p_marked = draw(st.sampled_from([0.0, 0.1, 0.3, 0.6, 1.0]))
    seed = draw(st.integers(0, 2**32 - 1))
    return _random_automaton(random.Random(seed), name, evs, n, density, p_marked)


@st.composite
def plant_and_spec(draw: st.DrawFn, max_spec: int = 30) -> tuple[Automaton, Automaton]:
    evs = draw(alphabets())
    return (draw(automata("G", evs)), draw(automata("K", evs, max_spec)))


@st.composite
def two_components(draw: st.DrawFn) -> tuple[Automaton, Automaton]:
    """Two automata over overlapping alphabets that agree on controllability."""
    evs = draw(alphabets())
    k = len(evs)
    cut_a = draw(st.integers(1, k))
    cut_b = draw(st.integers(0, k - 1))
    a_evs, b_evs = evs[:cut_a], evs[cut_b:]
    return draw(automata("A", a_evs, 15)), draw(automata("B", b_evs, 15))


# -- composition --------------------------------------------------------------------------
@CASES
@given(two_components())
def test_parallel_matches_libfaudes(ab: tuple[Automaton, Automaton]) -> None:
    a, b = ab
    ours = sv.parallel(a, b)
    theirs = faudes.Parallel(to_faudes(a), to_faudes(b))
    assert len(ours.states) == theirs.Size()
    assert set(ours.events) == set(theirs.ToLists()[1])
    assert lang_equal(to_faudes(ours), theirs)


@CASES
@given(two_components())
def test_product_matches_libfaudes(ab: tuple[Automaton, Automaton]) -> None:
    a, b = ab
    ours = sv.product(a, b)
    theirs = faudes.Product(to_faudes(a), to_faudes(b))
    assert len(ours.states) == theirs.Size()
    assert lang_equal(to_faudes(ours), theirs)


# -- synthesis and its properties -----------------------------------------------------------
@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(plant_and_spec())
def test_supcon_matches_libfaudes(gk: tuple[Automaton, Automaton]) -> None:
    g, k = gk
    ours = sv.supcon(g, k)
    theirs = faudes.SupCon(to_faudes(g), to_faudes(k))
    if theirs.Size() == 0:
        assert sv.is_empty(ours)
        assert len(ours.states) == 1
        assert not list(ours.transitions())
        return
    assert not sv.is_empty(ours)
    assert sv.is_trim(ours)
    assert lang_equal(to_faudes(ours), theirs)
    assert sv.is_controllable(g, ours)
    assert sv.is_nonblocking(ours)


@CASES
@given(plant_and_spec())
def test_is_controllable_matches_libfaudes_with_a_true_witness(
        gk: tuple[Automaton, Automaton]) -> None:
    g, k = gk
    verdict = sv.is_controllable(g, k)
    assert bool(verdict) == bool(faudes.IsControllable(to_faudes(g), to_faudes(k)))
    if verdict:
        return
    # the witness: a string of both closed languages, then an uncontrollable event the
    # plant allows and the spec does not
    assert verdict.event is not None
    assert not g.events[verdict.event].controllable
    x, y = g.initial, k.initial
    for e in verdict.witness:
        x, y = g.step(x, e), k.step(y, e)
        assert x is not None
        assert y is not None
    assert g.step(x, verdict.event) is not None
    assert k.step(y, verdict.event) is None


@CASES
@given(automata())
def test_trim_and_nonblocking_match_libfaudes(a: Automaton) -> None:
    fa = to_faudes(a)
    theirs = copy(fa)
    faudes.Trim(theirs)
    ours = sv.trim(a)
    if theirs.Size() == 0:
        assert sv.is_empty(ours)
    else:
        assert len(ours.states) == theirs.Size()
        assert lang_equal(to_faudes(ours), theirs)
    assert sv.is_trim(a) == bool(faudes.IsTrim(fa))
    verdict = sv.is_nonblocking(a)
    assert bool(verdict) == bool(faudes.IsNonblocking(fa))
    if not verdict:
        # the witness leads to a state from which no marked state is reachable
        x = a.initial
        for e in verdict.witness:
            x = a.step(x, e)
        assert sv.is_empty(_restart(a, x))


def _restart(a: Automaton, state: str) -> Automaton:
    opts = {s: {"initial": s == state, "marked": a.states[s].marked} for s in a.states}
    return Automaton("from", states=opts, events=list(a.events.values()),
                     transitions=list(a.transitions()))


# -- projection, determinisation, minimisation -------------------------------------------
@CASES
@given(automata(), st.data())
def test_project_matches_libfaudes(a: Automaton, data: st.DataObject) -> None:
    names = list(a.events)
    keep = data.draw(st.lists(st.sampled_from(names), unique=True, max_size=len(names)))
    sigma = faudes.EventSet()
    for e in keep:
        sigma.Insert(e)
    theirs = faudes.Project(to_faudes(a), sigma)
    ours = sv.project(a, keep)
    assert set(ours.events) == set(keep)
    assert lang_equal(to_faudes(ours), theirs)
    assert sv.language_equal(ours, sv.deterministic(ours))


@CASES
@given(automata())
def test_minimize_matches_libfaudes_state_count(a: Automaton) -> None:
    t = sv.trim(a)
    ours = sv.minimize(t)
    theirs = to_faudes(t)
    faudes.StateMin(theirs)
    if sv.is_empty(t):
        return
    assert len(ours.states) == theirs.Size()
    assert lang_equal(to_faudes(ours), theirs)
    # and on the untrimmed input: same closed and marked languages as the input
    m = sv.minimize(a)
    assert sv.language_equal(m, a)
    assert sv.language_equal(m, a, closed=True)
    assert len(m.states) <= len(sv.accessible(a).states)


@CASES
@given(two_components())
def test_language_inclusion_matches_libfaudes(ab: tuple[Automaton, Automaton]) -> None:
    a, b = ab
    # inclusion as libFAUDES defines it: over the same alphabet
    events = {**a.events, **b.events}
    a2 = _over(a, events)
    b2 = _over(b, events)
    verdict = sv.language_included(a2, b2)
    assert bool(verdict) == bool(faudes.LanguageInclusion(to_faudes(a2), to_faudes(b2)))
    if not verdict:
        assert _accepts(a2, verdict.witness)
        assert not _accepts(b2, verdict.witness)
    assert bool(sv.language_equal(a2, b2)) == bool(
        faudes.LanguageEquality(to_faudes(a2), to_faudes(b2)))


def _over(a: Automaton, events: dict[str, Event]) -> Automaton:
    opts = {s: {"initial": st.initial, "marked": st.marked} for s, st in a.states.items()}
    return Automaton(a.name, states=opts, events=list(events.values()),
                     transitions=list(a.transitions()))


def _accepts(a: Automaton, word: tuple[str, ...] | None) -> bool:
    assert word is not None
    x: str | None = a.initial
    for e in word:
        x = a.step(x, e) if x is not None else None
    return x is not None and a.states[x].marked


# -- .gen files -------------------------------------------------------------------------------
@CASES
@given(automata())
def test_to_gen_is_read_by_libfaudes(a: Automaton) -> None:
    g = read_gen_text(sv.to_gen(a))
    states, alphabet, controllable, trans, inits, marks = g.ToLists()
    assert states == list(a.states)
    # libfaudes lists an alphabet by its process-wide event index, i.e. in the order event
    # names were first seen by any generator of the process, not in this file's order
    assert sorted(alphabet) == sorted(a.events)
    assert set(controllable) == {e for e, ev in a.events.items() if ev.controllable}
    assert sorted(trans) == sorted(a.transitions())
    assert inits == [a.initial]
    assert set(marks) == set(a.by_flag("marked"))


@CASES
@given(plant_and_spec(max_spec=8))
def test_from_gen_reads_what_libfaudes_writes(gk: tuple[Automaton, Automaton]) -> None:
    g, k = gk
    theirs = as_system(faudes.SupCon(to_faudes(g), to_faudes(k)),
                       [e for e, v in g.events.items() if v.controllable])
    ours = sv.from_gen(write_gen_text(theirs))
    back = from_faudes(theirs, "back")
    if theirs.Size() == 0:
        assert sv.is_empty(ours)
        return
    assert sorted(ours.transitions()) == sorted(back.transitions())
    assert ours.initial == back.initial
    assert set(ours.by_flag("marked")) == set(
        back.by_flag("marked"))
    assert {e: v.controllable for e, v in ours.events.items()} == {
        e: v.controllable for e, v in g.events.items()}
    # and back again through our writer and libFAUDES's reader
    assert lang_equal(read_gen_text(sv.to_gen(ours)), theirs)

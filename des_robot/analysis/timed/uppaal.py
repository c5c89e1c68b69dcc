"""A network of timed automata written as UPPAAL 4.x's XML, for users who have UPPAAL.

The layout follows UPPAAL's flat system DTD (``flat-1_2.dtd``, described at
https://docs.uppaal.org/toolsandapi/file-formats): an ``<nta>`` holds the global
``<declaration>``, one ``<template>`` per automaton (``<name>``, its own ``<declaration>``,
``<location id=..>`` with ``<name>``, an ``invariant`` label and ``<urgent/>`` or
``<committed/>``, then ``<init ref=..>``, then ``<transition>`` with ``<source>``,
``<target>`` and ``guard`` / ``synchronisation`` / ``assignment`` labels), the ``<system>``
line and ``<queries>``. Labels are plain text in UPPAAL's expression syntax
(https://docs.uppaal.org/language-reference/expressions); queries in its symbolic query
syntax (https://docs.uppaal.org/language-reference/query-syntax/symbolic_queries), where a
local clock is named through its process (``lamp.x``).

Every label is written from the compiled network, so what UPPAAL reads is what des-robot's
checkers read: constants are inlined, ``x == 5`` becomes ``x <= 5 && x >= 5``. UPPAAL's
``p --> q`` has no time bound: a bounded response ``p --> q within T`` is exported as
``p --> q`` with a comment saying that the bound needs an observer automaton (a clock reset
when ``p`` becomes true, and ``A[]`` that it stays ``<= T`` while ``q`` has not held).

Examples
--------
>>> from des_robot.analysis.timed.model import Edge, Location, Network, TimedAutomaton
>>> lamp = TimedAutomaton("lamp", clocks=["x"], initial="off",
...                       locations=[Location("off"), Location("on", invariant="x <= 10")],
...                       edges=[Edge("off", "on", sync="press?", reset=["x"]),
...                              Edge("on", "off", guard="x >= 2", sync="press?")])
>>> user = TimedAutomaton("user", locations=[Location("idle")], initial="idle",
...                       edges=[Edge("idle", "idle", sync="press!")])
>>> net = Network([lamp, user], channels={"press": "binary"})
>>> text = to_uppaal_xml(net, ["sup{lamp.on}: x"])
>>> import xml.etree.ElementTree as ET
>>> root = ET.fromstring(text)
>>> [t.findtext("name") for t in root.iter("template")], root.findtext("system").strip()
(['lamp', 'user'], 'system lamp, user;')
>>> root.find("template/location/label[@kind='invariant']").text
'x <= 10'
>>> root.findtext("queries/query/formula")
'sup{lamp.on}: lamp.x'
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Iterable

from des_robot.analysis.timed.model import Constraint, Network, Update, VarGuard
from des_robot.analysis.timed.query import Predicate, Query, parse_query

__all__ = ["KEYWORDS", "to_uppaal_xml"]

DOCTYPE = ("<!DOCTYPE nta PUBLIC '-//Uppaal Team//DTD Flat System 1.1//EN' "
           "'http://www.it.uu.se/research/group/darts/uppaal/flat-1_2.dtd'>")

KEYWORDS = frozenset((
    "bool", "broadcast", "chan", "clock", "commit", "const", "default", "do", "double",
    "else", "exists", "false", "for", "forall", "guard", "if", "imply", "init", "int",
    "meta", "not", "or", "and", "priority", "process", "progress", "return", "scalar",
    "select", "state", "struct", "sum", "sync", "system", "trans", "true", "typedef",
    "urgent", "void", "while", "deadlock", "assign", "inf", "sup", "bounds", "string"))
"""Words UPPAAL reserves (https://docs.uppaal.org/language-reference/reserved-keywords):
a name of the network that is one of them cannot be exported."""

_IDENT = re.compile(r"^[A-Za-z_]\w*$")


def _check_names(net: Network) -> None:
    bad = []
    names = [a.name for a in net.automata] + list(net.channels) + list(net.variables)
    names += list(net.constants) + [c for c in net.clock_names if "." not in c]
    names += [c for a in net.declared for c in a.clocks]
    names += [loc.name for a in net.automata for loc in a.locations]
    for n in dict.fromkeys(names):
        if not _IDENT.match(n) or n in KEYWORDS:
            bad.append(n)
    if bad:
        raise ValueError(f"cannot export to UPPAAL: {bad} are not UPPAAL identifiers (a letter "
                         f"or '_' then letters, digits, '_'; not a reserved word)")


def _clock_names(net: Network) -> list[dict[int, str]]:
    """Per automaton, how its template names each clock index (its own clocks unqualified)."""
    out = []
    for a in net.declared:
        names = {k + 1: c for k, c in enumerate(net.clock_names) if "." not in c}
        for c in a.clocks:
            full = c if c in net.clock_names else f"{a.name}.{c}"
            names[net.clock_names.index(full) + 1] = c
        out.append(names)
    return out


def _query_clock_names(net: Network) -> dict[int, str]:
    """How a query names each clock: shared ones plainly, local ones through their process."""
    names = {k + 1: c for k, c in enumerate(net.clock_names)}
    for a in net.declared:
        for c in a.clocks:
            full = c if c in net.clock_names else f"{a.name}.{c}"
            names[net.clock_names.index(full) + 1] = f"{a.name}.{c}"
    return names


def _constraint(c: Constraint, names: dict[int, str]) -> str:
    op = "<" if c.strict else "<="
    if c.j == 0:
        return f"{names[c.i]} {op} {c.bound}"
    if c.i == 0:  # 0 - x <= b is x >= -b
        return f"{names[c.j]} {'>' if c.strict else '>='} {-c.bound}"
    return f"{names[c.i]} - {names[c.j]} {op} {c.bound}"


def _var_guard(g: VarGuard) -> str:
    return f"{g.var} {g.op} {g.value}"


def _update(u: Update) -> str:
    if u.source is None:
        return f"{u.var} = {u.offset}"
    if u.offset == 0:
        return f"{u.var} = {u.source}"
    return f"{u.var} = {u.source} {'+' if u.offset > 0 else '-'} {abs(u.offset)}"


def _predicate(net: Network, p: Predicate, clocks: dict[int, str]) -> str:
    terms = []
    for t in p.terms:
        atoms = [f"{'!' if neg else ''}{net.automata[a].name}."
                 f"{net.automata[a].locations[k].name}" for a, k, neg in t.locations]
        atoms += [_var_guard(g) for g in t.variables]
        atoms += [_constraint(c, clocks) for c in t.clocks]
        if t.deadlock:
            atoms.append("deadlock")
        terms.append(" && ".join(atoms) if atoms else "true")
    if not terms:
        return "false"
    return " || ".join(f"({t})" if len(terms) > 1 and "&&" in t else t for t in terms)


def _formula(net: Network, q: Query) -> tuple[str, str]:
    """The query in UPPAAL's syntax, and the comment that goes with it."""
    clocks = _query_clock_names(net)
    p = _predicate(net, q.predicate, clocks)
    if q.kind == "reach":
        return f"E<> {p}", q.text
    if q.kind == "invariant":
        return f"A[] {p}", q.text
    if q.kind == "sup":
        return f"sup{{{p}}}: {clocks[q.clock]}", q.text
    assert q.target is not None
    return (f"({p}) --> ({_predicate(net, q.target, clocks)})",
            f"{q.text}: UPPAAL's --> has no time bound; checking 'within {q.within}' needs "
            f"an observer automaton with a clock reset when the premise becomes true")


def _declaration(net: Network) -> str:
    lines = []
    for name, value in net.constants.items():
        lines.append(f"const int {name} = {value};")
    shared = [c for c in net.clock_names if "." not in c
              and not any(c in a.clocks for a in net.declared)]
    if shared:
        lines.append(f"clock {', '.join(shared)};")
    for kind, word in (("binary", "chan"), ("broadcast", "broadcast chan")):
        chans = [c for c, k in net.channels.items() if k == kind]
        if chans:
            lines.append(f"{word} {', '.join(chans)};")
    for name, (lo, hi, init) in net.variables.items():
        lines.append(f"int[{lo},{hi}] {name} = {init};")
    return "\n".join(lines)


def _label(parent: ET.Element, kind: str, text: str) -> None:
    if text:
        ET.SubElement(parent, "label", kind=kind).text = text


def to_uppaal_xml(net: Network, queries: Iterable[str | Query] = ()) -> str:
    """``net`` (and ``queries``) as the text of an UPPAAL 4.x ``.xml`` model file.

    Parameters
    ----------
    net : Network
        The network; every name in it must be an UPPAAL identifier.
    queries : iterable of str or Query
        Written to ``<queries>`` in UPPAAL's syntax, each with a comment holding des-robot's
        own text. A bounded response ``p --> q within T`` is written as ``p --> q``: UPPAAL
        has no bounded leads-to, and the bound needs an observer automaton there (the
        comment says so).

    Returns
    -------
    str
        The XML document, with UPPAAL's DOCTYPE line; ``<``, ``&`` and the like escaped.

    Raises
    ------
    ValueError
        Naming the names that UPPAAL would not read (not identifiers, or reserved words).
    DeclarationError
        If a query string cannot be read.
    """
    _check_names(net)
    parsed = [parse_query(net, q) if isinstance(q, str) else q for q in queries]
    root = ET.Element("nta")
    ET.SubElement(root, "declaration").text = _declaration(net)
    ids = 0
    for a, declared, names in zip(net.automata, net.declared, _clock_names(net), strict=True):
        t = ET.SubElement(root, "template")
        ET.SubElement(t, "name").text = a.name
        ET.SubElement(t, "declaration").text = (f"clock {', '.join(declared.clocks)};"
                                                if declared.clocks else "")
        loc_ids = []
        for loc in a.locations:
            loc_ids.append(f"id{ids}")
            ids += 1
            el = ET.SubElement(t, "location", id=loc_ids[-1])
            ET.SubElement(el, "name").text = loc.name
            _label(el, "invariant", " && ".join(_constraint(c, names) for c in loc.invariant))
            if loc.urgent:
                ET.SubElement(el, "urgent")
            if loc.committed:
                ET.SubElement(el, "committed")
        ET.SubElement(t, "init", ref=loc_ids[a.initial])
        for e in a.edges:
            el = ET.SubElement(t, "transition")
            ET.SubElement(el, "source", ref=loc_ids[e.source])
            ET.SubElement(el, "target", ref=loc_ids[e.target])
            guard = [_constraint(c, names) for c in e.guard] + [_var_guard(g) for g in e.var_guard]
            _label(el, "guard", " && ".join(guard))
            if e.channel is not None:
                _label(el, "synchronisation", f"{e.channel}{'!' if e.send else '?'}")
            assign = [f"{names[k]} = 0" for k in e.resets] + [_update(u) for u in e.updates]
            _label(el, "assignment", ", ".join(assign))
            ET.SubElement(el, "label", kind="comments").text = e.label
    ET.SubElement(root, "system").text = f"system {', '.join(a.name for a in net.automata)};"
    if parsed:
        qs = ET.SubElement(root, "queries")
        for q in parsed:
            formula, comment = _formula(net, q)
            el = ET.SubElement(qs, "query")
            ET.SubElement(el, "formula").text = formula
            ET.SubElement(el, "comment").text = comment
    ET.indent(root)
    body = ET.tostring(root, encoding="unicode")
    return f"<?xml version=\"1.0\" encoding=\"utf-8\"?>\n{DOCTYPE}\n{body}\n"

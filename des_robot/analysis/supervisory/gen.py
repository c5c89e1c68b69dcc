"""libFAUDES's ``.gen`` token format: write an automaton, read one back.

The writer emits a ``System`` (controllable events flagged ``+C+``, unobservable ones ``o``),
with state names quoted; when a state name cannot be a libFAUDES symbol (white space, ``#``
or a double quote in it) the states are written by index, ``1..n``, instead. The reader takes
what libFAUDES and DESTool write: plain ``Generator`` and ``System`` files, named or indexed
states, ``<Consecutive>`` index ranges and ``%`` comments. Events without ``C`` are
uncontrollable, as libFAUDES reads them.
"""

from __future__ import annotations

import bisect
import re
from pathlib import Path

import numpy as np

from des_robot.analysis.supervisory.arrays import Arrays
from des_robot.core.automaton import Event
from des_robot.errors import GenFormatError, SupervisoryError

__all__ = ["MAX_STATES", "parse_gen", "write_gen"]

MAX_STATES = 100_000
"""The most states a section's ``<Consecutive>`` ranges may name together (the tokens before
them counted too): ``<Consecutive> 1 9999999999 </Consecutive>`` would otherwise fill the
memory before anything is said. Reading 100,000 states takes about 10 s and 130 MB; a
million took 90 s and 840 MB."""

_SYMBOL = re.compile(r'[!-~]+')
_TOKEN = re.compile(r'%[^\n]*|<[^>]*>|"(?:[^"\\]|\\.)*"|[^\s<>"%]+|\S')
_SECTIONS = ("Alphabet", "States", "TransRel", "InitStates", "MarkedStates")


def _valid(name: str) -> bool:
    return bool(_SYMBOL.fullmatch(name)) and "#" not in name and '"' not in name


def _quote(name: str) -> str:
    return f'"{name}"'


def write_gen(a: Arrays) -> str:
    """The ``.gen`` text of ``a``."""
    bad = [e.name for e in a.events if not _valid(e.name)]
    if bad:
        raise SupervisoryError(f"automaton {a.name!r}: event names {bad!r} cannot be libFAUDES "
                               f"symbols (no white space, '#' or '\"')")
    names = a.names()
    named = all(_valid(s) for s in names)
    label = [_quote(s) for s in names] if named else [str(i + 1) for i in range(a.n)]
    title = a.name.replace('"', "'")
    out = [f'<Generator name="{title}" ftype="System">', "", "<Alphabet>"]
    for e in a.events:
        flags = ("C" if e.controllable else "") + ("" if e.observable else "o")
        out.append(_quote(e.name) + (f" +{flags}+" if flags else ""))
    out += ["</Alphabet>", "", "<States>"]
    out += label
    out += ["</States>", "", "<TransRel>"]
    enames = [_quote(e) for e in a.event_names]
    out += [f"{label[s]} {enames[e]} {label[d]}"
            for s, e, d in zip(a.src.tolist(), a.ev.tolist(), a.dst.tolist(), strict=True)]
    out += ["</TransRel>", "", "<InitStates>", label[a.init], "</InitStates>", "",
            "<MarkedStates>"]
    out += [label[i] for i in np.flatnonzero(a.marked).tolist()]
    out += ["</MarkedStates>", "", "</Generator>", ""]
    return "\n".join(out)


class _Reader:
    def __init__(self, text: str, where: str) -> None:
        self.where = where
        self.starts = [0] + [m.end() for m in re.finditer("\n", text)]
        self.tokens = [(m.group(), m.start()) for m in _TOKEN.finditer(text)
                       if not m.group().startswith("%")]
        self.i = 0

    def line(self, pos: int) -> int:
        return bisect.bisect_right(self.starts, pos)

    def fail(self, message: str, pos: int | None = None) -> GenFormatError:
        if pos is None:
            pos = self.tokens[min(self.i, len(self.tokens) - 1)][1] if self.tokens else 0
        return GenFormatError(f"{self.where}:{self.line(pos)}: {message}")

    def peek(self) -> str | None:
        return self.tokens[self.i][0] if self.i < len(self.tokens) else None

    def take(self) -> tuple[str, int]:
        if self.i >= len(self.tokens):
            raise self.fail("unexpected end of file", self.tokens[-1][1] if self.tokens else 0)
        tok = self.tokens[self.i]
        self.i += 1
        return tok

    def body(self, tag: str) -> list[tuple[str, int]]:
        """Tokens up to ``</tag>`` (after ``<tag>``); empty for ``<tag/>``."""
        tok, pos = self.take()
        if re.fullmatch(rf"<\s*{tag}\s*/\s*>", tok):
            return []
        if not re.fullmatch(rf"<\s*{tag}(\s[^>]*)?>", tok):
            raise self.fail(f"expected <{tag}>, found {tok!r}", pos)
        out: list[tuple[str, int]] = []
        while True:
            tok, pos = self.take()
            if re.fullmatch(rf"</\s*{tag}\s*>", tok):
                return out
            out.append((tok, pos))


def _unquote(tok: str) -> str:
    return tok[1:-1].replace('\\"', '"') if tok.startswith('"') else tok


def _expand(r: _Reader, toks: list[tuple[str, int]], what: str) -> list[tuple[str, int]]:
    """Replace ``<Consecutive> a b </Consecutive>`` by the indices a..b."""
    out: list[tuple[str, int]] = []
    i = 0
    while i < len(toks):
        tok, pos = toks[i]
        if re.fullmatch(r"<\s*Consecutive\s*>", tok):
            if i + 3 >= len(toks) or not re.fullmatch(r"</\s*Consecutive\s*>",
                                                      toks[i + 3][0]):
                raise r.fail(f"{what}: <Consecutive> must hold two indices", pos)
            lo, hi = toks[i + 1][0], toks[i + 2][0]
            if not (lo.isdigit() and hi.isdigit()):
                raise r.fail(f"{what}: <Consecutive> must hold two indices", pos)
            count = max(0, int(hi) - int(lo) + 1)
            if len(out) + count > MAX_STATES:
                raise r.fail(f"{what}: <Consecutive> {lo} {hi} names {count} states; "
                             f"des-robot reads at most {MAX_STATES} states", pos)
            out += [(str(k), pos) for k in range(int(lo), int(hi) + 1)]
            i += 4
            continue
        if tok.startswith("<"):
            raise r.fail(f"{what}: unexpected {tok!r}", pos)
        out.append((tok, pos))
        i += 1
    return out


def parse_gen(text: str, where: str = "<text>") -> Arrays:
    """Read ``.gen`` text; errors name ``where`` and the line."""
    r = _Reader(text, where)
    tok, pos = r.take()
    m = re.fullmatch(r"<\s*Generator(\s[^>]*)?>", tok)
    if not m:
        raise r.fail(f"expected <Generator>, found {tok!r}", pos)
    name_m = re.search(r'name\s*=\s*"([^"]*)"', m.group(1) or "")
    name = name_m.group(1) if name_m else ""
    nxt = r.peek()
    if nxt is not None and nxt.startswith('"'):
        name = _unquote(r.take()[0])  # the older format: the name after the tag
    name = name or Path(where).stem or "generator"

    events: list[Event] = []
    seen_ev: set[str] = set()
    toks = r.body("Alphabet")
    for i, (tok, pos) in enumerate(toks):
        if tok.startswith("+") and tok.endswith("+") and len(tok) >= 2:
            if not events or i == 0:
                raise r.fail(f"event flags {tok!r} follow no event", pos)
            flags = tok[1:-1]
            unknown = sorted(set(flags) - set("CcOoFfAa"))
            if unknown:
                raise r.fail(f"unknown event flags {unknown!r} in {tok!r}", pos)
            prev = events[-1]
            events[-1] = Event(prev.name, controllable="C" in flags,
                               observable="o" not in flags)
            continue
        if tok.startswith("<"):
            raise r.fail(f"Alphabet: unexpected {tok!r}", pos)
        label = _unquote(tok)
        if label in seen_ev:
            raise r.fail(f"event {label!r} is declared twice", pos)
        seen_ev.add(label)
        events.append(Event(label, controllable=False))
    eindex = {e.name: i for i, e in enumerate(events)}

    state_names: list[str] = []
    sindex: dict[str, int] = {}
    by_number: dict[int, int] = {}
    toks = _expand(r, r.body("States"), "States")
    next_index = 1  # libFAUDES numbers states 1, 2, ... in the order declared
    i = 0
    while i < len(toks):
        tok, pos = toks[i]
        explicit, step = None, 1
        m_idx = re.fullmatch(r"([^\s\"]+)#(\d+)", tok)
        if m_idx:  # libFAUDES writes "name#index" when the indices are not consecutive
            tok, explicit = m_idx.group(1), int(m_idx.group(2))
        elif i + 1 < len(toks) and re.fullmatch(r"#\d+", toks[i + 1][0]):
            explicit, step = int(toks[i + 1][0][1:]), 2
        if tok.isdigit():
            explicit, s = int(tok), tok
        else:
            s = _unquote(tok)
        number = next_index if explicit is None else explicit
        if s in sindex or number in by_number:
            raise r.fail(f"state {s!r} is declared twice", pos)
        sindex[s] = by_number[number] = len(state_names)
        next_index = number + 1
        state_names.append(s)
        i += step

    def state(tok: str, pos: int, what: str) -> int:
        if tok.isdigit() and int(tok) in by_number:
            return by_number[int(tok)]
        if _unquote(tok) in sindex:
            return sindex[_unquote(tok)]
        raise r.fail(f"{what} names undeclared state {_unquote(tok)!r}", pos)

    toks = r.body("TransRel")
    if len(toks) % 3:
        last = toks[-(len(toks) % 3)][1]
        raise r.fail("TransRel: transitions must be triples (source event target)", last)
    src, ev, dst = [], [], []
    for j in range(0, len(toks), 3):
        (a, pa), (e, pe), (b, pb) = toks[j:j + 3]
        for t, p in ((a, pa), (e, pe), (b, pb)):
            if t.startswith("<") or (t.startswith("+") and t.endswith("+")):
                raise r.fail(f"TransRel: unexpected {t!r}", p)
        src.append(state(a, pa, "a transition"))
        if _unquote(e) not in eindex:
            raise r.fail(f"a transition names event {_unquote(e)!r} missing from the "
                         f"Alphabet", pe)
        ev.append(eindex[_unquote(e)])
        dst.append(state(b, pb, "a transition"))
    inits = [state(t, p, "InitStates") for t, p in _expand(r, r.body("InitStates"),
                                                            "InitStates")]
    marks = [state(t, p, "MarkedStates") for t, p in _expand(r, r.body("MarkedStates"),
                                                              "MarkedStates")]
    # libFAUDES may add further sections (attributes); skip them up to the end tag
    while True:
        tok, pos = r.take()
        if re.fullmatch(r"</\s*Generator\s*>", tok):
            break
    if not state_names:  # libFAUDES writes an empty language (e.g. an empty SupCon) so
        none = np.zeros(0, dtype=np.int64)
        return Arrays(name, events, 0, np.zeros(1, dtype=bool), none, none, none,
                      names=["0"])
    if len(set(inits)) != 1:
        raise GenFormatError(f"{where}: automaton {name!r} has {len(set(inits))} initial "
                             f"states; des-robot automata have exactly one")
    marked = np.zeros(len(state_names), dtype=bool)
    marked[marks] = True
    return Arrays(name, events, inits[0], marked, np.array(src, dtype=np.int64),
                  np.array(ev, dtype=np.int64), np.array(dst, dtype=np.int64),
                  names=state_names)

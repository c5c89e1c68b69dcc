"""Difference-bound matrices: zones of clock valuations as free functions on numpy arrays.

A zone over clocks ``x_1..x_n`` (``x_0`` the constant zero) is an ``(n+1) x (n+1)`` matrix
``Z`` whose entry ``Z[i, j]`` bounds ``x_i - x_j`` (Bengtsson and Yi, "Timed Automata:
Semantics, Algorithms and Tools", 2004, section 4). A bound ``(c, <)`` or ``(c, <=)`` is one
int64, ``2*c`` if strict and ``2*c + 1`` if not, so that the order of the integers is the
order of the bounds and ``(c, <) < (c, <=)``; :data:`INF` stands for no bound. Every function
takes and returns *canonical* (closed) matrices and never changes its argument; an empty zone
is ``None``.

Examples
--------
>>> z = up(zero(2))                         # x == y, both free to grow
>>> z = constrain(z, 1, 0, bound(5, False))  # x <= 5
>>> z = reset(z, [2])                        # y := 0
>>> z = constrain(up(z), 0, 2, bound(-1, True))  # y > 1
>>> to_string(z, ["x", "y"])
'x>1 && y>1 && x-y<=5 && x-y>=0'
>>> constrain(z, 2, 0, bound(1, False)) is None   # y <= 1 too: empty
True
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from fractions import Fraction

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "INF",
    "LE_ZERO",
    "add",
    "bound",
    "close",
    "constrain",
    "contains",
    "decode",
    "down",
    "extrapolate",
    "extrapolate_lu",
    "free",
    "includes",
    "intersect",
    "reset",
    "subtract",
    "to_string",
    "up",
    "zero",
]

DBM = NDArray[np.int64]
INF = 1 << 60
"""No bound (``x_i - x_j < infinity``)."""
LE_ZERO = 1
"""The bound ``(0, <=)``."""


def bound(c: int, strict: bool) -> int:
    """The encoding of ``(c, <)`` (``strict``) or ``(c, <=)``."""
    return 2 * c + (0 if strict else 1)


def decode(b: int) -> tuple[int, bool] | None:
    """``(c, strict)`` of an encoded bound, ``None`` for :data:`INF`."""
    if b >= INF:
        return None
    return b >> 1, not b & 1


_HALF = INF >> 1


def _add(a: DBM, b: DBM) -> DBM:
    """Bound sums, elementwise with broadcasting: values add, strict if either is.

    Finite bounds stay far below ``INF / 2`` in magnitude, so a sum with an ``INF`` term is
    the only one that lands above ``INF / 2``: one comparison saturates it back to ``INF``.
    """
    s = ((a >> 1) + (b >> 1)) * 2 + (a & b & 1)
    return np.where(s >= _HALF, INF, s)


def add(a: int, b: int) -> int:
    """The sum of two encoded bounds (strict if either is)."""
    if a >= INF or b >= INF:
        return INF
    return ((a >> 1) + (b >> 1)) * 2 + (a & b & 1)


def zero(n: int) -> DBM:
    """The zone where all ``n`` clocks are 0."""
    return np.full((n + 1, n + 1), LE_ZERO, dtype=np.int64)


def close(z: DBM) -> DBM | None:
    """The canonical form by Floyd-Warshall shortest paths; ``None`` if the zone is empty."""
    z = z.copy()
    for k in range(z.shape[0]):
        np.minimum(z, _add(z[:, k:k + 1], z[k:k + 1, :]), out=z)
        if z[k, k] < LE_ZERO:
            return None
    if (np.diagonal(z) < LE_ZERO).any():
        return None
    return z


def constrain(z: DBM, i: int, j: int, b: int) -> DBM | None:
    """``z`` and ``x_i - x_j`` bounded by ``b``, closed incrementally; ``None`` if empty.

    Only the paths through the tightened entry can get shorter, so two pivot rounds (on
    ``i`` and ``j``) restore canonical form (Bengtsson and Yi 2004, section 4.2, ``and``).
    """
    if b >= z[i, j]:
        return z
    if add(int(z[j, i]), b) < LE_ZERO:
        return None
    z = z.copy()
    z[i, j] = b
    for k in (i, j):
        np.minimum(z, _add(z[:, k:k + 1], z[k:k + 1, :]), out=z)
    return z


def up(z: DBM) -> DBM:
    """The delay successors: every clock's upper bound removed (differences kept)."""
    z = z.copy()
    z[1:, 0] = INF
    return z


def down(z: DBM) -> DBM:
    """The delay predecessors: every clock's lower bound relaxed to ``>= 0``.

    A point below ``z``'s upper bounds and within its differences reaches ``z`` by waiting
    (canonical form makes ``x_i - x_j`` bounds cover the waits), so dropping the lower bounds
    and closing is exact.
    """
    z = z.copy()
    z[0, 1:] = LE_ZERO
    closed = close(z)
    if closed is None:  # only grows a non-empty zone
        raise AssertionError("down emptied a zone")
    return closed


def subtract(z: DBM, d: DBM) -> list[DBM]:
    """``z`` minus ``d`` as disjoint zones: per bound of ``d``, the part of ``z`` beyond it."""
    pieces: list[DBM] = []
    rest: DBM | None = z
    n = z.shape[0]
    for i in range(n):
        for j in range(n):
            b = int(d[i, j])
            if rest is None:
                return pieces
            if i == j or b >= INF or b >= rest[i, j]:
                continue
            # not (x_i - x_j < c) is x_j - x_i <= -c: the encoding of the negation is 1 - b
            beyond = constrain(rest, j, i, 1 - b)
            if beyond is not None:
                pieces.append(beyond)
            rest = constrain(rest, i, j, b)
    return pieces


def reset(z: DBM, clocks: Iterable[int]) -> DBM:
    """``z`` with each clock of ``clocks`` set to 0 (stays canonical)."""
    z = z.copy()
    for x in clocks:
        z[x, :] = z[0, :]
        z[:, x] = z[:, 0]
        z[x, x] = LE_ZERO
    return z


def free(z: DBM, x: int) -> DBM:
    """``z`` with every constraint on clock ``x`` removed but ``x >= 0`` (stays canonical)."""
    z = z.copy()
    z[x, :] = INF
    z[:, x] = z[:, 0]
    z[x, x] = LE_ZERO
    return z


def includes(big: DBM, small: DBM) -> bool:
    """Whether ``small`` is a subset of ``big`` (both canonical and non-empty)."""
    return bool((small <= big).all())


def intersect(a: DBM, b: DBM) -> DBM | None:
    """The intersection of two zones, ``None`` if empty."""
    return close(np.minimum(a, b))


def extrapolate(z: DBM, m: Sequence[int]) -> DBM:
    """Maximal-bound extrapolation ``Extra_M`` (``m[i]`` the largest constant of clock i).

    A bound ``x_i - x_j <= c`` beyond ``m[i]`` is dropped, one below ``-m[j]`` becomes
    ``< -m[j]``; then the result is closed again. This is the classic normalisation (Bengtsson
    and Yi 2004, section 4.3; Behrmann, Bouyer, Larsen and Pelanek, "Lower and Upper Bounds in
    Zone Based Abstractions of Timed Automata", 2004, where it is called ``Extra_M``). It is
    exact for reachability on automata without diagonal constraints; with ``x - y ~ c``
    guards it may over-approximate (Bouyer, "Untameable Timed Automata!", 2003).
    """
    mm = np.asarray(m, dtype=np.int64)
    upper = (2 * mm + 1)[:, None]          # (m_i, <=) per row
    lower = (-2 * mm)[None, :]             # (-m_j, <) per column
    out = np.where((z < INF) & (z > upper), INF, z)
    out = np.where(out < lower, lower, out)
    np.fill_diagonal(out, LE_ZERO)
    if (out == z).all():  # nothing beyond the constants: still canonical
        return z
    closed = close(out)
    if closed is None:  # extrapolation only enlarges a non-empty zone
        raise AssertionError("extrapolation emptied a zone")
    return closed


def extrapolate_lu(z: DBM, lower: Sequence[int], upper: Sequence[int]) -> DBM:
    """Lower/upper-bound extrapolation ``Extra+_LU`` (a negative constant: never compared).

    ``lower[i]`` is the largest constant ``x_i`` is compared with from below (``x_i > c``,
    ``x_i >= c``), ``upper[i]`` from above (``x_i < c``, ``x_i <= c``). With ``c_ij`` the
    bound of ``x_i - x_j``: an entry beyond ``L(x_i)`` is dropped, so is the row of a clock
    already above ``L(x_i)`` and, but for the lower bound itself, the column of a clock
    above ``U(x_j)``, whose lower bound becomes ``> U(x_j)`` (Behrmann, Bouyer, Larsen and
    Pelanek, "Lower and Upper Bounds in Zone-Based Abstractions of Timed Automata", STTT
    2006, section 4, ``Extra+_LU``). The result holds :func:`extrapolate`'s zone and more:
    only points that some point of ``z`` simulates (it can take every step they can, to
    points that again simulate theirs), so reachability of locations, and the largest value
    of a clock compared only from below, are kept exactly on diagonal-free automata. A point
    it adds may be stuck where its simulator is not, so ``deadlock`` cannot be read on it.

    Examples
    --------
    A clock ``r`` no guard reads from above keeps only its upper bounds:

    >>> z = constrain(constrain(up(zero(2)), 1, 0, bound(4, False)), 0, 1, bound(-3, False))
    >>> to_string(z, ["x", "r"])
    'x>=3 && x<=4 && r>=3 && r<=4 && x-r==0'
    >>> to_string(extrapolate_lu(z, [0, 9, 9], [0, 9, -1]), ["x", "r"])
    'x>=3 && x<=4 && r<=4 && x-r>=0'
    """
    lo = np.asarray(lower, dtype=np.int64)
    hi = np.asarray(upper, dtype=np.int64)
    row0 = z[0]
    # (L_i, <=) per row; -infinity: every bound is beyond it
    drop = z > np.where(lo < 0, -INF, 2 * lo + 1)[:, None]
    # a lower bound beyond L(x_i): -c_0i > L_i, i.e. c_0i below (-L_i, <)
    drop |= (row0 < np.where(lo < 0, INF, -2 * lo))[:, None]
    beyond_u = row0 < np.where(hi < 0, INF, -2 * hi)  # lower bound of x_j beyond U(x_j)
    drop[1:, :] |= beyond_u[None, :]
    drop[0, :] = False
    np.fill_diagonal(drop, False)
    out = np.where(drop, INF, z)
    out[0] = np.where(beyond_u, np.where(hi < 0, LE_ZERO, -2 * hi), out[0])
    changed = out != z
    if not changed.any():
        return z
    never = hi < 0
    never[0] = False
    if not changed[:, ~never].any():
        # only the lower bounds of clocks never compared from above were dropped: the
        # closure is known, x_i - x_j <= (upper bound of x_i) for such x_j
        return _lower_freed(z, never)
    closed = close(out)
    if closed is None:  # the abstraction only enlarges a non-empty zone
        raise AssertionError("extrapolation emptied a zone")
    return closed


def _lower_freed(z: DBM, columns: NDArray[np.bool_]) -> DBM:
    """``z`` with every lower bound of the clocks in ``columns`` removed (stays canonical)."""
    out = z.copy()
    out[:, columns] = z[:, :1]
    out[0, columns] = LE_ZERO
    idx = np.flatnonzero(columns)
    out[idx, idx] = LE_ZERO
    return out


def contains(z: DBM, point: Sequence[Fraction | int]) -> bool:
    """Whether the valuation ``point`` (``point[0]`` is 0) lies in ``z``."""
    n = z.shape[0]
    for i in range(n):
        for j in range(n):
            b = int(z[i, j])
            if b >= INF:
                continue
            d = point[i] - point[j]
            c = b >> 1
            if d > c or (d == c and not b & 1):
                return False
    return True


def _atom(b: int, left: str, right: str | None, negate: bool) -> str:
    c, strict = b >> 1, not b & 1
    if negate:  # the bound on x_0 - x_j is a lower bound on x_j
        return f"{left}{'>' if strict else '>='}{-c}"
    name = left if right is None else f"{left}-{right}"
    return f"{name}{'<' if strict else '<='}{c}"


def to_string(z: DBM | None, names: Sequence[str]) -> str:
    """A readable form: bounds per clock, then differences not implied by them."""
    if z is None:
        return "false"
    n = z.shape[0]
    parts: list[str] = []
    for i in range(1, n):
        lo, hi = int(z[0, i]), int(z[i, 0])
        x = names[i - 1]
        if hi < INF and lo == -hi + 2 and hi & 1:  # x <= c and x >= c
            parts.append(f"{x}=={hi >> 1}")
            continue
        if lo < LE_ZERO:
            parts.append(_atom(lo, x, None, True))
        if hi < INF:
            parts.append(_atom(hi, x, None, False))
    for i in range(1, n):
        for j in range(1, n):
            b = int(z[i, j])
            if i == j or b >= INF:
                continue
            implied = add(int(z[i, 0]), int(z[0, j]))
            if b < implied:
                if j < i and int(z[j, i]) < INF and int(z[j, i]) == -b + 2 and b & 1:
                    continue  # an equality, written once below
                if i < j and int(z[j, i]) < INF and int(z[j, i]) == -b + 2 and b & 1:
                    parts.append(f"{names[i - 1]}-{names[j - 1]}=={b >> 1}")
                    continue
                if j < i:  # a lower bound on x_j - x_i reads better the other way round
                    parts.append(_atom(b, f"{names[j - 1]}-{names[i - 1]}", None, True))
                else:
                    parts.append(_atom(b, names[i - 1], names[j - 1], False))
    return " && ".join(parts) if parts else "true"

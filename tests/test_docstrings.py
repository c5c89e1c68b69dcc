"""The public API's docstrings: every callable that takes parameters documents them (numpydoc).

The public callables are what ``des_robot`` exports (its ``__all__``, and the ``__all__`` of
every module it exports, such as :mod:`des_robot.analysis.checks`), what
:mod:`des_robot.supervisory` exports (model files import ``Supervisor`` from it), and the
public methods of the exported classes (names not starting with ``_``, defined in
``des_robot``, inherited ones included). A class's parameters are its constructor's,
documented in the class docstring; an enumeration's constructor is the standard library's.
Each one that takes parameters (beyond ``self``/``cls``) must have a numpydoc ``Parameters``
section naming exactly the signature's parameters, so that the section cannot go stale.
"""

from __future__ import annotations

import enum
import inspect
import types
from collections.abc import Callable, Iterator
from typing import Any

import pytest

import des_robot
import des_robot.supervisory

docscrape = pytest.importorskip("numpydoc.docscrape")


def _exports() -> Iterator[tuple[str, Any]]:
    """Each exported name with its value, following exported modules' ``__all__``."""
    seen: set[str] = set()

    def walk(module: types.ModuleType) -> Iterator[tuple[str, Any]]:
        for name in module.__all__:
            value = getattr(module, name)
            if isinstance(value, types.ModuleType):
                if value.__name__ not in seen and hasattr(value, "__all__"):
                    seen.add(value.__name__)
                    yield from walk(value)
            else:
                yield f"{module.__name__}.{name}", value

    for root in (des_robot, des_robot.supervisory):
        seen.add(root.__name__)
        yield from walk(root)


def _ours(obj: Any) -> bool:
    return (getattr(obj, "__module__", None) or "").startswith("des_robot")


def public_callables() -> dict[str, Callable[..., Any]]:
    """The public functions, classes and methods, by dotted name (each object once)."""
    found: dict[int, tuple[str, Callable[..., Any]]] = {}
    for qualname, obj in _exports():
        if not (inspect.isclass(obj) or inspect.isfunction(obj)) or not _ours(obj):
            continue
        found.setdefault(id(obj), (qualname, obj))
        if not inspect.isclass(obj):
            continue
        for klass in obj.__mro__:
            if not _ours(klass):
                continue
            for name, member in vars(klass).items():
                if name.startswith("_"):
                    continue
                func = member.__func__ if isinstance(member, staticmethod | classmethod) \
                    else member
                if inspect.isfunction(func):
                    found.setdefault(id(func), (f"{qualname}.{name}", getattr(obj, name)))
    return dict(found.values())


def parameters(obj: Callable[..., Any]) -> list[inspect.Parameter]:
    """The parameters a caller passes: the constructor's for a class, without self/cls.

    An enumeration's constructor is the standard library's (look-up by value), not ours.
    """
    if inspect.isclass(obj) and issubclass(obj, enum.Enum):
        return []
    try:
        signature = inspect.signature(obj)
    except (TypeError, ValueError):  # pragma: no cover - every export has a signature
        return []
    return [p for p in signature.parameters.values() if p.name not in ("self", "cls")]


def documented(obj: Callable[..., Any]) -> list[str] | None:
    """The names in the numpydoc ``Parameters`` section, or None when there is none."""
    text = inspect.getdoc(obj) or ""
    section = docscrape.NumpyDocString(text)["Parameters"]
    if not section:
        return None
    names: list[str] = []
    for entry in section:
        names.extend(part.strip() for part in entry.name.split(","))
    return names


def _spelled(p: inspect.Parameter) -> set[str]:
    """How a parameter may be written in the section (``*args`` or ``args``)."""
    star = {p.VAR_POSITIONAL: "*", p.VAR_KEYWORD: "**"}.get(p.kind, "")
    return {p.name, star + p.name}


CALLABLES = public_callables()
WITH_PARAMETERS = {name: obj for name, obj in CALLABLES.items() if parameters(obj)}


def test_the_collection_is_what_the_package_exports() -> None:
    # a guard against a collector that finds nothing and so passes: the declarations a model
    # file uses, a scenario recipe, a check and a method are all in it
    for name in ("des_robot.Automaton", "des_robot.Robot", "des_robot.DecisionTable",
                 "des_robot.navigator", "des_robot.analysis.checks.leads_to",
                 "des_robot.Automaton.step", "des_robot.Simulation.run",
                 "des_robot.supervisory.supcon", "des_robot.supervisory.Supervisor.disabled"):
        assert name in WITH_PARAMETERS, name
    assert len(WITH_PARAMETERS) > 100


def test_every_public_callable_with_parameters_has_a_parameters_section() -> None:
    missing = sorted(name for name, obj in WITH_PARAMETERS.items() if documented(obj) is None)
    assert not missing, (f"{len(missing)} of {len(WITH_PARAMETERS)} public callables with "
                         "parameters have no numpydoc Parameters section:\n  "
                         + "\n  ".join(missing))


@pytest.mark.parametrize("name", sorted(WITH_PARAMETERS))
def test_the_parameters_section_names_the_signature(name: str) -> None:
    obj = WITH_PARAMETERS[name]
    names = documented(obj)
    if names is None:
        pytest.skip("no Parameters section (reported by the test above)")
    signature = parameters(obj)
    undocumented = [p.name for p in signature if not _spelled(p) & set(names)]
    allowed = set().union(*(_spelled(p) for p in signature))
    stale = [n for n in names if n not in allowed]
    assert not undocumented, f"{name}: signature parameters not documented: {undocumented}"
    assert not stale, f"{name}: documented but not in the signature: {stale}"


def test_the_checks_catch_a_stale_section() -> None:
    # the comparison above, on a function whose section names a parameter it no longer has
    def f(a: int, *, b: int = 0) -> None:
        """Do nothing.

        Parameters
        ----------
        a, old : int
            Two names, one stale.
        """

    assert documented(f) == ["a", "old"]
    assert [p.name for p in parameters(f)] == ["a", "b"]

"""``--set NAME=VALUE``: a scenario function's parameters from the command line's text.

The library takes a scenario's parameters as Python values
(:func:`~des_robot.experiments.scenario.load_scenario`); turning the command line's text into
them, and the messages that name ``--set``, live here.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from des_robot.errors import ModelLoadError

__all__ = ["from_text", "parse_set", "scenario_settings"]

_WHAT = {bool: "true or false", int: "a whole number", float: "a finite number"}
TRUE, FALSE = ("true", "1", "yes", "on"), ("false", "0", "no", "off")


def parse_set(items: list[str] | None) -> dict[str, str]:
    """``["robots=3", ...]`` as ``{"robots": "3"}``.

    Raises
    ------
    ValueError
        For an item without ``=`` or a name given twice, naming it as ``--set`` does.
    """
    out: dict[str, str] = {}
    for item in items or ():
        name, eq, value = item.partition("=")
        if not eq or not name.strip():
            raise ValueError(f"--set {item}: expected NAME=VALUE")
        if name.strip() in out:
            raise ValueError(f"--set {name.strip()}: given twice")
        out[name.strip()] = value
    return out


def from_text(name: str, text: str, default: Any) -> Any:
    """``text`` as a value of the type of ``default`` (the parameter ``name``'s).

    Examples
    --------
    >>> from_text("robots", "3", 10), from_text("fast", "yes", False)
    (3, True)
    >>> from_text("robots", "many", 10)
    Traceback (most recent call last):
    ...
    ValueError: --set robots=many: robots takes a whole number
    """
    kind = type(default)
    try:
        if kind is bool:
            low = text.strip().lower()
            if low not in TRUE + FALSE:
                raise ValueError
            return low in TRUE
        if kind is int:
            return int(text)
        if kind is float:
            value = float(text)
            if not math.isfinite(value):
                raise ValueError
            return value
    except ValueError:
        raise ValueError(f"--set {name}={text}: {name} takes {_WHAT[kind]}") from None
    return text


def scenario_settings(path: str | Path, texts: Mapping[str, str]) -> dict[str, Any]:
    """The ``--set`` texts as the parameters of the file's scenario function.

    Raises
    ------
    ModelLoadError
        Naming ``--set`` and the parameter: undeclared, of the wrong kind, or a scenario that
        is not a function of parameters.
    """
    if not texts:
        return {}
    from des_robot.experiments.scenario import declared_parameters

    declared = declared_parameters(path)
    name = next(iter(texts))
    if declared is None:
        raise ModelLoadError(f"--set {name}: {path} declares no parameters (its scenario is "
                             f"a Scenario, not a function of parameters)")
    out: dict[str, Any] = {}
    for name, text in texts.items():
        if name not in declared:
            raise ModelLoadError(f"--set {name}: {path} declares no parameter {name!r} (it "
                                 f"declares {sorted(declared)!r})")
        try:
            out[name] = from_text(name, text, declared[name])
        except ValueError as exc:
            raise ModelLoadError(str(exc)) from None
    return out

"""Where the paper's inputs are: the LABMATE model, the experiments' scenarios and worlds.

An installed package carries them as package data (``des_robot/paper/inputs/``: copies of
the repository's ``models/`` and ``sim/``, put there by the wheel build); a checkout, or an
editable install, reads the repository's own folders.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

__all__ = ["input_file", "inputs_root"]


def inputs_root() -> Path:
    """The folder holding ``models/`` and ``sim/`` for the paper.

    Raises
    ------
    FileNotFoundError
        If neither the package data nor a checkout's folders are there.
    """
    shipped = Path(str(files("des_robot.paper"))) / "inputs"
    if (shipped / "models" / "labmate.py").is_file():
        return shipped
    checkout = Path(__file__).resolve().parents[2]
    if (checkout / "models" / "labmate.py").is_file():
        return checkout
    raise FileNotFoundError(f"the paper's inputs (models/labmate.py, sim/) are neither in "
                            f"{shipped} nor in a checkout at {checkout}; reinstall des-robot")


def input_file(*parts: str) -> Path:
    """A file of the paper's inputs, e.g. ``input_file("sim", "experiment1.py")``."""
    return inputs_root().joinpath(*parts)

"""Draw the LABMATE as ``des-robot render`` does: docs/labmate-robot.svg.

The drawing of models/labmate.py's robot (the paper's Figures 11, 12 and 14: the square
platform, the 24-sonar ring with its cones, the bumpers and the four logical sensors),
written by :func:`des_robot.diagram.draw_robot`. A test checks that the committed file is
what this script writes today.

    python docs/labmate_robot.py     # writes docs/labmate-robot.svg
"""

from __future__ import annotations

from pathlib import Path

from des_robot.core.loader import load_model
from des_robot.diagram import draw_robot

HERE = Path(__file__).resolve().parent
OUT = HERE / "labmate-robot.svg"


def main() -> Path:
    """Write the drawing and return its path."""
    return draw_robot(load_model(HERE.parent / "models" / "labmate.py"), OUT)


if __name__ == "__main__":
    print(main())

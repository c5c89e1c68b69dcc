"""Diagrams of models: a small description, then DOT, Mermaid, SVG and table text, then files."""

from des_robot.core import views
from des_robot.diagram.architecture import architecture_dot
from des_robot.diagram.describe import Diagram, EdgeSpec, NodeSpec, describe, query_events
from des_robot.diagram.dot import render_svg, to_dot
from des_robot.diagram.engine import have_dot
from des_robot.diagram.files import FORMATS, draw_robot, write, write_architecture
from des_robot.diagram.mermaid import to_mermaid
from des_robot.diagram.robot import RobotDrawing, robot_drawing
from des_robot.diagram.svg import robot_svg
from des_robot.diagram.tables import table_html, table_markdown

# the drawings behind the Jupyter representations of automata and tables (see core.views)
views.register("automaton-svg", render_svg)
views.register("automaton-mermaid", to_mermaid)
views.register("table-markdown", table_markdown)
views.register("table-html", table_html)

__all__ = [
    "FORMATS",
    "Diagram",
    "EdgeSpec",
    "NodeSpec",
    "RobotDrawing",
    "architecture_dot",
    "describe",
    "draw_robot",
    "have_dot",
    "query_events",
    "render_svg",
    "robot_drawing",
    "robot_svg",
    "table_html",
    "table_markdown",
    "to_dot",
    "to_mermaid",
    "write",
    "write_architecture",
]

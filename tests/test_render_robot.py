"""Seeing the robot (issue 21, item 6): the robot drawing and the architecture diagram.

The drawing is tested through its geometry (des_robot.diagram.robot) and through the SVG it
writes, parsed back into metres with its own scale bar; the architecture through its DOT text.
"""

from __future__ import annotations

import itertools
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from des_robot import (
    ANY,
    Automaton,
    Bands,
    Body,
    Bumpers,
    ClientKind,
    ClientSpec,
    CommandSet,
    CommandSpec,
    DecisionTable,
    DeclarationError,
    Drive,
    Event,
    Feed,
    LogicalSensor,
    Model,
    Robot,
    SonarRing,
)
from des_robot.cli import main
from des_robot.core.loader import load_model
from des_robot.diagram import architecture_dot, draw_robot, robot_drawing, robot_svg
from des_robot.diagram.robot import outline_arc

ROOT = Path(__file__).resolve().parent.parent
LABMATE = ROOT / "models" / "labmate.py"
SCOUT = ROOT / "models" / "scout.py"
SVG = "{http://www.w3.org/2000/svg}"

# an AGV of the issue: a 0.8 m x 0.5 m rectangle, 8 sonars in an uneven fan, a front bumper
FAN_DEG = (-70.0, -40.0, -20.0, -5.0, 5.0, 20.0, 40.0, 70.0)


def agv(*, bumpers=("front",), exit_client=True) -> Model:
    cmds = CommandSet([CommandSpec("GO"), CommandSpec("HALT"), CommandSpec("ACK")])
    aut = Automaton("agv", states={"REST": {"initial": True, "marked": True}, "MOVING": {},
                                   "ESTOP": {"fault": True}},
                    events=[*cmds.events(), Event("DONE", controllable=False),
                            Event("BUMP", controllable=False)],
                    transitions=[("REST", "GO", "MOVING"), ("MOVING", "HALT", "REST"),
                                 ("MOVING", "DONE", "REST"), ("MOVING", "BUMP", "ESTOP"),
                                 ("ESTOP", "ACK", "REST"), ("REST", "HALT", "REST"),
                                 ("MOVING", "GO", "MOVING")])
    table = DecisionTable("react", inputs={"state": ("MOVING",), "front": ("n", "f"),
                                           "side": ("n", "f")},
                          commands=cmds, rows=[(("MOVING", "n", ANY), "HALT"),
                                               (("MOVING", "f", ANY), "-")])
    robot = Robot("agv", body=Body.rectangle(0.8, 0.5),
                  drive=Drive("differential", speed=0.5, turn_rate=1.0, start_time=0.1,
                              track=0.4),
                  sonar=SonarRing(n=8, angles=tuple(math.radians(a) for a in FAN_DEG),
                                  mount_radius=0.25, theta=math.radians(12.0), y_min=0.1,
                                  y_max=10.0),
                  bumpers=Bumpers(sides=bumpers, event="BUMP"),
                  bindings={"GO": "forward", "HALT": "stop", "ACK": "reset"})
    clients = {"avoid": ClientSpec("avoid", ClientKind.COMMANDING_SENSOR, 1),
               "mission": ClientSpec("mission", ClientKind.GENERAL_CONTROLLER, 5)}
    if exit_client:
        clients["e-stop"] = ClientSpec("e-stop", ClientKind.EMERGENCY_EXIT, 1)
    return Model("agv", automaton=aut, commands=cmds, tables={"react": table},
                 interpretations={"nf": Bands("nf", [("n", 0.1, 0.8), ("f", 0.8, 10.0)],
                                              range=(0.1, 10.0))},
                 sensors={"CENTRE": LogicalSensor("CENTRE", (2, 3, 4, 5)),
                          "FLANKS": LogicalSensor("FLANKS", (0, 1, 6, 7))},
                 clients=clients, robot=robot,
                 wiring={"react": {"front": Feed("CENTRE", "nf"), "side": Feed("FLANKS", "nf")}},
                 reactions={"avoid": "react"})


def parse(svg: str):
    """The SVG's cones and footprint in metres (y up again), read with its own scale bar."""
    root = ET.fromstring(svg)
    bar = root.find(f".//{SVG}line[@class='scale']")
    label = next(t.text for t in root.iter(f"{SVG}text") if t.text and t.text.endswith(" m")
                 and float(t.get("x")) > float(bar.get("x2")))
    per_m = (float(bar.get("x2")) - float(bar.get("x1"))) / float(label.split()[0])

    def points(el):
        return [(float(x) / per_m, -float(y) / per_m)
                for x, y in (p.split(",") for p in el.get("points").split())]

    cones = [points(el) for el in root.iter(f"{SVG}polygon") if el.get("class") == "cone"]
    feet = [points(el) for el in root.iter(f"{SVG}polygon") if el.get("class") == "footprint"]
    return root, cones, feet


def cone_axis_and_half_angle(polygon):
    """The bisector and the half-angle of a cone drawn as apex + arc (radians)."""
    (ax, ay), first, last = polygon[0], polygon[1], polygon[-1]
    a0 = math.atan2(first[1] - ay, first[0] - ax)
    a1 = math.atan2(last[1] - ay, last[0] - ax)
    half = ((a1 - a0) % (2 * math.pi)) / 2
    return a0 + half, half


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


# -- the LABMATE: the paper's Figures 11, 12 and 14 ---------------------------------------------


def test_the_labmate_drawing_has_24_cones_and_its_footprint_to_scale():
    model = load_model(LABMATE)
    root, cones, feet = parse(robot_svg(model))
    assert len(cones) == 24
    assert len(feet) == 1
    xs, ys = [x for x, _ in feet[0]], [y for _, y in feet[0]]
    assert max(xs) - min(xs) == pytest.approx(0.762, abs=0.005)  # 30 in, to scale
    assert max(ys) - min(ys) == pytest.approx(0.762, abs=0.005)
    cx, cy = (max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2
    axes = sorted(math.degrees(cone_axis_and_half_angle(c)[0]) % 360 for c in cones)
    assert axes == pytest.approx([7.5 + 15 * i for i in range(24)], abs=0.05)
    for c in cones:  # each cone starts at its transducer, 0.38 m out on the ring
        assert math.hypot(c[0][0] - cx, c[0][1] - cy) == pytest.approx(0.38, abs=0.005)
        assert math.degrees(cone_axis_and_half_angle(c)[1]) == pytest.approx(11.0, abs=0.05)
    text = " ".join(t.text or "" for t in root.iter(f"{SVG}text"))
    for name in ("LS-FRWD", "LS-LEFT", "LS-BKWD", "LS-RIGHT"):
        assert name in text
    assert "true range 0.15 to 10.7 m" in text  # the cones are short, the legend says how far
    assert [b.get("data-name") for b in root.iter(f"{SVG}polyline")
            if b.get("class") == "bumper"] == ["front", "back"]


def test_each_logical_sensor_colours_its_own_transducers():
    model = load_model(LABMATE)
    d = robot_drawing(model)
    colour = {g.name: g.colour for g in d.groups}
    assert len(set(colour.values())) == 4
    for name, ls in model.sensors.items():
        assert {d.cones[i].colour for i in ls.sensors} == {colour[name]}
        assert {d.cones[i].group for i in ls.sensors} == {name}
    # each group's name is written on its own side: LS-FRWD ahead, LS-LEFT to the left
    at = {g.name: g.labels_at[0] for g in d.groups}
    assert all(len(g.labels_at) == 1 for g in d.groups)
    assert at["LS-FRWD"][0] > 0
    assert abs(at["LS-FRWD"][1]) < 1e-9
    assert at["LS-LEFT"][1] > 0
    assert at["LS-RIGHT"][1] < 0
    assert at["LS-BKWD"][0] < 0


# -- any robot: a rectangle with an uneven fan and one bumper ----------------------------------


def test_a_rectangular_8_sonar_robot_draws_8_cones_at_the_declared_angles():
    model = agv()
    d = robot_drawing(model, cone_length=0.6)
    assert d.footprint == model.robot.body.polygon
    assert [c.pose for c in d.cones] == list(model.robot.sonar.mounts)
    root, cones, feet = parse(robot_svg(d))
    assert len(cones) == 8
    xs, ys = [x for x, _ in feet[0]], [y for _, y in feet[0]]
    assert (max(xs) - min(xs), max(ys) - min(ys)) == pytest.approx((0.8, 0.5), abs=0.005)
    cx, cy = (max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2
    for c, declared, mount in zip(cones, FAN_DEG, model.robot.sonar.mounts, strict=True):
        axis, half = cone_axis_and_half_angle(c)
        assert math.degrees(wrap(axis)) == pytest.approx(declared, abs=0.05)
        assert math.degrees(half) == pytest.approx(12.0, abs=0.05)
        assert (c[0][0] - cx, c[0][1] - cy) == pytest.approx(mount[:2], abs=0.005)
        reach = max(math.hypot(x - c[0][0], y - c[0][1]) for x, y in c)
        assert reach == pytest.approx(0.6, abs=0.005)  # drawn to the length asked for
    # a group of both flanks is named on each flank, the centre once, ahead
    labels = {g.name: g.labels_at for g in d.groups}
    assert sorted(y > 0 for _, y in labels["FLANKS"]) == [False, True]
    assert len(labels["CENTRE"]) == 1
    assert labels["CENTRE"][0][0] > 0
    # the front bumper is the body's front face, and there is no other
    assert [(b.name, b.points) for b in d.bumpers] == [("front", ((0.4, -0.25), (0.4, 0.25)))]
    text = " ".join(t.text or "" for t in root.iter(f"{SVG}text"))
    assert "true range 0.1 to 10 m" in text
    assert "drawn to 0.6 m" in text


def test_sides_are_faces_and_arcs_follow_the_outline():
    body = Body.rectangle(0.8, 0.5)
    rect = body.polygon
    assert body.face("back") == ((-0.4, 0.25), (-0.4, -0.25))
    assert body.face("left") == ((0.4, 0.25), (-0.4, 0.25))
    assert body.face("right") == ((-0.4, -0.25), (0.4, -0.25))
    round_body = Body.regular(0.2, 16)
    assert len(round_body.face("front")) == 5  # a quarter of a 16-gon: four edges
    # the face is what the simulator calls that side: every point of it, and only those
    for shape in (body, round_body, Body(((0.5, -0.1), (0.3, 0.3), (-0.3, 0.2), (-0.2, -0.3)))):
        for side in ("front", "back", "left", "right"):
            pts = shape.face(side)
            for (ax, ay), (bx, by) in itertools.pairwise(pts):
                mx, my = (ax + bx) / 2, (ay + by) / 2
                assert shape.side_of(mx, my) == side
    arc = outline_arc(rect, math.radians(-45), math.radians(45))
    assert (0.4, 0.25) in [tuple(round(v, 12) for v in p) for p in arc]  # the corner is kept
    for x, y in arc:  # on the outline, within the bearings asked for
        assert math.isclose(x, 0.4) or math.isclose(abs(y), 0.25)
        assert -45.001 <= math.degrees(math.atan2(y, x)) <= 45.001


def test_bumper_arcs_are_drawn_from_the_declaration():
    model = agv(bumpers=())
    robot = model.robot
    model = Model(model.name, automaton=model.automaton, commands=model.commands,
                  robot=Robot(robot.name, body=robot.body, drive=robot.drive, sonar=robot.sonar,
                              bumpers=Bumpers(sides=(), arcs={"nose": (-0.3, 0.3)},
                                              event="BUMP"),
                              bindings=robot.bindings, done_event=robot.done_event))
    d = robot_drawing(model)
    assert [b.name for b in d.bumpers] == ["nose"]
    assert all(math.isclose(x, 0.4) for x, _ in d.bumpers[0].points)


def test_a_model_without_a_robot_has_no_drawing():
    model = agv()
    bare = Model("bare", automaton=model.automaton, commands=model.commands)
    with pytest.raises(DeclarationError, match="declares no robot"):
        robot_drawing(bare)
    with pytest.raises(ValueError, match="cone_length must be a positive number"):
        robot_drawing(model, cone_length=0)
    with pytest.raises(ValueError, match=r"must end in '\.svg'"):
        draw_robot(model, "robot.png")


# -- determinism --------------------------------------------------------------------------------


def test_two_renders_are_byte_identical(tmp_path, capsys):
    for run in ("a", "b"):
        assert main(["render", str(LABMATE), "--out", str(tmp_path / run), "--format",
                     "svg,dot"]) == 0
    capsys.readouterr()
    for name in ("robot.svg", "architecture.dot", "architecture.svg"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    # and the same as the committed drawing, written by docs/labmate_robot.py in another process
    assert (tmp_path / "a" / "robot.svg").read_bytes() == \
        (ROOT / "docs" / "labmate-robot.svg").read_bytes()


# -- the architecture: the paper's Figures 1-3 --------------------------------------------------


def edges(dot: str) -> set[tuple[str, str]]:
    return set(re.findall(r'^\s*"([^"]+)" -> "([^"]+)"', dot, flags=re.M))


@pytest.mark.parametrize("model", [load_model(LABMATE), load_model(SCOUT), agv()],
                         ids=["labmate", "scout", "agv"])
def test_the_architecture_names_every_client_and_sensor_and_bumps_bypass_the_server(model):
    dot = architecture_dot(model)
    e = edges(dot)
    for sensor in model.sensors:
        assert f'"ls:{sensor}"' in dot
    for name, spec in model.clients.items():
        assert f'"client:{name}"' in dot
        if spec.kind is ClientKind.EMERGENCY_EXIT:
            assert ("client:" + name, "controller") in e
            assert ("client:" + name, "server") not in e
        else:
            assert ("client:" + name, "server") in e
            assert ("server", "client:" + name) in e  # the broadcast
    assert ("bumpers", "controller") in e
    assert not any(a == "bumpers" and b != "controller" for a, b in e)
    assert ("server", "controller") in e
    assert ("controller", "robot") in e
    for client in model.reactions:  # each sensor feeding a reaction's table, to that client
        table = model.reactions[client]
        for sensor in model.inputs_of(table).values():
            assert ("ls:" + sensor, "client:" + client) in e


def test_labmate_architecture_reads_as_the_paper():
    dot = architecture_dot(load_model(LABMATE))
    assert 'label="T: close-far\\n-> d_frwd"' in dot
    assert "commanding sensor, priority 1\\nF: table1" in dot
    assert 'label="BUMP (bypasses the server)"' in dot


# -- the command line ---------------------------------------------------------------------------


def test_render_writes_and_lists_the_robot_and_the_architecture(tmp_path, capsys):
    assert main(["render", str(LABMATE), "--out", str(tmp_path), "--format", "svg,png,dot"]) == 0
    listed = {Path(p).name for p in capsys.readouterr().out.split()}
    assert {"robot.svg", "robot.png", "architecture.dot", "architecture.svg",
            "architecture.png"} <= listed
    assert (tmp_path / "robot.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["render", str(LABMATE), "--out", str(tmp_path / "no"), "--format", "svg,dot",
                 "--no-robot"]) == 0
    listed = {Path(p).name for p in capsys.readouterr().out.split()}
    assert "labmate.dot" in listed
    assert not {"robot.svg", "architecture.dot"} & listed


def test_a_file_of_two_models_names_each_drawing_after_its_model(tmp_path, capsys):
    path = tmp_path / "two.py"
    path.write_text("import dataclasses, pathlib\n"
                    f"exec(pathlib.Path({str(LABMATE)!r}).read_text())\n"
                    "other = dataclasses.replace(model, name='twin')\n", encoding="utf-8")
    assert main(["render", str(path), "--out", str(tmp_path / "out"), "--format", "dot"]) == 0
    listed = {Path(p).name for p in capsys.readouterr().out.split()}
    assert {"labmate-architecture.dot", "twin-architecture.dot"} <= listed

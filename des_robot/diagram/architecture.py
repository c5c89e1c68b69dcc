"""The scheme's architecture drawn from a model: sensors, clients, server, controller, exits.

The paper's control scheme (Section 3.2, its Figure 3, with the closed loop of Figure 1 and
the three views of a sensor of Figure 2) as Graphviz DOT, from what the model declares:

* each **logical sensor** with the transducers it fuses (the dumb view: raw data);
* an edge from a logical sensor to each reaction client whose table it feeds, labelled with
  the interpretation T and the table input (the intelligent view: events);
* each **client** with its kind and priority, and the table F of a reaction client (the
  controlling view: commands), sending its commands to the **server**;
* the server's selected command to the **low-level controller**, and its broadcast of the
  command and the state back to every client;
* the controller driving the robot, whose motion changes what the sensors see (the loop);
* the **emergency exits**, the bumpers and any client declared an emergency exit, straight to
  the controller, bypassing the server.

Nodes are named ``ls:NAME``, ``client:NAME``, ``server``, ``controller``, ``robot``,
``bumpers`` and ``ring``, so a test can find an edge by its ends.
"""

from __future__ import annotations

from des_robot.core.model import Model
from des_robot.core.sensors import ClientKind
from des_robot.diagram.dot import _q
from des_robot.diagram.robot import PALETTE

__all__ = ["architecture_dot"]

EXIT_STYLE = 'color="#b3261e", fontcolor="#b3261e", penwidth=2'


def _edge(a: str, b: str, label: str = "", extra: str = "") -> str:
    attrs = [f"label={_q(label)}"] if label else []
    if extra:
        attrs.append(extra)
    return f"  {_q(a)} -> {_q(b)}" + (f" [{', '.join(attrs)}];" if attrs else ";")


def architecture_dot(model: Model) -> str:
    """The DOT source of ``model``'s control architecture (the paper's Figures 1-3).

    Examples
    --------
    >>> from des_robot.core.loader import load_model
    >>> dot = architecture_dot(load_model("models/labmate.py"))
    >>> '"bumpers" -> "controller"' in dot, '"bumpers" -> "server"' in dot
    (True, False)
    """
    robot = model.robot
    reactions = model.reactions
    clients = list(model.clients) + [c for c in reactions if c not in model.clients]
    lines = [
        f"digraph {_q(model.name + '-architecture')} {{",
        f"  label={_q(f'{model.name}: the control scheme (paper Section 3.2)')}; "
        "labelloc=t; fontname=Helvetica;",
        "  rankdir=LR; nodesep=0.3; ranksep=0.8; newrank=true;",
        '  node [shape=box, style="rounded", fontname=Helvetica, fontsize=10];',
        "  edge [fontname=Helvetica, fontsize=8];",
    ]
    ring = robot.sonar if robot is not None else None
    lines.append("  subgraph cluster_sensors {")
    lines.append(f"    label={_q('logical sensors')}; style=dashed; fontsize=10;")
    if ring is not None:
        lines.append(f"    {_q('ring')} [shape=box3d, label="
                     f"{_q(f'range sensors: {ring.n} transducers')}];")
    for i, (name, ls) in enumerate(model.sensors.items()):
        colour = PALETTE[i % len(PALETTE)]
        fusion = ls.fusion if isinstance(ls.fusion, str) else "custom fusion"
        members = ", ".join(map(str, ls.sensors))
        text = f"{name}\n{fusion} of {members}"
        lines.append(f"    {_q('ls:' + name)} [label={_q(text)}, "
                     f'color="{colour}", fontcolor="{colour}", penwidth=1.5];')
    lines.append("  }")
    if ring is not None:
        lines += [_edge("ring", "ls:" + name, extra="arrowhead=none, style=dotted")
                  for name in model.sensors]
    lines.append("  subgraph cluster_clients {")
    lines.append(f"    label={_q('clients')}; style=dashed; fontsize=10;")
    for name in clients:
        spec = model.clients.get(name)
        text = name if spec is None else f"{name}\n{spec.kind.value}, priority {spec.priority}"
        reaction = reactions.of(name)
        if reaction is not None:
            text += f"\nF: {reaction.table}"
        style = f", {EXIT_STYLE}" if spec is not None and \
            spec.kind is ClientKind.EMERGENCY_EXIT else ""
        lines.append(f"    {_q('client:' + name)} [label={_q(text)}{style}];")
    lines.append("  }")
    server = "server (multiplexer)\nselects by priority"
    controller = f"low-level controller\nenforces automaton {model.automaton.name}"
    lines.append(f'  "server" [label={_q(server)}, penwidth=1.5];')
    lines.append(f'  "controller" [label={_q(controller)}, penwidth=1.5];')
    lines.append(f"  {_q('robot')} [shape=box3d, label="
                 f"{_q(robot.name if robot is not None else model.name)}];")
    for name in clients:
        reaction = reactions.of(name)
        if reaction is not None:
            for col, sensor in model.inputs_of(reaction.table).items():
                bands = model.bands_for(model.wiring[reaction.table][col])
                t = f"T: {bands.name}\n-> {col}" if bands is not None else col
                lines.append(_edge("ls:" + sensor, "client:" + name, t))
    for k, name in enumerate(clients):
        spec = model.clients.get(name)
        if spec is not None and spec.kind is ClientKind.EMERGENCY_EXIT:
            lines.append(_edge("client:" + name, "controller", "emergency (bypasses the server)",
                               EXIT_STYLE))
            continue
        label = "commands" if spec is None else f"commands, priority {spec.priority}"
        lines.append(_edge("client:" + name, "server", label))
        lines.append(_edge("server", "client:" + name,
                           "broadcast: command, state" if k == 0 else "",
                           "style=dashed, constraint=false"))
    lines.append(_edge("server", "controller", "selected command"))
    lines.append(_edge("controller", "robot", "drive actions"))
    if ring is not None:
        lines.append(_edge("robot", "ring", "the sensor space changes",
                           "style=dotted, constraint=false"))
    if robot is not None and (robot.bumpers.sides or robot.bumpers.arcs):
        where = [*robot.bumpers.sides, *robot.bumpers.arcs]
        text = f"bumpers: {', '.join(where)}\nemergency exit"
        lines.append(f'  "bumpers" [label={_q(text)}, {EXIT_STYLE}];')
        lines.append(_edge("robot", "bumpers", "contact", "style=dotted, arrowhead=none"))
        lines.append(_edge("bumpers", "controller",
                           f"{robot.bumpers.event} (bypasses the server)", EXIT_STYLE))
    lines.append("}")
    return "\n".join(lines) + "\n"

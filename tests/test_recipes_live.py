"""Every stock recipe runs live: recipes see the same typed Frame in the simulator and live.

A recipe used to be handed the whole ``Simulation`` (``frame.sim``), which live faked, so a
recipe that asked for its ring, schedule or goal hook failed live with an AttributeError.
The fast test builds each stock recipe's client process as a live run does (no processes,
a transport that sends nowhere) and runs its first simulated second; the slow one runs them
all in real live runs over the local transport.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from helpers import SilentTransport

from des_robot.live.roles import ClientProcess, LiveOptions, Node, Setup
from des_robot.runtime.guard import guard
from des_robot.trace import read_trace

ROOT = Path(__file__).resolve().parent.parent

RECIPES = {
    "collision-avoidance": "collision_avoidance()",
    "navigator": "navigator(period=0.5)",
    "goal-directed": "goal_directed()",
    "map-builder": "map_recipe()",
    "monitor": "monitor_recipe()",
    "ls-request": "requests([Request(0, tolerance=0.5, standoff=0.7)])",
    "central": "centralized()",
    "distributed": "*distributed()",
}
"""Every stock recipe, by the name of the client it makes (distributed() makes two)."""

SCENARIO = '''
from des_robot import Scenario, collision_avoidance, goal_directed, navigator
from des_robot.studies.mapping.recipes import map_recipe, monitor_recipe
from des_robot.studies.requests import Request
from des_robot.studies.requests.recipes import requests
from des_robot.studies.timing import centralized, distributed

scenario = Scenario("recipes", model={model!r}, world="lab", start="start", goal="goal",
                    until={until}, clients=[{clients}])
'''


def _scenario(tmp_path: Path, names: list[str], until: float = 8.0) -> Path:
    path = tmp_path / f"recipes-{len(list(tmp_path.iterdir()))}.py"
    path.write_text(SCENARIO.format(model=str(ROOT / "models" / "labmate.py"), until=until,
                                    clients=", ".join(RECIPES[n] for n in names)),
                    encoding="utf-8")
    return path


@pytest.mark.parametrize("name", list(RECIPES))
def test_every_stock_recipe_builds_and_starts_in_a_live_client_process(tmp_path: Path,
                                                                       name: str) -> None:
    opts = LiveOptions(str(_scenario(tmp_path, [name])), str(tmp_path / "out"),
                       transport="local")
    setup = Setup.load(opts)
    for rank in range(2, len(setup.names)):
        tx = SilentTransport(rank, len(setup.names))
        client = ClientProcess(Node(tx, setup, opts))  # recipe.make(frame) runs here
        failures: list[str] = []
        gen = client.process(client.ctx)
        env = client.node.env
        env.process(guard(env, client.spec.name, gen,
                          lambda _error, message, out=failures: out.append(message)))
        env.run(until=1.0)
        assert failures == []


@pytest.mark.slow
@pytest.mark.parametrize("names", [["collision-avoidance", "navigator", "goal-directed",
                                    "map-builder", "monitor", "ls-request"],
                                   ["central"], ["distributed"]])
def test_every_stock_recipe_runs_live(tmp_path: Path, names: list[str]) -> None:
    path = _scenario(tmp_path, names, until=10.0)
    done = subprocess.run([sys.executable, "-m", "des_robot.cli", "live", str(path),
                           "--transport", "local", "--out", str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=240, check=False)
    assert done.returncode == 0, done.stderr
    records = list(read_trace(tmp_path / "out" / "trace.jsonl"))
    assert not [r for r in records if r["kind"] == "client_failed"]
    acted = {r.get("client") for r in records if r["kind"] in
             ("command", "map_start", "monitor", "plan", "plan_step", "request_failed")}
    clients = {r["client"] for r in records if r["kind"] == "command"}
    assert clients, "no client sent a command"
    for name in names:
        if name in ("distributed",):
            assert {"collision-avoidance", "navigator"} & clients
        elif name != "monitor":  # the monitor sends no command: it writes monitor records
            assert name in acted, f"{name} did nothing live"


def test_a_live_client_reports_the_goal_to_the_server(tmp_path: Path) -> None:
    from des_robot.live import wire

    opts = LiveOptions(str(_scenario(tmp_path, ["navigator"])), str(tmp_path / "out"),
                       transport="local")
    setup = Setup.load(opts)
    tx = SilentTransport(2, len(setup.names))
    client = ClientProcess(Node(tx, setup, opts))
    client.node.env.run(until=1.5)
    client.ctx.report_goal()
    client.ctx.report_goal()
    sent = [wire.unpack(data).message for dest, data in tx.sent if dest == 0]
    goals = [m for m in sent if isinstance(m, wire.GoalMsg)]
    assert len(goals) == 1  # the server records it and ends the run; a second changes nothing
    assert goals[0].t >= 1.0

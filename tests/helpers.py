"""Plain helpers shared by the test modules (imported by them): the CLI tests' assertions, and
the purpose-built simulations of the runtime tests."""

from __future__ import annotations

import re

import shapely

from des_robot.core.sensors import ClientKind, ClientSpec
from des_robot.geometry import Pose, World
from des_robot.runtime import ClientDef, Notice, Reject, Simulation, Timing
from des_robot.runtime.options import RunOptions


def assert_one_line_error(err: str, pattern: str) -> None:
    """The CLI wrote exactly one ``error: ...`` line matching ``pattern``, no traceback."""
    assert "Traceback" not in err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ")
    assert re.search(pattern, lines[0]), (pattern, lines[0])


# -- purpose-built simulations (the runtime tests) ------------------------------------------
#
# An empty room, clients that send chosen commands at chosen times, and the trace to assert on.

ROOM = World("room", shapely.box(0.0, 0.0, 20.0, 20.0))
CENTRE = Pose(10.0, 10.0, 0.0)
T = Timing()
# a command sent at s is selected at s + c + W + L (server docstring), executed at + c
SELECT_DELAY = T.message_latency + T.server_window + T.server_latency


def client(name: str, priority: int, process) -> ClientDef:
    return ClientDef(ClientSpec(name, ClientKind.GENERAL_CONTROLLER, priority), process)


def sends(plan, log: dict | None = None):
    """A client that sends ``(time, command, arg)`` in order; notices and refusals go to ``log``."""

    def process(ctx):
        for t, cmd, arg in plan:
            yield ctx.env.timeout(t - ctx.env.now)
            ctx.send(cmd, arg)
            if log is not None:
                got = yield ctx.env.any_of([ctx.wait_for(Notice), ctx.wait_for(Reject),
                                            ctx.next_broadcast()])
                log.setdefault(ctx.name, []).extend(got.values())

    return process


OPTION_NAMES = ("stale", "hold", "faults", "noise", "priorities", "supervisors", "stuck")


def simulate(model, clients, *, until=3.0, seed=0, world=ROOM, start=CENTRE, **kw):
    """Run ``model`` with ``clients``; ``kw`` are RunOptions fields or Simulation arguments."""
    opts = {k: kw.pop(k) for k in OPTION_NAMES if k in kw}
    sim = Simulation(model, world, start, clients, seed=seed,
                     options=RunOptions(record_scans=False, **opts), **kw)
    sim.run(until)
    return sim


def of(sim, kind):
    return sim.trace.of(kind)


# -- the tolerance tests' hand values ---------------------------------------------------------
#
# for the default parameters (theta = 11 deg, y_min = 0.15 m, y_max = 10.7 m, 20 deg C,
# v_r = 0.3 m/s, w_r = 0.5 rad/s, t_d = 0.05 s, r = 0.3 m):
TAN = 0.19438030913771848  # tan(11 deg)
V_S = 343.21462268256795  # 331.3 * sqrt(1 + 20 / 273.15) m/s
T_M = 2 * 10.7 / V_S  # 0.0623517 s, one reading
Y = 2.0  # the reading every case starts from
WIDTH_1 = 2 * Y * TAN  # 0.777521 m, the region of that one reading
X_MIN = 0.15 * TAN  # 0.0291570 m


class SilentTransport:
    """A live transport that sends nowhere, keeping what it was asked to send.

    Enough to build a live rank's objects (its server, robot or client process) in a test,
    without processes.
    """

    def __init__(self, rank: int, size: int) -> None:
        self.rank, self.size = rank, size
        self.sent: list[tuple[int, object]] = []

    def send(self, dest: int, obj: object) -> bool:
        self.sent.append((dest, obj))
        return True

    def poll(self) -> list:
        return []

    def wait(self, timeout: float) -> None:
        pass

    def close(self) -> None:
        pass


def replay_data(path):
    """The data a replay page (``view.html``, docs/view.md) embeds: ``(html text, data)``."""
    import json as _json
    import re as _re
    from pathlib import Path as _Path

    text = _Path(path).read_text(encoding="utf-8")
    m = _re.search(r'<script id="data" type="application/json">(.*?)</script>', text, _re.S)
    assert m is not None, f"{path} embeds no replay data"
    return text, _json.loads(m.group(1))

"""The logical-sensor request as a client: read, plan, move through the server, fuse, report.

A request runs like any client of the paper's server (Section 3.2): its moves are commands
sent with its own priority, so collision avoidance still wins; its readings come from the
ring as a dumb sensor's raw data. Trace records (see ``docs/experiments34.md``):

- ``request``: the request arrives (sensor, tolerance or deadline, strategies);
- ``plan``: the planner's choice for the first reading (strategy, predicted time, tolerance,
  probability, steps, and the robot actions they compile to);
- ``plan_step``: each robot action as it was carried out (commands, status, reading);
- ``measure``: the answer (estimated point, region) beside the truth from the world geometry
  (the nearest point in the cone the answer is about) and the true error;
- ``request_retry`` / ``request_failed``: a step lost to another client, or no plan.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Generator, Sequence
from typing import Any

import simpy

from des_robot.analysis.tolerance import (
    InfeasibleRequest,
    Move,
    Plan,
    Read,
    Step,
    Turn,
    measurement_time,
)
from des_robot.errors import one_of
from des_robot.geometry import Pose
from des_robot.runtime.context import Context
from des_robot.runtime.messages import Position
from des_robot.studies.requests.compile import Action, command_for, compile_plan
from des_robot.studies.requests.edge import SideTest, approach_distance, side_test
from des_robot.studies.requests.frames import Frame, classify
from des_robot.studies.requests.fusion import Claim, Reading, fuse
from des_robot.studies.requests.motion import duration, execute, moved, rest, where
from des_robot.studies.requests.rig import Rig
from des_robot.studies.requests.spec import Request, plan_request
from des_robot.trace import kinds

__all__ = ["measure", "request_client"]

Gen = Generator[simpy.Event, Any, Any]
_STEP_TRIES = 3


class _Lost(Exception):
    """An attempt ended without an answer; ``retry`` says whether starting again makes sense."""

    def __init__(self, reason: str, *, retry: bool, cause: str = "lost") -> None:
        super().__init__(reason)
        self.retry = retry
        self.cause = cause


def _step_dict(step: Step) -> dict[str, Any]:
    if isinstance(step, Read):
        return {"step": "read", "sensor": step.sensor}
    if isinstance(step, Move):
        return {"step": "move", "kind": step.kind, "amount": step.amount}
    assert isinstance(step, Turn)
    return {"step": "turn", "angle": step.angle}


def _transducers(ctx: Context, req: Request, n: int) -> tuple[int, ...]:
    if isinstance(req.sensor, int):
        if req.sensor >= n:
            raise ValueError(f"{req.describe()}: transducer {req.sensor} is not on the ring "
                             f"(0..{n - 1})")
        return (req.sensor,)
    if req.sensor not in ctx.sensors:
        raise ValueError(one_of(f"{req.describe()}: logical sensor", req.sensor,
                                sorted(ctx.sensors)))
    return ctx.sensors[req.sensor].sensors


def _read(ctx: Context, rig: Rig, transducers: Sequence[int], after: float) -> Gen:
    """Wait for a firing of each transducer at or after ``after``; ``{k: (y, fired)}``."""
    env = ctx.env
    echo = max(rig.next_echo(k, after) for k in transducers)
    if echo > env.now:
        yield env.timeout(echo - env.now + 1e-6)
    ranges = ctx.ring()
    return {k: (float(ranges[k]), rig.last_firing(k, env.now)) for k in transducers}


def _truth(rig: Rig, fired: float, k: int) -> tuple[float, float] | None:
    return None if rig.oracle is None else rig.oracle.point(fired, k)


def _motion(ctx: Context, rig: Rig, req: Request, act: Action, before: Position,
            faults: Collection[str]) -> Gen:
    """Carry out a turn or a drive; returns ``(commands, status)`` or raises :class:`_Lost`."""
    cmd = command_for(act, ctx.commands, ctx.actions)
    if cmd is None:
        return [], "skipped: below the robot's resolution"
    sent = []
    for _ in range(_STEP_TRIES):
        sent.append(str(cmd))
        status, detail = yield from execute(ctx, cmd, duration(cmd, rig.params.v_r,
                                                              rig.params.w_r, ctx.actions),
                                            faults=faults)
        if status == "done":
            return sent, "done"
        if status == "cleared" and detail.startswith("query "):
            continue  # a query won the window: nothing moved, send it again
        if status in ("cleared", "refused", "unknown"):
            ok = yield from rest(ctx, faults=faults)
            now = (yield from where(ctx))[0] if ok else None
            if now is not None and not moved(before, now) and status != "refused":
                continue  # lost, but the robot is where the plan left it: send it again
        raise _Lost(f"{req.describe()}: step {act.describe()} ({cmd}) {status}: {detail}",
                    retry=status != "fault", cause="fault" if status == "fault" else "lost")
    raise _Lost(f"{req.describe()}: step {act.describe()} ({cmd}) lost {_STEP_TRIES} times",
                retry=True)


def _attempt(ctx: Context, req: Request, rig: Rig, attempt: int, t_request: float,
             faults: Collection[str]) -> Gen:
    env, ring, trace = ctx.env, rig.ring, ctx.trace
    t_start = env.now
    if not (yield from rest(ctx, faults=faults)):
        fault = ctx.state in faults
        raise _Lost(f"{req.describe()}: the robot is not at rest (state {ctx.state})",
                    retry=not fault, cause="fault" if fault else "lost")
    group = _transducers(ctx, req, ring.n)
    first = yield from _read(ctx, rig, group, env.now)
    k = min(group, key=lambda i: (first[i][0], i))
    y0, fired0 = first[k]
    pose, why = yield from where(ctx)
    if pose is None:
        raise _Lost(f"{req.describe()}: no position: {why}", retry=True)
    if ctx.state != ctx.rest:
        raise _Lost(f"{req.describe()}: the robot started moving (state {ctx.state}) during "
                    "the first reading", retry=True)
    readings = [Reading(Frame.of(ring, _pose(pose), k), y0, k, fired0)]
    truths = [_truth(rig, fired0, k)]
    if y0 >= ring.y_max:
        raise _Lost(f"{req.describe()}: transducer {k} has no echo within y_max = "
                    f"{ring.y_max:g} m", retry=False, cause="no echo")
    offset = float(ring.angles[k])
    start = pose

    def side_cost(p: Plan) -> float:
        """Worst-case time of the side test, should the plan's approach meet an edge."""
        dy = approach_distance(p) if req.edge_side else 0.0
        if dy <= 0.0:
            return 0.0
        test = _predicted_side_test(rig, start, k, readings[0], dy)
        if test is None:
            return 0.0
        return test.time(rig.params, command=rig.command_time, query=rig.query_time,
                         read=rig.schedule.cycle + measurement_time(rig.params))

    def overhead(p: Plan) -> float:
        return rig.overhead(p, compile_plan(p, offset)) + side_cost(p)

    # time gone beyond the first reading's t_m (its firing slot, the position query)
    spent = env.now - t_request - measurement_time(rig.params)
    try:
        the_plan = plan_request(rig.params, req, y0, n_sensors=ring.n,
                                spent=max(spent, 0.0) if req.deadline is not None else 0.0,
                                overhead=overhead if req.deadline is not None else None)
    except InfeasibleRequest as exc:
        raise _Lost(f"{req.describe()}: {exc}", retry=False, cause="infeasible") from None
    actions = compile_plan(the_plan, offset)
    expected = spent + the_plan.time + overhead(the_plan)
    dy = approach_distance(the_plan) if req.edge_side else 0.0
    if dy > 0.0 and _predicted_side_test(rig, start, k, readings[0], dy) is None:
        dy = 0.0  # no turn can reach the strips from where the approach ends
    edge_tolerance = dy * math.tan(rig.params.theta) if dy > 0.0 else None
    trace.emit(env.now, kinds.PLAN, request=req.label or req.describe(), attempt=attempt,
               transducer=k, y=y0, strategy=the_plan.strategy, time=the_plan.time,
               tolerance=the_plan.tolerance, probability=the_plan.probability,
               edge_tolerance=edge_tolerance,
               expected_time=expected, steps=[_step_dict(s) for s in the_plan.steps],
               actions=[a.describe() for a in actions])
    edge = False
    if actions:
        yield ctx.decide()  # deciding the first move (the plan's t_d)
    for n, act in enumerate(actions):
        began = env.now
        if act.kind == "read":
            kk = (k + int(act.amount)) % ring.n
            got = yield from _read_step(ctx, rig, req, attempt, n, kk, pose, truths,
                                        steps=list(act.steps))
            readings.append(got)
            if dy > 0.0 and len(readings) == 2 and classify(
                    readings[0].frame, readings[0].y, readings[1].frame, readings[1].y,
                    ring.theta, slack=rig.slack) == "farther":
                edge = True  # the approach met an edge: the plan's tail cannot help now
                break
            if n < len(actions) - 1:
                yield ctx.decide()
            continue
        sent, status = yield from _motion(ctx, rig, req, act, pose, faults)
        trace.emit(env.now, kinds.PLAN_STEP, request=req.label or req.describe(), attempt=attempt,
                   index=n, steps=list(act.steps), action=act.kind, started=began,
                   amount=act.amount, commands=sent, status=status)
        if sent:
            pose, why = yield from where(ctx)
            if pose is None:
                raise _Lost(f"{req.describe()}: no position after {act.describe()}: {why}",
                            retry=True)
    side: list[Reading] = []
    if edge and edge_tolerance is not None:
        yield ctx.decide()
        side = yield from _side_test(ctx, rig, req, attempt, k, pose, readings[0], truths,
                                     len(actions), faults)
    claim = fuse(the_plan.strategy, readings[:2] if side else readings, rig.params,
                 slack=rig.slack, side=side)
    return _record(ctx, req, the_plan, claim, readings + side, truths, attempt, t_start,
                   t_request, expected, edge_tolerance)


def _predicted_side_test(rig: Rig, pose: Position, k: int, first: Reading,
                         dy: float) -> SideTest | None:
    """The side test's turns where the plan's approach will leave the robot (``None``: none).

    The approach drives ``dy`` along transducer ``k``'s axis and turns back (compile_plan),
    so the robot's centre moves ``dy`` along that axis and its heading is unchanged.
    ``None`` when no turn up to the side test's limit reaches a strip (an approach from far
    to very near: the strips are then almost beside the sensor).
    """
    axis = first.frame.axis
    there = Pose(pose.x + dy * math.cos(axis), pose.y + dy * math.sin(axis), pose.heading)
    try:
        return side_test(rig.ring, rig.params, there, k, first.frame, first.y)
    except ValueError:
        return None


def _side_test(ctx: Context, rig: Rig, req: Request, attempt: int, k: int, pose: Position,
               first: Reading, truths: list[tuple[float, float] | None], index: int,
               faults: Collection[str]) -> Gen:
    """Turn left, read, turn over to the right, read (paper, Section 4.1); the readings.

    (A strip wider than one turned cone can cover takes several turns and readings.)

    Each turn goes through the server as the command the robot binds to ``turn-left`` or
    ``turn-right``, with the request's priority, like the plan's own steps; ``plan_step``
    records carry ``purpose="edge side"``.
    """
    env, ring, trace = ctx.env, rig.ring, ctx.trace
    try:
        test = side_test(ring, rig.params, _pose(pose), k, first.frame, first.y)
    except ValueError:  # the approach ended nearer than planned: keep the two strips
        return []
    turns = test.turns()
    side: list[Reading] = []
    for j, turn in enumerate(turns):
        began = env.now
        act = Action("turn", turn, ())
        sent, status = yield from _motion(ctx, rig, req, act, pose, faults)
        trace.emit(env.now, kinds.PLAN_STEP, request=req.label or req.describe(),
                   attempt=attempt, index=index + 2 * j, steps=[], action="turn",
                   started=began, amount=turn, commands=sent, status=status,
                   purpose="edge side")
        if sent:
            pose, why = yield from where(ctx)
            if pose is None:
                raise _Lost(f"{req.describe()}: no position after {act.describe()}: {why}",
                            retry=True)
        got = yield from _read_step(ctx, rig, req, attempt, index + 2 * j + 1, k, pose,
                                    truths, purpose="edge side")
        side.append(got)
        if j < len(turns) - 1:
            yield ctx.decide()
    return side


def _read_step(ctx: Context, rig: Rig, req: Request, attempt: int, index: int, k: int,
               pose: Position, truths: list[tuple[float, float] | None], *,
               steps: list[Any] | None = None, **extra: Any) -> Gen:
    """Read transducer ``k`` standing at ``pose``: the reading, its truth, its ``plan_step``.

    ``extra`` goes into the record (``purpose="edge side"``); returns the :class:`Reading`.
    """
    env, ring = ctx.env, rig.ring
    began = env.now
    got = yield from _read(ctx, rig, (k,), env.now)
    yield from _still(ctx, pose, f"{req.describe()} was reading")
    y, fired = got[k]
    truths.append(_truth(rig, fired, k))
    ctx.trace.emit(env.now, kinds.PLAN_STEP, request=req.label or req.describe(),
                   attempt=attempt, index=index, steps=steps or [], action="read",
                   started=began, transducer=k, range=y, fired=fired, commands=[],
                   status="done", **extra)
    return Reading(Frame.of(ring, _pose(pose), k), y, k, fired)


def _pose(pos: Position) -> Pose:
    return Pose(pos.x, pos.y, pos.heading)


def _still(ctx: Context, pose: Position, what: str) -> Gen:
    """Raise :class:`_Lost` if another client moved the robot since ``pose`` was taken.

    Cheap when nothing was broadcast since; otherwise one GET-POSITION settles it.
    """
    if not any(t > pose.t for sender, t in ctx.heard.items() if sender != ctx.name):
        return
    now, why = yield from where(ctx)
    if now is None or moved(pose, now):
        raise _Lost(f"the robot moved while {what}: {why or 'another client moved it'}",
                    retry=True)


def _dist(a: tuple[float, float] | None, b: tuple[float, float]) -> float | None:
    return None if a is None else math.hypot(a[0] - b[0], a[1] - b[1])


def _record(ctx: Context, req: Request, the_plan: Plan, claim: Claim,
            readings: list[Reading], truths: list[tuple[float, float] | None], attempt: int,
            t_start: float, t_request: float, expected: float,
            edge_tolerance: float | None = None) -> dict[str, Any]:
    env = ctx.env
    estimate = claim.estimate()
    truth = truths[claim.source]
    within = None if truth is None else claim.contains(truth)
    error = _dist(truth, estimate)
    elapsed = env.now - t_request
    met: bool | None = None
    if truth is not None and error is not None:
        close = req.tolerance is None or error <= req.tolerance / 2 + 1e-9
        quick = req.deadline is None or elapsed <= req.deadline + 1e-9
        met = bool(within) and close and quick
    return ctx.trace.emit(
        env.now, kinds.MEASURE, request=req.label or req.describe(), attempt=attempt,
        strategy=the_plan.strategy, outcome=claim.outcome, label=claim.label,
        estimate=list(estimate), region=claim.as_dict(),
        truth=None if truth is None else list(truth), error=error, within=within,
        requested_tolerance=req.tolerance, deadline=req.deadline,
        promised_tolerance=the_plan.tolerance, promised_probability=the_plan.probability,
        edge_tolerance=edge_tolerance, predicted_time=the_plan.time, expected_time=expected,
        plan_time=env.now - t_start,
        time=elapsed, met=met,
        first_truth=None if truths[0] is None else list(truths[0]),
        first_error=_dist(truths[0], estimate),
        readings=[[r.transducer, r.y, r.fired] for r in readings])


def measure(ctx: Context, req: Request, rig: Rig, *, faults: Collection[str] = ()) -> Gen:
    """Carry out one request; return its ``measure`` record, or ``None`` if it failed.

    Use as ``record = yield from measure(ctx, request, rig)``. A step lost to another client
    (cleared, interrupted, refused) after the robot moved starts the request again from a
    new reading, up to ``request.retries`` times; a request that cannot be planned, or a
    fault (the robot in one of ``faults``, or stopped by its bumper), fails at once. Each
    retry and the final failure are trace records.
    """
    t_request = ctx.env.now
    ctx.trace.emit(t_request, kinds.REQUEST, **req.as_dict())
    for attempt in range(req.retries + 1):
        try:
            record = yield from _attempt(ctx, req, rig, attempt, t_request, faults)
            return record
        except _Lost as lost:
            if lost.retry and attempt < req.retries:
                ctx.trace.emit(ctx.env.now, kinds.REQUEST_RETRY,
                               request=req.label or req.describe(), attempt=attempt,
                               reason=str(lost))
                continue
            ctx.trace.emit(ctx.env.now, kinds.REQUEST_FAILED, request=req.label or req.describe(),
                           attempt=attempt, cause=lost.cause, reason=str(lost))
            return None
    return None  # pragma: no cover - the loop always returns


def request_client(ctx: Context, requests: Sequence[Request], rig: Rig, *,
                   pause: float = 0.5, on_done: Callable[[float], None] | None = None,
                   faults: Collection[str] | None = None
                   ) -> Generator[simpy.Event, Any, None]:
    """A client that carries out ``requests`` one after another, ``pause`` seconds apart.

    ``on_done(t)`` is called when the last one has been answered or has failed (for
    example ``Simulation.goal_reached``, to end a run whose goal is the requests).
    ``faults`` are the fault states to stop at (default: the model's, ``ctx.fault_states``).
    """
    known = frozenset(ctx.fault_states if faults is None else faults)
    for i, req in enumerate(requests):
        if i:
            yield ctx.env.timeout(pause)
        yield from measure(ctx, req, rig, faults=known)
    if on_done is not None:
        on_done(ctx.env.now)

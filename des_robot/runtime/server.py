"""The server (multiplexer): picks one command per selection window by priority.

Timeline of one decision (times relative to the first command of the window)::

    0              W            W+L                 W+L+c+x          W+L+2c+x
    |-- window ----|-- select --|-- to controller --|-- broadcast --->|
    ^ first        ^ closes:    ^ winner sent,      ^ controller      ^ every client
      command        later        losers notified,    done (x: its      knows command
      opens it       arrivals     the rest cleared    stop time etc.)   and new state
                     wait for
                     the next

W is ``Timing.server_window``, L ``Timing.server_latency``, c ``Timing.message_latency``.
While a decision is under way the server is busy; commands that arrive meanwhile wait, and
the next window opens when the current decision is broadcast (or at once, if any wait). With
``stale="clear"`` they are cleared instead, with a notice, when the decision is broadcast.

The fault-tolerance options of :class:`~des_robot.runtime.faults.FaultOptions` (all off by
default) each live in a small step of their own: :meth:`Server._screen` drops stale and
masked commands when a window closes, :meth:`Server._control` takes and releases locks,
:meth:`Server.isolate` cuts a failed client off, and :meth:`Server._add_faults` makes a
client's channels lose and delay messages.

With ``hold="motion"`` (the default) the priority of the command that set the robot moving
is held while that motion runs, as a multiplexer holds its lock: until the motion ends (the
robot comes to rest or faults) or a command of the same or a higher priority replaces it,
commands of a lower priority are cleared with a notice (a ``held`` record) instead of
competing. Queries (commands that leave every state as it is, such as GET-POSITION) are
never held off. ``hold="reaction"`` holds only the motions of commanding sensors (collision
avoidance's reactions), not those of the general controllers. ``hold="none"`` lets any later
command through, whatever runs.
"""

from __future__ import annotations

import functools
import random
from collections.abc import Callable, Generator
from typing import Any, cast

import simpy

from des_robot.core.commands import Command
from des_robot.core.sensors import ClientKind, check_priority
from des_robot.runtime.channel import Channel
from des_robot.runtime.controller import Controller
from des_robot.runtime.messages import Broadcast, CommandMsg, LockMsg, Notice, Position, Reject
from des_robot.runtime.messages import broadcast as make_broadcast
from des_robot.runtime.options import HOLD_POLICIES, STALE_POLICIES, PriorityFunction, RunOptions
from des_robot.runtime.params import Timing
from des_robot.trace import kinds
from des_robot.trace.records import Trace

__all__ = ["HOLD_POLICIES", "STALE_POLICIES", "PriorityFunction", "Server"]

class Server:
    """The multiplexer between clients and the low-level controller.

    Parameters
    ----------
    env : simpy.Environment
    controller : Controller
        Where selected commands go (through a channel with the message latency).
    timing : Timing
        Window, server latency and message latency.
    trace : Trace
        Where commands, selections, notices and broadcasts are recorded.
    options : RunOptions, optional
        The run's server policy (``stale``, ``hold``, dynamic ``priorities``), its fault
        options and the supervisors to enforce (:class:`~des_robot.runtime.options.RunOptions`;
        the default is the paper's server).
    seed : int or str
        Seeds the tie-breaks between equal priorities and each channel's own generator for
        message faults (with the channel's name).
    """

    def __init__(self, env: simpy.Environment, controller: Controller, timing: Timing,
                 trace: Trace, *, options: RunOptions | None = None,
                 seed: int | str = 0) -> None:
        options = options or RunOptions()
        stale, hold, priorities = options.stale, options.hold, options.priorities
        self.hold = hold
        """Whether a running motion's priority is held (see :data:`HOLD_POLICIES`)."""
        self.held_off = 0
        """Commands cleared because a higher-priority motion was running (``hold``)."""
        self._held: tuple[CommandMsg, int] | None = None
        """The command that set the current motion going, and the priority it holds."""
        aut = controller.aut
        self._queries = frozenset(e for e in aut.events
                                  if all(aut.next_state(s, e) == s for s in aut.states))
        """Commands that leave every state as it is: never held off."""
        self.stale = stale
        """What happens to commands that arrive while a decision is under way."""
        self.env = env
        self.controller = controller
        self.timing = timing
        self.rng = random.Random(seed)
        """The run's seeded generator; breaks ties between equal priorities."""
        self.trace = trace
        self.priorities = dict(priorities or {})
        self.inboxes: dict[str, Channel] = {}
        self.pending: list[CommandMsg] = []
        self.selections = 0
        """Decisions made so far."""
        self.busy_time = 0.0
        """Simulated seconds the server spent deciding (window to broadcast)."""
        self.cleared_stale = 0
        """Commands cleared because they arrived during a decision (``stale="clear"``)."""
        self.max_queue = 0
        """The longest list of commands competing in one window."""
        self._to_controller_latency = timing.message_latency
        self._busy = False
        """Whether a decision is under way (from a window's first command to its broadcast)."""
        self._start = 0.0
        self._window: list[CommandMsg] = []
        self._winner: CommandMsg = None  # type: ignore[assignment]  # set per decision
        self._replies: list[tuple[str, Any]] = []
        self._accepted = False
        self._next: Callable[[], None] = self._close
        """The step of the decision that the pending timeout resumes."""
        self.faults = options.faults
        """The fault-tolerance options (:class:`~des_robot.runtime.faults.FaultOptions`)."""
        self.seed = seed
        self.isolated: set[str] = set()
        """Clients cut off after they failed (``on_client_error="isolate"``)."""
        self.locks_held: dict[str, str] = {}
        """Locks held now: lock name -> the client holding it."""
        self._screening = self.faults.max_age is not None or bool(self.faults.locks)
        self._links: list[Channel] = []
        """Every client's channels, both ways, when messages may be lost or delayed."""
        self.last_state = controller.state
        """The state of the last broadcast (what the clients were last told)."""
        if self.faults.state_every is not None:
            env.process(self._heartbeat(self.faults.state_every))
        self.supervisors: list[tuple[str, Any]] = []
        """Supervisors enforced (see :meth:`supervise`): ``(name, tracker)`` pairs."""
        for supervisor in options.supervisors:
            self.supervise(supervisor)

    # -- clients -----------------------------------------------------------------------
    def connect(self, name: str, sink: Callable[[Any], None]) -> Channel:
        """Register a client's inbox; return the channel the client sends its commands on."""
        self.inboxes[name] = Channel(self.env, self.timing.message_latency, sink,
                                     name=f"server->{name}")
        outbox = Channel(self.env, self.timing.message_latency, self._receive,
                         name=f"{name}->server")
        if self.faults.message_faults:
            self._add_faults(self.inboxes[name], outbox)
        return outbox

    def _add_faults(self, *channels: Channel) -> None:
        """Give each channel its loss and jitter, with a generator seeded by its name."""
        for ch in channels:
            loss, jitter = self.faults.channel(ch.name)
            ch.add_faults(loss, jitter, random.Random(f"{self.seed}:{ch.name}"),
                          functools.partial(self._lost, ch.name))
            self._links.append(ch)

    def _lost(self, channel: str, msg: Any) -> None:
        seq = getattr(msg, "seq", None)
        self.trace.emit(self.env.now, kinds.DROPPED, channel=channel, message=type(msg).__name__,
                        seq=seq)

    def _receive(self, msg: CommandMsg) -> None:
        if (self.isolated or type(msg) is not CommandMsg) and not self._admit(msg):
            return
        self.pending.append(msg)
        if not self._busy:
            self._busy = True
            env = self.env
            if env.peek() > env.now:
                # nothing else is due now, and the channel's delivery schedules nothing
                # after this: a wake-up event would be the very next one, so open at once
                self._open()
            else:
                # the window opens in an event of its own at this instant, after whatever
                # else is due now (as a process woken by this arrival would be)
                env.timeout(0).callbacks.append(self._open)

    def _tell(self, name: str, message: Any) -> None:
        inbox = self.inboxes.get(name)
        if inbox is not None:
            inbox.send(message)

    def broadcast(self, message: Broadcast, *, late: int = 0) -> None:
        """Send ``message`` to every client and record it.

        ``late``: the automaton's steps taken after the command's own and before this
        broadcast (recorded only when there are some; docs/trace.md).
        """
        c = message.command
        self.last_state = message.state
        trace = self.trace
        if trace.recording:
            extra = {"late": late} if late else {}
            trace.emit(self.env.now, kinds.BROADCAST, command=c.name, arg=c.arg,
                       state=message.state, sender=message.sender, **extra)
        else:
            trace.count(kinds.BROADCAST)
        if self._links:  # each link loses and delays on its own
            for inbox in self.inboxes.values():
                inbox.send(message)
            return
        # one delivery event for all clients: the same latency on every link
        ev = self.env.timeout(self.timing.message_latency, message)
        ev.callbacks.append(self._deliver_all)

    def _deliver_all(self, event: simpy.Event) -> None:
        for inbox in self.inboxes.values():
            inbox.sent += 1
            inbox.sink(event.value)

    # -- deciding ------------------------------------------------------------------------
    def priority(self, msg: CommandMsg) -> int:
        """The priority ``msg`` competes with now (dynamic if a function is registered)."""
        f = self.priorities.get(msg.sender.name)
        if f is None:
            return msg.sender.priority
        return check_priority(f(msg, self.controller.state), f"priority of {msg.sender.name!r}")

    def select(self, window: list[CommandMsg]) -> tuple[CommandMsg, list[CommandMsg]]:
        """The winner (highest priority, ties by the seeded rng) and the losers."""
        winner, losers, _ = self._select(window)
        return winner, losers

    def _select(self, window: list[CommandMsg]
                ) -> tuple[CommandMsg, list[CommandMsg], list[int]]:
        """Winner, losers, and each message's priority (asked once, in window order)."""
        prios = [self.priority(m) for m in window]
        if len(window) == 1:
            return window[0], [], prios
        best = min(prios)
        top = [m for p, m in zip(prios, window, strict=True) if p == best]
        winner = top[0] if len(top) == 1 else top[self.rng.randrange(len(top))]
        return winner, [m for m in window if m is not winner], prios

    # The decision is driven by callbacks on its timeouts instead of a generator process:
    # the same events are scheduled at the same moments (so same-time events keep their
    # order), without SimPy resuming a process at every step. The steps of one decision,
    # window opening to broadcast, are _open, _close, _select_now, _execute_now, _executed
    # and _back; a decision waits for one thing at a time, so one slot (``_next``) holds the
    # step that a timeout resumes.
    def _after(self, delay: float, step: Callable[[], None]) -> None:
        """Run ``step`` after ``delay`` seconds (at once, with no event, if the delay is 0)."""
        if delay > 0:
            self._next = step
            self.env.timeout(delay).callbacks.append(self._resume)
        else:
            step()

    def _resume(self, _event: Any) -> None:
        try:
            self._next()
        except BaseException as exc:
            self._fail(exc)

    def _open(self, _event: Any = None) -> None:
        """The first command of a window has arrived: wait for the window to close."""
        self._start = self.env.now
        self._next = self._close
        # an event even for a zero window: arrivals at this instant still join it
        self.env.timeout(self.timing.server_window).callbacks.append(self._resume)

    def _close(self) -> None:
        window, self.pending = self.pending, []
        if self.supervisors:
            window = [m for m in window if not self._disabled(m, self._tell_disabled)]
            if not window:  # everything disabled: the decision ends here
                self._end_decision()
                return
        if self._screening:
            window = self._screen(window)
            if not window:  # nothing left to decide on
                self._end_decision()
                return
        if self._held is not None:
            window = self._hold_off(window)
            if not window:  # everything was held off: nothing to execute
                self._end_decision()
                return
        self._window = window
        if len(window) > self.max_queue:
            self.max_queue = len(window)
        self._after(self.timing.server_latency, self._select_now)

    def held(self) -> tuple[CommandMsg, int] | None:
        """The running motion's command and the priority it holds, or ``None`` (no hold)."""
        held = self._held
        if held is not None and self.controller.mover != held[0].sender.name:
            # the motion ended (rest, fault) or another client's command moves the robot
            self._held = held = None
        return held

    def _hold_off(self, window: list[CommandMsg]) -> list[CommandMsg]:
        """Clear the window's commands of a lower priority than the running motion's."""
        held = self.held()
        if held is None:
            return window
        msg, prio = held
        keep: list[CommandMsg] = []
        out: list[tuple[CommandMsg, int]] = []
        for m in window:
            p = self.priority(m)
            if p > prio and m.command.name not in self._queries:
                out.append((m, p))
            else:
                keep.append(m)
        if out:
            command = msg.command
            self.trace.emit(self.env.now, kinds.HELD, client=msg.sender.name, priority=prio,
                            command=command.name, arg=command.arg,
                            losers=[{"client": m.sender.name, "priority": p,
                                     "command": m.command.name, "arg": m.command.arg}
                                    for m, p in out])
            for m, _ in out:
                self.trace.emit(self.env.now, kinds.NOTICE, client=m.sender.name,
                                command=command.name, arg=command.arg)
                self._tell(m.sender.name, Notice(msg, m))
            self.held_off += len(out)
        return keep

    def _select_now(self) -> None:
        window = self._window
        winner, losers, prios = self._select(window)
        self.selections += 1
        now = self.env.now
        trace = self.trace
        sender = winner.sender
        command = winner.command
        recording = trace.recording
        if losers:
            if recording:
                prio = {id(m): p for m, p in zip(window, prios, strict=True)}
                trace.emit(now, kinds.SELECT, client=sender.name, priority=prio[id(winner)],
                           command=command.name, arg=command.arg, seq=winner.seq,
                           losers=[{"client": m.sender.name, "priority": prio[id(m)],
                                    "command": m.command.name, "arg": m.command.arg}
                                   for m in losers])
            else:
                trace.count(kinds.SELECT)
            for m in losers:
                if recording:
                    trace.emit(now, kinds.NOTICE, client=m.sender.name,
                               command=command.name, arg=command.arg)
                else:
                    trace.count(kinds.NOTICE)
                self._tell(m.sender.name, Notice(winner, m))
        elif recording:  # a window of one: its priority is prios[0]
            trace.emit(now, kinds.SELECT, client=sender.name, priority=prios[0],
                       command=command.name, arg=command.arg, seq=winner.seq, losers=[])
        else:
            trace.count(kinds.SELECT)
        self._winner = winner
        self._after(self._to_controller_latency, self._execute_now)

    def _execute_now(self) -> None:
        winner = self._winner
        replies: list[tuple[str, Any]] = []
        self._replies = replies
        if self.supervisors and self._disabled(winner, lambda m, why: replies.append(
                ("reject", why))):  # disabled meanwhile (an uncontrollable event)
            self._executed(False)
            return
        if self.controller.waits(winner):
            proc = self.env.process(self.controller.execute(winner, replies.append))
            proc.callbacks.append(self._step_executed)
        else:  # takes no simulated time: no process needed
            self._executed(self.controller.execute_now(winner, replies.append))

    def _step_executed(self, event: simpy.Event) -> None:
        try:
            value: Any = event.value  # the process has ended: its value is there
            if not event.ok:  # the controller failed: so does the decision (as a process)
                event.defused = True
                exc = type(value)(*value.args)
                exc.__cause__ = value
                raise exc
            self._executed(value)
        except BaseException as exc:
            self._fail(exc)

    def _executed(self, accepted: bool) -> None:
        # the supervisors have seen the command's steps as the controller took them
        self._accepted = accepted
        self._steps_at = self.controller.steps
        self._after(self._to_controller_latency, self._back)

    def _back(self) -> None:
        winner = self._winner
        for kind, payload in self._replies:
            self._answer(winner, kind, payload)
        if self._accepted:
            if self.hold != "none" and self.controller.mover == winner.sender.name \
                    and winner.command.name not in self._queries \
                    and (self.hold == "motion"
                         or winner.sender.kind is ClientKind.COMMANDING_SENSOR):
                self._held = (winner, self.priority(winner))
            # steps the automaton took between this command's and its broadcast (a bump
            # during the latency back): the trace says so, to order its events right
            self.broadcast(make_broadcast(winner.command, winner.sender.name,
                                          self.controller.state, self.env.now),
                           late=self.controller.steps - self._steps_at)
        if self.stale == "clear" and self.pending:
            # they were decided on before this command changed the state: clear them,
            # telling each sender what was executed, as for the losers
            for m in self.pending:
                self.trace.emit(self.env.now, kinds.NOTICE, client=m.sender.name,
                                command=winner.command.name, arg=winner.command.arg)
                self._tell(m.sender.name, Notice(winner, m))
            self.cleared_stale += len(self.pending)
            self.pending = []
        self._window = []
        self._replies = []
        self._end_decision()

    def _end_decision(self) -> None:
        """The decision is over: open the next window at once if commands waited."""
        self.busy_time += self.env.now - self._start
        if self.pending:  # commands waited: the next window opens at once
            self._open()
        else:
            self._busy = False

    # -- supervisors -----------------------------------------------------------------------
    def supervise(self, supervisor: Any) -> None:
        """Enforce a :class:`~des_robot.supervisory.Supervisor` from now on.

        A command it disables in its current state is refused before selection (a
        ``disabled`` trace record, a reject to the sender) so that the best enabled command
        wins; its state follows every executed command and every uncontrollable event the
        controller applies (a command the automaton routes through a rest state, as a
        change of direction, is two steps of the same event there too).
        """
        tracker = supervisor.tracker()
        self.supervisors.append((supervisor.name, tracker))
        if len(self.supervisors) == 1:
            self.controller.event_observers.append(self._observe)
            self.controller.step_guards.append(self._guard)

    def _guard(self, name: str) -> str | None:
        """Why a command's remaining step is disabled now, after a delay of its execution.

        An event during the delay (a sensor's band change) may have moved a supervisor to
        a state that disables it: the reason, else ``None``.
        """
        for sname, tracker in self.supervisors:
            if not tracker.allows(name):
                return f"{name} is disabled by supervisor {sname} in state {tracker.state}"
        return None

    def _disabled(self, msg: CommandMsg, tell: Callable[[CommandMsg, str], None]) -> bool:
        name = msg.command.name
        ctl = self.controller
        target = ctl.aut.next_state(ctl.state, name)
        if target is None:
            return False  # the plant refuses it anyway: the controller's reject says so
        steps = 2 if ctl.stops_first(name, target) else 1  # through a rest state: 2 steps
        for sname, tracker in self.supervisors:
            if not tracker.allows(name, steps):
                why = f"{name} is disabled by supervisor {sname} in state {tracker.state}"
                self.trace.emit(self.env.now, kinds.DISABLED, client=msg.sender.name,
                                command=name, supervisor=sname, state=tracker.state)
                tell(msg, why)
                return True
        return False

    def _tell_disabled(self, msg: CommandMsg, why: str) -> None:
        self._tell(msg.sender.name, Reject(msg.command, self.controller.state, why))

    def sensor_event(self, event: str) -> None:
        """A logical sensor's band changed (:mod:`~des_robot.runtime.sensed`).

        The supervisors step on its event at once, as on the controller's steps.
        """
        self._observe(event)

    def _observe(self, event: str) -> None:
        """Each step the controller takes (:attr:`Controller.event_observers`), one at a time."""
        for sname, tracker in self.supervisors:
            if not tracker.observe(event):  # outside its language: it cannot follow any more
                self.trace.emit(self.env.now, kinds.UNSUPERVISED, supervisor=sname, event=event)

    def _fail(self, exc: BaseException) -> None:
        """A step raised: the server stops and the run fails one event later.

        The run fails with a copy of the exception, just as when a SimPy process fails.
        """
        self._busy = True  # for good: no later command opens a window
        # fail() schedules the failed event now; SimPy raises its value when it is processed
        # (it takes any BaseException, though it is annotated with Exception)
        self.env.event().fail(cast(Exception, exc))

    def _answer(self, msg: CommandMsg, kind: str, payload: Any) -> None:
        if kind == "reject":
            self._tell(msg.sender.name, Reject(msg.command, self.controller.state, payload))
        elif kind == "position":
            p, read_at = payload
            self._tell(msg.sender.name, Position(p.x, p.y, p.heading, read_at))
        else:
            self._tell(msg.sender.name, payload)

    # -- fault tolerance (FaultOptions) ----------------------------------------------------
    def _admit(self, msg: Any) -> bool:
        """Whether a message that is not a plain command of a live client joins the window.

        Lock messages are taken here; anything from an isolated client is dropped.
        """
        sender = getattr(msg, "sender", None)
        if sender is not None and sender.name in self.isolated:
            return False
        if isinstance(msg, LockMsg):
            self._control(msg)
            return False
        return True

    def _control(self, msg: LockMsg) -> None:
        """Take or release a declared lock."""
        name, client = msg.lock, msg.sender.name
        holder = self.locks_held.get(name)
        if msg.held and holder is None:
            self.locks_held[name] = client
        elif not msg.held and holder == client:
            del self.locks_held[name]
        else:
            return  # already held (by this client or another), or not held by it
        self.trace.emit(self.env.now, kinds.LOCK, client=client, lock=name, held=msg.held,
                        priority=self.faults.locks[name])

    def _mask(self, msg: CommandMsg) -> str | None:
        """The held lock that masks ``msg`` (its sender's priority is below it), if any."""
        for name, holder in self.locks_held.items():
            if holder != msg.sender.name and msg.sender.priority > self.faults.locks[name]:
                return name
        return None

    def _screen(self, window: list[CommandMsg]) -> list[CommandMsg]:
        """Drop the window's stale commands and those a held lock masks, telling each sender.

        A command is stale when it was sent more than ``max_age`` seconds before the window
        closes; the sender gets a :class:`Reject` with the reason, so that it need not wait
        for an answer that will not come.
        """
        now = self.env.now
        max_age = self.faults.max_age
        kept = []
        for m in window:
            age = now - m.sent
            lock = self._mask(m) if self.locks_held else None
            c = m.command
            if max_age is not None and age > max_age:
                self.trace.emit(now, kinds.STALE, client=m.sender.name, command=c.name, arg=c.arg,
                                seq=m.seq, age=age)
                reason = f"stale: sent {age:.3f} s ago, more than max_age {max_age:g} s"
            elif lock is not None:
                self.trace.emit(now, kinds.MASKED, client=m.sender.name, command=c.name,
                                arg=c.arg, seq=m.seq, lock=lock)
                reason = f"masked by lock {lock!r} held by {self.locks_held[lock]!r}"
            else:
                kept.append(m)
                continue
            self._tell(m.sender.name, Reject(c, self.controller.state, reason))
        return kept

    def _heartbeat(self, period: float) -> Generator[simpy.Event, Any, None]:
        """Re-broadcast the last broadcast state every ``period`` seconds (``state_every``).

        The state the clients were last told, not the controller's state of the moment: in
        the middle of a decision the controller passes through states (IDLE while the robot
        stops before a turn) that the paper's server never broadcasts, and a client told
        of them would act on them (the navigator would send GO-FRWD into the turn).
        """
        state = Command("STATE")
        while True:
            yield self.env.timeout(period)
            self.broadcast(make_broadcast(state, "server", self.last_state, self.env.now))

    def isolate(self, name: str) -> None:
        """Cut client ``name`` off.

        Its queued and later commands are dropped, its locks released, and nothing more is
        delivered to it.
        """
        self.isolated.add(name)
        self.pending = [m for m in self.pending if m.sender.name != name]
        self.inboxes.pop(name, None)
        for lock in [k for k, v in self.locks_held.items() if v == name]:
            del self.locks_held[lock]
            self.trace.emit(self.env.now, kinds.LOCK, client=name, lock=lock, held=False,
                            priority=self.faults.locks[lock])

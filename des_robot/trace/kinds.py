"""The kinds of trace record: one constant per kind, and :data:`KINDS`, every one of them.

Every record a run writes (``Trace.emit(t, kind, ...)``, ``Trace.write_raw(t, kind, ...)``)
has one of these kinds; a test scans the package for the kinds it writes and fails on one
that is not listed here, or not described in ``docs/trace.md``, which gives each kind's
fields in the order they are written. The constants are the kinds' spelling in the file.

Examples
--------
>>> SELECT
'select'
>>> len(KINDS) == len(set(KINDS))
True
"""

from __future__ import annotations

__all__ = [
    "BROADCAST",
    "CLIENT_FAILED",
    "COLLISION",
    "COMMAND",
    "DEADLOCK",
    "DISABLED",
    "DROPPED",
    "EMERGENCY",
    "END",
    "GOAL",
    "HELD",
    "KINDS",
    "LOCK",
    "MAP_SCAN",
    "MAP_START",
    "MASKED",
    "MEASURE",
    "MONITOR",
    "MOTION",
    "MOVER",
    "NOTICE",
    "PLAN",
    "PLAN_STEP",
    "REFUSED",
    "REJECT",
    "REQUEST",
    "REQUEST_FAILED",
    "REQUEST_RETRY",
    "RUN_KINDS",
    "SCAN",
    "SELECT",
    "SENSOR",
    "STALE",
    "START",
    "STATE",
    "STUCK",
    "STUDY_KINDS",
    "UNSTUCK",
    "UNSUPERVISED",
]

# -- a run: the simulator's, a fleet's and a live run's records

START = "start"
"""The run begins (the first record, t = 0): seed, world, start pose and model."""
MOTION = "motion"
"""A new stretch of exact motion begins: the pose then, the speeds and the moving client."""
SCAN = "scan"
"""The sonar ring completed a scan: one range per transducer (written by ``write_raw``)."""
COMMAND = "command"
"""A client sent a command to the server: sender, priority, command and argument."""
SELECT = "select"
"""The server chose one command of a selection window: the winner and the losers."""
NOTICE = "notice"
"""A loser of a selection is told which command was executed instead."""
BROADCAST = "broadcast"
"""Every client is told the command executed (or ``DONE``, ``BUMP``) and the new state."""
HELD = "held"
"""Commands cleared because a motion of a higher priority was running."""
STUCK = "stuck"
"""The robot stayed in a small box for the stuck watcher's whole window."""
UNSTUCK = "unstuck"
"""The robot left the box of its last ``stuck`` record."""
EMERGENCY = "emergency"
"""An emergency exit (a bumper) stopped the robot, bypassing the server."""
STATE = "state"
"""The controller's automaton changed state: from, to and the event that caused it."""
REJECT = "reject"
"""The controller refused a selected command that its state does not accept."""
REFUSED = "refused"
"""A bumper changed the state before an accepted command ran, to one that refuses it."""
COLLISION = "collision"
"""The footprint touched a wall, an obstacle or a robot: where, and which bumper (or none)."""
DEADLOCK = "deadlock"
"""The collision-avoidance client found every logical sensor reading close."""
GOAL = "goal"
"""The goal was reached; the run ends there."""
END = "end"
"""The run is over (the last record): the final state and pose, and why if stopped."""
STALE = "stale"
"""The server dropped a command older than ``FaultOptions.max_age`` when its window closed."""
MASKED = "masked"
"""The server dropped a command masked by a held lock of a higher priority."""
LOCK = "lock"
"""A client took or released a declared lock."""
CLIENT_FAILED = "client_failed"
"""A client failed and was isolated (``on_client_error="isolate"``)."""
DROPPED = "dropped"
"""A channel lost a message (message faults)."""
DISABLED = "disabled"
"""A supervisor the server enforces disabled a command before selection."""
UNSUPERVISED = "unsupervised"
"""An event left an enforced supervisor's language; it stops restricting."""
SENSOR = "sensor"
"""A logical sensor's band changed: the uncontrollable event a supervisor's plant knows."""
MOVER = "mover"
"""A mover (a moving obstacle) starts a stretch of its path, or stands: pose and speed."""

# -- the studies' clients: logical-sensor requests (experiment 4) and the map (experiment 3)

REQUEST = "request"
"""A logical-sensor request starts: its sensor, tolerance or deadline and strategies."""
PLAN = "plan"
"""The request's plan, made after its first reading."""
PLAN_STEP = "plan_step"
"""One action of a request's plan done (a turn, a move or a reading)."""
MEASURE = "measure"
"""A request's answer: the claim, its region, the truth and whether the promise was met."""
REQUEST_RETRY = "request_retry"
"""An attempt at a request was lost and is tried again."""
REQUEST_FAILED = "request_failed"
"""A request ended with no answer, and why."""
MONITOR = "monitor"
"""Experiment 3's monitor saw a logical sensor's event change."""
MAP_START = "map_start"
"""The map builder starts: the occupancy grid's settings."""
MAP_SCAN = "map_scan"
"""The map builder integrated a scan: its time, the firing poses and the ranges."""

RUN_KINDS: tuple[str, ...] = (
    START, MOTION, SCAN, COMMAND, SELECT, NOTICE, BROADCAST, HELD, STUCK, UNSTUCK,
    EMERGENCY, STATE, REJECT, REFUSED, COLLISION, DEADLOCK, GOAL, END, STALE, MASKED, LOCK,
    CLIENT_FAILED, DROPPED, DISABLED, UNSUPERVISED, SENSOR, MOVER,
)
"""The kinds any run may write (the simulator, a fleet, live), in docs/trace.md's order."""

STUDY_KINDS: tuple[str, ...] = (
    REQUEST, PLAN, PLAN_STEP, MEASURE, REQUEST_RETRY, REQUEST_FAILED, MONITOR, MAP_START,
    MAP_SCAN,
)
"""The kinds the studies' own clients add (docs/experiments34.md gives their fields)."""

KINDS: tuple[str, ...] = RUN_KINDS + STUDY_KINDS
"""Every kind of record des-robot writes: a run's, then the studies'."""

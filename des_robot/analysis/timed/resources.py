"""First-come-first-served resources (processors, a serial link) as shared variables of a network.

A SimPy ``Resource`` of capacity K hands a released unit to the oldest waiting request at
once. In a network of timed automata that is a few bounded integer variables and one
broadcast channel per resource: ``<busy>`` counts the units in use, ``<wait>`` the requests
queued, and each user's own ``<q>`` its place in the queue (0: not queued). A request
takes a free unit at once or joins the queue's end; a release broadcasts ``<free>!`` and
every queued user moves one place up, the first taking the unit. Each user holds at most
one request, as every process of the pipeline does.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from des_robot.analysis.timed.model import Edge

__all__ = ["Pool", "join"]


def join(*parts: str) -> str:
    """Guards (or updates) joined, the empty ones left out.

    Examples
    --------
    >>> join("x >= 2", "", "n == 0")
    'x >= 2 && n == 0'
    """
    return " && ".join(p for p in parts if p)


def _updates(*parts: str) -> str:
    return ", ".join(p for p in parts if p)


@dataclass
class Pool:
    """A resource of ``capacity`` units shared by ``users`` automata, first come first served.

    ``capacity`` 0 means one unit per user: no variables, no waiting. ``name`` prefixes the
    variables and the channel.

    Examples
    --------
    >>> cpu = Pool("cpu", capacity=1, users=["a", "b"])
    >>> sorted(cpu.variables()), cpu.channel
    (['cpu_busy', 'cpu_q_a', 'cpu_q_b', 'cpu_wait'], 'cpu_free')
    >>> [(e.target, e.guard, e.update) for e in cpu.request("a", "idle", "run", "queue")]
    [('run', 'cpu_busy < 1', 'cpu_busy += 1'), ('queue', 'cpu_busy >= 1', \
'cpu_q_a = cpu_wait + 1, cpu_wait += 1')]
    """

    name: str
    capacity: int
    users: list[str] = field(default_factory=list)

    @property
    def shared(self) -> bool:
        """Whether the units are contended (a capacity was given)."""
        return self.capacity > 0

    @property
    def channel(self) -> str:
        """The broadcast channel a release is announced on."""
        return f"{self.name}_free"

    def q(self, user: str) -> str:
        """``user``'s place in the queue (a variable)."""
        return f"{self.name}_q_{user}"

    def variables(self) -> dict[str, tuple[int, int, int]]:
        """The pool's variables, ``(low, high, initial)`` each (none when not shared)."""
        if not self.shared:
            return {}
        n = len(self.users)
        out = {f"{self.name}_busy": (0, self.capacity, 0), f"{self.name}_wait": (0, n, 0)}
        out.update({self.q(u): (0, n, 0) for u in self.users})
        return out

    def request(self, user: str, source: str, run: str, queue: str, *, guard: str = "",
                sync: str | None = None, update: str = "", reset: tuple[str, ...] = (),
                label: str = "") -> list[Edge]:
        """Edges ``source -> run`` (a unit is free) and ``source -> queue`` (none is).

        ``guard``, ``sync`` and ``update`` are the step's own (the update comes first);
        ``reset`` clocks are reset when the unit is taken. Without contention, one edge to
        ``run``.
        """
        if not self.shared:
            return [Edge(source, run, guard=guard, sync=sync, update=update, reset=reset,
                         label=label)]
        busy, wait, cap = f"{self.name}_busy", f"{self.name}_wait", self.capacity
        return [
            Edge(source, run, guard=join(guard, f"{busy} < {cap}"), sync=sync,
                 update=_updates(update, f"{busy} += 1"), reset=reset, label=label),
            Edge(source, queue, guard=join(guard, f"{busy} >= {cap}"), sync=sync,
                 update=_updates(update, f"{self.q(user)} = {wait} + 1", f"{wait} += 1"),
                 label=label + "-queued" if label else "queued"),
        ]

    def queued(self, user: str, queue: str, run: str, *, update: str = "",
               reset: tuple[str, ...] = (), label: str = "") -> list[Edge]:
        """The queue's edges: move up on each release, take the unit when first.

        ``update`` is done when the unit is taken (a snapshot of what the user starts on).
        """
        if not self.shared:
            return []
        q, busy, wait = self.q(user), f"{self.name}_busy", f"{self.name}_wait"
        return [
            Edge(queue, run, guard=f"{q} == 1", sync=f"{self.channel}?",
                 update=_updates(f"{q} = 0", f"{busy} += 1", f"{wait} -= 1", update),
                 reset=reset, label=label),
            Edge(queue, queue, guard=f"{q} >= 2", sync=f"{self.channel}?", update=f"{q} -= 1",
                 label="move-up"),
        ]

    def release(self) -> tuple[str | None, str]:
        """The sync and update of a step that releases the unit held."""
        if not self.shared:
            return None, ""
        return f"{self.channel}!", f"{self.name}_busy -= 1"

"""Live runs: the same clients, server and robot as separate processes, in real time.

``des-robot live SCENARIO.py`` runs the scenario's server with its controller (rank 0),
the robot (rank 1) and each client (ranks 2..) in processes of their own, over MPI
(:class:`~des_robot.live.transport.MpiTransport`) or Unix sockets
(:class:`~des_robot.live.transport.LocalTransport`), each on the wall clock
(:mod:`des_robot.live.clock`). Clients see a :class:`~des_robot.live.context.LiveContext`,
which implements the same :class:`~des_robot.runtime.context.Context` interface as the
simulator's, so their code runs unchanged. See ``docs/live.md``.

The package's modules are imported one by one (``from des_robot.live.roles import ...``):
a worker process takes its signals (:mod:`des_robot.live.signals`) before it imports
SimPy, numpy and the model.
"""

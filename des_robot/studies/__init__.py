"""The studies made of runs, above the experimental frame: timing, requests and mapping.

Each study builds its runs with the frame (:mod:`des_robot.experiments`) and computes its
results from their traces: ``timing`` (centralized against distributed control, sweeps over
executors), ``requests`` (logical-sensor requests in simulation, experiment 4) and ``mapping``
(monitoring and map building, experiment 3). The three are independent of each other (an
import contract holds it).
"""

"""Collision avoidance's tuned figures: what the LABMATE's scenarios pass to the recipe.

``collision_avoidance()`` answers with the model's reaction table as written (every option
off). The LABMATE's scenarios (experiments 1-4, the fleets) were tuned with the figures
below on top of it, and pass them explicitly: ``collision_avoidance(**TUNED)``, experiments
1 and 2 with ``EXPERIMENTS_1_2``. They are ours, not the paper's, which leaves the figures
to the user; docs/simulation.md ("How the free figures were chosen") says how each was
found. This file defines no scenario; a scenario reads it with
``load_file(Path(__file__).parent / "tuned.py")`` (a scenario file is loaded by path, not
imported as a package module).
"""

TUNED = {
    "angle": 20.0,
    "ahead_angle": 35.0,
    "straight": 20.0,
    "balance_once": True,
    "open_side": 0.3,
    "open_free": 1.6,
}
"""The figures tuned on the noiseless LABMATE (seeds 100-139):

- ``angle``: 20 degrees for Table 1's turns when nothing is close ahead (balancing a side);
- ``ahead_angle``: 35 degrees when something is close ahead;
- ``straight``: GO-FRWD and GO-BKWD bounded to 20 inches (about 0.5 m), so that the priority
  the server holds for them is released when they end;
- ``balance_once``: a balancing row answered once when the readings enter it;
- ``open_side``: TURN-L/R towards the side whose transducers read 0.3 m farther on average;
- ``open_free``: TURN-L/R by the smaller turn that brings a side transducer reading 1.6 m
  ahead (before ``open_side``)."""

EXPERIMENTS_1_2 = {**TUNED, "close": {"d_left": 0.5, "d_right": 0.5}, "balance_by": "answer"}
"""Experiments 1 and 2 add, tuned under sonar noise (seeds 100-139): a side is close below
0.5 m (the front and back keep the model's 0.6 m), and a balancing answer is given once per
answer rather than once per row."""

EXTRAS = {
    "turns of 20 and 35 degrees": ("angle", "ahead_angle"),
    "straight moves bounded to 20 inches": ("straight",),
    "a balancing answer given once": ("balance_once", "balance_by"),
    "TURN-L/R towards the open side": ("open_side",),
    "TURN-L/R towards a free transducer": ("open_free",),
    "sides close below 0.5 m": ("close",),
}
"""The tuned extras of ``EXPERIMENTS_1_2``, grouped as the ablations add them back to Table 1
alone, one group at a time (the report's "Ablation: Table 1 alone and each extra",
docs/ablations.md): each label names the options of ``collision_avoidance()`` it keeps. The
figures stay those above; ``ahead_angle`` only acts with ``balance_once`` (without it every
turn takes ``angle``), and ``balance_by`` only with ``balance_once``."""

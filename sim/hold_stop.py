"""Experiment 1 with a supervisor on sensor events (issue 23): STOP holds while the front is close.

The LABMATE's front logical sensor (``LS-FRWD``), read through the model's own interpretation
(``close-far``: close below 0.6 m), emits the uncontrollable events ``LS-FRWD-c`` and
``LS-FRWD-f`` into the discrete-event model at the instant its band changes; the
specification "no forward motion while the front is close" is synthesised with ``supcon`` on
the plant (the automaton in parallel with the sensor's bands), and the server enforces it:
the navigator's GO-FRWD is refused while the front reads close (``disabled`` records), so
collision avoidance's STOP is not undone by a creep. docs/supervisory.md, "Sensor events".

    des-robot run sim/hold_stop.py
    des-robot run sim/hold_stop.py --set at_rest=FORWARD        # and turn away at rest
    des-robot run sim/hold_stop.py --supervise hold-deadlock   # only while all sides are close

With hold-stop alone the robot, once at rest facing something, stays there: collision
avoidance consults Table 1 only in motion states and the navigator only sends GO-FRWD, which
is refused. With ``at_rest=FORWARD`` collision avoidance answers Table 1's FORWARD rows at rest
while the front reads close, and the robot turns or backs away (docs/supervisory.md measures
both). ``des-robot monitor --spec sim/hold_stop.py:hold-stop out/hold_stop/trace.jsonl`` checks a
run's trace against the specification, its ``sensor`` records as the uncontrollable events.
"""

from pathlib import Path

from des_robot import Scenario
from des_robot.analysis.supervisory.sensed import no_motion_while
from des_robot.core.loader import load_model
from des_robot.experiments.scenario import load_scenario
from des_robot.studies.crowding import with_at_rest

HERE = Path(__file__).parent
LABMATE = load_model(HERE.parent / "models" / "labmate.py")
EXPERIMENT1 = load_scenario(HERE / "experiment1.py")

HOLD_STOP = no_motion_while(LABMATE, "hold-stop", {"LS-FRWD": "forward"},
                            description="no forward motion while the front reads close")
"""The supervisor: no GO-FRWD while LS-FRWD reads close (its plant has the sensor events)."""
SIDES = ("LS-FRWD", "LS-BKWD", "LS-LEFT", "LS-RIGHT")
HOLD_DEADLOCK = no_motion_while(LABMATE, "hold-deadlock",
                                {"LS-FRWD": "forward", "LS-BKWD": "backward"}, when=SIDES,
                                description="no forward or backward motion while all four "
                                            "sides read close (the paper's deadlock)")
"""The paper's deadlock held: no GO-FRWD or GO-BKWD while every side reads close."""
HOLD_AHEAD = no_motion_while(LABMATE, "hold-ahead", {"LS-FRWD": "forward", "LS-BKWD": "backward"},
                             description="no motion towards a side that reads close")
"""No GO-FRWD while the front reads close, no GO-BKWD while the back does."""
SUPERVISORS = (HOLD_STOP, HOLD_AHEAD, HOLD_DEADLOCK)
"""The three, for the studies that choose one by name."""


def scenario(at_rest: str | None = None) -> Scenario:
    """Experiment 1 with hold-stop; ``at_rest="FORWARD"``: collision avoidance answers Table 1's
    FORWARD rows at rest while the front reads close (``collision_avoidance(at_rest=...)``), so
    that a robot the supervisor holds facing something turns away instead of waiting."""
    return with_at_rest(Scenario(
        name="hold_stop" if at_rest is None else "hold_stop_at_rest",
        description="experiment 1 with a supervisor on the front's sensor events"
                    + ("" if at_rest is None else f", collision avoidance at rest ({at_rest})"),
        model="../models/labmate.py",
        world="lab",
        clients=EXPERIMENT1.clients,
        noise=EXPERIMENT1.noise,
        timing=EXPERIMENT1.timing,
        supervisors=[HOLD_STOP],
        until=600.0,
        seed=0,
    ), at_rest)

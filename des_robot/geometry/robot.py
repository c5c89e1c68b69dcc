"""The geometry of a declared robot: its body and its sonar ring as the simulator uses them."""

from __future__ import annotations

from des_robot.core.model import Model
from des_robot.core.robot import Body, Robot
from des_robot.errors import DeclarationError
from des_robot.geometry.sonar.ring import SonarRing

__all__ = ["body_for", "ring_for", "robot_of"]


def robot_of(model: Model) -> Robot:
    """The model's robot, or a :class:`DeclarationError` saying that the run needs one."""
    if model.robot is None:
        raise DeclarationError(["the model declares no robot (robot=Robot(body=..., "
                                "drive=..., sonar=..., bindings=...)); simulating and the "
                                "analyses of the robot need one"], subject=model.name)
    return model.robot


def body_for(robot: Robot | Model) -> Body:
    """The body of a robot (or of a model's robot), for contact, sweeps and plots."""
    r = robot_of(robot) if isinstance(robot, Model) else robot
    if r.body is None:  # pragma: no cover - a Robot without a body is refused when declared
        raise DeclarationError(["Robot.body is missing"], subject=r.name)
    return r.body


def ring_for(model: Model) -> SonarRing:
    """The sonar ring of a model's robot.

    Raises
    ------
    DeclarationError
        If the model has no robot, or its robot no sonar ring.
    """
    robot = robot_of(model)
    s = robot.sonar
    if s is None:
        raise DeclarationError([f"robot {robot.name!r} declares no sonar ring "
                                f"(Robot.sonar); the simulated sensors need one"],
                               subject=model.name)
    if s.poses is not None:
        return SonarRing(n=s.n, theta=s.theta, y_min=s.y_min, y_max=s.y_max, mounts=s.poses)
    if s.even:
        return SonarRing(n=s.n, theta=s.theta, y_min=s.y_min,
                         y_max=s.y_max, mount_radius=s.mount_radius,
                         first_angle=s.first_angle)
    return SonarRing(n=s.n, theta=s.theta, y_min=s.y_min,
                     y_max=s.y_max, mount_radius=s.mount_radius, axes=s.axes)

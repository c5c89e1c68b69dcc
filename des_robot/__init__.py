"""des-robot: discrete-event-systems modeling for sensor-based robot control."""

from des_robot.errors import (
    CheckFailed,
    DeclarationError,
    DesRobotError,
    InvalidModel,
    ModelLoadError,
    SimulationError,
)

__version__ = "0.1.0"

__all__ = [
    "CheckFailed",
    "DeclarationError",
    "DesRobotError",
    "InvalidModel",
    "ModelLoadError",
    "SimulationError",
    "__version__",
]

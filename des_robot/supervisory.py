"""Supervisory control: ``import des_robot.supervisory`` for :mod:`des_robot.analysis.supervisory`.

A thin alias module; everything is defined in the analysis layer.
"""

from des_robot.analysis import supervisory as _impl
from des_robot.analysis.supervisory import *  # noqa: F403 - the alias re-exports all of it

__all__ = list(_impl.__all__)

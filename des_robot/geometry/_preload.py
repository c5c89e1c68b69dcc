"""Load the compiled kernels on import (for the fork server of a sweep's workers).

See :mod:`des_robot.studies.timing.sweep`.

Worker processes forked from a server that imported this module start with the kernels in
memory, instead of each importing Numba and loading them from the disk cache (about half a
second per worker). Without Numba, or with ``DES_ROBOT_JIT=0``, importing it does nothing.
"""

from des_robot.geometry.sonar.cone_jit import compiled, sweep_kernels

compiled()
sweep_kernels()

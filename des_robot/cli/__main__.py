"""``python -m des_robot.cli ...``: the ``des-robot`` command (how ``live`` starts its workers)."""

import sys

from des_robot.cli.main import main

sys.exit(main())

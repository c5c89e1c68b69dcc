"""The ``des-robot`` command line: one module per subcommand, registered in :mod:`.main`.

``common`` holds what they share (exit codes, the one-line ``error:``, tables, the progress
bar). Each subcommand parses its arguments, calls the layers below through their Python API
and prints; none calls another's command line.
"""

from des_robot.cli.main import build_parser, main

__all__ = ["build_parser", "main"]

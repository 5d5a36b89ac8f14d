"""Running a node that serves until stopped, the same way for every such executable.

Exit status 2 when the node refuses its parameters (the message, naming the parameter, goes to
stderr), 0 when SIGINT or SIGTERM stops it; no traceback either way. This is the convention of
every executable of the package: 0 done, 1 failed while running, 2 bad input.
"""

from __future__ import annotations

import sys
from collections.abc import Callable

import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

EXIT_OK, EXIT_FAILED, EXIT_BAD_PARAMETER = 0, 1, 2


def spin_until_stopped(
    name: str,
    make_node: Callable[[], Node],
    args: list[str] | None,
    refusals: tuple[type[Exception], ...] = (ValueError,),
) -> int:
    """Create the node with ``make_node`` and spin it until a signal; the exit status."""
    refused: tuple[type[Exception], ...] = (*refusals, ParameterException)
    rclpy.init(args=args)
    try:
        try:
            node = make_node()
        except refused as error:
            print(f"{name}: error: {error}", file=sys.stderr)
            return EXIT_BAD_PARAMETER
        try:
            rclpy.spin(node)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            node.destroy_node()
    finally:
        rclpy.try_shutdown()
    return EXIT_OK

"""``ride_bringup FILE.yaml``: start a set of the package's nodes, as ``ros2 launch`` would.

There is no ``launch`` package on PyPI, so the package brings its own: the file names the
nodes, their names, namespaces, parameters, remappings and environment (``--help`` shows the
format); :mod:`~tractor_ride_ros.bringup.supervisor` runs them. Nothing here imports rclpy.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from tractor_ride_ros.bringup.spec import DEFAULT_STOP_TIMEOUT_S, load_bringup
from tractor_ride_ros.bringup.supervisor import Supervisor
from tractor_ride_ros.executables import node_executables
from tractor_ride_ros.model.errors import ConfigError

PROG = "ride_bringup"
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130

FORMAT = """\
the file (YAML; keys marked * are required):
  namespace: tractor          namespace of every node (default /)
  env:                        environment variables set for every node, over the caller's
    ROS_DOMAIN_ID: 7
  parameter_files: [all.yaml] ROS parameter files given to every node (--params-file)
  stop_timeout: {stop:<14}s from SIGINT to SIGTERM, and from SIGTERM to SIGKILL
  nodes:                      * the nodes, started in this order
    - executable: sim_node    * one of: {executables}
      name: sim               node name (default: the executable's name)
      namespace: front        under the file's namespace; absolute (/front) replaces it
      parameters:             values by name (nested mappings are dotted names), over the
        realtime: false         parameter files; lists hold one type, never empty
        duration: 10.0
      parameter_files: [sim.yaml]   after the file's; paths relative to this file's folder
      remappings:             topic names, from: to (relative names resolve in the namespace)
        wheel_states: wheels
      env:                    over the file's env
        RCUTILS_LOGGING_USE_STDOUT: 1
      required: true          this node's end, even with status 0, ends the bring-up
                              (default false: it ends alone, the others keep running)

Every line a node writes goes to the same stream here, behind [<namespace>/<node>]; lines of
ride_bringup itself start [ride_bringup] and go to stderr. Each node's ROS log file (in
ROS_LOG_DIR) is named after its logger name: tractor.sim_<pid>_<time>.log for /tractor/sim.

Ctrl-C, SIGTERM or SIGHUP here, a node that fails (non-zero status or a signal) and a required
node's end stop every node: SIGINT, then SIGTERM and SIGKILL after stop_timeout each; a second
Ctrl-C skips the wait. Exit status: the worst status of the nodes that ended by themselves when
one of them failed, else the worst of all (0 when all stopped cleanly; 128 + N for signal N);
2 for a file that cannot be used (the message names file, key and value).

examples:
  ride_bringup config/bringup/paper_with_monitor.yaml
  ROS_DOMAIN_ID=7 ride_bringup my_bringup.yaml"""


def build_parser() -> argparse.ArgumentParser:
    """Build the command-line parser of ``ride_bringup``."""
    executables = ", ".join(node_executables()) or "(none installed)"
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Start the tractor_ride_ros nodes a bring-up file names, with their "
        "parameters,\nnamespaces and remappings; forward their output, each line behind the "
        "node's name;\nstop them all on Ctrl-C or when one fails.",
        epilog=FORMAT.format(stop=DEFAULT_STOP_TIMEOUT_S, executables=executables),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("file", type=Path, metavar="FILE.yaml", help="the bring-up file")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ride_bringup``; returns the exit status (argparse exits 2 itself)."""
    try:
        args = build_parser().parse_args(argv)
        try:
            bringup = load_bringup(args.file)
        except ConfigError as error:
            print(f"{PROG}: error: {error}", file=sys.stderr)
            return EXIT_BAD_INPUT
        return Supervisor(bringup, sys.stdout.buffer, sys.stderr.buffer).run()
    except KeyboardInterrupt:  # Ctrl-C before any node was started
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())

"""A colcon workspace build puts the executables where ``ros2 run`` finds them.

``ros2 run PKG EXE`` runs ``get_package_prefix(PKG)/lib/PKG/EXE`` from the ament index. There is
no ``ros2`` command on PyPI, so the lookup is made with ``ament_index_python`` in a shell that
has sourced the workspace's ``install/setup.sh``, as a user's shell would.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.ros.graph import RosGraph

PACKAGE = "tractor_ride_ros"
REPO = Path(__file__).resolve().parents[2]
SOURCES = ("setup.py", "setup.cfg", "package.xml", "resource", "config", PACKAGE)
EXECUTABLES = ("sim_node", "road_profile_node", "rollover_monitor")
VENV_BIN = Path(sys.executable).parent
LOOKUP = (
    "from ament_index_python.packages import get_package_prefix; import tractor_ride_ros; "
    f"print(get_package_prefix({PACKAGE!r})); print(tractor_ride_ros.__file__)"
)


def _environment(base: dict[str, str]) -> dict[str, str]:
    env = dict(base)
    env["PATH"] = f"{VENV_BIN}{os.pathsep}{env.get('PATH', '')}"
    env["AMENT_PREFIX_PATH"] = sys.prefix
    for key in ("COLCON_PREFIX_PATH", "PYTHONPATH"):
        env.pop(key, None)
    return env


def _sourced(workspace: Path, command: str, env: dict[str, str]) -> subprocess.CompletedProcess:
    """Run ``command`` in ``sh`` in ``workspace`` after sourcing its ``install/setup.sh``."""
    script = f'. "{workspace / "install" / "setup.sh"}" && {command}'
    return subprocess.run(
        ["sh", "-c", script],
        cwd=workspace,
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A colcon workspace holding a copy of the package, built (no symlink install)."""
    root = tmp_path_factory.mktemp("colcon_ws")
    package = root / "src" / PACKAGE
    package.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info")
    for name in SOURCES:
        source = REPO / name
        if source.is_dir():
            shutil.copytree(source, package / name, ignore=ignore)
        else:
            shutil.copy2(source, package / name)
    build = subprocess.run(
        [str(VENV_BIN / "colcon"), "build", "--base-paths", "src"],
        cwd=root,
        env=_environment(dict(os.environ)),
        capture_output=True,
        text=True,
        timeout=240,
        check=False,
    )
    assert build.returncode == 0, f"colcon build failed:\n{build.stdout}\n{build.stderr}"
    return root


def test_the_ament_index_lookup_of_ros2_run_finds_every_node_in_the_install(
    workspace: Path,
) -> None:
    lookup = _sourced(workspace, f'python -c "{LOOKUP}"', _environment(dict(os.environ)))
    assert lookup.returncode == 0, lookup.stderr
    prefix_line, module_line = lookup.stdout.split()
    prefix = Path(prefix_line)
    assert prefix == workspace / "install" / PACKAGE
    assert Path(module_line).is_relative_to(prefix), "the shell imports the package elsewhere"
    for name in EXECUTABLES:
        executable = prefix / "lib" / PACKAGE / name
        assert executable.is_file(), f"{executable} missing"
        assert os.access(executable, os.X_OK), f"{executable} not executable"


def test_the_install_holds_the_ament_marker_the_manifest_and_the_config(
    workspace: Path,
) -> None:
    prefix = workspace / "install" / PACKAGE
    share = prefix / "share"
    assert (share / "ament_index" / "resource_index" / "packages" / PACKAGE).is_file()
    assert (share / PACKAGE / "package.xml").is_file()
    installed = sorted(p.relative_to(share / PACKAGE) for p in (share / PACKAGE).rglob("*.*"))
    expected = sorted(p.relative_to(REPO) for p in (REPO / "config").rglob("*") if p.is_file())
    assert set(expected) <= set(installed)


def test_sim_node_run_from_the_install_finishes_a_short_simulation(
    workspace: Path, ros_graph: RosGraph
) -> None:
    executable = workspace / "install" / PACKAGE / "lib" / PACKAGE / "sim_node"
    args = "--ros-args -p realtime:=false -p duration:=0.5 -p record:=false"
    run = _sourced(workspace, f'"{executable}" {args}', _environment(ros_graph.env))
    assert run.returncode == 0, f"sim_node failed:\n{run.stdout}\n{run.stderr}"
    assert "Traceback" not in run.stderr

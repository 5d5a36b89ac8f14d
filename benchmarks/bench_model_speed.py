"""Speed of the model, the tractor alone and the tractor–semitrailer side by side.

1. One real-time step in process: ``Stepper.step`` with its outputs, what ``sim_node`` calls
   every 10 ms, on three roads (the paper scenario as shipped: heun, linear; the paper road
   with exact and lift-off; the ISO 8608 class C road with exact and lift-off), the IMU off the
   CG; then a breakdown of one step into its pieces, and what a step with a gate open (a tire
   near lift-off) costs.
2. ``simulate_batch`` of ``--runs`` paper-road runs of 10 s (bump heights 0.02 to 0.12 m),
   outputs included: exact linear, exact with lift-off, heun linear.
3. The batch's products, of its real shapes (a step's ``[x, u, 1]`` of every run times the
   step map; the outputs of every sample of every run), plain ``@`` against
   :func:`~tractor_ride_ros.model.rows.rows_product` in blocks of several sizes: what making
   each run's bits its own costs, and which block size costs least.

Times are medians of rounds that alternate the contenders (a burst of load from elsewhere slows
every contender of a round, not just one). Each is reported as CPU time of this process, which
a shared machine inflates less than wall time, and as wall time. Run on one core:

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_model_speed.py [--rounds N] [--runs N]
        [--batch-only] [--block-rows N]

``--block-rows`` sets the rows of the batch's fixed-shape products
(:data:`tractor_ride_ros.model.rows.BLOCK_ROWS`), to choose it by measurement.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import os
import statistics
import time
from collections.abc import Callable

import numpy as np

from tractor_ride_ros.model import (
    RideSystem,
    Scenario,
    Stepper,
    Vehicle,
    default_config_dir,
    load_combination,
    load_scenario,
    load_vehicle,
    make_integrator,
    rows,
    simulate_batch,
)
from tractor_ride_ros.model.outputs import OutputMap
from tractor_ride_ros.model.step_map import StepMap

IMU_POINT = (1.0, 0.5, 0.8)
BLOCK_ROWS = rows.BLOCK_ROWS
STEPS = 1000


def timed(run: Callable[[], object]) -> tuple[float, float]:
    """CPU and wall time (s) of one call."""
    cpu, wall = time.process_time(), time.perf_counter()
    run()
    return time.process_time() - cpu, time.perf_counter() - wall


def alternating(
    runs: dict[str, Callable[[], object]], rounds: int
) -> dict[str, tuple[float, float]]:
    """Median CPU and wall time (s) of each callable, the callables taken in turn each round."""
    times: dict[str, list[tuple[float, float]]] = {name: [] for name in runs}
    for _ in range(rounds):
        for name, run in runs.items():
            times[name].append(timed(run))
    return {
        name: (statistics.median(t[0] for t in found), statistics.median(t[1] for t in found))
        for name, found in times.items()
    }


def stepper(system: RideSystem, scenario: Scenario) -> Stepper:
    return Stepper.for_scenario(system, scenario, imu_point=IMU_POINT)


def steps_of(system: RideSystem, scenario: Scenario) -> Callable[[], object]:
    """A fresh stepper's first STEPS steps (building it is not timed)."""
    made: list[Stepper] = []

    def run() -> None:
        current = made.pop()
        for _ in range(STEPS):
            current.step()
        made.append(stepper(system, scenario))

    made.append(stepper(system, scenario))
    return run


def step_costs(systems: dict[str, RideSystem], roads: dict[str, Scenario], rounds: int) -> None:
    contenders = {
        f"{road}|{vehicle}": steps_of(system, scenario)
        for road, scenario in roads.items()
        for vehicle, system in systems.items()
    }
    found = alternating(contenders, rounds)
    print(
        f"Stepper.step with its outputs (sim_node's per-step model cost), IMU off the CG: "
        f"us per step, CPU (wall), medians of {rounds} rounds of {STEPS} steps"
    )
    print(f"  {'':<40}" + "".join(f"{name:>22}" for name in systems))
    for road in roads:
        cells = ""
        for vehicle in systems:
            cpu, wall = found[f"{road}|{vehicle}"]
            cells += f"{cpu / STEPS * 1e6:>14.1f} ({wall / STEPS * 1e6:5.1f})"
        print(f"  {road:<40}{cells}")


def best_of(run: Callable[[], object], calls: int = 2000, repeats: int = 7) -> float:
    """Median over ``repeats`` of the CPU time (us) per call of ``calls`` calls."""
    per_call = []
    for _ in range(repeats):
        cpu = time.process_time()
        for _ in range(calls):
            run()
        per_call.append((time.process_time() - cpu) / calls * 1e6)
    return statistics.median(per_call)


def breakdown(system: RideSystem, scenario: Scenario) -> dict[str, float]:
    """The pieces of one step on ``scenario``'s road (CPU us), and what an open gate costs."""
    current = stepper(system, scenario)
    before, opened = [], []
    step_map = current._step_map  # the benchmark times the step's parts
    for _ in range(STEPS):
        fronts = current.position + current.speed * current.dt * np.asarray(
            current.integrator.stages
        )
        stages = current.stage_inputs(fronts)
        v = step_map.vector(current.state, stages) @ step_map.main
        before.append((current.state.copy(), current.position, current.k))
        opened.append(not step_map.clear(v, step_map.gates))
        current.step()

    def replay(indices: list[int]) -> Callable[[], object]:
        cycle = itertools.cycle(indices)

        def run() -> None:
            current.state, current.position, current.k = before[next(cycle)]
            current.step()

        return run

    current.state, current.position, current.k = before[STEPS // 2]
    fronts = current.position + current.speed * current.dt * np.asarray(current.integrator.stages)
    stages = current.stage_inputs(fronts)
    z = step_map.vector(current.state, stages)
    v = z @ step_map.main
    y, x = v[step_map.outputs], v[step_map.state]
    output_map = current._output_map
    gated = [i for i, o in enumerate(opened) if o]
    clear = [i for i, o in enumerate(opened) if not o]
    pieces = {
        "road input at the stages": best_of(lambda: current.stage_inputs(fronts)),
        "the one product (state, outputs, gates)": best_of(lambda: z @ step_map.main),
        "gates and finiteness check": best_of(lambda: step_map.clear(v, step_map.gates)),
        "outputs of a step with no force": best_of(
            lambda: output_map.step_outputs(y, x, stages[-1])
        ),
        "whole step, gates clear": best_of(replay(clear), 1000),
        "whole step, a gate open": best_of(replay(gated), 1000) if gated else float("nan"),
    }
    pieces["steps with a gate open (%)"] = 100.0 * len(gated) / STEPS
    return pieces


def batch_costs(vehicles: dict[str, Vehicle], paper: Scenario, runs: int, rounds: int) -> None:
    heights = np.linspace(0.02, 0.12, runs)
    right = paper.road.right  # type: ignore[attr-defined]
    batch = [
        dataclasses.replace(
            paper,
            road=dataclasses.replace(paper.road, right=dataclasses.replace(right, height_m=h)),
        )
        for h in heights
    ]
    systems = {name: RideSystem(vehicle) for name, vehicle in vehicles.items()}
    settings = {
        "exact, linear": ("exact", False),
        "exact, lift-off": ("exact", True),
        "heun, linear": ("heun", False),
    }
    contenders = {
        f"{label}|{name}": (
            lambda system=system, integrator=integrator, lift=lift: simulate_batch(
                [system], batch, integrator=integrator, tire_liftoff=lift
            )
        )
        for label, (integrator, lift) in settings.items()
        for name, system in systems.items()
    }
    found = alternating(contenders, rounds)
    threads = os.environ.get("OPENBLAS_NUM_THREADS", "unset")
    print(
        f"simulate_batch: {runs} runs of {paper.duration:g} s (paper road, bump 0.02-0.12 m), "
        f"outputs included, OPENBLAS_NUM_THREADS={threads}: s, CPU (wall), medians of {rounds}"
    )
    print(f"  {'':<20}" + "".join(f"{name:>20}" for name in systems))
    for label in settings:
        cells = "".join(
            f"{found[f'{label}|{n}'][0]:>12.2f} ({found[f'{label}|{n}'][1]:5.2f})" for n in systems
        )
        print(f"  {label:<20}{cells}")


def product_costs(system: RideSystem, scenario: Scenario, rounds: int) -> None:
    """CPU time of the batch's products, plain and in fixed blocks of rows, side by side."""
    output_map = OutputMap(system, imu_point=IMU_POINT, tire_liftoff=True)
    step_map = StepMap(make_integrator("exact", system, scenario.dt), output_map)
    sample = np.ascontiguousarray(step_map.main[:, : step_map.gates.start])
    rng = np.random.default_rng(0)
    samples = round(scenario.duration / scenario.dt) + 1
    sizes = (8, 16, 32, 64, 128)

    def contenders(
        a: np.ndarray, b: np.ndarray, **options: bool
    ) -> dict[str, Callable[[], object]]:
        transposed = options.get("transposed", False)
        found: dict[str, Callable[[], object]] = {
            "@": (lambda: b.T @ a.T) if transposed else (lambda: a @ b)
        }
        for size in sizes:

            def blocked(size: int = size) -> None:
                rows.BLOCK_ROWS = size
                rows.rows_product(a, b, transposed=transposed)

            found[str(size)] = blocked
        return found

    print(
        f"the batch's products, {system.vehicle.name}: CPU ms, medians of {rounds} rounds; "
        f"'@' plain, a number the rows per block of rows_product"
    )
    print(f"  {'':<40}" + "".join(f"{name:>9}" for name in ("@", *map(str, sizes))))
    for runs in (100, 1000):
        z = rng.standard_normal((runs, sample.shape[0]))
        step = alternating(
            {name: _repeated(run, 100) for name, run in contenders(z, sample).items()}, rounds
        )
        label = f"one step, {runs} runs (x100)"
        print(f"  {label:<40}" + "".join(f"{cpu * 1e3:>9.2f}" for cpu, _ in step.values()))
    flat = rng.standard_normal((samples * 100, output_map.matrix.shape[0]))
    outputs = alternating(contenders(flat, output_map.matrix, transposed=True), rounds)
    label = f"outputs, 100 runs x {samples} samples"
    print(f"  {label:<40}" + "".join(f"{cpu * 1e3:>9.2f}" for cpu, _ in outputs.values()))
    rows.BLOCK_ROWS = BLOCK_ROWS


def _repeated(run: Callable[[], object], times: int) -> Callable[[], object]:
    def repeat() -> None:
        for _ in range(times):
            run()

    return repeat


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--runs", type=int, default=1000)
    parser.add_argument("--batch-only", action="store_true", help="only simulate_batch (2.)")
    parser.add_argument("--block-rows", type=int, help="rows per product of a batch's step")
    args = parser.parse_args()
    if args.block_rows is not None:
        rows.BLOCK_ROWS = args.block_rows

    config = default_config_dir()
    vehicles: dict[str, Vehicle] = {
        "tractor": load_vehicle(config / "tractor_3axle.yaml"),
        "combination": load_combination(config / "tractor_semitrailer.yaml"),
    }
    systems = {name: RideSystem(vehicle) for name, vehicle in vehicles.items()}
    paper = load_scenario(config / "scenarios" / "paper_bump.yaml")
    iso = load_scenario(config / "scenarios" / "iso8608_class_c.yaml")
    roads = {
        "paper_bump (heun, linear)": paper,
        "paper road, exact with lift-off": dataclasses.replace(
            paper, integrator="exact", tire_liftoff=True
        ),
        "iso8608_class_c (exact with lift-off)": iso,
    }
    if not args.batch_only:
        step_costs(systems, roads, args.rounds)
        print()
        for road in ("paper road, exact with lift-off", "iso8608_class_c (exact with lift-off)"):
            print(f"one step on {road}: CPU us, medians")
            pieces = {name: breakdown(system, roads[road]) for name, system in systems.items()}
            print(f"  {'':<44}" + "".join(f"{name:>14}" for name in pieces))
            for piece in next(iter(pieces.values())):
                print(f"  {piece:<44}" + "".join(f"{p[piece]:>14.1f}" for p in pieces.values()))
        print()
    batch_costs(vehicles, paper, args.runs, max(3, args.rounds // 2))
    print()
    for system in systems.values():
        product_costs(system, paper, args.rounds)


if __name__ == "__main__":
    main()

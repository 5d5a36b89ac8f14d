"""Fixed-step integrators of the ride model: ``heun``, ``rk4`` and ``exact``.

Every integrator advances states of shape ``(..., n_states)`` by one step ``dt`` from the road
input sampled at the fractions ``stages`` of the step (``u`` of shape ``(..., n_stages,
2 n_wheels)``, ``[zr, żr]``). ``heun`` and ``rk4`` are explicit Runge–Kutta methods; ``exact``
is the exact discretization of the linear system with the road elevation taken piecewise-linear
between the two ends of the step (a first-order hold), computed once with a matrix exponential.

A step that makes an explicit method unstable for the given vehicle is refused with
:class:`StabilityError`, naming the offending mode and the largest stable step.

Tire lift-off (``wheel_force``) adds, per wheel, the upward force that stops a tire from pulling
on the road. The explicit methods evaluate it at every stage. ``exact`` takes it linear over the
step between its value at the start and at a predicted end (a predictor–corrector on the force
alone, second order), which keeps the step exact whenever no tire is lifted.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import ClassVar

import numpy as np
import scipy.linalg

from tractor_ride_ros.model.errors import ModelError, StabilityError
from tractor_ride_ros.model.system import RideSystem

WheelForce = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""``(x, u) -> extra upward force on each unsprung mass (N)``; lift-off correction."""

STABILITY_MARGIN = 1e-12
"""Amplification allowed above 1 before a step counts as unstable (round-off only)."""


class Integrator:
    """Base of the fixed-step integrators; subclasses define ``stages`` and ``step``.

    ``stages`` are the fractions of the step where the road is sampled; the last is 1.0, the
    step's end, whose road input the outputs of the new state use.
    """

    name: ClassVar[str]
    stages: ClassVar[tuple[float, ...]]

    def __init__(self, system: RideSystem, dt: float) -> None:
        if not np.isfinite(dt) or dt <= 0.0:
            raise StabilityError(
                f"integrator {self.name!r}: dt must be a positive number of seconds, got {dt}"
            )
        self.system = system
        self.dt = float(dt)
        self.check_stability()

    def check_stability(self) -> None:
        """Refuse an unstable step; the default (exact) is stable whenever the model is."""
        unstable = self.system.eigenvalues().real > 1e-9
        if np.any(unstable):
            raise StabilityError(f"vehicle {self.system.vehicle.name!r} is dynamically unstable")

    def step(
        self, x: np.ndarray, u: np.ndarray, wheel_force: WheelForce | None = None
    ) -> np.ndarray:
        """States after one step; ``u`` holds the road input at each stage."""
        raise NotImplementedError

    def _rate(self, x: np.ndarray, u: np.ndarray, wheel_force: WheelForce | None) -> np.ndarray:
        rate = self.system.derivative(x, u)
        if wheel_force is not None:
            rate = rate + wheel_force(x, u) @ self.system.b_wheel_force.T
        return rate


class _ExplicitRungeKutta(Integrator):
    """An explicit method with stability polynomial ``1 + z + z²/2! + ... + z^order/order!``."""

    order: ClassVar[int]

    def amplification(self, dt: float) -> tuple[float, complex]:
        """Largest ``|R(λ dt)|`` over the model's eigenvalues, and the eigenvalue that gives it."""
        eigenvalues = self.system.eigenvalues()
        z = eigenvalues * dt
        terms = np.cumprod(
            np.vstack([np.ones_like(z)] + [z / n for n in range(1, self.order + 1)]), axis=0
        )
        gains = np.abs(terms.sum(axis=0))
        worst = int(np.argmax(gains))
        return float(gains[worst]), complex(eigenvalues[worst])

    def largest_stable_step(self) -> float:
        """Bisection for the largest step with amplification at most 1 (s)."""
        low, high = 0.0, self.dt
        while self.amplification(high)[0] <= 1.0 + STABILITY_MARGIN:
            low, high = high, 2.0 * high
        for _ in range(60):
            middle = 0.5 * (low + high)
            if self.amplification(middle)[0] <= 1.0 + STABILITY_MARGIN:
                low = middle
            else:
                high = middle
        return low

    def check_stability(self) -> None:
        """Refuse ``dt`` when any mode's amplification factor exceeds 1."""
        super().check_stability()
        gain, eigenvalue = self.amplification(self.dt)
        if gain > 1.0 + STABILITY_MARGIN:
            frequency = abs(eigenvalue) / (2.0 * np.pi)
            damping = -eigenvalue.real / abs(eigenvalue) if abs(eigenvalue) > 0 else 0.0
            raise StabilityError(
                f"integrator {self.name!r} is unstable with dt={self.dt:g} s for vehicle "
                f"{self.system.vehicle.name!r}: amplification {gain:.6f} > 1 for the mode at "
                f"{frequency:.2f} Hz (damping ratio {damping:.3f}); "
                f"the largest stable step is {self.largest_stable_step():.6g} s"
            )


class Heun(_ExplicitRungeKutta):
    """Heun's method (explicit trapezoid), second order; the paper's solver."""

    name = "heun"
    stages = (0.0, 1.0)
    order = 2

    def step(
        self, x: np.ndarray, u: np.ndarray, wheel_force: WheelForce | None = None
    ) -> np.ndarray:
        """Predict with Euler, correct with the trapezoid rule."""
        u0, u1 = u[..., 0, :], u[..., 1, :]
        k1 = self._rate(x, u0, wheel_force)
        k2 = self._rate(x + self.dt * k1, u1, wheel_force)
        return x + 0.5 * self.dt * (k1 + k2)


class RungeKutta4(_ExplicitRungeKutta):
    """The classical fourth-order Runge–Kutta method."""

    name = "rk4"
    stages = (0.0, 0.5, 1.0)
    order = 4

    def step(
        self, x: np.ndarray, u: np.ndarray, wheel_force: WheelForce | None = None
    ) -> np.ndarray:
        """Four stages, the road sampled at the start, middle and end of the step."""
        h = self.dt
        u0, u_mid, u1 = u[..., 0, :], u[..., 1, :], u[..., 2, :]
        k1 = self._rate(x, u0, wheel_force)
        k2 = self._rate(x + 0.5 * h * k1, u_mid, wheel_force)
        k3 = self._rate(x + 0.5 * h * k2, u_mid, wheel_force)
        k4 = self._rate(x + h * k3, u1, wheel_force)
        return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


class Exact(Integrator):
    """Exact discretization with the road elevation linear between step ends (first-order hold).

    With ``u(t_k + s) = u_k + s v`` on the step, ``x_{k+1} = Φ x_k + Γ1 u_k + Γ2 v``, where
    ``exp([[A, B, 0], [0, 0, I], [0, 0, 0]] dt) = [[Φ, Γ1, Γ2], ...]``. The road velocity of the
    step is the slope of the hold, ``(zr_{k+1} - zr_k) / dt``, so the tire damping term stays
    consistent with the elevation.
    """

    name = "exact"
    stages = (0.0, 1.0)

    def __init__(self, system: RideSystem, dt: float) -> None:
        super().__init__(system, dt)
        n_wheels = system.n_wheels
        elevation_input = system.b[:, :n_wheels]
        velocity_input = system.b[:, n_wheels:]
        self.phi, g1_elevation, g2_elevation = self._hold_integrals(elevation_input)
        self.gamma_start = g1_elevation  # multiplies zr_k
        change = g2_elevation
        if np.any(velocity_input):  # tire damping: żr is the hold's slope
            change = change + self._hold_integrals(velocity_input)[1]
        self.gamma_change = change / self.dt  # multiplies zr_{k+1} - zr_k
        # Lift-off: response to a wheel force held over the step, and to its change.
        _, self.gamma_force, force_ramp = self._hold_integrals(system.b_wheel_force)
        self.gamma_force_change = force_ramp / self.dt

    def _hold_integrals(self, inputs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``Φ``, ``Γ1`` (held input) and ``Γ2`` (ramp) for ``inputs``, from one expm."""
        n, m = self.system.n_states, inputs.shape[1]
        block = np.zeros((n + 2 * m, n + 2 * m))
        block[:n, :n] = self.system.a
        block[:n, n : n + m] = inputs
        block[n : n + m, n + m :] = np.eye(m)
        expm = scipy.linalg.expm(block * self.dt)
        return expm[:n, :n], expm[:n, n : n + m], expm[:n, n + m :]

    def forcing(self, zr_start: np.ndarray, zr_end: np.ndarray) -> np.ndarray:
        """Road contribution to ``x_{k+1}`` for elevations at the ends of the step(s)."""
        return zr_start @ self.gamma_start.T + (zr_end - zr_start) @ self.gamma_change.T

    def step(
        self, x: np.ndarray, u: np.ndarray, wheel_force: WheelForce | None = None
    ) -> np.ndarray:
        """One exact step; a lift-off force, if any, is taken linear over the step.

        The force at the end comes from the end state predicted with the force held, so a step
        with no tire lifted at either end is the exact step.
        """
        n_wheels = self.system.n_wheels
        zr_start, zr_end = u[..., 0, :n_wheels], u[..., 1, :n_wheels]
        x_next = x @ self.phi.T + self.forcing(zr_start, zr_end)
        if wheel_force is None:
            return x_next
        force_start = wheel_force(x, u[..., 0, :])
        held = force_start @ self.gamma_force.T
        force_end = wheel_force(x_next + held, u[..., 1, :])
        return x_next + held + (force_end - force_start) @ self.gamma_force_change.T

    def propagate(self, x0: np.ndarray, zr: np.ndarray) -> np.ndarray:
        """All states of linear runs: ``x0 (..., n)``, elevations ``zr (..., N+1, n_wheels)``.

        Solves ``x_{k+1} = Φ x_k + w_k`` with every ``w_k`` from one matrix product. A single
        run uses a doubling scan (``log2 N`` products over the whole run instead of ``N`` small
        ones); several runs step together, vectorized across runs.
        """
        terms = np.concatenate(
            [x0[..., None, :], self.forcing(zr[..., :-1, :], zr[..., 1:, :])], axis=-2
        )
        if math.prod(terms.shape[:-2]) == 1:
            run = terms.reshape(-1, terms.shape[-1])
            power, shift = self.phi, 1
            while shift < len(run):
                run[shift:] += run[:-shift] @ power.T
                power, shift = power @ power, 2 * shift
            return run.reshape(terms.shape)
        phi_t = self.phi.T
        for k in range(1, terms.shape[-2]):
            terms[..., k, :] += terms[..., k - 1, :] @ phi_t
        return terms


INTEGRATORS: dict[str, type[Integrator]] = {cls.name: cls for cls in (Heun, RungeKutta4, Exact)}


def make_integrator(name: str, system: RideSystem, dt: float) -> Integrator:
    """The integrator ``name`` for ``system`` and ``dt``; refuses unknown names, unstable steps."""
    try:
        cls = INTEGRATORS[name]
    except KeyError:
        raise ModelError(
            f"unknown integrator {name!r}; expected one of {sorted(INTEGRATORS)}"
        ) from None
    return cls(system, dt)

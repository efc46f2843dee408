"""Will the grown artery settle? The stability of a grown steady state (MODEL.md §13).

At a steady state ``(u*, y*)`` the growth equations, linearised with the equilibrium eliminated
(the chain rule of the time-stepper's Jacobian, :meth:`GrowthSystem.evaluate`), read
``K W du/dt = A (u - u*)`` in the discrete weak form (``W``: the quadrature weights of the grown
volume, :mod:`biogrowth.evolution`). The generalised eigenvalues ``A v = s K W v`` decide: the
state is stable when every ``Re s < 0``; the growth time scale is ``1 / |Re s|`` of the slowest.
``K W`` is block-diagonal, one block per degree of freedom (the dissipation tangent: ``1 x 1``, or
``m x m`` for a dissipation that couples the growth directions), so they are the eigenvalues
of ``J = (K W)^-1 A``, the Jacobian ``d udot / du`` that :meth:`GrowthSystem.evaluate` returns.

Two further facts enter ``stable``: the equilibrium itself must be elastically stable (a
positive radial and axial stiffness, :meth:`Model.stiffness`: past a limit point of the
pressure-radius curve the lumen snaps before growth acts); and with ``kappa_hat = 0`` the
operator is local in ``R`` up to compact (integral) parts, so its spectrum has a continuous
part: the discrete eigenvalues inside it move with the nodes and only the slowest rate is a
property of the artery (which may be that part's edge, converging slowly). The others are
reported as what they are, discretisation-dependent.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .mechanics import Model


@dataclass(frozen=True)
class Stability:
    """The linear stability of one grown steady state (MODEL.md §13); :func:`stability` makes it.

    ``eigenvalues`` are all the ``s_j`` of ``A v = s K W v``, rightmost first; ``shapes[j]`` is the
    mode of ``s_j``, the growth unknowns ``(m, N)`` at the nodes ``R`` (one row per growing
    direction; isotropic growth: the one ``g(R)``; real, largest component +1; for a complex pair
    the real part of the eigenvector in that phase). ``radial_stiffness``, ``axial_stiffness``: of the
    equilibrium (:meth:`Model.stiffness`; inf when the stretch is given).
    """

    t: float
    eigenvalues: np.ndarray
    shapes: np.ndarray
    R: np.ndarray
    radial_stiffness: float
    axial_stiffness: float
    components: tuple = ("g",)      # the names of the growth unknowns: ("g",), or the growing directions

    @property
    def elastic(self) -> bool:
        """The equilibrium is elastically stable (both stiffnesses positive)."""
        return bool(self.radial_stiffness > 0 and self.axial_stiffness > 0)

    @property
    def slowest_rate(self) -> float:
        """``Re s`` of the rightmost eigenvalue: the slowest decay when stable (< 0), the fastest growth
        of a perturbation when not (> 0)."""
        return float(self.eigenvalues[0].real)

    @property
    def stable(self) -> bool:
        """Every perturbation decays: ``Re s_j < 0`` for all ``j``, and the equilibrium is elastically stable."""
        return self.elastic and self.slowest_rate < 0

    @property
    def time_scale(self) -> float:
        """The growth time scale ``tau = 1 / |Re s|`` of the slowest eigenvalue (inf at a fold)."""
        rate = abs(self.slowest_rate)
        return 1.0 / rate if rate > 0 else float("inf")

    def summary(self, k: int = 6) -> dict:
        """``steady_state.stability`` of summary.json (INTERFACE.md): the ``k`` slowest eigenvalues."""
        tau = self.time_scale
        return {"stable": self.stable, "slowest_rate": self.slowest_rate,
                "time_scale": tau if np.isfinite(tau) else None,
                "eigenvalues": [[float(s.real), float(s.imag)] for s in self.eigenvalues[:k]],
                "elastic": self.elastic}

    def __repr__(self):
        state = "stable" if self.stable else "unstable" if self.elastic else "elastically unstable"
        return (f"Stability(t={self.t:g}: {state}, slowest rate {self.slowest_rate:.4g}, time scale "
                f"{self.time_scale:.4g}, {len(self.eigenvalues)} eigenvalues)")

    def plot(self, ax=None, k: int = 3):
        """The ``k`` slowest mode shapes (a line per growing direction); returns the Figure (a new one
        unless ``ax`` is given)."""
        from .plotting import new_axes

        fig, ax = new_axes(ax, figsize=(6, 4))
        for j in range(min(k, len(self.eigenvalues))):
            s = self.eigenvalues[j]
            label = f"$s_{j + 1}$ = {s.real:.4g}" + (f" {s.imag:+.3g}i" if s.imag else "")
            for shape, name, style in zip(np.reshape(self.shapes[j], (-1, len(self.R))), self.components, ("-", ":", "-.")):
                ax.plot(self.R, shape, style, marker=".", color=f"C{j}",
                        label=label + ("" if name == "g" else f", $g_{name}$"))
        ax.axhline(0.0, color="0.7", lw=0.8)
        ax.set(xlabel="reference radius $R$ (mm)", ylabel="mode shape of the growth factors (-, largest = 1)",
               title=f"slowest growth modes of the steady state at t = {self.t:g}")
        ax.legend(fontsize=8)
        return fig


def analyse(system, rates, t) -> list[Stability]:
    """The :class:`Stability` of each state of batched ``rates`` (with ``jac``) of ``system`` at ``t``."""
    radial, axial = Model.stiffness(rates.h_y)
    out = []
    for v, J in enumerate(rates.jac):
        s, vectors = np.linalg.eig(J)
        order = np.lexsort((-s.imag, -s.real))
        s, vectors = s[order], vectors[:, order]
        # phase: the largest component real and positive, then the real part scaled to a largest value of 1
        big = vectors[np.argmax(np.abs(vectors), axis=0), np.arange(len(s))]
        shapes = np.real(vectors * (np.abs(big) / big))
        shapes = system.g_of(shapes.T)
        shapes = shapes / np.max(np.abs(shapes.reshape(len(s), -1)), axis=1).reshape((-1,) + (1,) * (shapes.ndim - 1))
        out.append(Stability(t=float(t), eigenvalues=s, shapes=shapes, R=system.model.grid.R.copy(),
                             radial_stiffness=float(radial[v]), axial_stiffness=float(axial[v]),
                             components=tuple(system.model.growth_kinematics.components)))
    return out


def stability(source, t=None, *, guess=None):
    """The stability of the grown steady state (MODEL.md §13).

    ``source`` is a :class:`~biogrowth.simulation.Simulation` (its steady state under the load at
    ``t``, default its current time once past onset, as :meth:`Simulation.steady_state`) or a scene
    (anything :func:`~biogrowth.scene.load_scene` takes; ``t`` defaults to its ``run.end_time``).
    Returns a :class:`Stability`, or a list of them for a simulation of several variants.
    """
    from .scene import load_scene
    from .simulation import Simulation

    if isinstance(source, Simulation):
        sim = source
    else:
        sc = load_scene(source)
        sim = sc.simulation()
        t = sc.run.end_time if t is None else t
    system, t, _, _, rates = sim.steady_solution(t, guess, jac=True)
    out = analyse(system, rates, t)
    return out if sim.batched else out[0]

"""Radial discretisation: Gauss-Lobatto-Legendre nodes per layer (spectral within each layer).

Each layer carries its own ``n`` GLL nodes, ends included, so an interface appears twice and
fields may jump there. Integrals use the GLL weights (exact for polynomials of degree
``2n - 3``), cumulative integrals the exact integral of the interpolating polynomial, and
derivatives the differentiation matrix of that polynomial. All three converge exponentially
for fields that are smooth within each layer.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.polynomial import legendre as L


@lru_cache(maxsize=None)
def gll(n: int):
    """GLL nodes ``x`` on [-1, 1], weights ``w``, differentiation ``D`` and cumulative ``Q``.

    ``Q[j, k] = Integral_{-1}^{x_j} l_k(x) dx`` for the Lagrange basis ``l_k``; its last row is ``w``.
    """
    if n < 3:
        raise ValueError(f"a layer needs at least 3 nodes; got {n}")
    c = np.zeros(n)
    c[-1] = 1.0                                   # P_{n-1}
    interior = np.sort(np.real(L.legroots(L.legder(c))))
    x = np.concatenate([[-1.0], interior, [1.0]])
    # polish the interior roots of P'_{n-1} by Newton steps
    d1, d2 = L.legder(c), L.legder(c, 2)
    for _ in range(3):
        x[1:-1] -= L.legval(x[1:-1], d1) / L.legval(x[1:-1], d2)
    w = 2.0 / (n * (n - 1) * L.legval(x, c) ** 2)
    V = L.legvander(x, n - 1)                     # V[j, k] = P_k(x_j)
    Vinv = np.linalg.inv(V)
    eye = np.eye(n)
    dV = np.stack([L.legval(x, L.legder(eye[k])) for k in range(n)], axis=1)
    iV = np.stack([L.legval(x, L.legint(eye[k], lbnd=-1.0)) for k in range(n)], axis=1)
    D = dV @ Vinv
    Q = iV @ Vinv
    Q[-1] = w                                     # identical up to rounding; make it exact
    for a in (x, w, D, Q):
        a.setflags(write=False)
    return x, w, D, Q


@dataclass(frozen=True)
class RadialGrid:
    """Nodes, weights and operators over all layers of an artery (inside out)."""

    R: np.ndarray            # (N,) referential radii of all nodes
    w: np.ndarray            # (N,) quadrature weights, Integral f dR = w @ f
    Q: np.ndarray            # (N, N) cumulative integration from R_i: (Q f)_j = Int_{R_i}^{R_j} f dR
    D: tuple                 # per-layer differentiation matrices (n_k, n_k)
    slices: tuple            # per-layer slice into the node arrays
    layer_of_node: np.ndarray

    @classmethod
    def build(cls, radii, nodes_per_layer):
        """``radii = [R_0, ..., R_L]`` and one node count per layer."""
        Rs, ws, Ds, slices, owners = [], [], [], [], []
        start = 0
        for k, n in enumerate(nodes_per_layer):
            a, b = radii[k], radii[k + 1]
            x, w, D, _ = gll(int(n))
            h = 0.5 * (b - a)
            Rs.append(a + h * (x + 1.0))
            Rs[-1][0], Rs[-1][-1] = a, b
            ws.append(h * w)
            Ds.append(D / h)
            slices.append(slice(start, start + n))
            owners.append(np.full(n, k))
            start += n
        N = start
        Q = np.zeros((N, N))
        for k, s in enumerate(slices):
            _, _, _, Qk = gll(int(nodes_per_layer[k]))
            Q[s, s] = Qk * 0.5 * (radii[k + 1] - radii[k])
            for j in range(k):                    # full integrals of the layers inside
                Q[s, slices[j]] = ws[j][None, :]
        w = np.concatenate(ws)
        R = np.concatenate(Rs)
        for a in (R, w, Q):
            a.setflags(write=False)
        return cls(R=R, w=w, Q=Q, D=tuple(Ds), slices=tuple(slices),
                   layer_of_node=np.concatenate(owners))

    @property
    def size(self) -> int:
        return len(self.R)

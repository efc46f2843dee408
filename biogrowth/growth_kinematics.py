"""Growth kinematics: the growth unknowns ``q`` and the growth tensor they make (MODEL.md §11).

``F_g = diag(g_r, g_t, g_z)`` in the orthonormal frame of ``G0``. A scene grows either
isotropically (Part I: one unknown ``g`` per node, ``g_r = g_t = g_z = g``) or in a chosen set of
directions (``g_a`` for ``a`` in the set; the others are exactly 1 and are not unknowns). The
solver speaks to growth only through this map: the equilibrium needs ``J_g = g_r g_t g_z`` and
``g_t``, ``g_z``; the growth equation the driving forces projected on the unknowns,
``M_k = sum_a (d g_a / d q_k) M_a`` (chain rule of ``-delta W`` at fixed deformation, §11); the
Jacobians the derivatives of ``ln J_g``, ``ln g_t``, ``ln g_z`` in ``q``.

Arrays carry the component axis second to last: ``q`` is ``(..., m, N)`` (a batch of states in
the solver, or ``(m, points)`` in a law) and the per-direction driving forces ``(..., 3, N)``.
"""
from __future__ import annotations

import numpy as np

from .errors import InvalidInputError, short_repr

#: the principal directions of growth, in the order of ``F_g = diag(g_r, g_t, g_z)``
DIRECTIONS = ("r", "t", "z")


class GrowthKinematics:
    """The map ``q -> (g_r, g_t, g_z)``; see the module docstring. Subclasses: :class:`Isotropic`, :class:`Anisotropic`."""

    #: the names of the unknowns: ``("g",)`` for isotropic growth, else the growing directions
    components: tuple[str, ...] = ()
    #: for each unknown, the directions ``a`` with ``g_a = q_k``
    directions: tuple[tuple[str, ...], ...] = ()

    @property
    def m(self) -> int:
        """Unknowns per node."""
        return len(self.components)

    def __eq__(self, other):
        return type(other) is type(self) and other.components == self.components

    def __hash__(self):
        return hash((type(self), self.components))

    def to_scene(self):
        """``growth.directions`` of a scene (None: isotropic, the key is omitted)."""
        return None


class Isotropic(GrowthKinematics):
    """``F_g = g I`` (MODEL.md §2, Part I): one unknown per node."""

    components = ("g",)
    directions = (DIRECTIONS,)
    isotropic = True

    def __repr__(self):
        return "Isotropic()"

    def diagonal(self, q):
        """``(g_r, g_t, g_z)`` stacked on the component axis, or an array that broadcasts to it."""
        return q

    def tensor(self, q):
        g = q[..., 0, :]
        return g, g, g

    def volume_ratio(self, q):
        return q[..., 0, :] ** 3

    def log_derivatives(self, q):
        """``(d ln J_g, d ln g_t, d ln g_z) / d q_k``, each ``(..., m, N)``."""
        inv = 1.0 / q
        return 3.0 * inv, inv, inv

    def log_hessians(self, q):
        """Their derivatives in ``q_l``, each ``(..., m, m, N)``."""
        d = -1.0 / q[..., None, :] ** 2
        return 3.0 * d, d, d

    def project(self, forces):
        """``M_k = sum_a (d g_a / d q_k) M_a`` of per-direction forces ``(..., 3, N)``."""
        return forces.sum(axis=-2, keepdims=True)


class Anisotropic(GrowthKinematics):
    """``F_g = diag(g_r, g_t, g_z)`` growing in ``directions`` (MODEL.md §11), the others exactly 1."""

    isotropic = False

    def __init__(self, directions):
        if isinstance(directions, str):
            directions = list(directions)
        if isinstance(directions, (bytes, dict)) or not hasattr(directions, "__iter__"):
            raise InvalidInputError(f"growth.directions must be a list of r, t, z; got {short_repr(directions)}",
                                    key="directions")
        given = list(directions)
        bad = [d for d in given if d not in DIRECTIONS]
        if not given or bad or len(set(given)) != len(given):
            rule = "a non-empty list of distinct directions among r, t, z (e.g. [r, t, z])"
            why = f" ({short_repr(bad[0])} is not one)" if bad else ""
            raise InvalidInputError(f"growth.directions must be {rule}{why}; got {short_repr(directions)}",
                                    key="directions")
        self.components = tuple(d for d in DIRECTIONS if d in given)
        self.directions = tuple((d,) for d in self.components)
        self._index = [DIRECTIONS.index(d) for d in self.components]
        self._t = self.components.index("t") if "t" in self.components else None
        self._z = self.components.index("z") if "z" in self.components else None

    def __repr__(self):
        return f"Anisotropic({list(self.components)})"

    def to_scene(self):
        return list(self.components)

    def diagonal(self, q):
        g = np.ones(q.shape[:-2] + (3, q.shape[-1]))
        g[..., self._index, :] = q
        return g

    def tensor(self, q):
        g = self.diagonal(q)
        return g[..., 0, :], g[..., 1, :], g[..., 2, :]

    def volume_ratio(self, q):
        return np.prod(q, axis=-2)

    def _unit(self, q, k):
        """``e_k / q_k``: the derivative of ``ln q_k`` in the unknowns (zero when direction ``k`` does not grow)."""
        out = np.zeros_like(q)
        if k is not None:
            out[..., k, :] = 1.0 / q[..., k, :]
        return out

    def log_derivatives(self, q):
        return 1.0 / q, self._unit(q, self._t), self._unit(q, self._z)

    def log_hessians(self, q):
        m = q.shape[-2]
        d = np.zeros(q.shape[:-2] + (m, m, q.shape[-1]))
        idx = np.arange(m)
        d[..., idx, idx, :] = -1.0 / q ** 2
        t, z = np.zeros_like(d), np.zeros_like(d)
        for k, out in ((self._t, t), (self._z, z)):
            if k is not None:
                out[..., k, k, :] = d[..., k, k, :]
        return d, t, z

    def project(self, forces):
        return forces[..., self._index, :]


def growth_kinematics(directions=None) -> GrowthKinematics:
    """``None`` (isotropic, MODEL.md §2) or the growing directions, e.g. ``["r", "t", "z"]`` (§11)."""
    if isinstance(directions, GrowthKinematics):
        return directions
    return Isotropic() if directions is None else Anisotropic(directions)

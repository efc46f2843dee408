"""Neo-Hookean matrix, ``W = mu/2 (I1 - 3)``."""
from __future__ import annotations

from ..errors import check_number

from .elastic import ElasticEnergy, zeros_gradient, zeros_hessian


class NeoHookean(ElasticEnergy):
    """Incompressible neo-Hookean solid, ``W = mu/2 (I1 - 3)`` (paper eq. Fung-material, k1 = 0).

    ``mu`` is the shear modulus in kPa.
    """

    law = "neo-hookean"
    batch_parameters = ("mu",)

    def __init__(self, mu: float):
        self.mu = check_number(mu, "mu", gt=0, unit="kPa", hint="mu is the shear modulus, e.g. 3.0")

    invariants_used = (0,)

    def energy(self, I):
        return 0.5 * self.mu * (I[0] - 3.0)

    def gradient(self, I):
        W = zeros_gradient(I)
        W[0] = 0.5 * self.mu
        return W

    def hessian(self, I):
        return zeros_hessian(I)

    def parameters(self):
        return {"mu": self.mu}

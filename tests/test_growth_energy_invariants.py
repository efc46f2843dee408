"""A growth energy whose modulus depends on the deformation (MODEL.md §6: "kappa_g may depend on
the invariants"): a user's law through the same contract, with nothing changed in the solver."""
import numpy as np
import pytest
from hypothesis import strategies as st

from biogrowth.artery import Artery, Layer
from biogrowth.constitutive import HGO, GrowthEnergy, QuadraticDissipation
from biogrowth.evolution import GrowthSystem
from biogrowth.mechanics import Model
from biogrowth.protocol import Load

from constitutive.contract import GrowthEnergyContract
from test_growth import T_ON, assert_balance, paper_protocol, simulate


class StiffeningGrowthEnergy(GrowthEnergy):
    """``psi = kappa_0/2 (1 + a (I1 - 3)) |g - 1|^2``: growth costs more in a stretched wall (``g`` the
    growth vector ``(m, points)``, one component for isotropic growth)."""

    law = "stiffening-growth-test"
    depends_on_invariants = True

    def __init__(self, kappa_0: float, a: float, kappa_hat: float = 0.0):
        self.kappa_0, self.a, self.kappa_hat = float(kappa_0), float(a), float(kappa_hat)

    def _k(self, I):
        return self.kappa_0 * (1.0 + self.a * (I[0] - 3.0))

    def energy(self, g, I):
        return 0.5 * self._k(I) * ((g - 1.0) ** 2).sum(axis=0)

    def dg(self, g, I):
        return self._k(I) * (g - 1.0)

    def dgdg(self, g, I):
        m = len(g)
        return self._k(I) * np.eye(m).reshape(m, m, *([1] * (g.ndim - 1))) * np.ones_like(g[0])

    def dI(self, g, I):
        out = np.zeros((9,) + np.shape(g)[1:])
        out[0] = 0.5 * self.kappa_0 * self.a * ((g - 1.0) ** 2).sum(axis=0)
        return out

    def dIdI(self, g, I):
        return np.zeros((9, 9) + np.shape(g)[1:])

    def dgdI(self, g, I):
        out = np.zeros((len(g), 9) + np.shape(g)[1:])
        out[:, 0] = self.kappa_0 * self.a * (g - 1.0)
        return out

    def parameters(self):
        return {"kappa_0": self.kappa_0, "a": self.a, "kappa_hat": self.kappa_hat}


class TestStiffeningGrowthEnergy(GrowthEnergyContract):
    """The user's law passes the same contract as the built-in ones."""

    law_class = StiffeningGrowthEnergy

    def make_law(self, data):
        return StiffeningGrowthEnergy(data.draw(st.floats(0.0, 100.0), label="kappa_0"),
                                      data.draw(st.floats(0.0, 2.0), label="a"))


def layer(kappa_hat=0.0):
    return Layer(0.71, 0.97, HGO(3.0, 2.36, 0.84, (29.0, -29.0)),
                 StiffeningGrowthEnergy(2.0, 0.5, kappa_hat), QuadraticDissipation(30.0), name="media")


@pytest.mark.parametrize("directions", [None, "rtz", "z"])
def test_exact_jacobian_with_an_invariant_dependent_growth_energy(directions):
    for kappa_hat in (0.0, 0.02):
        m = Model(Artery([layer(kappa_hat)]), 10, directions)
        growth = m.growth_laws(0.0)
        system = GrowthSystem(m, growth, lambda t: Load(6.7, 0.1, "force", 5.0, 0.0),
                              np.full(m.n_dof, 1.0), (0.71 ** 2, 1.0))
        u = 1.0 + 0.05 * np.sin(np.arange(m.n_dof))
        J = system.rates(u, 1.0, jac=True).jac
        fd = np.empty_like(J)
        h = 1e-4
        for k in range(m.n_dof):
            du = np.zeros(m.n_dof)
            du[k] = h
            rate = lambda x: system.rates(u + x * du, 1.0).udot          # noqa: E731
            fd[:, k] = (8 * (rate(1) - rate(-1)) - (rate(2) - rate(-2))) / (12 * h)
        # 4th-order central differences with h = 1e-4: truncation ~h^4 = 1e-16, rounding and the
        # equilibrium residual (1e-13) over h: the measured FD error is ~1e-10 of max|J|; a missing or wrong
        # term of the growth energy's invariant derivatives is O(1e-3) or more
        assert np.max(np.abs(J - fd)) <= 1e-8 * np.max(np.abs(J)), np.max(np.abs(J - fd))


def test_energy_balance_with_an_invariant_dependent_growth_energy():
    """The growth energy now enters the stress: the balance of MODEL.md §7 must still close."""
    sim, h = simulate(Artery([layer()]), paper_protocol(), T_ON + 0.05)
    assert np.all(h["g"][-1] > 1.0)
    assert_balance(h)


class SteppedStiffeningGrowthEnergy(StiffeningGrowthEnergy):
    """``kappa_0`` steps at ``t_step``: with ``a > 0`` the step changes the stress, so the equilibrium moves."""

    law = "stepped-stiffening-test"

    def __init__(self, kappa_0, a, t_step, kappa_after):
        super().__init__(kappa_0, a)
        self.t_step, self.kappa_after = float(t_step), float(kappa_after)

    def breakpoints(self):
        return [self.t_step]

    def frozen(self, t):
        return StiffeningGrowthEnergy(self.kappa_after if t >= self.t_step else self.kappa_0, self.a)


def test_a_growth_interval_starts_from_an_equilibrium_of_its_own_laws():
    """At an event the last equilibrium is checked with the new interval's laws (one evaluation) and
    solved afresh only if the event moved it: a step of an invariant-dependent kappa_g moves it, a step
    of a kappa_g that (nearly) does not enter the stress does not."""
    t_step = T_ON + 0.3
    for a, moved in ((2.0, True), (1e-12, False)):
        energy = SteppedStiffeningGrowthEnergy(1.0, a, t_step, 0.05)
        artery = Artery([Layer(0.71, 0.97, HGO(3.0, 2.36, 0.84, (29.0, -29.0)), energy, QuadraticDissipation(30.0))])
        sim, _ = simulate(artery, paper_protocol(), t_step, rtol=1e-8, nodes=8)
        system = sim._growth_system(T_ON + 0.6)            # the interval after the step
        y, start = sim._start(system)
        assert (start is None) == moved
        r = system.evaluate(sim.u, y, [sim.t], complete=False)
        assert np.all(np.abs(r.h) <= system.tol * r.h_scale), (a, r.h / r.h_scale)
        if moved:                                          # the last equilibrium is not one of the new laws
            old = system.evaluate(sim.u, system.unknowns(*sim.guess, "force"), [sim.t], complete=False)
            assert np.any(np.abs(old.h) > system.tol * old.h_scale)

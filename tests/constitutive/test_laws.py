"""One contract-test subclass per constitutive law, plus each law's own closed-form checks."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from biogrowth.constitutive import (HGO, ConstantEigenstrain, ElasticSum, LinearEigenstrain,
                                    Monoclinic, NeoHookean, QuadraticDissipation,
                                    QuadraticGrowthEnergy, Schedule, as_eigenstrain)
from biogrowth.constitutive.monoclinic import HESSIAN_STEP, Invariants
from biogrowth.errors import InvalidInputError
from biogrowth.kinematics import CylindricalInvariants

from biogrowth.growth_kinematics import Anisotropic, Isotropic

from .contract import (CONTRACT_SETTINGS, EPS, DissipationContract, EigenstrainContract,
                       ElasticEnergyContract, GrowthEnergyContract, compressible_log_stretches,
                       fibre_angles, growth_factors, incompressible_log_stretches)


def floats(lo, hi):
    return st.floats(min_value=lo, max_value=hi, allow_nan=False, allow_infinity=False,
                     allow_subnormal=False)


def modulus(hi, lo=1e-3):
    """A non-negative modulus: exactly 0 (a frequent draw, not a lucky one) or in [lo, hi].
    Moduli like 1e-284 only test underflow, not the law."""
    return st.one_of(st.just(0.0), floats(lo, hi))


def with_zero(strategy):
    return st.one_of(st.just(0.0), strategy)


# ----------------------------------------------------------------------------------------
# elastic energies
# ----------------------------------------------------------------------------------------
class TestNeoHookean(ElasticEnergyContract):
    law_class = NeoHookean

    def make_law(self, data):
        return NeoHookean(data.draw(floats(0.01, 100.0), label="mu"))

    def test_closed_form(self):
        law = NeoHookean(3.0)
        I = CylindricalInvariants().invariants(np.array([[-0.3], [0.1], [0.2]]))
        assert law.energy(I)[0] == pytest.approx(1.5 * (I[0, 0] - 3.0), rel=1e-15)
        assert law.gradient(I)[:, 0].tolist() == [1.5] + [0.0] * 8
        assert not np.any(law.hessian(I))
        assert not law.uses_fibers

    @pytest.mark.parametrize("mu", [0.0, -1.0, np.nan, np.inf])
    def test_rejects_bad_modulus(self, mu):
        with pytest.raises(InvalidInputError, match="mu"):
            NeoHookean(mu)


def draw_hgo(data, tension_only=False):
    return HGO(mu=data.draw(floats(0.1, 10.0), label="mu"),
               k1=data.draw(modulus(10.0), label="k1"),
               k2=data.draw(modulus(2.0), label="k2"),
               fiber_angles=data.draw(fibre_angles(), label="fiber_angles"),
               tension_only=tension_only)


#: |I_j - 1| below which a FD stencil may straddle the kink of a tension-only W_j: the widest
#: stencil is 2h = 1.2e-5 in I, or in e, where |dI4/de| <= 2 I4 <= 6.7 moves I4 by <= 8e-5
KINK_MARGIN = 1e-3


def tension_kinks(law, I):
    """Points near I4 = 1 or I6 = 1 for tension-only HGO terms (where W4, W6 are not C1)."""
    terms = law.terms if isinstance(law, ElasticSum) else (law,)
    near = np.zeros(I.shape[1], dtype=bool)
    for t in terms:
        if isinstance(t, HGO) and t.tension_only and t.k1 > 0:
            near |= (np.abs(I[3] - 1.0) < KINK_MARGIN) | (np.abs(I[5] - 1.0) < KINK_MARGIN)
    return near


class TestHGO(ElasticEnergyContract):
    law_class = HGO

    def make_law(self, data):
        return draw_hgo(data)

    def test_closed_form(self):
        law = HGO(mu=3.0, k1=2.36, k2=0.84, fiber_angles=(29.0, -29.0))
        I = np.ones((9, 1))
        I[0], I[3], I[5] = 3.2, 1.3, 0.9
        W = 1.5 * 0.2 + 2.36 / (2 * 0.84) * (np.exp(0.84 * 0.09) + np.exp(0.84 * 0.01) - 2)
        assert law.energy(I)[0] == pytest.approx(W, rel=1e-14)
        grad = law.gradient(I)[:, 0]
        assert grad[3] == pytest.approx(2.36 * 0.3 * np.exp(0.84 * 0.09), rel=1e-14)
        assert grad[5] == pytest.approx(2.36 * -0.1 * np.exp(0.84 * 0.01), rel=1e-14)

    def test_quadratic_limit(self):
        """k2 = 0 is the limit k1/2 (I4-1)^2 of k1/(2 k2)(exp(k2 (I4-1)^2) - 1)."""
        I = np.ones((9, 1))
        I[0], I[3], I[5] = 3.0, 1.4, 0.7
        quad = HGO(1.0, 2.0, 0.0, (10.0, 50.0))
        near = HGO(1.0, 2.0, 1e-9, (10.0, 50.0))
        # the two differ by O(k2): k1 k2 x^4 / 4 with x <= 0.4
        assert quad.energy(I)[0] == pytest.approx(0.5 * 2.0 * (0.16 + 0.09), rel=1e-15)
        np.testing.assert_allclose(near.energy(I), quad.energy(I), rtol=1e-8)
        np.testing.assert_allclose(near.gradient(I), quad.gradient(I), rtol=1e-8)

    def test_k1_zero_is_isotropic(self):
        law = HGO(2.0, 0.0, 0.84, (29.0, -29.0))
        assert law.fiber_angles is None and not law.uses_fibers
        assert HGO(2.0, 1.0, 0.84, (29.0, -29.0)).fiber_angles == (29.0, -29.0)

    @pytest.mark.parametrize("kwargs", [dict(mu=0.0), dict(k1=-1.0), dict(k2=-0.1),
                                        dict(fiber_angles=(91.0, 0.0)), dict(fiber_angles=(0.0,))])
    def test_rejects_bad_parameters(self, kwargs):
        args = dict(mu=1.0, k1=1.0, k2=1.0, fiber_angles=(29.0, -29.0)) | kwargs
        with pytest.raises(InvalidInputError):
            HGO(**args)


class TestHGOTensionOnly(ElasticEnergyContract):
    """Fibres that bear no compression: the contract away from the kink of W4 at I4 = 1 (where
    the second derivative jumps and no FD is meaningful), plus consistency across it."""

    law_class = HGO

    def make_law(self, data):
        return draw_hgo(data, tension_only=True)

    def nonsmooth(self, law, I):
        return tension_kinks(law, I)

    @CONTRACT_SETTINGS
    @given(data=st.data())
    def test_compressed_fibres_carry_nothing(self, data):
        law = draw_hgo(data, tension_only=True)
        full = HGO(law.mu, law.k1, law.k2, law._angles)
        I = CylindricalInvariants(law._angles).invariants(data.draw(compressible_log_stretches()))
        W, W_full = law.gradient(I), full.gradient(I)
        H, H_full = law.hessian(I), full.hessian(I)
        fibre = {3: I[3] > 1.0, 5: I[5] > 1.0}    # rows of I4, I6
        energy = 0.5 * law.mu * (I[0] - 3.0)
        for k, on in fibre.items():
            one = HGO(law.mu, law.k1, law.k2, law._angles)
            Ik = np.ones_like(I)
            Ik[0] = 3.0
            Ik[k] = I[k]
            energy = energy + np.where(on, one.energy(Ik), 0.0)
            np.testing.assert_array_equal(W[k], np.where(on, W_full[k], 0.0))
            np.testing.assert_array_equal(H[k, k], np.where(on, H_full[k, k], 0.0))
            assert np.all(W[k][~on] == 0.0) and np.all(H[k, k][~on] == 0.0)
        np.testing.assert_allclose(law.energy(I), energy, rtol=4 * EPS, atol=4 * EPS * law.mu)
        # the fibre energy is non-negative and vanishes exactly when no fibre is stretched
        fibre_energy = law.energy(I) - 0.5 * law.mu * (I[0] - 3.0)
        assert np.all(fibre_energy >= -4 * EPS * np.abs(law.energy(I)))

    def test_continuous_at_the_kink(self):
        """Energy and W4 tend to 0 from both sides of I4 = 1 (C1 energy); only W44 jumps."""
        law = HGO(1.0, 2.0, 0.5, (0.0, 0.0), tension_only=True)
        I = np.ones((9, 3))
        I[0] = 3.0
        I[3] = [1.0 - 1e-7, 1.0, 1.0 + 1e-7]
        I[5] = 0.5
        assert np.all(np.abs(law.energy(I)) <= 2.0 * 1e-14)      # k1/2 x^2 = 1e-14
        W4 = law.gradient(I)[3]
        assert W4[0] == 0.0 and W4[1] == 0.0 and W4[2] == pytest.approx(2e-7, rel=1e-6)
        H44 = law.hessian(I)[3, 3]
        assert H44[0] == 0.0 and H44[2] == pytest.approx(2.0, rel=1e-6)


# A monoclinic user law: Mooney-Rivlin + a penalty on I3 + an exponential I4 family + I5/I7
# terms that vanish with their stress at the identity + an I8/I9 coupling; complex-safe numpy.
def mono_params(data):
    return dict(c1=data.draw(floats(0.1, 5.0), label="c1"),
                c2=data.draw(modulus(2.0), label="c2"),
                c3=data.draw(modulus(5.0), label="c3"),
                a=data.draw(modulus(5.0), label="a"),
                b=data.draw(modulus(2.0), label="b"),
                k5=data.draw(modulus(3.0), label="k5"),
                k7=data.draw(modulus(3.0), label="k7"),
                k8=data.draw(modulus(3.0), label="k8"))


def mono_energy(p):
    def W(I):
        I1, I2, I3, I4, I5, I6, I7, I8, I9 = (I[k] for k in range(9))   # I.I1 ... also works
        x = I4 - 1.0
        return (p["c1"] * (I1 - 3.0) + p["c2"] * (I2 - 3.0) + p["c3"] * (I3 - 1.0) ** 2
                + 0.5 * p["a"] * (np.exp(p["b"] * x * x) - 1.0)
                + 0.5 * p["k5"] * (I5 - 2.0 * I4 + 1.0)
                + 0.5 * p["k7"] * (I7 - 2.0 * I6 + 1.0)
                + 0.5 * p["k8"] * (I8 - I9) ** 2)
    return W


def mono_gradient(p):
    def dW(I):
        x = I.I4 - 1.0
        ex = np.exp(p["b"] * x * x)
        out = np.zeros(np.shape(I[0:9]))
        out[0] = p["c1"]
        out[1] = p["c2"]
        out[2] = 2.0 * p["c3"] * (I.I3 - 1.0)
        out[3] = p["a"] * p["b"] * x * ex - p["k5"]
        out[4] = 0.5 * p["k5"]
        out[5] = -p["k7"]
        out[6] = 0.5 * p["k7"]
        out[7] = p["k8"] * (I.I8 - I.I9)
        out[8] = -p["k8"] * (I.I8 - I.I9)
        return out
    return dW


def mono_hessian(p):
    def d2W(I):
        x = I.I4 - 1.0
        out = np.zeros((9,) + np.shape(I[0:9]))
        out[2, 2] = 2.0 * p["c3"]
        out[3, 3] = p["a"] * p["b"] * (1.0 + 2.0 * p["b"] * x * x) * np.exp(p["b"] * x * x)
        out[7, 7] = out[8, 8] = p["k8"]
        out[7, 8] = out[8, 7] = -p["k8"]
        return out
    return d2W


class TestMonoclinic(ElasticEnergyContract):
    """Energy-only route: gradient by complex step, Hessian by FD of that gradient."""

    law_class = Monoclinic

    def make_law(self, data):
        return Monoclinic(mono_energy(mono_params(data)), data.draw(fibre_angles()))

    def mono_points(self, data):
        p = mono_params(data)
        angles = data.draw(fibre_angles())
        e = data.draw(st.one_of(incompressible_log_stretches(), compressible_log_stretches()))
        return p, angles, CylindricalInvariants(angles).invariants(e)

    @CONTRACT_SETTINGS
    @given(data=st.data())
    def test_complex_step_gradient_is_exact(self, data):
        """Complex step has no subtractive cancellation: it agrees with the analytic gradient
        to rounding. 1e-12 of the largest |W_i| at the point is ~5000 ulps: it allows for the
        rounding of the terms (few eps each, magnified by cancellation in e.g. W4 = a b x e - k5,
        whose terms are bounded by the largest W_i times O(10)) and nothing else."""
        p, angles, I = self.mono_points(data)
        cs = Monoclinic(mono_energy(p), angles).gradient(I)
        exact = mono_gradient(p)(Invariants(I))
        scale = np.max(np.abs(exact), axis=0)
        np.testing.assert_array_less(np.abs(cs - exact), 1e-12 * (np.abs(exact) + scale) + 1e-300)

    @CONTRACT_SETTINGS
    @given(data=st.data())
    def test_fd_hessian_is_accurate(self, data):
        """Monoclinic's Hessian is a central difference of the complex-step gradient with step
        h = 1e-5 max(1, |I|): truncation h^2/6 |W'''|/|W''| <= (3.3e-5)^2/6 * 60 ~ 1e-8 at the
        largest (I4 - 1) and b drawn here -- 1e-8 of the largest entry --, and the rounding of the
        difference, eps |W_i| / h with the largest gradient entry (2e-11 at |W_i| = 1: it decides
        where the Hessian is small against the gradient, as hypothesis found at the identity with
        a = 0.0625, b = 0.0156 and a unit I1 term: an error of 2.5e-11 against 1.95e-11 without it)."""
        p, angles, I = self.mono_points(data)
        fd = Monoclinic(mono_energy(p), angles).hessian(I)
        exact = mono_hessian(p)(Invariants(I))
        scale = np.max(np.abs(exact), axis=(0, 1))
        rounding = 4 * EPS * np.max(np.abs(mono_gradient(p)(Invariants(I))), axis=0) / HESSIAN_STEP   # smallest h
        np.testing.assert_array_less(np.abs(fd - exact), 1e-8 * (np.abs(exact) + scale) + rounding + 1e-300)

    def test_invariants_view(self):
        a = np.arange(18.0).reshape(9, 2)
        v = Invariants(a)
        assert v.I1 is not None and np.all(v.I1 == a[0]) and np.all(v.I9 == a[8])
        assert np.all(v[3] == a[3])
        with pytest.raises(AttributeError):
            v.I10

    def test_user_derivatives_are_used(self):
        p = dict(c1=1.0, c2=0.5, c3=1.0, a=1.0, b=0.5, k5=1.0, k7=0.5, k8=0.3)
        sentinel = np.full((9, 1), 7.0)
        law = Monoclinic(mono_energy(p), gradient=lambda I: sentinel,
                         hessian=lambda I: np.zeros((9, 9, 1)))
        assert np.all(law.gradient(np.ones((9, 1))) == 7.0)

    def test_rejects_bad_input(self):
        with pytest.raises(TypeError):
            Monoclinic(3.0)
        with pytest.raises(InvalidInputError):
            Monoclinic(lambda I: I.I1, fiber_angles=(0.0, 120.0))


class TestMonoclinicUserDerivatives(ElasticEnergyContract):
    """The same law with analytic gradient and Hessian supplied by the user."""

    law_class = Monoclinic

    def make_law(self, data):
        p = mono_params(data)
        return Monoclinic(mono_energy(p), data.draw(fibre_angles()),
                          gradient=mono_gradient(p), hessian=mono_hessian(p))


class TestElasticSum(ElasticEnergyContract):
    law_class = ElasticSum

    def make_law(self, data):
        return NeoHookean(1.0) + draw_hgo(data, tension_only=data.draw(st.booleans()))

    def nonsmooth(self, law, I):
        return tension_kinks(law, I)

    @CONTRACT_SETTINGS
    @given(data=st.data())
    def test_sum_of_parts(self, data):
        a, b = NeoHookean(data.draw(floats(0.1, 5.0))), draw_hgo(data)
        s = a + b
        assert isinstance(s, ElasticSum) and s.fiber_angles == b.fiber_angles
        I = CylindricalInvariants(b.fiber_angles).invariants(data.draw(incompressible_log_stretches()))
        for name in ("energy", "gradient", "hessian"):
            np.testing.assert_array_equal(getattr(s, name)(I),
                                          getattr(a, name)(I) + getattr(b, name)(I))

    def test_flattens_and_checks_angles(self):
        h = HGO(1.0, 1.0, 1.0, (29.0, -29.0))
        s = NeoHookean(1.0) + h + NeoHookean(2.0)
        assert len(s.terms) == 3 and s.fiber_angles == (29.0, -29.0)
        assert ElasticSum([NeoHookean(1.0)]).fiber_angles is None
        with pytest.raises(InvalidInputError, match="fibre angles"):
            h + HGO(1.0, 1.0, 1.0, (10.0, -10.0))
        # an isotropic HGO (k1 = 0) carries no angles, so it may join any layer
        assert (h + HGO(1.0, 0.0, 1.0, (10.0, -10.0))).fiber_angles == (29.0, -29.0)
        assert s.parameters()["terms"][0] == {"law": "neo-hookean", "mu": 1.0}


# ----------------------------------------------------------------------------------------
# growth energies
# ----------------------------------------------------------------------------------------
def per_direction(data, growth, draw, label):
    """One value, or (anisotropic growth, when drawn so) one per growing direction."""
    if growth is not None and not growth.isotropic and data.draw(st.booleans(), label=f"{label} per direction"):
        return {d: data.draw(draw, label=f"{label}.{d}") for d in growth.components}
    return data.draw(draw, label=label)


class TestQuadraticGrowthConstant(GrowthEnergyContract):
    law_class = QuadraticGrowthEnergy

    def make_law(self, data):
        # kappa_hat positive in every growing direction or zero in all (MODEL.md §11)
        on = data.draw(st.booleans(), label="gradient term")
        return QuadraticGrowthEnergy(per_direction(data, self.growth, modulus(1e3), "kappa_g"),
                                     per_direction(data, self.growth, floats(1e-6, 1.0), "kappa_hat") if on else 0.0)

    @CONTRACT_SETTINGS
    @given(k=floats(0.0, 1e3), g=growth_factors(3))
    def test_values(self, k, g):
        """Isotropic: Part I's ``kappa_g/2 (g-1)^2``, one component."""
        law = QuadraticGrowthEnergy(k).for_growth(Isotropic())
        I, g = np.ones((9, 3)), g[None]
        np.testing.assert_array_equal(law.energy(g, I), 0.5 * k * (g[0] - 1.0) ** 2)
        np.testing.assert_array_equal(law.dg(g, I), k * (g - 1.0))
        np.testing.assert_array_equal(law.dgdg(g, I), np.full((1, 1, 3), k))
        assert law.energy(np.ones((1, 3)), I).tolist() == [0.0] * 3
        assert law.breakpoints() == [] and law.frozen(7.0) is law
        assert not law.depends_on_invariants and law.kappa_hat == 0.0

    def test_per_direction(self):
        """``sum_a kappa_a/2 (g_a - 1)^2`` (MODEL.md §11), each modulus with its direction; one number
        means the same in every growing direction."""
        g, I = np.array([[1.1, 0.9], [1.2, 1.0]]), np.ones((9, 2))
        law = QuadraticGrowthEnergy({"r": 2.0, "z": 5.0}, kappa_hat={"r": 0.1, "z": 0.3}).for_growth(
            Anisotropic(["z", "r"]))
        np.testing.assert_allclose(law.energy(g, I), 0.5 * (2.0 * (g[0] - 1) ** 2 + 5.0 * (g[1] - 1) ** 2))
        np.testing.assert_allclose(law.dgdg(g, I)[:, :, 0], np.diag([2.0, 5.0]))
        np.testing.assert_array_equal(law.gradient_moduli[:, 0], [0.1, 0.3])
        same = QuadraticGrowthEnergy(3.0).for_growth(Anisotropic("rz"))
        np.testing.assert_allclose(same.dg(g, I), 3.0 * (g - 1.0))
        assert QuadraticGrowthEnergy({"t": 1.0}).parameters() == {"kappa_g": {"t": 1.0}, "kappa_hat": 0.0}

    @pytest.mark.parametrize("args, growth, match", [
        (({"r": 1.0},), Isotropic(), "isotropic"),
        (({"r": 1.0},), Anisotropic("rt"), "no value for the growing direction.* t"),
        (({"r": 1.0, "t": 1.0, "z": 1.0},), Anisotropic("rt"), "direction.* z that do not grow"),
        ((1.0, {"r": 1.0, "t": 0.0}), Anisotropic("rt"), "positive in every growing direction or zero in all"),
    ])
    def test_rejects_parameters_that_do_not_fit_the_kinematics(self, args, growth, match):
        with pytest.raises(InvalidInputError, match=match):
            QuadraticGrowthEnergy(*args).for_growth(growth)

    @pytest.mark.parametrize("args", [(-0.1,), (0.1, -1.0), (0.1, np.inf), ([[0, 0.1], [5, -1]],),
                                      ([[5, 0.1], [5, 0.2]],), ([],), ({"x": 1.0},), ({},), ({"r": -1.0},)])
    def test_rejects_bad_parameters(self, args):
        with pytest.raises(InvalidInputError):
            QuadraticGrowthEnergy(*args)


class TestQuadraticGrowthSchedule(GrowthEnergyContract):
    law_class = QuadraticGrowthEnergy

    def make_law(self, data):
        def schedule():
            times = data.draw(st.lists(floats(-10.0, 50.0), min_size=1, max_size=4, unique=True),
                              label="times")
            values = data.draw(st.lists(modulus(1e3), min_size=len(times),
                                        max_size=len(times)), label="values")
            return [[t, v] for t, v in zip(sorted(times), values)]
        per = not self.growth.isotropic and data.draw(st.booleans(), label="per direction")
        kappa = {d: schedule() for d in self.growth.components} if per else schedule()
        return QuadraticGrowthEnergy(kappa, data.draw(modulus(1.0), label="kappa_hat"))

    def test_paper_step(self):
        """kappa_g = 0.1 until t = 20, then 0.001 (MODEL.md §10: a step at fixed load)."""
        law = QuadraticGrowthEnergy([[0, 0.1], [20, 0.001]], kappa_hat=0.5).for_growth(Isotropic())
        assert law.breakpoints() == [20.0]
        g, I = np.array([[0.9, 1.0, 1.3]]), np.ones((9, 3))
        for t, k in [(-1.0, 0.1), (0.0, 0.1), (19.999999, 0.1), (20.0, 0.001), (1e6, 0.001)]:
            f = law.frozen(t)
            np.testing.assert_allclose(f.dg(g, I), k * (g - 1.0), rtol=1e-15)
            np.testing.assert_allclose(f.energy(g, I), 0.5 * k * (g[0] - 1.0) ** 2, rtol=1e-15)
            assert f.kappa_hat == 0.5 and f.breakpoints() == []
        assert law.parameters() == {"kappa_g": [[0.0, 0.1], [20.0, 0.001]], "kappa_hat": 0.5}
        assert QuadraticGrowthEnergy(law.parameters()["kappa_g"]).breakpoints() == [20.0]

    def test_steps_per_direction(self):
        """Schedules per direction step at the union of their times, each direction at its own."""
        law = QuadraticGrowthEnergy({"r": [[0, 1.0], [5, 2.0]], "t": [[0, 3.0], [8, 4.0]]}).for_growth(
            Anisotropic("rt"))
        assert law.breakpoints() == [5.0, 8.0]
        g, I = np.full((2, 1), 2.0), np.ones((9, 1))
        assert law.frozen(6.0).dg(g, I)[:, 0].tolist() == [2.0, 3.0]
        assert law.frozen(9.0).dg(g, I)[:, 0].tolist() == [2.0, 4.0]

    def test_schedule(self):
        s = Schedule([[0, 1.0], [2, 3.0], [5, 4.0]])
        assert [s(t) for t in (-1, 0, 1.9, 2, 4.99, 5, 9)] == [1, 1, 1, 3, 3, 4, 4]
        assert s.breakpoints == [2.0, 5.0] and s.values == [1.0, 3.0, 4.0]
        assert Schedule(0.3).to_scene() == 0.3 and Schedule(0.3).breakpoints == []


# ----------------------------------------------------------------------------------------
# dissipation
# ----------------------------------------------------------------------------------------
class TestQuadraticDissipation(DissipationContract):
    law_class = QuadraticDissipation

    def make_law(self, data):
        return QuadraticDissipation(per_direction(data, self.growth, floats(1e-6, 1e6), "K"))

    def test_values(self):
        phi = QuadraticDissipation(0.03).for_growth(Isotropic())
        x = np.array([[-2.0, 0.0, 3.0]])
        np.testing.assert_allclose(phi.potential(x), 0.015 * x[0] ** 2, rtol=1e-15)
        np.testing.assert_allclose(phi.force(x), 0.03 * x, rtol=1e-15)
        np.testing.assert_allclose(phi.dissipation(x), 0.03 * x[0] ** 2, rtol=1e-15)
        assert phi.stiffness(x).tolist() == [[[0.03] * 3]]
        assert phi.parameters() == {"K": 0.03}

    def test_per_direction(self):
        """``phi = 1/2 gdot . K gdot`` with a diagonal ``K`` (MODEL.md §11)."""
        phi = QuadraticDissipation({"r": 1.0, "t": 4.0}).for_growth(Anisotropic("tr"))
        x = np.array([[1.0], [2.0]])
        assert phi.potential(x).tolist() == [0.5 * (1.0 + 16.0)]
        np.testing.assert_array_equal(phi.quadratic_modulus[:, 0], [1.0, 4.0])
        with pytest.raises(InvalidInputError, match="isotropic"):
            QuadraticDissipation({"r": 1.0}).for_growth(Isotropic())

    @pytest.mark.parametrize("K", [0.0, -1.0, np.nan, np.inf, {"r": 0.0}, {"q": 1.0}])
    def test_rejects_bad_K(self, K):
        with pytest.raises(InvalidInputError, match="K"):
            QuadraticDissipation(K)


# ----------------------------------------------------------------------------------------
# eigenstrains
# ----------------------------------------------------------------------------------------
class TestConstantEigenstrain(EigenstrainContract):
    law_class = ConstantEigenstrain

    def make_law(self, data):
        return ConstantEigenstrain(data.draw(with_zero(floats(-3.0, 3.0)), label="value"))

    def test_values(self):
        R = np.array([0.71, 0.9, 1.1])
        assert ConstantEigenstrain(0.2)(R).tolist() == [0.2] * 3
        assert ConstantEigenstrain().is_zero and ConstantEigenstrain(0.0).is_zero
        assert not ConstantEigenstrain(-0.1).is_zero
        assert isinstance(as_eigenstrain(0.3), ConstantEigenstrain)
        with pytest.raises(InvalidInputError):
            ConstantEigenstrain(np.nan)


class TestLinearEigenstrain(EigenstrainContract):
    law_class = LinearEigenstrain

    def make_law(self, data):
        return LinearEigenstrain(data.draw(with_zero(floats(-3.0, 3.0)), label="a"),
                                 data.draw(with_zero(floats(-3.0, 3.0)), label="b"))

    def test_values(self):
        R = np.array([0.71, 0.97, 1.1])
        field = LinearEigenstrain(-1.9, 1.54)
        np.testing.assert_allclose(field(R), -1.9 + 1.54 * R, rtol=1e-15)
        assert field.to_scene() == {"a": -1.9, "b": 1.54} and not field.is_zero
        assert LinearEigenstrain(0.0, 0.0).is_zero
        assert not LinearEigenstrain(0.0, 1.0).is_zero and not LinearEigenstrain(1.0, 0.0).is_zero
        back = as_eigenstrain({"a": -1.9, "b": 1.54})
        assert isinstance(back, LinearEigenstrain) and (back.a, back.b) == (-1.9, 1.54)
        with pytest.raises(InvalidInputError):
            LinearEigenstrain(0.0, np.inf)

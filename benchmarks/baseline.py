"""The straightforward implementation a new user would write from the paper (issue "Speed against accuracy").

Independent of biogrowth's internals: the scene parameters are hard-coded below (the values of
``biogrowth/scenes/*.yaml``, MPa reading of MODEL.md §8.8), the equations are those of
``/work/shared/spec/MODEL.md`` written out by hand.

* uniform finite-difference radial grid, ``n`` points per layer (an interface appears twice);
* trapezoid integrals: cumulative trapezoid for ``r(R)^2 = r_i^2 + (2/lam) Int R g^3 e^{w1+w2} dR``
  and for ``sigma_rr``; trapezoid for ``p_i`` and the wall force ``N``;
* ``scipy.optimize.fsolve`` for ``r_i`` (and ``lam`` under force control) inside the RHS;
* ``scipy.integrate.solve_ivp(method="BDF")`` with its default finite-difference Jacobian for
  ``K gdot = M - M_h - kappa_g (g - 1)``, ``M = tr(sigma) / g``.

Protocol (as the scenes): pressure piecewise linear [[0,0],[5,p0],[10,1.25 p0],[20,1.25 p0]],
``lam = 1`` up to ``t = 5``, then the wall force frozen at its ``t = 5`` value; ``t_h = 5``,
growth from ``t = 10``. Before onset ``g = 1``, so only two equilibria are needed there (t = 5
for ``M_h`` and ``N``, t = 10 to start); the ODE is integrated on [10, 20] where the load is constant.

The gradient term (``kappa_hat > 0``) is not implemented here.

Run ``python benchmarks/baseline.py`` for the validation against biogrowth (convergence in n).
"""
from __future__ import annotations

import time

import numpy as np
from scipy.integrate import cumulative_trapezoid, solve_ivp, trapezoid
from scipy.optimize import fsolve

HGO_MEDIA = dict(R=(0.71, 0.97), mu=3.0, k1=2.36, k2=0.84, gamma=29.0, kappa_g=1.0, K=30.0,
                 omega1=0.0, omega2=0.0)
HGO_ADVENTITIA = dict(R=(0.97, 1.10), mu=0.3, k1=0.56, k2=0.71, gamma=62.0, kappa_g=1.0, K=30.0,
                      omega1=0.0, omega2=0.0)

#: hard-coded scenes (same numbers as biogrowth/scenes/<name>.yaml)
SCENES = {
    "media-hgo-kg0.001": dict(layers=[HGO_MEDIA], p0=5.36),
    "media-neohookean-kg0.001": dict(layers=[dict(HGO_MEDIA, k1=0.0)], p0=0.7364831203932644),
    "fig6-two-layers": dict(layers=[HGO_MEDIA, HGO_ADVENTITIA], p0=5.36),
    "fig7-omega2": dict(layers=[dict(HGO_MEDIA, omega2=0.1)], p0=5.36),
}
T_H, T_ONSET, T_END = 5.0, 10.0, 20.0
#: fsolve's xtol: tighter than its default 1.5e-8 so that the finite-difference Jacobian and
#: rtol down to 1e-8 are not swamped by equilibrium noise (the one non-default a careful user sets)
XTOL = 1e-12


class Timeout(RuntimeError):
    pass


class Baseline:
    def __init__(self, scene: str, n: int):
        spec = SCENES[scene]
        self.p0 = spec["p0"]
        parts = {k: [] for k in ("R", "mu", "k1", "k2", "c2", "s2", "kappa_g", "K", "w1", "w2")}
        for L in spec["layers"]:
            R = np.linspace(L["R"][0], L["R"][1], n)
            one = np.ones(n)
            gam = np.radians(L["gamma"])
            for key, val in (("R", R), ("mu", L["mu"] * one), ("k1", L["k1"] * one), ("k2", L["k2"] * one),
                             ("c2", np.cos(gam) ** 2 * one), ("s2", np.sin(gam) ** 2 * one),
                             ("kappa_g", L["kappa_g"] * one), ("K", L["K"] * one),
                             ("w1", L["omega1"] * one), ("w2", L["omega2"] * one)):
                parts[key].append(val)
        for key, val in parts.items():
            setattr(self, key, np.concatenate(val))
        self.ends = np.cumsum([0] + [n] * len(spec["layers"]))
        self.layer_end_nodes = sorted({i for k in range(len(spec["layers"]))
                                       for i in (self.ends[k], self.ends[k + 1] - 1)})

    def pressure(self, t):
        return float(np.interp(t, [0, 5, 10, 20], [0, self.p0, 1.25 * self.p0, 1.25 * self.p0]))

    # ---------------------------------------------------------------- mechanics
    def fields(self, g, r_i, lam):
        R = self.R
        f = R * g ** 3 * np.exp(self.w1 + self.w2)
        r2 = r_i ** 2 + (2.0 / lam) * cumulative_trapezoid(f, R, initial=0.0)
        r = np.sqrt(r2)
        lt = r / (R * g * np.exp(self.w2))
        lz = lam / g
        lr = 1.0 / (lt * lz)
        I4 = self.c2 * lt ** 2 + self.s2 * lz ** 2
        x = I4 - 1.0
        dW4 = self.k1 * x * np.exp(self.k2 * x * x)          # dW/dI4 of one family (two families +-gamma)
        s_rr = self.mu * lr ** 2
        s_tt = self.mu * lt ** 2 + 2 * dW4 * 2 * self.c2 * lt ** 2
        s_zz = self.mu * lz ** 2 + 2 * dW4 * 2 * self.s2 * lz ** 2
        q = (s_tt - s_rr) * f / (lam * r2)
        p_i = trapezoid(q, R)
        sigma_rr = -p_i + cumulative_trapezoid(q, R, initial=0.0)
        sigma_tt = sigma_rr + s_tt - s_rr
        sigma_zz = sigma_rr + s_zz - s_rr
        N = 2 * np.pi / lam * trapezoid(sigma_zz * f, R)
        M = (sigma_rr + sigma_tt + sigma_zz) / g
        return dict(r=r, p_i=p_i, N=N, M=M, sigma_tt=sigma_tt, thickness=r[-1] - r[0])

    def equilibrium(self, g, p, N=None, guess=(0.8, 1.0)):
        """Solve for r_i (lam = 1) or (r_i, lam) with the wall force N given."""
        if N is None:
            sol, info, ier, msg = fsolve(lambda x: [(self.fields(g, x[0], 1.0)["p_i"] - p) / p],
                                         [guess[0]], full_output=True, xtol=XTOL)
            x = (sol[0], 1.0)
        else:
            def res(x):
                fl = self.fields(g, x[0], x[1])
                return [(fl["p_i"] - p) / p, (fl["N"] - N) / self.Nscale]
            sol, info, ier, msg = fsolve(res, list(guess), full_output=True, xtol=XTOL)
            x = (sol[0], sol[1])
        # fsolve reports "not making good progress" once it sits at round-off: accept small residuals
        if ier != 1 and np.max(np.abs(info["fvec"])) > 1e-10:
            raise RuntimeError(f"fsolve: {msg}")
        return x, self.fields(g, *x)

    # ---------------------------------------------------------------- the run
    def run(self, rtol=1e-6, t_eval=None, cap_s=60.0):
        start = time.perf_counter()
        g1 = np.ones_like(self.R)
        x5, f5 = self.equilibrium(g1, self.pressure(T_H))
        self.M_h, self.N_h = f5["M"], f5["N"]
        self.Nscale = max(abs(self.N_h), 1.0)
        p = self.pressure(T_END)                    # constant on [10, 20]
        x10, _ = self.equilibrium(g1, p, self.N_h, guess=x5)
        guess = [x10]

        def rhs(t, g):
            if time.perf_counter() - start > cap_s:
                raise Timeout(f"baseline exceeded {cap_s:g} s")
            x, fl = self.equilibrium(g, p, self.N_h, guess=guess[0])
            guess[0] = x
            return (fl["M"] - self.M_h - self.kappa_g * (g - 1.0)) / self.K

        sol = solve_ivp(rhs, (T_ONSET, T_END), g1, method="BDF", rtol=rtol, atol=rtol, dense_output=True)
        if sol.status != 0:
            raise RuntimeError(f"solve_ivp: {sol.message}")
        t_eval = np.linspace(T_ONSET, T_END, 201) if t_eval is None else np.asarray(t_eval)
        thick = []
        x = x10
        for t in t_eval:
            x, fl = self.equilibrium(sol.sol(t), p, self.N_h, guess=x)
            thick.append(fl["thickness"])
        x, fend = self.equilibrium(sol.y[:, -1], p, self.N_h, guess=x)
        return dict(g_end=sol.y[:, -1], g_mid=sol.sol(10.5), t_eval=t_eval, thickness=np.array(thick),
                    sigma_tt_end=fend["sigma_tt"], nfev=sol.nfev, njev=sol.njev, steps=sol.t.size - 1,
                    wall_s=time.perf_counter() - start)


def validate(scene="media-hgo-kg0.001", ns=(20, 40, 80, 160), rtol=1e-9):
    """g(R_i, 20), g(R_i, 10.5) and the thickness at 20 against biogrowth (Radau, rtol 1e-10, 24 nodes)."""
    from biogrowth.scene import load_scene
    import biogrowth as bg
    sc = load_scene(scene)
    sim = bg.Simulation(sc.artery, sc.protocol, homeostatic_time=5.0, onset_time=10.0, nodes_per_layer=24,
                        rtol=1e-10, method="Radau", output_times=[5.0, 10.0, 10.5, 20.0])
    h = sim.run(20.0)
    ref = dict(g_end=h["g"][-1][0], g_mid=h.at(10.5, "g")[0], thick=h["thickness"][-1])
    print(f"{scene}: biogrowth g(R_i,20) = {ref['g_end']:.10f}, g(R_i,10.5) = {ref['g_mid']:.10f}, "
          f"thickness(20) = {ref['thick']:.10f} mm")
    print(f"{'n':>5} {'err g(Ri,20)':>13} {'err g(Ri,10.5)':>15} {'err thick(20)':>14} {'time s':>8}")
    prev = None
    rows = []
    for n in ns:
        out = Baseline(scene, n).run(rtol=rtol, t_eval=[20.0])
        e = (abs(out["g_end"][0] / ref["g_end"] - 1), abs(out["g_mid"][0] / ref["g_mid"] - 1),
             abs(out["thickness"][-1] / ref["thick"] - 1))
        rate = "" if prev is None else "  order " + " ".join(f"{np.log2(a / b):.2f}" for a, b in zip(prev, e))
        print(f"{n:5d} {e[0]:13.3e} {e[1]:15.3e} {e[2]:14.3e} {out['wall_s']:8.2f}{rate}")
        prev = e
        rows.append((n,) + e)
    return rows


if __name__ == "__main__":
    import sys
    for name in (sys.argv[1:] or ["media-hgo-kg0.001"]):
        validate(name)

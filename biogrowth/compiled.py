"""Compiled field evaluation for the built-in laws (issue 18): :meth:`Model.fields` in one pass.

The formulas are those of :meth:`biogrowth.mechanics.Model.fields` and its module docstring (MODEL.md
§2, §4-6, §11), written once more as loops over states and nodes for the laws whose response is known
here -- the neo-Hookean and HGO matrices (§3-4, ``tension_only`` included) with the quadratic growth
energy (§6, per direction under §11) -- and every growth kinematics: ``F_g = diag(g_r, g_t, g_z)``
with ``g_a = prod_k q_k^D_ka`` for a 0/1 matrix ``D`` (m x 3) that says which unknown grows which
direction (isotropic: one row of ones). Then ``ln J_g``, ``ln g_t``, ``ln g_z`` have the derivatives
``beta_k / q_k``, ``D_kt / q_k``, ``D_kz / q_k`` (``beta_k = sum_a D_ka``) and the driving force of
unknown ``k`` is ``sum_a D_ka M_a``. All layers are evaluated in the same pass (the laws' parameters
are node arrays), so the cost is per node, not per layer or per call.

The numpy path stays the reference and serves every other law: the two agree to rounding (the tests
hold 1e-13). The kernel is compiled by numba once per installation and cached on disk. Compiling it
takes several seconds, so a process that finds no cached kernel starts the build in a process of its
own (``python -m biogrowth.compiled``, in the background) and goes on on the numpy path; once the
build has finished (:func:`ready`), later processes load it from the cache (~0.3 s). With
``BIOGROWTH_COMPILED=0`` in the environment, or without numba, the numpy path serves every law;
``BIOGROWTH_COMPILED=wait`` compiles in the process itself when needed.
"""
from __future__ import annotations

import hashlib
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from .constitutive.growth import QuadraticGrowthEnergy
from .constitutive.hgo import HGO
from .constitutive.neohookean import NeoHookean

#: the derivative levels of :meth:`Model.fields`, as the kernel numbers them
LEVELS = {"none": 0, "equilibrium": 1, "y": 2, "g": 3}
#: a background build older than this (seconds) is taken for dead and started again
BUILD_TIMEOUT = 600.0

_kernel = None          # the dispatcher once loaded; False where numba is missing
_started = False        # this process has started a background build


def _setting() -> str:
    return os.environ.get("BIOGROWTH_COMPILED", "1").strip().lower()


def enabled() -> bool:
    """May the compiled path be used (numba importable, not switched off by ``BIOGROWTH_COMPILED=0``)?"""
    if _setting() in ("0", "false", "no", "off"):
        return False
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


_markers = {}


def _marker() -> Path:
    """The file that says the kernel of this source, Python and numba has been built and cached (the
    source's size and time stamp, as numba's cache keys it, and its text)."""
    import numba
    src = Path(__file__)
    st = src.stat()
    if st.st_mtime_ns in _markers:
        return _markers[st.st_mtime_ns]
    key = hashlib.sha256(f"{numba.__version__} {sys.version} {st.st_size} {st.st_mtime_ns}".encode()
                         + src.read_bytes()).hexdigest()[:20]
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "biogrowth"
    _markers[st.st_mtime_ns] = base / f"kernel-{key}.ready"
    return _markers[st.st_mtime_ns]


def ready() -> bool:
    """Has the kernel been built (and cached) on this installation?"""
    try:
        return _marker().exists()
    except OSError:
        return False


def kernel(wait=None):
    """The compiled kernel, or None: when it is not built yet (``wait`` false; the default follows
    ``BIOGROWTH_COMPILED``) a background build is started and the caller uses the numpy path."""
    global _kernel, _started
    if _kernel is None and enabled():
        wait = _setting() == "wait" if wait is None else wait
        if wait or ready():
            import numba
            _kernel = numba.njit(cache=True, error_model="numpy", nogil=True)(_fields)
        elif not _started:
            _started = True
            _build_in_background()
    return _kernel or None


def _build_in_background():
    """``python -m biogrowth.compiled`` detached, unless another build is under way (its lock file)."""
    try:
        marker = _marker()
        marker.parent.mkdir(parents=True, exist_ok=True)
        lock = marker.with_suffix(".building")
        if lock.exists() and time.time() - lock.stat().st_mtime < BUILD_TIMEOUT:
            return
        lock.write_text(str(os.getpid()))
        subprocess.Popen([sys.executable, "-m", "biogrowth.compiled"], stdin=subprocess.DEVNULL,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
                         env={**os.environ, "BIOGROWTH_COMPILED": "wait"})
    except OSError:                                   # no cache folder, no process: the numpy path it is
        pass


def build():
    """Compile the kernel (numba caches it) and mark it built: what the background build runs."""
    k = kernel(wait=True)
    if k is None:
        return False
    B, m, N = 1, 1, 3
    one = np.ones(N)
    k(np.ones((B, m, N)), np.ones(B), np.ones(B), one.copy(), one.copy(), np.eye(N), one.copy(), 0 * one,
      np.ones((m, 3)), np.zeros((N, 5)), np.ones((1, N)), np.ones((1, N)), np.ones((1, N)), np.ones((1, m, N)), 1, 0)
    marker = _marker()
    marker.parent.mkdir(parents=True, exist_ok=True)
    marker.write_text("built\n")
    marker.with_suffix(".building").unlink(missing_ok=True)
    return True


def _array(a):
    """A C-contiguous, writable float64 array (the one type the kernel is compiled for)."""
    return np.require(a, np.float64, ["C", "W"])


class CompiledFields:
    """The compiled evaluation of one :class:`~biogrowth.mechanics.Model`, or :meth:`of` gives None
    where a law is not one of the built-in ones (the numpy path then serves it)."""

    @classmethod
    def of(cls, model):
        if not enabled():
            return None
        for law in model.elastic:
            if type(law) not in (NeoHookean, HGO):
                return None
        return cls(model)

    def __init__(self, model):
        grid, V, N = model.grid, model.variants, model.grid.size
        self.model = model
        self.mu, self.k1, self.k2 = np.zeros((V, N)), np.zeros((V, N)), np.zeros((V, N))
        self.fibres = np.zeros((N, 5))           # c1^2, s1^2, c2^2, s2^2, tension_only
        for law, sl in zip(model.elastic, grid.slices):
            self.mu[:, sl] = np.broadcast_to(np.asarray(law.mu, dtype=float), (V,))[:, None]
            if type(law) is HGO and law.fibres:
                self.k1[:, sl] = np.broadcast_to(np.asarray(law.k1, dtype=float), (V,))[:, None]
                self.k2[:, sl] = np.broadcast_to(np.asarray(law.k2, dtype=float), (V,))[:, None]
                g1, g2 = np.radians(law.fiber_angles)
                self.fibres[sl] = np.cos(g1) ** 2, np.sin(g1) ** 2, np.cos(g2) ** 2, np.sin(g2) ** 2, law.tension_only
        kin = model.growth_kinematics
        self.D = np.zeros((kin.m, 3))
        for k, directions in enumerate(kin.directions):
            for a in directions:
                self.D[k, "rtz".index(a)] = 1.0
        self.R, self.w, self.Q, self.E, self.omega2 = (np.array(a, dtype=float, order="C") for a in (
            grid.R, grid.w, grid.Q, model.E, model.omega2))
        self._moduli = (None, None)               # (the growth laws, their kappa_g as node arrays)

    def moduli(self, growth):
        """``kappa_g`` of the (frozen, stacked) growth laws as ``(V, m, N)``, or None where a law is not the
        quadratic one (or depends on the invariants)."""
        laws, kg = self._moduli
        if laws is not None and len(laws) == len(growth) and all(a is b for a, b in zip(laws, growth)):
            return kg
        m, V = self.model.m, self.model.variants
        kg = np.zeros((V, m, self.model.grid.size))          # C-contiguous, writable: the kernel's type
        for law, sl in zip(growth, self.model.grid.slices):
            if type(law) is not QuadraticGrowthEnergy or law.depends_on_invariants:
                return None
            kg[:, :, sl] = np.broadcast_to(np.asarray(law.modulus, dtype=float).reshape(m, -1), (m, V)).T[:, :, None]
        self._moduli = (list(growth), kg)
        return kg

    def __call__(self, q, s, lam, growth, derivatives):
        """The kernel's arrays at a batch ``q`` ``(B, m, N)``, ``s``, ``lam`` ``(B,)``, or None where the laws
        are not supported; raises FloatingPointError when no state has a positive ``r^2``."""
        kg = self.moduli(growth)
        if kg is None:
            return None
        k = kernel()
        if k is None:
            return None
        out = k(_array(q), _array(s), _array(lam), self.R, self.w,
                     self.Q, self.E, self.omega2, self.D, self.fibres, self.mu, self.k1, self.k2, kg,
                     len(q) // self.model.variants, LEVELS[derivatives])
        if not out[-1].any():
            raise FloatingPointError("non-positive r^2")
        return out


def _fields(q, s, lam, R, w, Q, E, omega2, D, fibres, mu, k1, k2, kg, per, level):
    """The arrays of :meth:`Model.fields` (see the module docstring); compiled by :func:`kernel`.

    Returns ``r, dvdR, V, W, Wi, sig, tau, dtau, psi_g, psi_gg, P, P_scale, N, sigma_rr, p, M_a, M, force,
    P_y, N_y, F_y, P_g, N_g, F_g, ok``; arrays of a level not asked for are empty."""
    B, m, N = q.shape
    two_pi = 2.0 * math.pi
    lv1, lv2, lv3 = level >= 1, level >= 2, level >= 3
    r = np.empty((B, N))
    dvdR = np.empty((B, N))
    Vc = np.empty((B, N))
    W = np.empty((B, N))
    Wi = np.zeros((B, 9, N))
    sig = np.empty((B, 3, N))
    tau = np.empty((B, 2, N))
    dtau = np.zeros((B if lv1 else 0, 2, 2, N))
    psi_g = np.empty((B, m, N))
    psi_gg = np.zeros((B if lv1 else 0, m, m, N))
    P = np.empty(B)
    P_scale = np.empty(B)
    Nf = np.empty(B)
    sigma_rr = np.empty((B, N))
    p = np.empty((B, N))
    M_a = np.empty((B, 3, N))
    M = np.empty((B, m, N))
    force = np.empty((B, m, N))
    P_y = np.empty((B if lv1 else 0, 2))
    N_y = np.empty((B if lv1 else 0, 2))
    F_y = np.empty((B if lv2 else 0, 2, m, N))
    P_g = np.empty((B if lv2 else 0, m, N))
    N_g = np.empty((B if lv2 else 0, m, N))
    F_g = np.zeros((B if lv3 else 0, m, N, m, N))
    ok = np.ones(B, dtype=np.bool_)
    beta = np.zeros(m)
    for k in range(m):
        beta[k] = D[k, 0] + D[k, 1] + D[k, 2]
    ga = np.empty((3, N))
    r2 = np.empty(N)
    c = np.empty(N)
    f = np.empty(N)
    tt = np.empty((2, 2, N))
    a_f = np.empty(N)
    f_s = np.empty(N)
    f_l = np.empty(N)
    a_u = np.empty(N)
    u_t = np.empty(N)
    u_z = np.empty(N)
    Ls = np.empty(N)
    Ll = np.empty(N)
    b = np.empty((m, N))
    a_t = np.empty((m, N))
    a_z = np.empty((m, N))
    m_t = np.empty((m, N))
    m_z = np.empty((m, N))
    b_f = np.empty((m, N))
    colc = np.empty((m, N))
    rowc = np.empty(N)
    A = np.empty((N, N))
    for bb in range(B):
        v = bb // per
        sb, lb = s[bb], lam[bb]
        il = 1.0 / lb
        # growth tensor, volume ratio, r^2 = s + 2 V / lam (MODEL.md §2, §11)
        for i in range(N):
            for a in range(3):
                x = 1.0
                for k in range(m):
                    if D[k, a] != 0.0:
                        x *= q[bb, k, i]
                ga[a, i] = x
            dvdR[bb, i] = R[i] * (ga[0, i] * ga[1, i] * ga[2, i]) * E[i]
        good = True
        for i in range(N):
            acc = 0.0
            for j in range(N):
                acc += Q[i, j] * dvdR[bb, j]
            Vc[bb, i] = acc
            r2[i] = sb + 2.0 * acc / lb
            if not (r2[i] > 0.0 and math.isfinite(r2[i])):
                good = False
        if not good:
            ok[bb] = False
            for i in range(N):
                r2[i] = np.nan
        # the local response (MODEL.md §3-4, §6): invariants I1, I4, I6 of C_e = diag(c_r, c_t, c_z)
        for i in range(N):
            r[bb, i] = math.sqrt(r2[i])
            e_t = math.log(r[bb, i] / (R[i] * ga[1, i])) - omega2[i]
            e_z = math.log(lb / ga[2, i])
            e_r = -e_t - e_z
            cr, ct, cz = math.exp(2.0 * e_r), math.exp(2.0 * e_t), math.exp(2.0 * e_z)
            w1 = 0.5 * mu[v, i]
            We = w1 * (cr + ct + cz - 3.0)
            Wi[bb, 0, i] = w1
            sr, st, sz = 2.0 * w1 * cr, 2.0 * w1 * ct, 2.0 * w1 * cz
            # d tau_a / d e_b along e_r = -e_t - e_z: W_1 d2 I1 (W_11 = 0)
            htt, htz, hzz = 4.0 * w1 * (cr + ct), 4.0 * w1 * cr, 4.0 * w1 * (cr + cz)
            if k1[v, i] > 0.0:
                for fam in range(2):
                    cc, ss = fibres[i, 2 * fam], fibres[i, 2 * fam + 1]
                    x = cc * ct + ss * cz - 1.0
                    kx2 = k2[v, i] * x * x
                    ex = math.exp(kx2)
                    wf = 0.5 * k1[v, i] * (math.expm1(kx2) / k2[v, i] if k2[v, i] > 0.0 else x * x)
                    dw = k1[v, i] * x * ex
                    d2w = k1[v, i] * (1.0 + 2.0 * kx2) * ex
                    if fibres[i, 4] != 0.0 and not x > 0.0:
                        wf, dw, d2w = 0.0 * wf, 0.0 * dw, 0.0 * d2w
                    We += wf
                    Wi[bb, 3 + 2 * fam, i] = dw
                    gt, gz = 2.0 * cc * ct, 2.0 * ss * cz
                    st += dw * gt
                    sz += dw * gz
                    htt += d2w * gt * gt + dw * 2.0 * gt
                    htz += d2w * gt * gz
                    hzz += d2w * gz * gz + dw * 2.0 * gz
            psi = 0.0
            for k in range(m):
                x = q[bb, k, i] - 1.0
                psi += 0.5 * kg[v, k, i] * x * x
                psi_g[bb, k, i] = kg[v, k, i] * x
                if lv1:
                    psi_gg[bb, k, k, i] = kg[v, k, i]
            W[bb, i] = We + psi
            sig[bb, 0, i], sig[bb, 1, i], sig[bb, 2, i] = sr, st, sz
            tau[bb, 0, i], tau[bb, 1, i] = st - sr, sz - sr
            tt[0, 0, i], tt[0, 1, i], tt[1, 0, i], tt[1, 1, i] = htt, htz, htz, hzz
            if lv1:
                dtau[bb, 0, 0, i], dtau[bb, 0, 1, i], dtau[bb, 1, 0, i], dtau[bb, 1, 1, i] = htt, htz, htz, hzz
        # radial equilibrium, sigma_rr with both tractions exact, the wall force (MODEL.md §5)
        Pb, Ps = 0.0, 0.0
        for i in range(N):
            c[i] = dvdR[bb, i] / (lb * r2[i])
            f[i] = tau[bb, 0, i] * c[i]
            Pb += w[i] * f[i]
            Ps += w[i] * abs(f[i])
        kk = two_pi / lb
        Nw = 0.0
        for i in range(N):
            acc = 0.0
            for j in range(N):
                acc += Q[i, j] * f[j]
            sigma_rr[bb, i] = acc - Pb
            p[bb, i] = sig[bb, 0, i] - sigma_rr[bb, i]
            for a in range(3):
                M_a[bb, a, i] = (sig[bb, a, i] - p[bb, i]) / ga[a, i]
            for k in range(m):
                acc = 0.0
                for a in range(3):
                    acc += D[k, a] * M_a[bb, a, i]
                M[bb, k, i] = acc
                force[bb, k, i] = acc - psi_g[bb, k, i]
            Nw += w[i] * (tau[bb, 1, i] - 0.5 * tau[bb, 0, i]) * dvdR[bb, i]
        Nw *= kk
        P[bb], P_scale[bb], Nf[bb] = Pb, Ps, Nw + math.pi * sb * Pb
        if not lv1:
            continue
        # derivatives in y = (s, lam): e_t through r (Ls, Ll), e_z = ln(lam / g_z)
        P_s, P_l, Ns_acc, Nl_acc = 0.0, 0.0, 0.0, 0.0
        for i in range(N):
            Ls[i] = 0.5 / r2[i]
            Ll[i] = -Vc[bb, i] / (lb * lb * r2[i])
            tau_t = tau[bb, 0, i]
            a_f[i] = c[i] * (tt[0, 0, i] - 2.0 * tau_t)
            f_s[i] = a_f[i] * Ls[i]
            f_l[i] = a_f[i] * Ll[i] + c[i] * (tt[0, 1, i] - tau_t) * il
            P_s += w[i] * f_s[i]
            P_l += w[i] * f_l[i]
            u_t[i] = tt[1, 0, i] - 0.5 * tt[0, 0, i]
            u_z[i] = tt[1, 1, i] - 0.5 * tt[0, 1, i]
            a_u[i] = dvdR[bb, i] * u_t[i]
            Ns_acc += w[i] * a_u[i] * Ls[i]
            Nl_acc += w[i] * (a_u[i] * Ll[i] + dvdR[bb, i] * u_z[i] * il)
        P_y[bb, 0], P_y[bb, 1] = P_s, P_l
        N_y[bb, 0] = kk * Ns_acc + math.pi * (Pb + sb * P_s)
        N_y[bb, 1] = -Nw / lb + kk * Nl_acc + math.pi * sb * P_l
        if not lv2:
            continue
        # the growth force F_k = a_tk tau_t + a_zk tau_z + b_k sigma_rr - dpsi/dq_k: in y, and P, N in q
        PQ = np.zeros(N)
        NQ = np.zeros(N)
        for i in range(N):
            acc_s, acc_l = 0.0, 0.0
            for j in range(N):
                acc_s += Q[i, j] * f_s[j]
                acc_l += Q[i, j] * f_l[j]
            sig_s, sig_l = acc_s - P_s, acc_l - P_l
            rowc[i] = 1.0 / (lb * r2[i])
            u_i = tau[bb, 1, i] - 0.5 * tau[bb, 0, i]
            for k in range(m):
                qi = q[bb, k, i]
                b[k, i], a_t[k, i], a_z[k, i] = beta[k] / qi, D[k, 1] / qi, D[k, 2] / qi
                m_t[k, i] = a_t[k, i] * tt[0, 0, i] + a_z[k, i] * tt[1, 0, i]
                m_z[k, i] = a_t[k, i] * tt[0, 1, i] + a_z[k, i] * tt[1, 1, i]
                F_y[bb, 0, k, i] = m_t[k, i] * Ls[i] + b[k, i] * sig_s
                F_y[bb, 1, k, i] = m_t[k, i] * Ll[i] + m_z[k, i] * il + b[k, i] * sig_l
                colc[k, i] = dvdR[bb, i] * b[k, i]
                b_f[k, i] = c[i] * (b[k, i] * tau[bb, 0, i] - a_t[k, i] * tt[0, 0, i] - a_z[k, i] * tt[0, 1, i])
                N_g[bb, k, i] = dvdR[bb, i] * (b[k, i] * u_i - a_t[k, i] * u_t[i] - a_z[k, i] * u_z[i])  # b_u
            wa, wu = w[i] * a_f[i] * rowc[i], w[i] * a_u[i] * rowc[i]
            for j in range(N):
                PQ[j] += wa * Q[i, j]
                NQ[j] += wu * Q[i, j]
        for k in range(m):
            for j in range(N):
                P_g[bb, k, j] = PQ[j] * colc[k, j] + w[j] * b_f[k, j]
                N_g[bb, k, j] = kk * (NQ[j] * colc[k, j] + w[j] * N_g[bb, k, j]) + math.pi * sb * P_g[bb, k, j]
        if not lv3:
            continue
        # dF_k(R_i)/dq_l(R_j): through r (L = rowc Q colc), sigma_rr (Q f_g - P_g) and locally
        for n in range(N):
            x = a_f[n] * rowc[n]
            for j in range(N):
                A[n, j] = x * Q[n, j]
        QAQ = np.dot(Q, A)
        for k in range(m):
            for i in range(N):
                for l in range(m):
                    for j in range(N):
                        sig_g = QAQ[i, j] * colc[l, j] + Q[i, j] * b_f[l, j] - P_g[bb, l, j]
                        F_g[bb, k, i, l, j] = m_t[k, i] * rowc[i] * Q[i, j] * colc[l, j] + b[k, i] * sig_g
                    # the diagonal in R: m_g - m_t a_t - m_z a_z + sigma_rr db (d ln g / dq diagonal in k, l)
                    loc = -m_t[k, i] * a_t[l, i] - m_z[k, i] * a_z[l, i]
                    if k == l:
                        qi2 = q[bb, k, i] * q[bb, k, i]
                        loc += (-(D[k, 1] * tau[bb, 0, i] + D[k, 2] * tau[bb, 1, i]) / qi2 - psi_gg[bb, k, k, i]
                                - sigma_rr[bb, i] * beta[k] / qi2)
                    F_g[bb, k, i, l, i] += loc
    return (r, dvdR, Vc, W, Wi, sig, tau, dtau, psi_g, psi_gg, P, P_scale, Nf, sigma_rr, p, M_a, M, force,
            P_y, N_y, F_y, P_g, N_g, F_g, ok)


if __name__ == "__main__":
    sys.exit(0 if build() else 1)

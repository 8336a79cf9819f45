"""Plain baseline for the stick-slip benchmark: the same equations as dsfem, written the way an
engineer would write a MATLAB-style script, integrated by SciPy's ``solve_ivp``.

    from baseline import PlainFull, PlainReduced
    plain = PlainFull(model)
    sol = plain.solve(t_eval, rtol=1e-7, atol=1e-9)      # scipy.integrate.solve_ivp, RK45

Integrator: RK45 (Dormand-Prince 5(4), the analogue of MATLAB's ode45, the default an engineer
reaches for). It is also the same method as dsfem's compiled DOPRI5, so the two take about the
same steps and the comparison measures implementation cost, not a change of scheme.

Right-hand side (full order, docs/theory/energies.md, equations.md and bit.md), in dense NumPy:

    (M0 + Mc(e)) ë = F_static − K e − ΩG ė − C ė + f_c(e, ė) − f_ab(e) − WOB e_u − TOB e_φ

* M0, K, G, C: the dense matrices of the model (``model.mass`` ...); F_static = gravity −
  prestress (``model.static_loads``); C is zero for the paper case and skipped then.
* Mc, f_c, f_ab: the torsional-transverse inertia coupling and the nonlinear axial-bending
  force, evaluated by a Python loop over the elements calling the generated kernels
  (``dsfem.generated``: numba functions, called here from Python one element at a time) and
  scattered into dense arrays with NumPy fancy indexing.
* WOB = W0 + kf x0 sin(Ωt + φ_bit), TOB = μk WOB (tanh ω + α1 ω / (1 + α2 ω²)), ω = Ω + φ̇_bit
  (the paper law, in NumPy/math).
* Mass solve: ``scipy.linalg.cho_solve`` with the Cholesky factor of M0 computed once; when the
  coupling mass Mc(e) is non-zero (bending present) M0 + Mc is factorised with ``cho_factor``
  at that call. In the stick-slip case nothing excites bending, so Mc stays exactly zero.

Unlike dsfem, the baseline does not skip elements whose bending coordinates are all zero (the
kernels then return zeros): it evaluates every element on every call, as a plain script would.

The reduced baseline (``PlainReduced``) uses dsfem's modal basis (set-up, not timed; with the
residual static modes of the bit forces, as dsfem's reduced stick-slip model) and the
same plain force evaluation: q̇ = Λq + L1ᵀ(f_nl − Mc ë), e, ė = 2 Re(R q), solved directly as
a real 2k x 2k system when Mc ≠ 0.
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import cho_factor, cho_solve

from dsfem.generated import axial_bending_force, coupling_force, mass_coupling

METHOD = "RK45"


class _PlainForces:
    """Everything but the linear terms and the mass: couplings, bit, static load."""

    def __init__(self, model, rpm=None, inertia_coupling=True, axial_bending=True, bit=True):
        cfg = model.config
        if cfg.bit.friction.law != "paper":
            raise ValueError("the plain baseline implements the paper friction law only")
        law = {"mu_k": 0.04, "alpha1": 2.0, "alpha2": 1.0}
        law.update(cfg.bit.friction.as_dict())
        self.mu_k, self.alpha1, self.alpha2 = law["mu_k"], law["alpha1"], law["alpha2"]
        self.omega = (cfg.top.rpm if rpm is None else rpm) * 2 * np.pi / 60
        self.w0, self.kf, self.x0 = cfg.bit.wob, cfg.bit.formation_stiffness, cfg.bit.depth_of_cut
        self.n = model.n_dof
        grav, pre = model.static_loads
        self.f_static = grav - pre
        self.bu, self.bphi = model.bit_axial_dof, model.bit_torsion_dof
        self.inertia_coupling, self.axial_bending, self.bit = inertia_coupling, axial_bending, bit
        self.props = model.mesh.props
        # per element: the local slots that are free and their global DOFs
        self.elements = []
        for el in range(self.props.shape[0]):
            dofs = model.dofmap[el]
            local = np.nonzero(dofs >= 0)[0]
            self.elements.append((self.props[el], local, dofs[local], np.ix_(dofs[local], dofs[local]),
                                  np.ix_(local, local)))
        self.le = np.zeros(12)
        self.led = np.zeros(12)
        self.vbuf = np.zeros(12)
        self.mbuf = np.zeros((12, 12))

    def forces(self, t, e, ed):
        """(f without the linear terms, Mc dense or None, bit speed)."""
        n = self.n
        f = self.f_static.copy()
        mc = np.zeros((n, n)) if self.inertia_coupling else None
        le, led, vbuf, mbuf = self.le, self.led, self.vbuf, self.mbuf
        for props, local, glob, gg, ll in self.elements:
            le[:] = 0.0
            led[:] = 0.0
            le[local] = e[glob]
            led[local] = ed[glob]
            if self.inertia_coupling:
                mass_coupling(props, le, mbuf)
                mc[gg] += mbuf[ll]
                coupling_force(props, le, led, vbuf)
                f[glob] += vbuf[local]
            if self.axial_bending:
                axial_bending_force(props, le, vbuf)
                f[glob] -= vbuf[local]
        speed = self.omega + ed[self.bphi]
        if self.bit:
            wob = self.w0 + self.kf * self.x0 * math.sin(self.omega * t + e[self.bphi])
            fric = math.tanh(speed) + self.alpha1 * speed / (1.0 + self.alpha2 * speed * speed)
            f[self.bphi] -= self.mu_k * wob * fric
        else:
            wob = self.w0
        f[self.bu] -= wob
        if mc is not None and not mc.any():
            mc = None
        return f, mc, speed


class PlainFull(_PlainForces):
    """Full-order model, state y = [e; ė]."""

    def __init__(self, model, **kw):
        super().__init__(model, **kw)
        self.M0, self.K, self.G = model.mass, model.stiffness, model.gyroscopic
        self.C = model.damping if np.any(model.damping) else None
        self.M0_factor = cho_factor(self.M0)

    def rhs(self, t, y):
        n = self.n
        e, ed = y[:n], y[n:]
        f, mc, _ = self.forces(t, e, ed)
        f -= self.K @ e
        f -= self.omega * (self.G @ ed)
        if self.C is not None:
            f -= self.C @ ed
        if mc is None:
            acc = cho_solve(self.M0_factor, f)
        else:
            acc = cho_solve(cho_factor(self.M0 + mc), f)
        return np.concatenate([ed, acc])

    def initial_state(self, e0=None, ed0=None):
        z = np.zeros(self.n)
        return np.concatenate([z if e0 is None else e0, z if ed0 is None else ed0])

    def bit_speed(self, Y):
        """Absolute bit speed from states (rows)."""
        return self.omega + Y[:, self.n + self.bphi]

    def solve(self, t_eval, y0=None, rtol=1e-7, atol=1e-9, method=METHOD):
        return _solve(self, t_eval, self.initial_state() if y0 is None else y0, rtol, atol, method)


class PlainReduced(_PlainForces):
    """k retained complex modes (dsfem's basis), state y = [Re q; Im q]."""

    def __init__(self, model, modes, families=("torsional", "axial"), **kw):
        super().__init__(model, **kw)
        from dsfem.reduction import reduced_basis

        # the basis dsfem's reduced stick-slip model uses: retained modes plus the residual
        # static modes of the bit's WOB and TOB (dsfem.dynamics.integrate.Dynamics, static_correction; dsfem.reduction)
        n = self.n
        patterns = [np.eye(n)[d] for d in (self.bu, self.bphi) if d >= 0]
        basis = reduced_basis(model, self.omega, modes, families, load_patterns=patterns)
        self.k = basis.k
        self.lam = basis.eigenvalues
        self.R1, self.R2 = basis.right[:n], basis.right[n:]  # velocity, displacement rows
        self.L1t = basis.left[:n].T.copy()

    def rhs(self, t, y):
        k = self.k
        q = y[:k] + 1j * y[k:]
        ed = 2.0 * (self.R1 @ q).real
        e = 2.0 * (self.R2 @ q).real
        f, mc, _ = self.forces(t, e, ed)
        b = self.lam * q + self.L1t @ f
        if mc is not None:
            # x + L1ᵀ Mc 2 Re(R1 x) = b, in real form for x = q̇
            proj = np.vstack([self.L1t.real, self.L1t.imag]) @ mc
            lhs = np.eye(2 * k) + 2.0 * proj @ np.hstack([self.R1.real, -self.R1.imag])
            x = np.linalg.solve(lhs, np.concatenate([b.real, b.imag]))
            return x
        return np.concatenate([b.real, b.imag])

    def initial_state(self):
        return np.zeros(2 * self.k)

    def bit_speed(self, Y):
        k = self.k
        q = Y[:, :k] + 1j * Y[:, k:]
        return self.omega + 2.0 * (q @ self.R1[self.bphi]).real

    def solve(self, t_eval, y0=None, rtol=1e-7, atol=1e-9, method=METHOD):
        return _solve(self, t_eval, self.initial_state() if y0 is None else y0, rtol, atol, method)


def _solve(plain, t_eval, y0, rtol, atol, method):
    """solve_ivp over t_eval; returns (sol, wall seconds of the solve_ivp call)."""
    t_eval = np.asarray(t_eval, dtype=float)
    start = time.perf_counter()
    sol = solve_ivp(plain.rhs, (t_eval[0], t_eval[-1]), y0, method=method, t_eval=t_eval,
                    rtol=rtol, atol=atol)
    wall = time.perf_counter() - start
    if not sol.success:
        raise RuntimeError(f"baseline {method} failed: {sol.message}")
    return sol, wall

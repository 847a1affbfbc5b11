"""Model I and Model II as one py-pde PDE class.

Discretisation (method of lines, finite volumes):

* Gel, material frame Z in [0, 1]: ``n_gel`` uniform cells.  Per cell the state is
  the 1D volume change J = 1 + du/dZ and the nominal fractions of free copper
  Phi^(0), free acid Phi^(0)_+, bound copper Phi^(b), bound acid Phi^(b)_+ (Model I:
  J and the agent only).  Evolving J instead of u makes the displacement equation
  (Eq. gel_displacement_model2) a conservation law, J_t = d/dZ [u_t], and gives the
  height exactly as h = int_0^1 J dZ.  The pore pressure is
  p = (J - 1/J)/2 + J (chi Phi_b+ + gamma Phi_b) - nu_DP Phi^(0) + c_mix f(Phi_s/J),
  f(x) = log(1 - x) + x, and u_t = U + (k_f/J) dp/dZ.
* Supernatant, lab frame: ``n_supernatant`` cells, geometrically graded from the
  interface, on zeta in [0, 1] with z = b(t) + L(t) zeta.  ``supernatant_domain=
  moving``: b = h(t), L = 1 + alpha - h, i.e. the true supernatant [h, 1 + alpha]
  (arbitrary Lagrangian-Eulerian form with mesh velocity h_t (1 - zeta)); ``fixed``:
  b = 1, L = alpha, the paper's approximation [1, 2].  The state holds the amount
  per cell m_k = phi_k L dzeta_k, so total mass is a linear invariant.
* Interface Z = 1: the stress balance fixes J there (Eq. ch2_dless_bc), the true
  fractions are continuous and one flux value leaves the gel and enters the
  supernatant (flux continuity), so mass is conserved to round-off.

Both domains live on one py-pde ``CartesianGrid`` in a computational coordinate
s in [0, 1 + M/N]: the first N cells are the gel (s = Z), the last M cells the
supernatant.  Fields that exist only in the gel (J, bound species) hold J = 1 and 0
in the supernatant cells; free copper/acid hold nominal fractions in the gel and
true fractions in the supernatant.  The time integrators work on a compact,
cell-interleaved vector (see :meth:`pack`), whose Jacobian is banded.
"""

from __future__ import annotations

import math

import numpy as np
import pde
from pde.pdes.base import PDEBase

from .kernel import (
    banded_jacobian_kernel,
    margin_kernel,
    monitor_kernel,
    rhs_kernel,
)
from .parameters import KERNEL_OPTIONS, Parameters

GEL_FIELDS_II = ("J", "free_copper", "free_acid", "bound_copper", "bound_acid")
GEL_FIELDS_I = ("J", "free_copper")

# Values the compiled kernel reads besides the options marked kernel=True (by name):
KERNEL_DERIVED = {
    "mobility": lambda m: m.mobility,  # nu_DP (R_e/R)^2 at k_f = k_f0 (Eq. ch_2_eta_DP)
    "flux_factor": lambda m: m.flux_factor,  # lambda of the interface flux: 1 physical, alpha literal (NOTES 3)
    "xi_copper_gel": lambda m: m.xi_gel[0],  # copper (Model I: agent) diffusivity in the gel
    "xi_acid_gel": lambda m: m.xi_gel[-1],  # acid diffusivity in the gel (Model I: the agent's again)
    "d_copper_sup": lambda m: m.D_sup[0],  # D^(a)/D of copper (agent) in the supernatant
    "d_acid_sup": lambda m: m.D_sup[-1],  # D^(a)/D of acid in the supernatant
}
KERNEL_FLAGS = {
    "model2": lambda m: m.model2,
    "has_flow": lambda m: m.has_flow,  # Scenario 3
    "moving": lambda m: m.moving,  # the supernatant follows h(t) (NOTES 9)
    "local_nu": lambda m: m.local_nu,  # nu_DP with the local permeability (NOTES 6)
    "perm_const": lambda m: m.params.permeability_model == "constant",
    "inlet_flux": lambda m: m.params.inlet_condition == "flux",  # NOTES 4
    "outflow": lambda m: m.params.outlet_condition == "outflow",  # NOTES 4
    "n_in": lambda m: m.n_in, "n_out": lambda m: m.n_out, "N": lambda m: m.N, "M": lambda m: m.M,
}
KERNEL_DTYPE = np.dtype([(key, np.float64) for key in (*KERNEL_OPTIONS, *KERNEL_DERIVED)])
FLAG_DTYPE = np.dtype([(key, np.int64) for key in KERNEL_FLAGS])


def _log_cosh(x: np.ndarray) -> np.ndarray:
    ax = np.abs(x)
    return ax + np.log1p(np.exp(-2.0 * ax)) - math.log(2.0)


def graded_faces(n: int, first: float) -> np.ndarray:
    """Faces of ``n`` cells on [0, 1], geometric growth from a first width ``first``."""
    if first * n >= 1.0:
        return np.linspace(0.0, 1.0, n + 1)

    def total(q):  # first (q^n - 1)/(q - 1), the length of n cells growing by q
        try:
            return first * (q**n - 1.0) / (q - 1.0)
        except OverflowError:  # q^n beyond the float range: certainly longer than 1
            return math.inf

    lo, hi = 1.0, 2.0
    while total(hi) < 1.0:
        hi *= 2.0
    for _ in range(200):  # bisection for the growth ratio q
        q = 0.5 * (lo + hi)
        if total(q) < 1.0:
            lo = q
        else:
            hi = q
    q = 0.5 * (lo + hi)
    faces = first * (q ** np.arange(n + 1) - 1.0) / (q - 1.0)  # finite: q^n ~ q/first
    faces /= faces[-1]
    return faces


class GelDiffusiophoresisPDE(PDEBase):
    """The hyperelastic gel-diffusiophoresis model of Katke & Kaplan in 1D."""

    explicit_time_dependence = False
    complex_valued = False

    def __init__(self, params: Parameters):
        super().__init__()
        self.params = p = params
        self.model2 = p.model == "II"
        self.scenario = p.scenario if self.model2 else 0
        self.gel_fields = GEL_FIELDS_II if self.model2 else GEL_FIELDS_I
        self.nvg = len(self.gel_fields)
        self.nvs = 2 if self.model2 else 1  # mobile species in the supernatant
        N, M = p.n_gel, p.n_supernatant
        self.N, self.M = N, M
        self.grid = pde.CartesianGrid([[0.0, 1.0 + M / N]], N + M)

        # gel geometry
        self.dZ = 1.0 / N
        self.Z = (np.arange(N) + 0.5) * self.dZ
        # supernatant geometry on zeta in [0, 1]
        self.zeta_faces = graded_faces(M, p.supernatant_first_cell / p.alpha)
        self.dzeta = np.diff(self.zeta_faces)
        self.zeta = 0.5 * (self.zeta_faces[1:] + self.zeta_faces[:-1])
        self.zeta_gap = np.diff(self.zeta)  # centre-to-centre distances

        # options turned into numbers once
        self.moving = p.supernatant_domain == "moving"
        self.flux_factor = p.alpha if p.interface_flux_scaling == "literal" else 1.0
        if self.flux_factor != 1.0:
            self.moving = False  # the literal reading lives on the fixed domain [1, 2]
        self.xi_gel = [p.copper_diffusivity_gel] + ([p.xi_acid] if self.model2 else [])
        self.D_sup = [p.copper_diffusivity_supernatant] + (
            [p.supernatant_acid_diffusivity] if self.model2 else []
        )
        self.mobility = p.mobility
        self.local_nu = p.nu_dp_mode == "local_permeability"
        self.has_flow = self.scenario == 3
        # quadrature states for the acid that enters at Z = 0 and leaves at the top
        # (Scenario 3); each sits next to the cells its flux depends on (banded Jacobian)
        self.n_in = 1 if self.has_flow else 0
        self.n_out = 1 if (self.has_flow and p.outlet_condition == "outflow") else 0
        self.n_gel_state = N * self.nvg
        # compact layout: inflow | gel cells (interleaved) | h | supernatant cells | outflow
        self.i_gel = self.n_in
        self.i_height = self.i_gel + self.n_gel_state
        self.i_sup = self.i_height + 1
        self.size = self.i_sup + M * self.nvs + self.n_out
        self.diagnostics = {}
        self.guard = None  # geldp.engine.control.RunGuard of the run in progress: budget and stop request
        self._prm, self._flg = self._kernel_arrays()
        # work space of the solvers' fast paths (rhs_into, jacobian_into, checks): one model per run
        self._work = (np.empty(N), np.empty(N + 1), np.empty(N), np.empty(N), np.empty(6))
        self._jac_work = (np.empty(self.size), np.empty(self.size), np.empty(self.size))
        self._margin_work = np.empty(N)
        self._y_work = np.empty(self.size)

    # ------------------------------------------------------------------ constitutive
    def permeability(self, solid_true: np.ndarray) -> np.ndarray:
        """Unitless k_f/k_f0 (Eq. ch2_permeability)."""
        p = self.params
        if p.permeability_model == "constant":
            return np.ones_like(solid_true)
        return p.perm_b * np.tanh(p.perm_a * (1.0 - solid_true) / solid_true)

    def top_J(self, g_top):
        """J at Z = 1 from (J - 1/J)/2 + J g = sigma_top (stress balance, Eq. ch2_dless_bc)."""
        s = self.params.top_stress
        a = 1.0 + 2.0 * g_top
        return (s + np.sqrt(s * s + a)) / a

    # ------------------------------------------------------------------ state layout
    def split(self, y: np.ndarray):
        N, M = self.N, self.M
        gel = y[self.i_gel : self.i_gel + self.n_gel_state].reshape(N, self.nvg)
        sup = y[self.i_sup : self.i_sup + M * self.nvs].reshape(M, self.nvs)
        inflow = y[0] if self.n_in else 0.0
        outflow = y[-1] if self.n_out else 0.0
        return gel, sup, (inflow, outflow)

    def extra_indices(self) -> list[int]:
        """Positions of the quadrature states (not part of the py-pde fields)."""
        return ([0] if self.n_in else []) + ([self.size - 1] if self.n_out else [])

    def pack(self, data: np.ndarray) -> np.ndarray:
        """FieldCollection data (n_fields, N + M) -> compact interleaved vector."""
        N = self.N
        gel = data[:, :N].T.ravel()
        h = data[0, :N].sum() * self.dZ
        sup = (self.cell_widths(h) * data[1 : 1 + self.nvs, N:]).T.ravel()
        return np.concatenate([np.zeros(self.n_in), gel, [h], sup, np.zeros(self.n_out)])

    def unpack(self, y: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        N = self.N
        gel, sup, _ = self.split(y)
        if out is None:
            out = np.zeros((self.nvg, N + self.M))
            out[0, N:] = 1.0
        out[:, :N] = gel.T
        out[1 : 1 + self.nvs, N:] = sup.T / self.cell_widths(y[self.i_height])
        return out

    def unpack_all(self, Y: np.ndarray) -> np.ndarray:
        """:meth:`unpack` of stacked states (nt, size): FieldCollection data (nt, n_fields, N + M)."""
        N, nt = self.N, len(Y)
        out = np.zeros((nt, self.nvg, N + self.M))
        out[:, 0, N:] = 1.0
        out[:, :, :N] = self.gel_states(Y).transpose(0, 2, 1)
        out[:, 1 : 1 + self.nvs, N:] = self.supernatant_fractions_all(Y).transpose(0, 2, 1)
        return out

    def bottom_face(self, h: float) -> float:
        """Lower end of the supernatant: h(t) (moving) or 1 (fixed)."""
        return h if self.moving else 1.0

    def length(self, h: float) -> float:
        """Supernatant length L (units of H): 1 + alpha - h (moving) or alpha (fixed)."""
        return (1.0 + self.params.alpha - h) if self.moving else self.params.alpha

    def cell_widths(self, h: float) -> np.ndarray:
        """Physical supernatant cell widths (units of H)."""
        return self.length(h) * self.dzeta

    def cell_centres(self, h: float) -> np.ndarray:
        """Lab-frame heights of the supernatant cell centres (units of H)."""
        return self.bottom_face(h) + self.length(h) * self.zeta

    def bandwidth(self) -> int:
        """Half bandwidth of the Jacobian in the compact ordering (local couplings)."""
        return 2 * self.nvg - 1

    # ------------------------------------------------------------------ initial state
    def initial_vector(self) -> np.ndarray:
        p = self.params
        N, M = self.N, self.M
        gel = np.zeros((N, self.nvg))
        sup = np.zeros((M, self.nvs))
        if self.model2:
            gel[:, 0] = p.initial_height  # u = -(1 - h0) Z  (Eq. ch2_initial_cond)
            gel[:, 3] = p.initial_bound_copper
            if self.scenario in (1, 2):
                # Eq. ch2_initial_cond2, exact cell averages in the paper's z in [1, 2]
                h0 = p.initial_height
                faces = self.bottom_face(h0) + self.length(h0) * self.zeta_faces
                zf = 1.0 + (faces - 1.0) / p.alpha  # the paper's z in [1, 2]
                G, z0 = p.acid_front_steepness, p.acid_front_position
                prim = 0.5 * (zf + _log_cosh(G * (zf - z0)) / G)
                sup[:, 1] = p.acid_fraction * np.diff(prim) / np.diff(zf)
        else:
            gel[:, 0] = 1.0
            phi_in, phi_out = p.agent_inlet_fraction, p.agent_outlet_fraction
            slope = (phi_out - phi_in) / (1.0 + p.alpha)  # Eq. IC_model1
            gel[:, 1] = phi_in + slope * self.Z
            sup[:, 0] = phi_in + slope * self.cell_centres(1.0)
        h = gel[:, 0].sum() * self.dZ
        sup *= self.cell_widths(h)[:, None]
        return np.concatenate([np.zeros(self.n_in), gel.ravel(), [h], sup.ravel(), np.zeros(self.n_out)])

    def get_initial_state(self) -> pde.FieldCollection:
        data = self.unpack(self.initial_vector())
        fields = [pde.ScalarField(self.grid, data[i], label=name) for i, name in enumerate(self.gel_fields)]
        return pde.FieldCollection(fields, labels=list(self.gel_fields))

    # ------------------------------------------------------------------ right-hand side
    def _kernel_arrays(self):
        """The parameter and flag records of :func:`geldp.engine.kernel.rhs_kernel`, each a
        one-element structured array: every option marked ``kernel=True`` in the option registry
        (by its key), then the derived values of :data:`KERNEL_DERIVED` and the flags of
        :data:`KERNEL_FLAGS` (their layouts are generated from these lists: a new option reaches
        the kernel by its flag alone)."""
        p = self.params
        values = {key: float(p[key]) for key in KERNEL_OPTIONS}
        values.update({key: float(f(self)) for key, f in KERNEL_DERIVED.items()})
        prm = np.zeros(1, dtype=KERNEL_DTYPE)
        for key, value in values.items():
            prm[key] = value
        flg = np.zeros(1, dtype=FLAG_DTYPE)
        for key, f in KERNEL_FLAGS.items():
            flg[key] = int(f(self))
        return prm, flg  # one-element arrays: passed to a kernel, 4 us a call cheaper than records

    def rhs(self, t: float, y: np.ndarray, detail: bool = False, flow: float | None = None,
            mesh: tuple[float, float] | None = None):
        """d y / d t for the compact state vector ``y`` (compiled: :mod:`geldp.engine.kernel`).

        ``flow`` freezes the Scenario 3 speed U and ``mesh`` the supernatant length
        and mesh speed (L, h_t).  Jacobians use both: every balance law holds for any
        U, L and h_t, so a Jacobian taken with them frozen keeps the balances exact
        while every remaining coupling is local (banded).
        """
        if self.guard is not None:  # every solver calls this many times per step
            self.guard.check(t)
        N = self.N
        dy = np.empty(self.size)
        press, w, kperm, nu = np.empty(N), np.empty(N + 1), np.empty(N), np.empty(N)
        scal = np.empty(6)
        rhs_kernel(
            self._kernel_state(np.ascontiguousarray(y, dtype=float)), self._prm, self._flg, self.zeta_faces,
            self.zeta, self.zeta_gap, self.dzeta, flow is not None, 0.0 if flow is None else float(flow),
            mesh is not None, 0.0 if mesh is None else float(mesh[0]), 0.0 if mesh is None else float(mesh[1]),
            dy, press, w, kperm, nu, scal,
        )
        if detail:
            return dy, {
                "U": scal[0], "h_t": scal[1], "L": scal[2], "J_top": scal[3], "pressure": press, "w": w,
                "interface_fraction": list(scal[4 : 4 + self.nvs]), "permeability": kperm, "nu": nu,
            }
        return dy

    def _kernel_state(self, y: np.ndarray) -> np.ndarray:
        """``y`` as the kernels take it: a writable array (CVODE's is read-only, a type of its
        own to numba: one more compilation of every kernel, ~4 s each with a cold cache)."""
        if y.flags.writeable:
            return y
        np.copyto(self._y_work, y)
        return self._y_work

    def rhs_into(self, t: float, y: np.ndarray, out: np.ndarray) -> None:
        """The solvers' fast path: d y / d t written into ``out`` (no allocation, no details)."""
        if self.guard is not None:  # every solver calls this many times per step
            self.guard.check(t)
        press, w, kperm, nu, scal = self._work
        rhs_kernel(self._kernel_state(y), self._prm, self._flg, self.zeta_faces, self.zeta, self.zeta_gap,
                   self.dzeta, False, 0.0, False, 0.0, 0.0, out, press, w, kperm, nu, scal)

    def jacobian_into(self, t: float, y: np.ndarray, JJ: np.ndarray, floor: float) -> None:
        """The band of the finite-difference Jacobian (global couplings frozen, so c^T J = 0)
        written into the dense ``JJ``, in one compiled call (:func:`banded_jacobian_kernel`)."""
        if self.guard is not None:
            self.guard.check(t)
        press, w, kperm, nu, scal = self._work
        f0, yd, df = self._jac_work
        banded_jacobian_kernel(self._kernel_state(y), self._prm, self._flg, self.zeta_faces, self.zeta, self.zeta_gap,
                               self.dzeta, self.bandwidth(), floor, JJ, press, w, kperm, nu, scal, f0, yd, df)

    # ------------------------------------------------------------------ py-pde interface
    def evolution_rate(self, state: pde.FieldCollection, t: float = 0.0) -> pde.FieldCollection:
        rate = state.copy()
        rate.data[:] = self.field_rate(state.data, t)
        return rate

    def field_rate(self, data: np.ndarray, t: float = 0.0) -> np.ndarray:
        """The rate of FieldCollection data: the compact right-hand side, unpacked into a
        zeroed field array (what :meth:`evolution_rate` returns, without the collections;
        the explicit solver's step)."""
        return self.unpack(self.rhs(t, self.pack(data)), out=np.zeros_like(data))

    # ------------------------------------------------------------------ diagnostics
    def supernatant_fractions(self, y: np.ndarray) -> np.ndarray:
        """True volume fractions in the supernatant cells, shape (M, n_species)."""
        return self.split(y)[1] / self.cell_widths(y[self.i_height])[:, None]

    # ------------------------------------------------------------ stacked states (nt, size)
    def gel_states(self, Y: np.ndarray) -> np.ndarray:
        """The gel fields of stacked states: (nt, N, n_vars)."""
        return Y[:, self.i_gel : self.i_gel + self.n_gel_state].reshape(len(Y), self.N, self.nvg)

    def _lengths(self, H: np.ndarray) -> np.ndarray:
        return (1.0 + self.params.alpha - H) if self.moving else np.full(len(H), float(self.params.alpha))

    def cell_centres_all(self, H: np.ndarray) -> np.ndarray:
        """:meth:`cell_centres` for an array of heights: (nt, M)."""
        bottom = H if self.moving else np.ones(len(H))
        return bottom[:, None] + self._lengths(H)[:, None] * self.zeta[None, :]

    def supernatant_fractions_all(self, Y: np.ndarray) -> np.ndarray:
        """:meth:`supernatant_fractions` of stacked states: (nt, M, n_species)."""
        sup = Y[:, self.i_sup : self.i_sup + self.M * self.nvs].reshape(len(Y), self.M, self.nvs)
        widths = self._lengths(Y[:, self.i_height])[:, None] * self.dzeta[None, :]
        return sup / widths[:, :, None]

    def details_all(self, Y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The flow speed U (nt,) and the mobility nu_DP (nt, N) of stacked states: the
        by-products of the right-hand side, one compiled :func:`rhs_kernel` call per state
        (a separate batch kernel would cost ~4 s of compilation with a cold numba cache,
        for the 1-2 ms of Python calls it would save per run: about 5 us a call)."""
        Y = np.ascontiguousarray(Y, dtype=float)
        U, nu_all = np.empty(len(Y)), np.empty((len(Y), self.N))
        press, w, kperm, nu, scal = self._work
        dy = np.empty(self.size)
        for k in range(len(Y)):
            rhs_kernel(Y[k], self._prm, self._flg, self.zeta_faces, self.zeta, self.zeta_gap, self.dzeta,
                       False, 0.0, False, 0.0, 0.0, dy, press, w, kperm, nu, scal)
            U[k] = scal[0]
            nu_all[k] = nu
        return U, nu_all

    def totals(self, y: np.ndarray) -> dict[str, np.ndarray]:
        """Integrated amounts (units of H times volume fraction) of one state ``y`` or of
        stacked states (nt, size); values are floats or arrays accordingly."""
        y = np.asarray(y, dtype=float)
        Y = np.atleast_2d(y)
        gel = Y[:, self.i_gel : self.i_gel + self.n_gel_state].reshape(len(Y), self.N, self.nvg)
        mass = Y[:, self.i_sup : self.i_sup + self.M * self.nvs].reshape(len(Y), self.M, self.nvs)
        dZ = self.dZ
        out = {"height": gel[:, :, 0].sum(axis=1) * dZ}
        out["free_copper_gel"] = gel[:, :, 1].sum(axis=1) * dZ
        out["copper_supernatant"] = mass[:, :, 0].sum(axis=1)
        if self.model2:
            out["bound_copper"] = gel[:, :, 3].sum(axis=1) * dZ
            out["bound_acid"] = gel[:, :, 4].sum(axis=1) * dZ
            out["free_acid_gel"] = gel[:, :, 2].sum(axis=1) * dZ
            out["acid_supernatant"] = mass[:, :, 1].sum(axis=1)
            out["copper_total"] = out["free_copper_gel"] + out["bound_copper"] + out["copper_supernatant"]
            out["acid_total"] = out["free_acid_gel"] + out["bound_acid"] + out["acid_supernatant"]
            inflow = Y[:, 0] if self.n_in else 0.0
            outflow = Y[:, -1] if self.n_out else 0.0
            out["acid_net_inflow"] = np.broadcast_to(inflow - outflow, (len(Y),)).astype(float)
        else:
            out["copper_total"] = out["free_copper_gel"] + out["copper_supernatant"]
        if y.ndim == 1:
            return {k: float(v[0]) for k, v in out.items()}
        return out

    def parabolicity_margin(self, gel: np.ndarray) -> np.ndarray:
        """dp/dJ at fixed true copper fraction per cell; ``gel`` has shape (..., N, n_vars).

        The principal part of the J and free-copper equations has determinant
        proportional to p_J - nu phi^(0) (this quantity); a negative value means
        backward diffusion: the model is ill-posed there and grid-scale modes grow.
        """
        rows = np.ascontiguousarray(gel, dtype=float).reshape(-1, self.nvg)
        out = np.empty(rows.shape[0])
        margin_kernel(rows, self._prm, self._flg, out)
        return out.reshape(gel.shape[:-1])

    def checks(self, y: np.ndarray) -> dict[str, float]:
        """Every well-posedness indicator of one state, in one compiled pass: ``min_J``,
        ``max_J``, ``min_fluid`` (J - Phi_s), the parabolicity ``margin`` and its ``margin_Z``
        (NaN when J <= 0 or Phi_f <= 0 somewhere), and the grid-scale ``oscillation``
        (:meth:`oscillation`)."""
        gel = np.ascontiguousarray(self.split(y)[0])
        min_J, max_J, min_fluid, margin, arg, d1, d2 = monitor_kernel(gel, self._prm, self._flg, self._margin_work)
        out = {"min_J": float(min_J), "max_J": float(max_J), "min_fluid": float(min_fluid)}
        out.update(margin=float(margin), margin_Z=float(self.Z[arg]) if arg >= 0 else float("nan"))
        out["oscillation"] = self._oscillation(d1, d2)
        return out

    def checks_batch(self, Y: np.ndarray) -> list[dict[str, float]]:
        """:meth:`checks` for stacked states ``Y`` (n_states, size): one compiled
        :func:`monitor_kernel` call per state (a batch kernel would cost ~1.5 s of compilation
        with a cold numba cache, for well under a millisecond of Python calls per run)."""
        gels = np.ascontiguousarray(Y[:, self.i_gel : self.i_gel + self.n_gel_state]).reshape(len(Y), self.N, self.nvg)
        out = []
        for gel in gels:
            min_J, max_J, min_fluid, margin, arg, d1, d2 = monitor_kernel(gel, self._prm, self._flg, self._margin_work)
            out.append({"min_J": float(min_J), "max_J": float(max_J), "min_fluid": float(min_fluid),
                        "margin": float(margin), "margin_Z": float(self.Z[int(arg)]) if arg >= 0 else float("nan"),
                        "oscillation": self._oscillation(d1, d2)})
        return out

    def well_posedness(self, y: np.ndarray) -> dict[str, float]:
        """Local checks: J > 0, Phi_f > 0, J bounded, and the parabolicity margin."""
        out = self.checks(y)
        out.pop("oscillation")
        return out

    def _oscillation(self, d1: float, d2: float) -> float:
        if self.N < 5 or d2 < max(1e-4, 20.0 * self.params.rtol):
            return 0.0
        return float(d2 / max(d1, 1e-300))

    def oscillation(self, y: np.ndarray) -> float:
        """Grid-scale content of J: max|second difference| / max|first difference|.

        About 2 for a sawtooth or an isolated one-cell spike, O(dZ) for a resolved
        profile; 0 below the noise the integrator's tolerance allows
        (max(1e-4, 20 rtol)), which cannot show in h(t).
        """
        return self.checks(y)["oscillation"]

"""The right-hand side of the discretised model, compiled with numba.

One function, :func:`rhs_kernel`, evaluates d y/d t for the compact state vector of
:class:`geldp.engine.model.GelDiffusiophoresisPDE` (layout and discretisation described
there).  It is compiled once and cached on disk (``cache=True``).

Its parameters arrive as two numpy records built by the model, with fields by name, so
nothing here depends on positions. Each comes as a one-element structured array (``prm_array``,
``flg_array``; the kernels read element 0): numba types a record scalar passed from Python in
Python, about 4.5 us per record and call, against 0.5 us for an array, and the right-hand side
itself takes 3-4 us. ``prm`` holds every option marked ``kernel=True`` in the
option registry (``geldp.engine.parameters``), under the option's key, plus the derived
values ``geldp.engine.model.KERNEL_DERIVED`` (mobility, flux_factor, xi_copper_gel,
xi_acid_gel, d_copper_sup, d_acid_sup); ``flg`` holds the flags
``geldp.engine.model.KERNEL_FLAGS`` (model2, has_flow, moving, local_nu, perm_const,
inlet_flux, outflow, n_in, n_out, N, M). The record types are part of the compiled
signature, so a change of layout compiles anew.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def _permeability(x, a, b, constant):
    """k_f/k_f0 = b tanh(a (1 - phi_s)/phi_s) (Eq. ch2_permeability)."""
    if constant:
        return 1.0
    return b * np.tanh(a * (1.0 - x) / x)


@njit(cache=True, error_model="numpy")
def _mixing(x, c):
    """c_mix [log(1 - phi_s) + phi_s] (the entropic term of Eq. gel_displacement_model2)."""
    return c * (np.log1p(-x) + x)


@njit(cache=True, error_model="numpy")
def rhs_kernel(y, prm_array, flg_array, zeta_faces, zeta, zeta_gap, dzeta,
               flow_frozen, flow_value, mesh_frozen, length_value, mesh_speed_value,
               dy, press, w, kperm, nu, scal):
    prm, flg = prm_array[0], flg_array[0]
    model2, has_flow, moving, local_nu, perm_const = flg.model2, flg.has_flow, flg.moving, flg.local_nu, flg.perm_const
    inlet_flux, outflow, n_in, n_out, N, M = flg.inlet_flux, flg.outflow, flg.n_in, flg.n_out, flg.N, flg.M
    nvg = 5 if model2 else 2
    nvs = 2 if model2 else 1
    i_gel = n_in
    i_h = i_gel + N * nvg
    i_sup = i_h + 1
    dZ = 1.0 / N
    phip, chi, gam, cstar, r = prm.polymer_fraction, prm.chi, prm.gamma, prm.carboxylate_fraction, prm.reaction_rate
    mob, cmix, pa, pb, dp, sig = prm.mobility, prm.mixing_prefactor, prm.perm_a, prm.perm_b, prm.pressure_drop, prm.top_stress
    lam, alpha = prm.flux_factor, prm.alpha
    xi_gel_0, xi_gel_1, d_sup_0, d_sup_1 = prm.xi_copper_gel, prm.xi_acid_gel, prm.d_copper_sup, prm.d_acid_sup

    h = y[i_h]
    if mesh_frozen:
        L = length_value
    elif moving:
        L = 1.0 + alpha - h
    else:
        L = alpha

    # pore pressure p (braces of Eq. gel_displacement_model2) in every cell
    kmin = 1e300
    for i in range(N):
        b = i_gel + i * nvg
        J = y[b]
        if model2:
            solid = phip + y[b + 3] + y[b + 4]
            g = chi * y[b + 4] + gam * y[b + 3]
        else:
            solid = phip
            g = 0.0
        x = solid / J
        k = _permeability(x, pa, pb, perm_const)
        kperm[i] = k
        nu[i] = mob / k if local_nu else mob  # Eq. ch_2_eta_DP
        press[i] = 0.5 * (J - 1.0 / J) + J * g - nu[i] * y[b + 1] + _mixing(x, cmix)
        if k < kmin:
            kmin = k

    # Z = 1: stress balance (Eq. ch2_dless_bc) fixes J; bound species extrapolated
    last = i_gel + (N - 1) * nvg
    if model2:
        prev = last - nvg
        bcu_t = 1.5 * y[last + 3] - 0.5 * y[prev + 3]
        bac_t = 1.5 * y[last + 4] - 0.5 * y[prev + 4]
        g_t = max(chi * bac_t + gam * bcu_t, -0.45)
        solid_t = phip + bcu_t + bac_t
    else:
        g_t = 0.0
        solid_t = phip
    a_t = 1.0 + 2.0 * g_t
    J_t = (sig + np.sqrt(sig * sig + a_t)) / a_t
    phis_t = solid_t / J_t
    k_t = _permeability(phis_t, pa, pb, perm_const)
    nu_t = mob / k_t if local_nu else mob
    if k_t < kmin:
        kmin = k_t
    if flow_frozen:
        U = flow_value
    elif has_flow:
        U = dp * kmin  # Eq. flow
    else:
        U = 0.0

    mov = 1.0 if moving else 0.0
    J_last = y[last]
    Jhalf = 0.5 * (J_last + J_t)
    Khalf = 0.5 * (kperm[N - 1] / J_last + k_t / J_t)
    beta_t = 1.0 / (1.0 - phis_t)
    mix_t = _mixing(phis_t, cmix)

    # interface fractions: flux matching (linear in phi_I), two passes for v = U - h_t
    gI0 = 2.0 * xi_gel_0 / (Jhalf * dZ)
    sD0 = d_sup_0 / (L * zeta[0])
    phil0 = y[last + 1] / J_last
    num0 = lam * gI0 * phil0 + sD0 * y[i_sup] / (L * dzeta[0])
    phiI0 = num0 / (lam * gI0 + sD0)
    w_top = Khalf * (sig - nu_t * J_t * phiI0 + mix_t - press[N - 1]) / (0.5 * dZ)
    v = -w_top
    phiI0 = num0 / (lam * gI0 + sD0 + lam * v * (1.0 - beta_t))
    gI1 = 0.0
    phil1 = 0.0
    phiI1 = 0.0
    if model2:
        gI1 = 2.0 * xi_gel_1 / (Jhalf * dZ)
        sD1 = d_sup_1 / (L * zeta[0])
        phil1 = y[last + 2] / J_last
        phiI1 = (lam * gI1 * phil1 + sD1 * y[i_sup + 1] / (L * dzeta[0])) / (
            lam * gI1 + sD1 + lam * v * (1.0 - beta_t))
    w_top = Khalf * (sig - nu_t * J_t * phiI0 + mix_t - press[N - 1]) / (0.5 * dZ)
    h_t = U + w_top

    # Darcy velocity on the faces, u_t = U + w; J_t = d(u_t)/dZ
    w[0] = -U  # u = 0 at Z = 0
    for i in range(N - 1):
        b = i_gel + i * nvg
        Kf = 0.5 * (kperm[i + 1] / y[b + nvg] + kperm[i] / y[b])
        w[i + 1] = Kf * (press[i + 1] - press[i]) / dZ
    w[N] = w_top
    for i in range(N):
        dy[i_gel + i * nvg] = (w[i + 1] - w[i]) / dZ

    # free copper and acid in the gel: advection with Phi V_f = -(Phi/Phi_f) w, diffusion
    inflow = 0.0
    qtop0 = 0.0
    qtop1 = 0.0
    for s in range(nvs):
        xi = xi_gel_0 if s == 0 else xi_gel_1
        J0 = y[i_gel]
        phi0 = y[i_gel + 1 + s] / J0
        if not model2:
            q_prev = -xi / J0 * (phi0 - prm.agent_inlet_fraction) * 2.0 / dZ  # phi = phi_in at Z = 0
        elif s == 1 and has_flow:
            feed = prm.acid_fraction
            if inlet_flux:
                q_prev = feed * U
            else:
                adv0 = 1.0 / (1.0 - (phip + y[i_gel + 3] + y[i_gel + 4]) / J0)
                q_prev = feed * adv0 * U - xi / J0 * (phi0 - feed) * 2.0 / dZ
            inflow = q_prev
        else:
            q_prev = 0.0
        for i in range(N):
            b = i_gel + i * nvg
            if i < N - 1:
                c = b + nvg
                Ji = y[b]
                Jj = y[c]
                phii = y[b + 1 + s] / Ji
                phij = y[c + 1 + s] / Jj
                if model2:
                    advi = 1.0 / (1.0 - (phip + y[b + 3] + y[b + 4]) / Ji)
                    advj = 1.0 / (1.0 - (phip + y[c + 3] + y[c + 4]) / Jj)
                else:
                    advi = 1.0 / (1.0 - phip / Ji)
                    advj = 1.0 / (1.0 - phip / Jj)
                q = -0.5 * (phii * advi + phij * advj) * w[i + 1] - xi / (0.5 * (Ji + Jj)) * (phij - phii) / dZ
            elif s == 0:
                q = phiI0 * v * beta_t - gI0 * (phiI0 - phil0)
                qtop0 = q
            else:
                q = phiI1 * v * beta_t - gI1 * (phiI1 - phil1)
                qtop1 = q
            dy[b + 1 + s] = -(q - q_prev) / dZ
            q_prev = q

    if model2:  # reactions, Eqs. ch2_free_copper_gel - ch2_bound_acid_gel
        for i in range(N):
            b = i_gel + i * nvg
            J = y[b]
            acid = y[b + 2]
            bcu = y[b + 3]
            bac = y[b + 4]
            R_cu = r / J * (acid * bcu - y[b + 1] * (cstar - 2.0 * bcu - bac))
            R_plus = r / J * acid * (cstar - bac)
            dy[b + 1] += R_cu
            dy[b + 2] -= R_plus
            dy[b + 3] = -R_cu
            dy[b + 4] = R_plus
    dy[i_h] = h_t

    # supernatant: ALE finite volumes on the amounts m_k = L dzeta_k phi_k
    mesh_speed = (mesh_speed_value if mesh_frozen else h_t) * mov
    topout = 0.0
    for s in range(nvs):
        D = d_sup_0 if s == 0 else d_sup_1
        if s == 0:
            f_prev = lam * (qtop0 + (1.0 - mov) * phiI0 * h_t)
        else:
            f_prev = lam * (qtop1 + (1.0 - mov) * phiI1 * h_t)
        for k in range(M):
            ck = y[i_sup + k * nvs + s] / (L * dzeta[k])
            if k < M - 1:
                cn = y[i_sup + (k + 1) * nvs + s] / (L * dzeta[k + 1])
                f = 0.5 * (ck + cn) * (lam * U - mesh_speed * (1.0 - zeta_faces[k + 1])) - D * (cn - ck) / (
                    L * zeta_gap[k])
            elif not model2:
                f = -D * (prm.agent_outlet_fraction - ck) / (L * (1.0 - zeta[M - 1]))  # phi = phi_out at the top
            elif has_flow and outflow:
                f = lam * U * ck
                topout = f
            else:
                f = 0.0
            dy[i_sup + k * nvs + s] = -(f - f_prev)
            f_prev = f
    if n_in:
        dy[0] = inflow
    if n_out:
        dy[i_sup + M * nvs] = topout
    scal[0] = U
    scal[1] = h_t
    scal[2] = L
    scal[3] = J_t
    scal[4] = phiI0
    scal[5] = phiI1


@njit(cache=True, error_model="numpy")
def margin_kernel(gel, prm_array, flg_array, out):
    """Parabolicity margin dp/dJ at fixed true copper fraction, per cell.

    ``gel`` is (n, n_vars) rows of cells (any number of states stacked); the
    principal part of the (J, Phi^(0)) equations has determinant proportional to
    this quantity, so a negative value means backward diffusion (ill-posed).
    """
    prm, flg = prm_array[0], flg_array[0]
    model2, local_nu, perm_const = flg.model2, flg.local_nu, flg.perm_const
    phip, chi, gam, mob, cmix, pa, pb = prm.polymer_fraction, prm.chi, prm.gamma, prm.mobility, prm.mixing_prefactor, prm.perm_a, prm.perm_b
    for i in range(gel.shape[0]):
        J = gel[i, 0]
        phi = gel[i, 1] / J
        if model2:
            solid = phip + gel[i, 3] + gel[i, 4]
            g = chi * gel[i, 4] + gam * gel[i, 3]
        else:
            solid = phip
            g = 0.0
        dJ = 1e-6 * J
        p_plus = 0.0
        p_minus = 0.0
        for sign in (1.0, -1.0):
            Jv = J + sign * dJ
            x = solid / Jv
            k = _permeability(x, pa, pb, perm_const)
            nu = mob / k if local_nu else mob
            p = 0.5 * (Jv - 1.0 / Jv) + Jv * g - nu * phi * Jv + _mixing(x, cmix)
            if sign > 0:
                p_plus = p
            else:
                p_minus = p
        out[i] = (p_plus - p_minus) / (2.0 * dJ)


@njit(cache=True, error_model="numpy")
def banded_jacobian_kernel(y, prm_array, flg_array, zeta_faces, zeta, zeta_gap, dzeta, bw, floor, JJ,
                           press, w, kperm, nu, scal, f0, yd, df):
    """Finite-difference banded Jacobian in one compiled call (column groups of width 2 bw + 1).

    The global couplings (the Scenario 3 flow U, the supernatant length L and mesh speed
    h_t) are evaluated once and frozen for every perturbed evaluation, so the matrix keeps
    every balance law exact (c^T J = 0). Writes the band entries of the dense ``JJ``; the
    other arrays are work space (sizes as for :func:`rhs_kernel`; ``f0``, ``yd``, ``df``
    have the length of ``y``).
    """
    n = y.shape[0]
    # Every call below has the argument types of the callers' calls from Python (a writable
    # y and run-time booleans: the constants True/False would be typed as literals), so
    # rhs_kernel is compiled once, not once per call site (~3.5 s each with a cold cache).
    frozen = n > 0
    free = not frozen
    for i in range(n):
        yd[i] = y[i]
    rhs_kernel(yd, prm_array, flg_array, zeta_faces, zeta, zeta_gap, dzeta, free, 0.0, free, 0.0, 0.0,
               f0, press, w, kperm, nu, scal)  # the global couplings at y
    U, h_t, L = scal[0], scal[1], scal[2]
    rhs_kernel(yd, prm_array, flg_array, zeta_faces, zeta, zeta_gap, dzeta, frozen, U, frozen, L, h_t,
               f0, press, w, kperm, nu, scal)
    width = 2 * bw + 1
    for g in range(min(width, n)):
        for i in range(n):
            yd[i] = y[i]
        for j in range(g, n, width):
            yd[j] += 1.5e-8 * max(abs(y[j]), floor)
        rhs_kernel(yd, prm_array, flg_array, zeta_faces, zeta, zeta_gap, dzeta, frozen, U, frozen, L, h_t,
                   df, press, w, kperm, nu, scal)
        for j in range(g, n, width):
            delta = 1.5e-8 * max(abs(y[j]), floor)
            for i in range(max(0, j - bw), min(n, j + bw + 1)):
                JJ[i, j] = (df[i] - f0[i]) / delta


@njit(cache=True, error_model="numpy")
def monitor_kernel(gel, prm_array, flg_array, margin):
    """The well-posedness checks of one state in one pass over its gel cells (``gel``:
    (N, n_vars)): min J, max J, min fluid fraction J - Phi_s, the minimum parabolicity
    margin and its cell (``margin`` receives every cell's), and the largest first and second
    differences of J (the grid-scale indicator)."""
    prm, flg = prm_array[0], flg_array[0]
    n = gel.shape[0]
    min_J = np.inf
    max_J = -np.inf
    min_fluid = np.inf
    for i in range(n):
        J = gel[i, 0]
        solid = prm.polymer_fraction + (gel[i, 3] + gel[i, 4] if flg.model2 else 0.0)
        min_J = min(min_J, J)
        max_J = max(max_J, J)
        min_fluid = min(min_fluid, J - solid)
    margin_min = np.nan
    arg = -1
    if min_J > 0 and min_fluid > 0:
        margin_kernel(gel, prm_array, flg_array, margin)
        arg = 0
        for i in range(1, n):
            if margin[i] < margin[arg]:
                arg = i
        margin_min = margin[arg]
    d1 = 0.0
    d2 = 0.0
    for i in range(n - 1):
        d1 = max(d1, abs(gel[i + 1, 0] - gel[i, 0]))
    for i in range(n - 2):
        d2 = max(d2, abs(gel[i + 2, 0] - 2.0 * gel[i + 1, 0] + gel[i, 0]))
    return min_J, max_J, min_fluid, margin_min, arg, d1, d2

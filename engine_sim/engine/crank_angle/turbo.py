"""Turbocharger: physically shaped analytic compressor and turbine maps.

Compressor (Euler turbomachine similarity, Dixon & Hall, *Fluid Mechanics and
Thermodynamics of Turbomachinery*, ch. 7): isentropic head coefficient
psi = dh_is / U2^2 falls with the flow coefficient Phi = mdot / (rho01 U2 D2^2) along
psi = psi0 (1 - (Phi/Phi_max)^2); so for a given pressure ratio and tip speed the flow
follows. Efficiency is parabolic around Phi_opt. The zero-flow head psi0 bounds the
pressure ratio at a given speed (the surge side is held at zero flow).

Turbine: an equivalent nozzle of effective area A_t (flow from the orifice equation),
efficiency parabolic in the blade speed ratio U_t / c_s, c_s = sqrt(2 dh_is).
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def compressor_flow_kg_s(pr, omega_rad_s, T01_K, p01_Pa, D2_m, psi0, phi_max, cp, gamma, R):
    """Mass flow [kg/s] delivered at pressure ratio ``pr`` and shaft speed ``omega``."""
    U2 = 0.5 * omega_rad_s * D2_m
    if U2 <= 1.0:
        return 0.0
    dh = cp * T01_K * (max(pr, 1e-6) ** ((gamma - 1.0) / gamma) - 1.0)
    psi = dh / (U2 * U2)
    if psi >= psi0:
        return 0.0
    if psi < 0.0:
        psi = 0.0
    phi = phi_max * math.sqrt(1.0 - psi / psi0)
    rho01 = p01_Pa / (R * T01_K)
    return phi * rho01 * U2 * D2_m * D2_m


@njit(cache=True)
def compressor_efficiency(mdot_kg_s, omega_rad_s, T01_K, p01_Pa, D2_m, phi_opt, eta_max, k_eta, R):
    """Isentropic efficiency, parabolic in the flow coefficient (floored at 0.3)."""
    U2 = 0.5 * omega_rad_s * D2_m
    if U2 <= 1.0:
        return eta_max
    rho01 = p01_Pa / (R * T01_K)
    phi = mdot_kg_s / (rho01 * U2 * D2_m * D2_m)
    return max(eta_max - k_eta * (phi - phi_opt) ** 2, 0.3)


@njit(cache=True)
def turbine_efficiency(omega_rad_s, D_t_m, dh_is, eta_max, bsr_opt):
    """Total-to-static efficiency vs blade speed ratio (parabolic, floored at 0)."""
    if dh_is <= 0.0:
        return 0.0
    cs = math.sqrt(2.0 * dh_is)
    bsr = 0.5 * omega_rad_s * D_t_m / cs
    x = (bsr - bsr_opt) / bsr_opt
    return max(eta_max * (1.0 - x * x), 0.0)

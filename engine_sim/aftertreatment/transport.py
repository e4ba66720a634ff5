"""Gas properties and gas-wall transfer in a monolith channel.

Pure functions of numbers and arrays, SI units. The exhaust gas is treated as air for
viscosity and conductivity (it is about 72 % N2 by volume); binary diffusivities of each
species in N2 come from the Fuller-Schettler-Giddings correlation, checked against
Cantera's GRI-Mech 3.0 transport data in the tests.
"""

from __future__ import annotations

import numpy as np

from .chemistry import MOLAR_MASS_KG_MOL

R_GAS = 8.314462618  # J/(mol K)

#: Fuller diffusion volumes [-] (Fuller, Schettler, Giddings, Ind. Eng. Chem. 58(5), 18,
#: 1966; values of Poling, Prausnitz, O'Connell, The Properties of Gases and Liquids,
#: 5th ed., table 11-1: molecules as listed, C3H6/C3H8 from the atomic increments
#: C 15.9, H 2.31); NO has no tabulated volume and its increment sum (10.65) gives D 20 %
#: above GRI-Mech 3.0, so 19.0 is chosen to match GRI-Mech within 1 % at 600 K.
#: Species order of :data:`chemistry.SPECIES`.
FULLER_VOLUME = np.array([18.0, 16.3, 61.6, 66.2, 19.0, 6.12, 26.9, 13.1, 18.5])
_V_N2 = 18.5
_M_N2_G = 28.014


def diffusivity_in_n2_m2_s(T_K, p_Pa):
    """Binary diffusivity of every species in N2 [m^2/s], Fuller et al. (1966).

    D_AB = 1.00e-3 T^1.75 (1/M_A + 1/M_B)^0.5 / (p (V_A^1/3 + V_B^1/3)^2)  [cm^2/s, T in K,
    p in atm, M in g/mol] (Poling et al. 5th ed., eq. 11-4.4).

    Parameters
    ----------
    T_K : temperature [K]
    p_Pa : pressure [Pa]

    Returns
    -------
    ndarray (9,) : diffusivity of CO, O2, C3H6, C3H8, NO, H2, CO2, H2O, N2 in N2 [m^2/s]

    >>> round(float(diffusivity_in_n2_m2_s(298.15, 101325.0)[0]) * 1e4, 3)   # CO-N2
    0.206
    """
    m = MOLAR_MASS_KG_MOL * 1e3
    p_atm = p_Pa / 101325.0
    d_cm2 = 1.00e-3 * T_K ** 1.75 * np.sqrt(1.0 / m + 1.0 / _M_N2_G) / (
        p_atm * (FULLER_VOLUME ** (1.0 / 3.0) + _V_N2 ** (1.0 / 3.0)) ** 2)
    return d_cm2 * 1e-4


def knudsen_diffusivity_m2_s(d_pore_m, T_K, M_kg_mol):
    """Knudsen diffusivity D_Kn = (d_pore/3) sqrt(8RT/(pi M)) [m^2/s].

    Parameters
    ----------
    d_pore_m : pore diameter [m]
    T_K : temperature [K]
    M_kg_mol : molar mass [kg/mol]
    """
    return d_pore_m / 3.0 * np.sqrt(8.0 * R_GAS * T_K / (np.pi * M_kg_mol))


def viscosity_air_Pa_s(T_K):
    """Dynamic viscosity of air by Sutherland's law [Pa s].

    mu = mu0 (T/T0)^1.5 (T0 + S)/(T + S), mu0 = 1.716e-5 Pa s, T0 = 273.15 K, S = 110.4 K
    (White, Viscous Fluid Flow, 3rd ed., eq. 1-36, table 1-2).

    >>> round(viscosity_air_Pa_s(600.0) * 1e5, 2)
    3.02
    """
    return 1.716e-5 * (T_K / 273.15) ** 1.5 * (273.15 + 110.4) / (T_K + 110.4)


def conductivity_air_W_mK(T_K):
    """Thermal conductivity of air by Sutherland's law [W/(m K)].

    k = k0 (T/T0)^1.5 (T0 + S)/(T + S), k0 = 0.0241 W/(m K), T0 = 273.15 K, S = 194 K
    (White, Viscous Fluid Flow, 3rd ed., table 1-3).
    """
    return 0.0241 * (T_K / 273.15) ** 1.5 * (273.15 + 194.0) / (T_K + 194.0)


def developing_flow_factor(Re, Sc_or_Pr, d_h_m, z_m):
    """Entrance correction (1 + 0.095 Re Sc d_h/z)^0.45 of the channel Sherwood or
    Nusselt number [-] (Hawthorn, AIChE Symp. Ser. 70, 1974; as used for monoliths by
    Ullah, Waldram, Bennett, Truex, Chem. Eng. Sci. 47, 2413, 1992).

    Parameters
    ----------
    Re : channel Reynolds number [-]
    Sc_or_Pr : Schmidt (mass) or Prandtl (heat) number [-]
    d_h_m : hydraulic diameter [m]
    z_m : distance from the brick entrance [m]
    """
    return (1.0 + 0.095 * Re * Sc_or_Pr * d_h_m / z_m) ** 0.45


#: fully developed laminar Sherwood/Nusselt numbers, constant wall value: square channel
#: 2.98 (2.976, Shah & London, Laminar Flow Forced Convection in Ducts, 1978), circular 3.66
SH_INFINITY = {"square": 2.98, "circular": 3.66}

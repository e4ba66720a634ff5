"""Washcoat pore diffusion by an effectiveness factor (thesis eqs 3.86-3.91).

The washcoat is a porous slab of thickness L_pore (the pore length, thesis table 3.4).
For a reaction first order in its key species with rate constant k per unit catalytic
surface [m/s], the reaction-diffusion equation (3.86) with gamma = F_CatGeo / L_pore
(3.87) has the analytic solution (3.89) and the effectiveness factor

    eta = tanh(phi) / phi,   phi = L_pore sqrt(gamma k / D_eff)          (3.90)

D_eff combines molecular and Knudsen diffusion in series, reduced by porosity over
tortuosity: D_eff = (eps/tau) (1/D_mol + 1/D_Kn)^-1 (Hayes & Kolaczkowski, Introduction
to Catalytic Combustion, 1997, ch. 5).
"""

from __future__ import annotations

import numpy as np


def effective_diffusivity_m2_s(D_mol_m2_s, D_Kn_m2_s, porosity, tortuosity):
    """D_eff = (eps/tau) (1/D_mol + 1/D_Kn)^-1 [m^2/s].

    Parameters
    ----------
    D_mol_m2_s : molecular diffusivity [m^2/s]
    D_Kn_m2_s : Knudsen diffusivity [m^2/s]
    porosity : washcoat porosity eps [-]
    tortuosity : washcoat tortuosity tau [-]

    >>> round(effective_diffusivity_m2_s(1e-4, 1e-4, 0.3, 3.0) * 1e6, 3)
    5.0
    """
    return porosity / tortuosity / (1.0 / D_mol_m2_s + 1.0 / D_Kn_m2_s)


def thiele_modulus(L_pore_m, F_cat_geo, k_m_s, D_eff_m2_s):
    """phi = L sqrt(gamma k / D_eff) with gamma = F_CatGeo / L (eqs 3.87, 3.90) [-].

    Parameters
    ----------
    L_pore_m : pore length = washcoat thickness [m]
    F_cat_geo : catalytic to geometric surface ratio F_CatGeo [-]
    k_m_s : first-order rate constant per unit catalytic surface [m/s]
    D_eff_m2_s : effective diffusivity [m^2/s]
    """
    return np.sqrt(L_pore_m * F_cat_geo * k_m_s / D_eff_m2_s)


def effectiveness_factor(phi):
    """eta = tanh(phi)/phi of a slab, 1 for phi -> 0 [-].

    >>> round(float(effectiveness_factor(2.0)), 4)
    0.482
    """
    phi = np.asarray(phi, dtype=float)
    small = phi < 1e-6
    safe = np.where(small, 1.0, phi)
    return np.where(small, 1.0 - phi ** 2 / 3.0, np.tanh(safe) / safe)

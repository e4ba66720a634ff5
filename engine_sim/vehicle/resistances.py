"""Driving resistances of the vehicle body (thesis section 3.4, eqs 3.36, 3.39, 3.41).

Plain functions of numbers, SI units; compiled so the driveline kernel can call them.
"""

from __future__ import annotations

import math

from numba import njit

G_MPS2 = 9.80665  # standard gravity [m/s^2], ISO 80000-3
R_AIR_J_KGK = 287.05  # specific gas constant of dry air [J/(kg K)]


@njit(cache=True)
def rolling_resistance_force_N(c_roll, mass_kg, slope_rad):
    """Rolling resistance magnitude, thesis eq 3.36: F_roll = c_roll * F_load * cos(alpha).

    Parameters
    ----------
    c_roll : rolling resistance coefficient [-]
    mass_kg : vehicle mass carried by the tires [kg]
    slope_rad : road slope angle [rad]

    Returns
    -------
    float : force [N], >= 0 (its direction opposes the motion).

    Examples
    --------
    >>> round(rolling_resistance_force_N(0.01, 1000.0, 0.0), 4)
    98.0665
    """
    return c_roll * mass_kg * G_MPS2 * math.cos(slope_rad)


@njit(cache=True)
def aero_drag_force_N(rho_air_kg_m3, frontal_area_m2, c_drag, v_mps):
    """Aerodynamic drag, thesis eq 3.39: F_aero = 1/2 * rho * A * c_d * v * |v|.

    Parameters
    ----------
    rho_air_kg_m3 : air density [kg/m^3]
    frontal_area_m2 : frontal area [m^2]
    c_drag : drag coefficient [-]
    v_mps : vehicle speed [m/s] (sign kept, so the force opposes the motion)

    Returns
    -------
    float : force [N], signed like v.

    Examples
    --------
    >>> round(aero_drag_force_N(1.2, 2.0, 0.3, 10.0), 6)
    36.0
    """
    return 0.5 * rho_air_kg_m3 * frontal_area_m2 * c_drag * v_mps * abs(v_mps)


@njit(cache=True)
def slope_force_N(mass_kg, slope_rad):
    """Grade resistance, thesis eq 3.41: F_slope = m * g * sin(alpha) [N] (positive uphill)."""
    return mass_kg * G_MPS2 * math.sin(slope_rad)


@njit(cache=True)
def coastdown_force_N(f0_N, f1_N_s_m, f2_N_s2_m2, v_mps):
    """Road load from coast-down coefficients: F = f0 + f1*v + f2*v^2 for v > 0 [N].

    The form of UN GTR 15 Annex 4 (road load determination); its sign follows the motion.
    """
    a = abs(v_mps)
    f = f0_N + f1_N_s_m * a + f2_N_s2_m2 * a * a
    return f if v_mps >= 0.0 else -f


@njit(cache=True)
def air_density_kg_m3(p_Pa, T_K):
    """Ideal-gas density of dry air, rho = p / (R_air T) [kg/m^3].

    >>> round(air_density_kg_m3(101325.0, 293.15), 4)
    1.2041
    """
    return p_Pa / (R_AIR_J_KGK * T_K)

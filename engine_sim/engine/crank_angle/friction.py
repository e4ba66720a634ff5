"""Engine friction: Chen & Flynn FMEP with an oil-viscosity correction."""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def oil_viscosity_Pa_s(T_oil_K, A_Pa_s, B_K, C_K):
    """Vogel equation mu = A exp(B / (T - C)) [Pa s] (coefficients of the oil in YAML)."""
    return A_Pa_s * math.exp(B_K / max(T_oil_K - C_K, 1.0))


@njit(cache=True)
def chen_flynn_fmep_Pa(A_Pa, B, C_Pa_s_m, D_Pa_s2_m2, p_max_Pa, mean_piston_speed_m_s, viscosity_ratio, exponent):
    """Chen & Flynn (SAE 650733): FMEP = A + B p_max + C Sp + D Sp^2 [Pa]; the speed terms
    (hydrodynamic friction) scale with (mu/mu_ref)^exponent for oil temperature."""
    s = mean_piston_speed_m_s
    return A_Pa + B * p_max_Pa + (C_Pa_s_m * s + D_Pa_s2_m2 * s * s) * viscosity_ratio ** exponent

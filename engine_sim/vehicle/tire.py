"""Tire longitudinal slip and force (thesis section 3.4, eqs 3.34 and 3.37).

The slip definition of eq 3.34 uses the larger of the wheel's circumferential speed and
the vehicle speed as reference, so slip lies in [-1, 1]. The force–slip law is linear
with a slope ``C_x`` (longitudinal slip stiffness normalised by the normal load), capped
by the friction limit mu * F_z of eq 3.37.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def longitudinal_slip(omega_tire_rad_s, r_tire_m, v_mps):
    """Longitudinal slip, thesis eq 3.34.

    s = (omega r - v) / (omega r)  when traction (|omega r| > |v|),
    s = (omega r - v) / |v|        when v != 0 and |v| >= |omega r|,
    s = 0                          when both are zero.

    Parameters
    ----------
    omega_tire_rad_s : tire speed [rad/s]
    r_tire_m : rolling radius [m]
    v_mps : vehicle speed [m/s]

    Returns
    -------
    float : slip [-], in [-1, 1].

    Examples
    --------
    >>> round(longitudinal_slip(33.0, 0.3, 9.8), 6)   # 9.9 m/s at the tread, 9.8 m/s body
    0.010101
    """
    u = omega_tire_rad_s * r_tire_m
    if abs(u) > abs(v_mps):
        return (u - v_mps) / abs(u)
    if v_mps != 0.0:
        return (u - v_mps) / abs(v_mps)
    return 0.0


@njit(cache=True)
def tire_force_N(slip, normal_load_N, slip_stiffness, mu):
    """Longitudinal tire force from slip, capped by the friction limit (eq 3.37).

    F = clip(C_x * s * F_z, -mu F_z, mu F_z)

    Parameters
    ----------
    slip : longitudinal slip [-]
    normal_load_N : normal load of the driven tires [N]
    slip_stiffness : C_x, force per unit slip per unit normal load [-]
    mu : tire–road friction coefficient [-]
    """
    f = slip_stiffness * slip * normal_load_N
    cap = mu * normal_load_N
    if f > cap:
        return cap
    if f < -cap:
        return -cap
    return f


@njit(cache=True)
def slip_for_force(force_N, normal_load_N, slip_stiffness):
    """Inverse of the linear force law: s = F / (C_x F_z) (grip region only)."""
    return force_N / (slip_stiffness * normal_load_N)

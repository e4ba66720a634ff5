"""Crank kinematics and the spherical-flame geometry of a flat cylindrical chamber.

Crank angle theta [rad] of one cylinder: 0 = firing TDC, 2*pi = gas-exchange TDC,
4*pi per working cycle (docs/architecture.md: conventions).
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def piston_position_m(theta_rad, crank_radius_m, rod_length_m):
    """Piston distance from TDC, slider-crank (Heywood 1988 eq 2.5):
    s = a (1 - cos th) + l - sqrt(l^2 - a^2 sin^2 th)  [m]

    >>> round(piston_position_m(math.pi, 0.0473, 0.144), 6)   # BDC: 2a
    0.0946
    """
    a = crank_radius_m
    l = rod_length_m
    st = math.sin(theta_rad)
    return a * (1.0 - math.cos(theta_rad)) + l - math.sqrt(l * l - a * a * st * st)


@njit(cache=True)
def piston_velocity_m_per_rad(theta_rad, crank_radius_m, rod_length_m):
    """ds/dtheta [m/rad] of the slider crank."""
    a = crank_radius_m
    l = rod_length_m
    st = math.sin(theta_rad)
    ct = math.cos(theta_rad)
    return a * st * (1.0 + a * ct / math.sqrt(l * l - a * a * st * st))


@njit(cache=True)
def cylinder_volume_m3(theta_rad, bore_m, crank_radius_m, rod_length_m, clearance_volume_m3):
    """V = V_c + pi B^2/4 s(theta) [m^3] (Heywood eq 2.4)."""
    return clearance_volume_m3 + 0.25 * math.pi * bore_m * bore_m * piston_position_m(theta_rad, crank_radius_m, rod_length_m)


@njit(cache=True)
def flame_volume_m3(r_m, h_m, R_m):
    """Volume of a sphere of radius r centred on the axis at the head (z = 0), cut by the
    head, the liner (radius R) and the piston (z = h):
    V = int_0^min(r,h) pi min(r^2 - z^2, R^2) dz  [m^3]."""
    zt = min(r_m, h_m)
    if zt <= 0.0:
        return 0.0
    zc = math.sqrt(max(r_m * r_m - R_m * R_m, 0.0))
    if zc >= zt:
        return math.pi * R_m * R_m * zt
    v = math.pi * R_m * R_m * zc
    v += math.pi * ((r_m * r_m * zt - zt ** 3 / 3.0) - (r_m * r_m * zc - zc ** 3 / 3.0))
    return v


@njit(cache=True)
def flame_area_m2(r_m, h_m, R_m):
    """Flame front area inside the chamber: the sphere zone between z_lo = sqrt(max(r^2-R^2,0))
    and z_hi = min(r, h) has area 2 pi r (z_hi - z_lo) (Archimedes' hat-box theorem) [m^2]."""
    z_hi = min(r_m, h_m)
    z_lo = math.sqrt(max(r_m * r_m - R_m * R_m, 0.0))
    return 2.0 * math.pi * r_m * max(z_hi - z_lo, 0.0)


@njit(cache=True)
def flame_wall_areas_m2(r_m, h_m, R_m):
    """Wall areas wetted by the burned gas behind the flame: (head, liner, piston) [m^2]."""
    head = math.pi * min(r_m * r_m, R_m * R_m)
    # the liner (radius R) lies inside the sphere where R^2 + z^2 < r^2
    z_lo = math.sqrt(max(r_m * r_m - R_m * R_m, 0.0))
    liner = 2.0 * math.pi * R_m * min(z_lo, h_m)
    piston = 0.0
    if r_m > h_m:
        piston = math.pi * min(r_m * r_m - h_m * h_m, R_m * R_m)
    return head, liner, piston


@njit(cache=True)
def flame_radius_for_volume_m(V_m3, h_m, R_m):
    """Inverse of flame_volume_m3 in r (bisection; monotonic in r)."""
    V_max = math.pi * R_m * R_m * h_m
    if V_m3 <= 0.0:
        return 0.0
    if V_m3 >= V_max:
        return math.sqrt(R_m * R_m + h_m * h_m)
    lo = 0.0
    hi = math.sqrt(R_m * R_m + h_m * h_m)
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        if flame_volume_m3(mid, h_m, R_m) < V_m3:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-7:
            break
    return 0.5 * (lo + hi)

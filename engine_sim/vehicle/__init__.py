"""Vehicle room: longitudinal driveline and body (thesis 3.4)."""

from .longitudinal import LongitudinalVehicle, VehicleParams
from .resistances import aero_drag_force_N, air_density_kg_m3, coastdown_force_N, rolling_resistance_force_N, slope_force_N
from .tire import longitudinal_slip, slip_for_force, tire_force_N

__all__ = [
    "LongitudinalVehicle", "VehicleParams", "aero_drag_force_N", "air_density_kg_m3", "coastdown_force_N",
    "rolling_resistance_force_N", "slope_force_N", "longitudinal_slip", "slip_for_force", "tire_force_N",
]

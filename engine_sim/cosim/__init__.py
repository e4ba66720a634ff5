"""Co-simulation room: building the coupled model, the master loop, the recorder."""

from .loop import SimulationFailure, SimulationResult, simulate
from .model import CoupledModel, build_coupled_model
from .run import RunOutput, execute_run

__all__ = ["CoupledModel", "RunOutput", "SimulationFailure", "SimulationResult", "build_coupled_model",
           "execute_run", "simulate"]

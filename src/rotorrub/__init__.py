"""rotorrub: nonlinear dynamics of an overhung rotor rubbing on its stator.

The model (MODEL.md): a two-degree-of-freedom overhung rotor with gyroscopic
coupling, a linear-elastic stator contact and Coulomb friction.
"""

from .model.parameters import ParameterError, RotorParameters, SimulationSettings
from .solver.simulate import Response, simulate

__version__ = "0.1.0"

__all__ = ["ParameterError", "RotorParameters", "SimulationSettings", "Response", "simulate", "__version__"]

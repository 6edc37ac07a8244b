"""The in-plane straight-running motorcycle of thesis ch. 6 / Appendix B (Table C).

Modules follow the mathematics: params (Table C), geometry (the reference
configuration), coordinates (Eq. 6.10, mass matrix), constraints (Eq. 6.8, B.5),
forces (virtual work), coupling (the flexible rider), system (assembly),
statics, integrator (generalized-α on the index-3 DAE), road, ride, sweep,
linear. Derivations: docs/motorcycle.md.
"""
from .params import MagicFormula, MotorcycleParameters
from .ride import RideResult, simulate
from .road import BumpRoad, Iso8608Road, SineRoad, parse_road
from .system import RideModel, build

__all__ = ["MagicFormula", "MotorcycleParameters", "RideResult", "simulate", "BumpRoad",
           "Iso8608Road", "SineRoad", "parse_road", "RideModel", "build"]

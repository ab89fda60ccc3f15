"""The built-in large-deflection beam solver (hand-written: it is the core the project exists
for, and its structure — springs meeting only at a rigid hub — is what makes it fast)."""

from __future__ import annotations

from inwheel.beam.frame import SpringSolution, solve_spring
from inwheel.beam.model import BeamModel, build_beam_model, from_nodes
from inwheel.beam.solve import HubLoad, HubSolution, StepRecord, solve_wheel

__all__ = ["BeamModel", "HubLoad", "HubSolution", "SpringSolution", "StepRecord",
           "build_beam_model", "from_nodes", "solve_spring", "solve_wheel"]

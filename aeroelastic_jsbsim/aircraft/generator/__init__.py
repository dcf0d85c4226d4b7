"""The aircraft generator: a flexible model of a JSBSim aircraft from a spec file (docs/generator.md).

``build_aircraft(load_spec("aircraft/flex737/spec.toml"), "aircraft/flex737")`` writes the modal
models (stick-model structure calibrated to JSBSim's loading, doublet-lattice GAFs) and the
aircraft TOML; the command line is ``aeroelastic-jsbsim build-aircraft SPEC.toml -o DIR``.
"""

from aeroelastic_jsbsim.aircraft.generator.build import BuildResult, build_aircraft
from aeroelastic_jsbsim.aircraft.generator.spec import AircraftSpec, SpecError, load_spec

__all__ = ["AircraftSpec", "BuildResult", "SpecError", "build_aircraft", "load_spec"]

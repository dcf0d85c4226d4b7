"""The coupled flexible aircraft: the ROM's dynamic increments advanced beside each JSBSim frame.

``coupler`` (the frame map, docs/method.md §8), ``simulation`` (:class:`~.FlexibleSimulation`: trim,
attach, frames, publishing), ``disturbances`` (surface inputs, gusts, turbulence), ``logs`` (the
CSV history), ``loop_loads`` (section loads in the loop, §12), ``checks`` (the coupled
linearization and integration checks).
"""

from aeroelastic_jsbsim._lazy import lazy_public

_PUBLIC = {
    "FlexibleSimulation": ".simulation",
    "Coupler": ".coupler",
    "TrimPoint": ".coupler",
    "InputSignal": ".disturbances",
    "parse_input": ".disturbances",
    "linearize_coupled": ".checks",
    "run_load_terms": ".loop_loads",
}
__all__ = sorted(_PUBLIC)

__getattr__, __dir__ = lazy_public(__name__, _PUBLIC)

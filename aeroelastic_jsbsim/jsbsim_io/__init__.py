"""JSBSim itself: the ``FGFDMExec`` wrapper, trim, property names, and the aircraft XML patched at run time.

``link`` (:class:`~.JSBSimLink`, trim, mass properties, docs/method.md §9) and ``aircraft_xml``
(the augmented aircraft with its external force and moment, script names). No aeroelastics.
"""

from aeroelastic_jsbsim._lazy import lazy_public

_PUBLIC = {
    "JSBSimLink": ".link",
    "JSBSimInputError": ".link",
    "JSBSimLinkError": ".link",
    "TrimResult": ".link",
    "trimmed_mass_properties": ".link",
    "build_augmented_aircraft": ".aircraft_xml",
    "Loading": ".aircraft_xml",
    "PayloadMass": ".aircraft_xml",
}
__all__ = sorted(_PUBLIC)

__getattr__, __dir__ = lazy_public(__name__, _PUBLIC)

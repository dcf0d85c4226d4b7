"""Why level-flight n_z is 0.995, not 1, at 20,000 ft (README "CSV columns").

n_z = -a_z / g0 is the body-z specific force over the standard gravity g0 = 32.174 ft/s^2.
In steady level flight over a rotating Earth the specific force is the apparent gravity,
less than g0 by (1) gravity's fall with altitude, g(h) = g_surface (R / (R + h))^2, (2) the
centrifugal acceleration of the Earth's rotation, omega^2 r cos(lat) (largest at the equator,
where JSBSim's default initial conditions put the aircraft), (3) the centripetal
acceleration of flying along the curved Earth, (V_east + omega r cos(lat))^2 / r less the
Earth's own, and it is tilted by the pitch attitude theta (body z is cos(theta) of vertical).
The thrust line does not enter: thrust is part of the specific force, and in steady flight
all non-gravity forces together balance the apparent gravity whatever their split.

Measured (this script): 0.99500 simulated; 0.99500 predicted from g(h), the Earth's spin and
theta; the flight path's own curvature (6.7e-4 g flying north at 630 ft/s) is not in JSBSim's
trimmed state (its trim holds the body rates at zero, not at the path's -V/r).

This script trims flex737 at 20,000 ft, Mach 0.65 (rigid, JSBSim alone) and prints each
term from JSBSim's own properties, and the n_z they predict against the simulated one.
"""

from __future__ import annotations

import math
from pathlib import Path

from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation
from aeroelastic_jsbsim.units import G0_FTPS2

AC = Path(__file__).resolve().parents[1] / "aircraft" / "flex737"
OMEGA_EARTH = 7.292115e-5  # rad/s (WGS-84)


def main() -> None:
    sim = FlexibleSimulation(load_aircraft_dir(AC), rigid=True)
    try:
        sim.trim(20000.0, mach=0.65)
        for _ in range(12):
            sim.step()
        f = sim.link.fdm
        p = f.get_property_value
        g = p("accelerations/gravity-ft_sec2")  # gravitational attraction at h (JSBSim's model)
        lat = math.radians(p("position/lat-geod-deg"))
        r = p("position/radius-to-vehicle-ft")
        theta = math.radians(p("attitude/theta-deg"))
        phi = math.radians(p("attitude/phi-deg"))
        v_east = p("velocities/v-east-fps")
        v_north = p("velocities/v-north-fps")
        spin = OMEGA_EARTH * r * math.cos(lat)  # the ground's own eastward speed
        centripetal = ((v_east + spin) ** 2 + v_north**2) / r  # of the inertial circular path
        apparent = g - centripetal
        predicted = apparent * math.cos(theta) * math.cos(phi) / G0_FTPS2
        spin_only = (g - spin**2 / r) * math.cos(theta) * math.cos(phi) / G0_FTPS2
        nz = float(sim.station_nz[list(sim.config.stations_in).index("cg")])
        print(f"g0 (standard)                     {G0_FTPS2:.4f} ft/s^2")
        print(f"g(h) gravitational, JSBSim        {g:.4f} ft/s^2  ({g / G0_FTPS2:.5f} g0)")
        print(f"latitude                          {math.degrees(lat):.3f} deg, radius {r:.0f} ft")
        print(f"centripetal (Earth spin + flight) {centripetal:.4f} ft/s^2 ({centripetal / G0_FTPS2:.5f} g0)")
        print(f"  of it the Earth's spin alone    {spin**2 / r:.4f} ft/s^2, flight east {v_east:.1f} ft/s")
        print(f"theta, phi                        {math.degrees(theta):.3f}, {math.degrees(phi):.3f} deg")
        print(f"predicted n_z = (g - centripetal) cos(theta) cos(phi) / g0 = {predicted:.5f}")
        print(f"  with the Earth's spin alone (g - omega^2 r cos^2 lat)     = {spin_only:.5f}")
        print(f"simulated n_z at the CG                                    = {nz:.5f}")
        print(
            f"difference to the full / spin-only prediction = {nz - predicted:+.1e} / {nz - spin_only:+.1e}"
        )
    finally:
        sim.close()


if __name__ == "__main__":
    main()

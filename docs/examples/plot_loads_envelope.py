"""
The loads envelope: wing-root bending against torque
====================================================

The section loads at flex737's right wing root (force summation of the aerodynamic and
inertial forces outboard of the station, ``docs/method.md §12``) through CS-25 gusts up and
down at three gradient lengths, fed into the coupled JSBSim loop with ``loads`` on. Each run
traces a loop about the 1 g trim point in the bending-torque plane; their convex hull is the
correlated loads envelope a loads engineer reads the design cases from.
"""

import tempfile

import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial import ConvexHull

from aeroelastic_jsbsim.aircraft.config import load_aircraft_dir
from aeroelastic_jsbsim.campaigns.gust_loads import gust_cases
from aeroelastic_jsbsim.campaigns.maneuvers import run_maneuver

config = load_aircraft_dir("flex737")
cases = gust_cases(config, tempfile.mkdtemp(), gradients_ft=(50, 150, 350))
BEND, TORQUE = "wing_root_right_bending_lbft", "wing_root_right_torque_lbft"

fig, ax = plt.subplots(figsize=(6.4, 5.0))
points = []
for name, case in cases:
    res = run_maneuver(case)
    xy = np.column_stack([res.column(TORQUE), res.column(BEND)]) / 1e3
    points.append(xy)
    ax.plot(xy[:, 0], xy[:, 1], lw=0.9, label=name)
points = np.vstack(points)
hull = ConvexHull(points)
ring = np.append(hull.vertices, hull.vertices[0])
ax.plot(points[ring, 0], points[ring, 1], "k-", lw=1.8, label="envelope")
ax.plot(*points[0], "ko", label="1 g trim")
print(f"bending {points[:, 1].min():.0f} to {points[:, 1].max():.0f} kip ft; torque {points[:, 0].min():.0f} to {points[:, 0].max():.0f} kip ft")
ax.set_xlabel("wing-root torque (1000 lbf ft, nose up +)")
ax.set_ylabel("wing-root bending (1000 lbf ft, tip up +)")
ax.legend(fontsize=7, ncol=2)
ax.grid(alpha=0.3)
ax.set_title("flex737 right wing root, CS-25 gusts at 20,000 ft, Mach 0.6")
fig.tight_layout()

"""01 — a robot model from Python: load the shipped Panda (URDF + limits up to jerk), list its
joints, and compute a link's pose and geometric Jacobian at a configuration as numpy arrays.

Run: PYTHONPATH=build/release/python python3 python/examples/01_model.py
"""

import numpy as np

import baton

print(__doc__)
panda = baton.model.RobotModel.panda()  # models/panda: panda.urdf + panda_limits.yaml
print(f"{panda.name}: {panda.num_joints()} joints, base link {panda.base_link}")
print("  joint            lower [rad]  upper [rad]  vel [rad/s]  acc [rad/s²]  jerk [rad/s³]")
for j in panda.joints():
    lim = j.limits
    print(f"  {j.name:15s} {lim.lower:11.4f}  {lim.upper:11.4f}  {lim.velocity:11.3f}"
          f"  {lim.acceleration:12.1f}  {lim.jerk:13.0f}")

q = baton.model.panda_ready_configuration()
flange_link = panda.description().flange  # panda_link8 (models/panda/panda_description.yaml)
flange = panda.link_pose(flange_link, q)
print(f"\nat the ready configuration q = {np.round(q, 4)}:")
print(f"  flange ({flange_link}) position in {{base}}: {np.round(flange.p, 4)} [m]")
print(f"  its z axis (the tool's direction):       {np.round(flange.R[:, 2], 4)}")

J = panda.jacobian("panda_grasp_centre", q)  # 6×7: rows 0–2 linear [m/rad], 3–5 angular
print("\ngeometric Jacobian of the grasp centre (rows: vx vy vz wx wy wz):")
print(np.array2string(J, precision=3, suppress_small=True))

# The Jacobian's linear rows are the derivative of the position: check one column numerically.
h = 1e-6
dq = np.zeros(7)
dq[1] = h
dp = (panda.link_pose("panda_grasp_centre", q + dq).p -
      panda.link_pose("panda_grasp_centre", q - dq).p) / (2 * h)
print(f"\ncolumn 2 by central differences: {np.round(dp, 6)} (Jacobian: {np.round(J[:3, 1], 6)})")
assert np.allclose(dp, J[:3, 1], atol=1e-7)
print("the Jacobian matches the finite differences.")

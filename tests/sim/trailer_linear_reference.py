#!/usr/bin/env python3
"""Independent reference for the linear trailer model (test_trailer_reference.cpp).

Builds the linearized trailer axle in matrix form (M q'' + C q' + K q = input forces, with the
first-order servo x' = Kp (u - x)), discretizes it exactly for a zero-order-hold input with
scipy's matrix exponential, and simulates with PROTOCOL.md's sampling: y(t) is measured before
u(t) is latched. Written from the physics, not from the C++ code.

usage: trailer_linear_reference.py DRIVE_CSV OUT_CSV key=value...
"""
import sys

import numpy as np
from scipy.linalg import expm

drive_path, out_path = sys.argv[1], sys.argv[2]
p = {k: float(v) for k, v in (a.split("=") for a in sys.argv[3:])}
fs = p["rate"]
kp = 2 * np.pi * p["bandwidth_hz"]
mb, jb, ma, ja = p["body_mass"], p["body_roll_inertia"], p["axle_mass"], p["axle_roll_inertia"]
ys, yw = p["spring_track"] / 2, p["track"] / 2
ks, cs = p["k_susp"], 0.5 * (p["c_comp"] + p["c_reb"])  # the linear model's mean damping
kt, ct = p["k_tire"], p["c_tire"]

# Generalized coordinates q = [z_body, roll_body, z_axle, roll_axle].
g = [np.array([-1.0, -ys, 1.0, ys]), np.array([-1.0, ys, 1.0, -ys])]  # strut compressions
w = [np.array([0.0, 0.0, 1.0, yw]), np.array([0.0, 0.0, 1.0, -yw])]   # wheel displacements
M = np.diag([mb, jb, ma, ja])
K = ks * sum(np.outer(v, v) for v in g) + kt * sum(np.outer(v, v) for v in w)
C = cs * sum(np.outer(v, v) for v in g) + ct * sum(np.outer(v, v) for v in w)
W = np.column_stack(w)  # 4 x 2: tire force j acts along w_j
Minv = np.linalg.inv(M)

# State s = [x (2 actuators), q (4), q' (4)], input u (2 setpoints).
A = np.zeros((10, 10))
B = np.zeros((10, 2))
A[0:2, 0:2] = -kp * np.eye(2)
B[0:2, :] = kp * np.eye(2)
A[2:6, 6:10] = np.eye(4)
# q'' = Minv (-K q - C q' + W (kt x + ct x')), x' = kp (u - x)
A[6:10, 2:6] = -Minv @ K
A[6:10, 6:10] = -Minv @ C
A[6:10, 0:2] = Minv @ W * (kt - ct * kp)
B[6:10, :] = Minv @ W * (ct * kp)
Cy = W.T @ A[6:10, :]  # spindle accelerations w_j . q''
Dy = W.T @ B[6:10, :]

T = 1.0 / fs
E = expm(np.block([[A, B], [np.zeros((2, 12))]]) * T)
Ad, Bd = E[:10, :10], E[:10, 10:]

u = np.loadtxt(drive_path, delimiter=",", ndmin=2)
x = np.zeros(10)
u_prev = np.zeros(2)
y = np.zeros((u.shape[0], 2))
for t in range(u.shape[0]):
    y[t] = Cy @ x + Dy @ u_prev  # sampled at SYNC(t), target of tick t-1 still held
    x = Ad @ x + Bd @ u[t]
    u_prev = u[t]
np.savetxt(out_path, y, delimiter=",", fmt="%.17g")

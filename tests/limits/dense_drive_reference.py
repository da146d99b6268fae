#!/usr/bin/python3
"""Independent reference for rigdrive's limits/ drive solves, built the slow, literal way.

It shares no code with the C++ solver, only the documented problem (limits/drive_solve.hpp and
limits/constrain.hpp):

    minimize ||W (T c - a)||^2 + lambda s ||D c||^2
    T the dense block-Toeplitz convolution matrix of the causal FIR H(0..K) (c = 0 before the
    record), W = diag(1 / RMS(a_j)), s = sum_i ||W H(i)||_F^2 / n, D the order-p difference along
    time per drive channel (c = 0 before the record),

unconstrained by numpy's lstsq on the stacked system [W T; sqrt(lambda s) D] c = [W a; 0], and with
stroke / velocity / acceleration limits (per sample: |c(k)-c(k-1)| <= v/fs, |c(k+1)-2c(k)+c(k-1)|
<= acc/fs^2) by scipy's SLSQP. The unknowns here are channel-major, c = [c_1(0..L-1); c_2(...)],
not the C++ solver's sample-major order.

usage: dense_drive_reference.py IN OUT
IN:  "L n m K fs lambda order constrained", then K+1 blocks of m rows of n values (H(i)), then L
     rows of m target values, then (if constrained) n rows "stroke_min stroke_max vmax amax".
OUT: L rows of n drive values, then one line with the objective.
"""
import sys

import numpy as np


def main():
    with open(sys.argv[1]) as f:
        tok = f.read().split()
    pos = 0

    def take(count):
        nonlocal pos
        v = np.array([float(t) for t in tok[pos:pos + count]])
        pos += count
        return v

    L, n, m, K = (int(v) for v in take(4))
    fs, lam, order, constrained = take(4)
    order, constrained = int(order), int(constrained)
    H = take((K + 1) * m * n).reshape(K + 1, m, n)
    a = take(L * m).reshape(L, m)
    w = 1.0 / np.sqrt(np.mean(a ** 2, axis=0))
    Hw = H * w[None, :, None]
    s = np.sum(Hw ** 2) / n
    pen = lam * s

    # T maps channel-major c (n L) to channel-major y (m L).
    T = np.zeros((m * L, n * L))
    for i in range(K + 1):
        shift = np.eye(L, k=-i)  # (shift c)(k) = c(k - i)
        for j in range(m):
            for c in range(n):
                T[j * L:(j + 1) * L, c * L:(c + 1) * L] += Hw[i, j, c] * shift
    coef = {0: [1.0], 1: [-1.0, 1.0], 2: [1.0, -2.0, 1.0]}[order]
    D1 = np.zeros((L, L))
    for k in range(L):
        for t, cf in enumerate(coef):
            g = k - order + t
            if g >= 0:
                D1[k, g] += cf
    D = np.kron(np.eye(n), D1)
    y = (a * w[None, :]).T.reshape(-1)  # channel-major
    A = np.vstack([T, np.sqrt(pen) * D])
    rhs = np.concatenate([y, np.zeros(n * L)])

    def objective(c):
        return float(np.sum((A @ c - rhs) ** 2))

    c, *_ = np.linalg.lstsq(A, rhs, rcond=None)
    if constrained:
        from scipy.optimize import minimize
        lim = take(4 * n).reshape(n, 4)
        V = np.zeros((L - 1, L))
        V[np.arange(L - 1), np.arange(1, L)] = 1.0
        V[np.arange(L - 1), np.arange(L - 1)] = -1.0
        Acc = np.zeros((L - 2, L))
        for k in range(1, L - 1):
            Acc[k - 1, k - 1:k + 2] = [1.0, -2.0, 1.0]
        rows, bounds = [], []
        ub = []
        for ch in range(n):
            smin, smax, vmax, amax = lim[ch]
            for M, b in ((V, vmax / fs), (Acc, amax / fs ** 2)):
                G = np.zeros((M.shape[0], n * L))
                G[:, ch * L:(ch + 1) * L] = M
                rows += [G, -G]
                ub += [np.full(M.shape[0], b)] * 2
            bounds += [(smin, smax)] * L
        G = np.vstack(rows)
        h = np.concatenate(ub)
        AtA, Atb = A.T @ A, A.T @ rhs
        x0 = np.clip(c, [b[0] for b in bounds], [b[1] for b in bounds])
        res = minimize(lambda x: objective(x), x0, jac=lambda x: 2.0 * (AtA @ x - Atb), method="SLSQP",
                       bounds=bounds,
                       constraints=[{"type": "ineq", "fun": lambda x: h - G @ x, "jac": lambda x: -G}],
                       options={"ftol": 1e-12, "maxiter": 2000})
        # Status 8 ("positive directional derivative in line search") is SLSQP reaching the end
        # of double precision at the optimum; accept it when the point is feasible.
        violation = max(0.0, float(np.max(G @ res.x - h)))
        if not (res.success or (res.status == 8 and violation < 1e-9)):
            raise SystemExit("SLSQP failed: %s (constraint violation %g)" % (res.message, violation))
        c = res.x
    with open(sys.argv[2], "w") as f:
        C = c.reshape(n, L).T
        for k in range(L):
            f.write(" ".join(repr(v) for v in C[k]) + "\n")
        f.write(repr(objective(c)) + "\n")


if __name__ == "__main__":
    main()

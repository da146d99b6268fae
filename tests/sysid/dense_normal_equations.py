#!/usr/bin/python3
"""Independent reference for rigdrive's inverse FIR: the dense regularized normal equations of
Brudnak (2005) eq. (17), built the slow, literal way with numpy.

It shares no code and not even the unknowns' order with the C++ solver: the regressor here is the
paper's phi_r(k) = [r(k-kmin); ...; r(k-kmax)] (lag major), the system is the full Kronecker form
(I_n kron Phi^T Phi + gamma I_n kron Q0) x = (I_n kron Phi^T) vec(N) with vec stacking columns.
What it shares is the documented convention: every channel divided by its RMS first, gamma on that
normalized problem, Q_k diagonal exp(2|k|/k_c), Q_theta with the sin formula, Q0 acting on lags.

usage: dense_normal_equations.py IN OUT kmin=K kmax=K kind=none|ridge|decay|band|combined
       [gamma=G mu=M ks=S kc=C flow=F fup=F a=A b=B]
IN: first line "l n m fs", then l rows of n drive values and m response values.
OUT: r rows (lags kmin..kmax), each n*m taps Hinv_cj, c-major, in physical units.
"""
import sys

import numpy as np


def lag_penalty(opts, lags, fs):
    kind = opts["kind"]
    r = len(lags)
    if kind == "none":
        return np.zeros((r, r))
    if kind == "ridge":
        return np.eye(r)

    def decay():
        kc = float(opts.get("kc", 0))
        if kc <= 0:
            kc = float(opts["ks"]) / np.log(1.0 / float(opts["mu"]))
        return np.diag(np.exp(2.0 * np.abs(lags) / kc))

    def band():
        thl = 2 * np.pi * float(opts["flow"]) / fs
        thu = 2 * np.pi * float(opts["fup"]) / fs
        q = np.empty((r, r))
        for i in range(r):
            for j in range(r):
                d = i - j
                if d == 0:
                    q[i, j] = 1 - (thu - thl) / np.pi
                else:
                    q[i, j] = -(np.sin(thu * d) - np.sin(thl * d)) / (np.pi * d)
        return q

    if kind == "decay":
        return decay()
    if kind == "band":
        return band()
    if kind == "combined":
        return float(opts["a"]) * decay() + float(opts["b"]) * band()
    raise SystemExit("unknown kind " + kind)


def main():
    path_in, path_out = sys.argv[1], sys.argv[2]
    opts = dict(a.split("=", 1) for a in sys.argv[3:])
    with open(path_in) as f:
        head = f.readline().split()
    l, n, m, fs = int(head[0]), int(head[1]), int(head[2]), float(head[3])
    data = np.loadtxt(path_in, skiprows=1, ndmin=2)
    assert data.shape == (l, n + m), data.shape
    N, R = data[:, :n], data[:, n:]
    sN = np.sqrt(np.mean(N ** 2, axis=0))
    sR = np.sqrt(np.mean(R ** 2, axis=0))
    Nn, Rn = N / sN, R / sR

    kmin, kmax = int(opts["kmin"]), int(opts["kmax"])
    lags = np.arange(kmin, kmax + 1)
    r = len(lags)
    # Row k (1-based in the paper) of Phi: r(k - lag) for each lag, r = 0 outside 1..l.
    Phi = np.zeros((l, m * r))
    for p, lag in enumerate(lags):
        for k in range(l):
            src = k - lag
            if 0 <= src < l:
                Phi[k, p * m:(p + 1) * m] = Rn[src, :]

    gamma = float(opts.get("gamma", 0))
    Q0 = np.kron(lag_penalty(opts, lags, fs), np.eye(m))  # lag-major unknowns
    In = np.eye(n)
    A = np.kron(In, Phi.T @ Phi) + gamma * np.kron(In, Q0)
    rhs = np.kron(In, Phi.T) @ Nn.reshape(-1, order="F")
    x = np.linalg.solve(A, rhs)
    Ht = x.reshape((m * r, n), order="F")  # vec^-1: row p*m + j, column c

    out = np.empty((r, n * m))
    for p in range(r):
        for c in range(n):
            for j in range(m):
                out[p, c * m + j] = Ht[p * m + j, c] * sN[c] / sR[j]
    np.savetxt(path_out, out, fmt="%.17g")


if __name__ == "__main__":
    main()

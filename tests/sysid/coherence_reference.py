#!/usr/bin/env python3
"""Independent coherence for test_sysid (scipy): reads drives and responses as raw float64
(samples x channels, row-major), writes per response j and drive c scipy.signal.coherence, then
per response the multiple coherence S_rn S_nn^-1 S_nr / S_rr from scipy.signal.csd, each as a
column of lines, float64.

usage: coherence_reference.py DRIVE N RESPONSE M FS NPERSEG NOVERLAP OUT"""
import sys

import numpy as np
from scipy import signal

drive_file, n, resp_file, m = sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4])
fs, nperseg, noverlap, dst = float(sys.argv[5]), int(sys.argv[6]), int(sys.argv[7]), sys.argv[8]
x = np.fromfile(drive_file, dtype="<f8").reshape(-1, n)
y = np.fromfile(resp_file, dtype="<f8").reshape(-1, m)
kw = dict(fs=fs, window="hann", nperseg=nperseg, noverlap=noverlap, detrend=False)
cols = []
for j in range(m):
    for c in range(n):
        cols.append(signal.coherence(x[:, c], y[:, j], **kw)[1])
# csd(a, b) estimates E[conj(A) B]: S_nn[c, d] = csd(x_c, x_d), S_rn[j, c] = csd(x_c, y_j).
snn = np.stack([np.stack([signal.csd(x[:, c], x[:, d], **kw)[1] for d in range(n)], -1) for c in range(n)], -2)
for j in range(m):
    s_nr = np.stack([signal.csd(x[:, c], y[:, j], **kw)[1] for c in range(n)], -1)   # lines x n
    s_rr = signal.csd(y[:, j], y[:, j], **kw)[1].real
    # gamma^2 = s^H G^-1 s / S_rr with G[c, d] = E[X_c conj(X_d)] = conj(snn[:, c, d]) and
    # s[c] = E[X_c conj(Y)] = conj(s_nr[:, c]).
    g = np.conj(snn)
    s = np.conj(s_nr)
    num = np.einsum("fc,fc->f", np.conj(s), np.linalg.solve(g, s[..., None])[..., 0]).real
    cols.append(num / s_rr)
np.stack(cols, -1).astype("<f8").tofile(dst)

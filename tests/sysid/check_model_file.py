#!/usr/bin/python3
"""Opens a rigdrive model file with scipy.io.loadmat alone and checks it against the taps the C++
test wrote as text: usage check_model_file.py MODEL.mat TAPS.txt
TAPS.txt: first line "n m kmin kmax fs", then one line per lag of n*m taps, c-major.
Also applies the model the way the file's description says (numpy convolution) to a test signal
in TAPS.txt's companion file TAPS.txt.in / .out when present."""
import sys

import numpy as np
import scipy.io

model = scipy.io.loadmat(sys.argv[1])
with open(sys.argv[2]) as f:
    n, m, kmin, kmax, fs = f.readline().split()
n, m, kmin, kmax, fs = int(n), int(m), int(kmin), int(kmax), float(fs)
taps = np.loadtxt(sys.argv[2], skiprows=1, ndmin=2)

assert str(model["rigdrive_format"][0]) == "rigdrive.inverse_fir", model["rigdrive_format"]
assert model["format_version"][0, 0] == 1
H = model["Hinv"]
assert H.shape == (n, m, kmax - kmin + 1), H.shape
assert model["kmin"][0, 0] == kmin and model["kmax"][0, 0] == kmax
assert model["sample_rate_hz"][0, 0] == fs
assert list(model["lags"][0]) == list(range(kmin, kmax + 1))
for p in range(kmax - kmin + 1):
    ref = taps[p].reshape(n, m)
    assert np.array_equal(H[:, :, p], ref), (p, H[:, :, p], ref)
names = [s.rstrip() for s in model["drive_names"]]
assert names == ["DRV%d" % (i + 1) for i in range(n)], names
assert [s.rstrip() for s in model["response_units"]] == ["m/s^2"] * m

# Apply as documented: c(k) = sum_p Hinv[:, :, p] a(k - lags[p]).
a = np.loadtxt(sys.argv[2] + ".in", ndmin=2)
expected = np.loadtxt(sys.argv[2] + ".out", ndmin=2)
L = a.shape[0]
c = np.zeros((L, n))
for p, lag in enumerate(range(kmin, kmax + 1)):
    for k in range(L):
        if 0 <= k - lag < L:
            c[k] += H[:, :, p] @ a[k - lag]
err = np.abs(c - expected).max() / np.abs(expected).max()
assert err < 1e-12, err
print("ok")

#!/usr/bin/python3
"""Opens a rigdrive forward model file with scipy.io.loadmat alone and checks it against the taps
the C++ test wrote as text: usage check_forward_model.py FORWARD.mat TAPS.txt
TAPS.txt: first line "m n K fs", then one line per lag i = 0..K of the m*n taps H(i)(j, c),
j-major (row by row). TAPS.txt.in holds a drive (samples x n), TAPS.txt.out the response the C++
model predicted for it; it is applied here the way the file's description says."""
import sys

import numpy as np
import scipy.io

f = scipy.io.loadmat(sys.argv[1])
with open(sys.argv[2]) as t:
    m, n, K, fs = t.readline().split()
m, n, K, fs = int(m), int(n), int(K), float(fs)
taps = np.loadtxt(sys.argv[2], skiprows=1, ndmin=2)

assert str(f["rigdrive_format"][0]) == "rigdrive.forward_fir", f["rigdrive_format"]
assert f["format_version"][0, 0] == 1
H = f["H"]
assert H.shape == (m, n, K + 1), H.shape
assert f["max_lag"][0, 0] == K
assert f["sample_rate_hz"][0, 0] == fs
assert list(f["lags"][0]) == list(range(K + 1))
for i in range(K + 1):
    ref = taps[i].reshape(m, n)
    assert np.array_equal(H[:, :, i], ref), (i, H[:, :, i], ref)
assert [s.rstrip() for s in f["drive_names"]] == ["ACT%d" % (c + 1) for c in range(n)], f["drive_names"]
assert [s.rstrip() for s in f["response_units"]] == ["m/s^2"] * m, f["response_units"]

# Apply as documented: y(k) = sum_i H[:, :, i] c(k - i), c = 0 before the record.
c = np.loadtxt(sys.argv[2] + ".in", ndmin=2)
expected = np.loadtxt(sys.argv[2] + ".out", ndmin=2)
L = c.shape[0]
y = np.zeros((L, m))
for i in range(K + 1):
    y[i:] += c[: L - i] @ H[:, :, i].T
err = np.abs(y - expected).max() / np.abs(expected).max()
assert err < 1e-12, err
print("ok")

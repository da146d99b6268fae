"""Evaluates a rigdrive composite model file with scipy alone, as its header documents it.

usage: composite_file_check.py MODEL.mat RESPONSE.txt PSI.txt DRIVE.txt

RESPONSE.txt holds a response record (samples x m); PSI.txt and DRIVE.txt what rigdrive computed
for it: psi alone and the composite drive Hinv * a + psi (samples x n). Nothing of rigdrive is
imported: the regressor, the standardization, the kernel, the bias, the target scale and the FIR
come from the file's variables and the formulas in include/rigdrive/control/composite_file.hpp.
"""
import sys

import numpy as np
import scipy.io


def text(m, key):
    return str(m[key][0]) if m[key].size else ""


def psi_of(m, a):
    lags = m["psi_lags"][0].astype(int)
    first, last, stride = (int(v) for v in m["psi_window"][0])
    assert list(lags) == list(range(first, last + 1, stride)), (lags, first, last, stride)
    L, channels = a.shape
    T = len(lags)
    x = np.zeros((L, channels * T))
    for j in range(channels):
        for t, lag in enumerate(lags):
            k = np.arange(L) + lag
            inside = (k >= 0) & (k < L)
            x[inside, j * T + t] = a[k[inside], j]
    z = (x - m["psi_input_mean"][:, 0]) / m["psi_input_scale"][:, 0]
    sv = m["psi_support_vectors"]
    kernel = text(m, "psi_kernel")
    g = float(m["psi_kernel_gamma"][0, 0])
    if kernel == "rbf":
        d2 = (z**2).sum(axis=1)[:, None] - 2.0 * z @ sv.T + (sv**2).sum(axis=1)[None, :]
        K = np.exp(-g * d2)
    elif kernel == "polynomial":
        K = (g * (z @ sv.T) + float(m["psi_kernel_coef0"][0, 0])) ** int(m["psi_kernel_degree"][0, 0])
    elif kernel == "linear":
        K = z @ sv.T
    else:
        raise SystemExit("unknown kernel " + kernel)
    return (K @ m["psi_coefficients"] + m["psi_bias"][:, 0]) * m["psi_target_scale"][:, 0]


def fir_of(m, a):
    H, lags = m["Hinv"], m["lags"][0].astype(int)
    if H.ndim == 2:
        H = H[:, :, None]
    L = a.shape[0]
    c = np.zeros((L, H.shape[0]))
    for p, lag in enumerate(lags):
        if lag >= 0:
            c[lag:] += a[: L - lag] @ H[:, :, p].T
        else:
            c[: L + lag] += a[-lag:] @ H[:, :, p].T
    return c


def main():
    m = scipy.io.loadmat(sys.argv[1])
    assert text(m, "rigdrive_format") == "rigdrive.inverse_fir", m["rigdrive_format"]
    assert text(m, "psi_format") == "rigdrive.composite_psi", m["psi_format"]
    a = np.loadtxt(sys.argv[2], ndmin=2)
    ours_psi = np.loadtxt(sys.argv[3], ndmin=2)
    ours_drive = np.loadtxt(sys.argv[4], ndmin=2)
    psi = psi_of(m, a)
    drive = fir_of(m, a) + psi
    scale = max(1.0, np.abs(ours_drive).max())
    err_psi = np.abs(psi - ours_psi).max()
    err_drive = np.abs(drive - ours_drive).max()
    print("kernel %s, loss norm %g: max |psi - ours| = %.3g, max |drive - ours| = %.3g" % (
        text(m, "psi_kernel"), float(m["psi_loss_norm"][0, 0]), err_psi, err_drive))
    assert err_psi <= 1e-10 * scale, err_psi
    assert err_drive <= 1e-10 * scale, err_drive
    print("scipy ok")


if __name__ == "__main__":
    main()

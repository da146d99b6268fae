#!/usr/bin/env python3
"""Independent Welch PSD for test_signal: reads a raw little-endian float64 file of one channel,
writes scipy.signal.welch's one-sided density (Hann, given segment and overlap) as float64."""
import sys

import numpy as np
from scipy import signal

src, dst, fs, nperseg, noverlap = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
x = np.fromfile(src, dtype="<f8")
f, p = signal.welch(x, fs=fs, window="hann", nperseg=nperseg, noverlap=noverlap, detrend=False, scaling="density")
np.concatenate([f, p]).astype("<f8").tofile(dst)

#!/usr/bin/env python3
"""Independent Fourier resampling for test_signal: scipy.signal.resample of a raw float64 channel."""
import sys

import numpy as np
from scipy import signal

src, dst, num = sys.argv[1], sys.argv[2], int(sys.argv[3])
x = np.fromfile(src, dtype="<f8")
signal.resample(x, num).astype("<f8").tofile(dst)

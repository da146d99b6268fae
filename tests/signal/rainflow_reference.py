#!/usr/bin/env python3
"""Independent rainflow count for test_signal, written from ASTM E1049-85 (numpy only).

usage: rainflow_reference.py IN OUT LEVELS
IN: raw little-endian float64 samples of one channel. LEVELS: raw float64 crossing levels.
OUT (float64): n_half, then n_half rows of (range, mean, count) of the count of 5.4.4
(residue as half cycles); n_rep, then n_rep rows of the count of 5.4.5 (repeating history);
then one up-crossing count per level, taken from the samples themselves.
Rows are sorted by (range, mean, count)."""
import sys

import numpy as np


def peaks_and_valleys(x):
    """5.4.4's peaks and valleys: plateaus merged, the ends kept, then the points where the slope's sign changes."""
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        return x
    y = x[np.concatenate(([True], np.diff(x) != 0.0))]
    if y.size < 3:
        return y
    slope = np.sign(np.diff(y))
    turn = slope[1:] != slope[:-1]
    return np.concatenate(([y[0]], y[1:-1][turn], [y[-1]]))


def count_5_4_4(points):
    """Rainflow counting, 5.4.4 steps 1-6, with an explicit starting point S (an index into points)."""
    alive = []           # indices of points read and not discarded, in order
    start = 0            # S
    rows = []
    for i in range(len(points)):          # step 1: read the next peak or valley
        alive.append(i)
        while len(alive) >= 3:            # step 2: X the latest range, Y the one before it
            a, b, c = alive[-3], alive[-2], alive[-1]
            X = abs(points[c] - points[b])
            Y = abs(points[b] - points[a])
            if X < Y:                     # step 3
                break
            if start in (a, b):           # step 4 -> step 5: Y contains S
                rows.append((Y, (points[a] + points[b]) / 2.0, 0.5))
                alive.remove(a)           # discard the first point of Y
                start = b                 # S moves to the second point of Y
            else:                         # step 4: one cycle, both points of Y discarded
                rows.append((Y, (points[a] + points[b]) / 2.0, 1.0))
                alive.remove(a)
                alive.remove(b)
    for a, b in zip(alive[:-1], alive[1:]):   # step 6: what is left counts half
        rows.append((abs(points[b] - points[a]), (points[a] + points[b]) / 2.0, 0.5))
    return rows


def count_5_4_5(points):
    """Simplified rainflow for a repeating history, 5.4.5: begin (and end) at the peak or valley of
    largest magnitude, then count only whole cycles."""
    k = int(np.argmax(np.abs(points)))
    seq = peaks_and_valleys(np.concatenate((points[k:], points[:k + 1])))
    stack = []
    rows = []
    for p in seq:
        stack.append(p)
        while len(stack) >= 3:
            X = abs(stack[-1] - stack[-2])
            Y = abs(stack[-2] - stack[-3])
            if X < Y:
                break
            rows.append((Y, (stack[-2] + stack[-3]) / 2.0, 1.0))
            del stack[-3:-1]
    return rows


def up_crossings(x, levels):
    lo, hi = x[:-1], x[1:]
    return np.array([np.count_nonzero((lo < L) & (hi >= L)) for L in levels], dtype=float)


def table(rows):
    a = np.array(sorted(rows), dtype=float).reshape(-1, 3)
    return np.concatenate(([len(rows)], a.ravel()))


src, dst, levels_file = sys.argv[1], sys.argv[2], sys.argv[3]
x = np.fromfile(src, dtype="<f8")
levels = np.fromfile(levels_file, dtype="<f8")
pv = peaks_and_valleys(x)
out = np.concatenate((table(count_5_4_4(pv)), table(count_5_4_5(pv)), up_crossings(x, levels)))
out.astype("<f8").tofile(dst)

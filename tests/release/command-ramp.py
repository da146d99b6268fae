#!/usr/bin/python3
"""Checks in a `candump -L` log that the daemon ramped an actuator out to hold after a stop.

    command-ramp.py CANDUMP_LOG --node 1 --after UNIX_TIME --ticks N [--hold-counts 0]

Decodes the COMMAND frames (0x200 + node, PROTOCOL.md: bytes 0-3 i32 setpoint in counts, 4-5 u16
tick, little-endian) sent after UNIX_TIME, finds where the setpoint reaches hold for good, and
compares the N commands before it with the raised cosine of include/rigdrive/daemon/ramp.hpp,
  x_k = from + (hold - from) (1 - cos(pi k / N)) / 2,  k = 1..N,
written here from that formula, not from the daemon's code. A jump to hold, a ramp of another
length or shape, or no return to hold fails. Exit 0 on a match, 1 otherwise; prints the figures.
"""
import argparse
import math
import re
import sys


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("log")
    ap.add_argument("--node", type=int, default=1)
    ap.add_argument("--after", type=float, required=True)
    ap.add_argument("--ticks", type=int, required=True, help="ramp_out_s * sample_rate_hz")
    ap.add_argument("--hold-counts", type=int, default=0)
    a = ap.parse_args()

    ident = 0x200 + a.node
    line_re = re.compile(r"^\((\d+\.\d+)\)\s+\S+\s+([0-9A-Fa-f]{3})#([0-9A-Fa-f]*)\s*$")
    setpoints = []  # (time, tick, counts), one per tick
    with open(a.log) as f:
        for line in f:
            m = line_re.match(line)
            if not m or int(m.group(2), 16) != ident:
                continue
            t = float(m.group(1))
            data = bytes.fromhex(m.group(3))
            if t < a.after or len(data) != 8:
                continue
            counts = int.from_bytes(data[0:4], "little", signed=True)
            tick = int.from_bytes(data[4:6], "little")
            if setpoints and setpoints[-1][1] == tick:
                continue  # the same tick's command again
            setpoints.append((t, tick, counts))
    print(f"command-ramp: {len(setpoints)} COMMAND frames of node {a.node} after the stop request")
    if len(setpoints) < a.ticks + 1:
        print(f"command-ramp: FAIL: fewer commands than the {a.ticks}-tick ramp plus its start")
        return 1
    values = [c for _, _, c in setpoints]
    # The first index from which the setpoint stays at hold.
    h = len(values)
    while h > 0 and abs(values[h - 1] - a.hold_counts) <= 1:
        h -= 1
    if h == len(values):
        print(f"command-ramp: FAIL: the last command is {values[-1]} counts, not hold ({a.hold_counts})")
        return 1
    # x_N = hold exactly; the last few ramp commands before it round to hold as well, so x_N is
    # one of the first frames of that run: take the alignment that fits best.
    best = None
    for end in range(h, min(h + 8, len(values))):
        start = end - a.ticks  # `from`, the last command before the ramp
        if start < 0:
            continue
        frm = values[start]
        worst = 0.0
        for k in range(1, a.ticks + 1):
            expected = frm + (a.hold_counts - frm) * (1.0 - math.cos(math.pi * k / a.ticks)) / 2.0
            worst = max(worst, abs(values[start + k] - expected))
        if best is None or worst < best[0]:
            best = (worst, start, end)
    if best is None:
        print(f"command-ramp: FAIL: hold reached {h} ticks after the stop request, sooner than a "
              f"{a.ticks}-tick ramp allows (a jump, or a shorter ramp)")
        return 1
    worst, start, end = best
    frm = values[start]
    step_before = abs(values[start] - values[start - 1]) if start > 0 else float("nan")
    ramp_s = setpoints[end][0] - setpoints[start][0]
    print(f"command-ramp: ramp from {frm} counts to hold {a.hold_counts} over {a.ticks} ticks "
          f"({ramp_s:.2f} s of wall time), largest deviation from the raised cosine "
          f"{worst:.2f} counts; the drive's last step before it {step_before} counts")
    if abs(frm - a.hold_counts) < 20:
        print("command-ramp: FAIL: the ramp starts at hold; the drive was not moving, nothing is shown")
        return 1
    if worst > 1.5:  # setpoints are rounded to whole counts
        print("command-ramp: FAIL: the commands before hold are not the raised-cosine ramp")
        return 1
    print("command-ramp: the stop ramped out to hold")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Writes config/rig-protocol-v1.dbc, the DBC description of the rig CAN protocol v1 (docs/protocol.md).

Run from the repository root: python3 tests/can/generate_dbc.py > config/rig-protocol-v1.dbc
The file is committed; test_can (DbcFile.*) holds it to the codec's layout, so regenerate and
rerun the test after any protocol change.
"""

ACTUATORS = 32
RESPONSES = 64
DAQ = 0x40
HOST = 0x7F
ACT = [f"ACT{a:02d}" for a in range(1, ACTUATORS + 1)]


def sg(name, start, length, signed=False, scale=1, offset=0, lo=None, hi=None, unit="", rx="HOST"):
    if lo is None:
        lo = -(1 << (length - 1)) * scale + offset if signed else offset
        hi = ((1 << (length - 1)) - 1) * scale + offset if signed else ((1 << length) - 1) * scale + offset
    sign = "-" if signed else "+"
    return f' SG_ {name} : {start}|{length}@1{sign} ({scale:g},{offset:g}) [{lo:.12g}|{hi:.12g}] "{unit}" {rx}'


def feedback_status(start, rx):
    return [sg("enabled", start, 1, rx=rx), sg("fault", start + 1, 1, rx=rx),
            sg("limit", start + 2, 1, rx=rx), sg("interlock", start + 3, 1, rx=rx),
            sg("bad_command", start + 4, 1, rx=rx), sg("status_reserved", start + 5, 3, rx=rx)]


out = []
out.append('VERSION "rig-protocol-v1"')
out.append("")
out.append("NS_ :\n    CM_\n    BA_DEF_\n    BA_\n    VAL_\n    SIG_VALTYPE_\n")
out.append("BS_:")
out.append("")
out.append("BU_: HOST DAQ " + " ".join(ACT))
out.append("")

msgs = []  # (id, name, dlc, tx, signals, comment)
msgs.append((0x080, "SYNC", 4, "HOST", [sg("tick", 0, 32, rx="DAQ," + ",".join(ACT))],
             "Sample tick t: every node samples now, then latches COMMAND(t)."))
for a in range(1, ACTUATORS + 1):
    n = ACT[a - 1]
    msgs.append((0x080 + a, f"EMCY_{n}", 8, n,
                 [sg("error_code", 0, 16)] + feedback_status(16, "HOST") +
                 [sg("reserved", 24, 8), sg("tick", 32, 32)],
                 f"Emergency of actuator {a}: error code, status as FEEDBACK, u32 tick."))
for a in range(1, ACTUATORS + 1):
    n = ACT[a - 1]
    msgs.append((0x180 + a, f"FEEDBACK_{n}", 8, n,
                 [sg("position", 0, 32, signed=True, scale=1e-6, unit="m"), sg("tick", 32, 16)] +
                 feedback_status(48, "HOST") + [sg("crc", 56, 8)],
                 f"Position of actuator {a} at SYNC(t); scale is the default scale_m = 1e-6 m per count."))
for a in range(1, ACTUATORS + 1):
    n = ACT[a - 1]
    msgs.append((0x200 + a, f"COMMAND_{n}", 8, "HOST",
                 [sg("setpoint", 0, 32, signed=True, scale=1e-6, unit="m", rx=n), sg("tick", 32, 16, rx=n),
                  sg("enable", 48, 1, rx=n), sg("hold", 49, 1, rx=n), sg("flags_reserved", 50, 5, rx=n),
                  sg("estop", 55, 1, rx=n), sg("crc", 56, 8, rx=n)],
                 f"Setpoint of actuator {a} for tick t; scale is the default scale_m = 1e-6 m per count."))
for j in range(1, RESPONSES + 1):
    msgs.append((0x280 + j, f"RESPONSE_CH{j:02d}", 8, "DAQ",
                 [sg("value", 0, 32, signed=True, lo=-3.4e38, hi=3.4e38), sg("tick", 32, 16),
                  sg("valid", 48, 1), sg("overrange", 49, 1), sg("status_reserved", 50, 6),
                  sg("crc", 56, 8)],
                 f"Response channel {j} at SYNC(t), IEEE-754 float in the channel's SI unit."))
hb_nodes = [(a, ACT[a - 1]) for a in range(1, ACTUATORS + 1)] + [(DAQ, "DAQ"), (HOST, "HOST")]
for node, n in hb_nodes:
    rx = "HOST" if n != "HOST" else "DAQ," + ",".join(ACT)
    msgs.append((0x700 + node, f"HEARTBEAT_{n}", 1, n, [sg("state", 0, 8, rx=rx)],
                 f"Heartbeat of {n}, every 100 ms."))

for mid, name, dlc, tx, sigs, _ in msgs:
    out.append(f"BO_ {mid} {name}: {dlc} {tx}")
    out.extend(sigs)
    out.append("")

out.append('CM_ "Rig CAN protocol v1 (PROTOCOL.md). Little-endian; crc = CRC-8/SAE-J1850 '
           '(poly 0x1D, init 0xFF, xorout 0xFF) over bytes 0-6.";')
for mid, name, dlc, tx, sigs, comment in msgs:
    out.append(f'CM_ BO_ {mid} "{comment}";')
for mid, name, *_ in msgs:
    if name.startswith("RESPONSE_"):
        out.append(f"SIG_VALTYPE_ {mid} value : 1;")
for mid, name, *_ in msgs:
    if name.startswith("HEARTBEAT_"):
        out.append(f'VAL_ {mid} state 0 "BOOT" 4 "STOPPED" 5 "OPERATIONAL" 127 "PRE_OPERATIONAL" ;')
print("\n".join(out))

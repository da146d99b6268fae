#!/usr/bin/python3
"""An independent RPC III reader, written from MTS's published layout, to check rigdrive's C++
reader and writer against. It shares no code with them and decodes the data in a different way
(numpy reshapes of the whole data block instead of a loop over groups and channels).

Layout: header of NUM_HEADER_BLOCKS blocks of 512 bytes, each 4 records of a 32-byte key and a
96-byte value, NUL padded; FORMAT, NUM_HEADER_BLOCKS, NUM_PARAMS first. Data after the header,
group after group; inside a group channel after channel, PTS_PER_GROUP values each. int16 values
times SCALE.CHAN_n (SHORT_INTEGER, the default) or float32 (FLOATING_POINT). BINARY and
BINARY_IEEE_LITTLE_END are little-endian, BINARY_IEEE_BIG_END big-endian. A channel has
FRAMES * PTS_PER_FRAME samples (SAMPLES, where present, gives a shorter true length); the last
group is padded to full size or cut to the frames it holds.

It also writes files the same independent way (`make-test-files`), the third-party files in
tests/data/rpc3/ that the C++ reader is tested on: every value there follows a formula
(test_value below) that the C++ test evaluates itself.

Usage (run with Debian's /usr/bin/python3, which has numpy):
  rpc3_reference.py make-test-files DIR   write the files of tests/data/rpc3/
  rpc3_reference.py summary FILE          print rate, samples and per-channel name/unit/min/max/mean/rms
  rpc3_reference.py compare FILE DUMP [FILE DUMP ...]
                                          compare each FILE's decoded values with DUMP.bin / DUMP.txt,
                                          written by the C++ test; exit 1 on any difference
"""
import math
import sys

import numpy as np


def _text(field: bytes) -> str:
    return field.split(b"\0", 1)[0].decode("latin-1").strip()


def read_rpc3(path):
    raw = open(path, "rb").read()
    records = []
    for i in range(len(raw) // 128):
        if i >= 3 and i >= int(records[2][1]):
            break
        rec = raw[i * 128:(i + 1) * 128]
        records.append((_text(rec[:32]), _text(rec[32:])))
    if [k for k, _ in records[:3]] != ["FORMAT", "NUM_HEADER_BLOCKS", "NUM_PARAMS"]:
        raise ValueError("not an RPC III header")
    header = {}
    for k, v in records:
        if k and k not in header:
            header[k] = v
    endian = {"BINARY": "<", "BINARY_IEEE_LITTLE_END": "<", "BINARY_IEEE_BIG_END": ">"}[header["FORMAT"]]
    data_type = header.get("DATA_TYPE", "SHORT_INTEGER")
    kind = {"SHORT_INTEGER": "i2", "FLOATING_POINT": "f4"}[data_type]
    channels = int(header["CHANNELS"])
    ppf = int(header["PTS_PER_FRAME"])
    ppg = int(header["PTS_PER_GROUP"])
    frames = int(header["FRAMES"])
    fpg = ppg // ppf
    groups = math.ceil(frames / fpg)
    start = int(header["NUM_HEADER_BLOCKS"]) * 512
    values = np.frombuffer(raw, dtype=np.dtype(endian + kind), offset=start)
    full = groups * channels * ppg
    if values.size >= full:
        per_channel = values[:full].reshape(groups, channels, ppg).transpose(1, 0, 2).reshape(channels, -1)
    else:
        # Short last group: the full groups, then each channel's remaining frames.
        head = values[:(groups - 1) * channels * ppg].reshape(groups - 1, channels, ppg)
        last_pts = (frames - (groups - 1) * fpg) * ppf
        tail = values[(groups - 1) * channels * ppg:][:channels * last_pts].reshape(channels, last_pts)
        per_channel = np.concatenate([head.transpose(1, 0, 2).reshape(channels, -1), tail], axis=1)
    n = frames * ppf
    if "SAMPLES" in header and 0 <= int(header["SAMPLES"]) <= n:
        n = int(header["SAMPLES"])
    out = per_channel[:, :n].astype(np.float64)
    names, units = [], []
    for c in range(1, channels + 1):
        if data_type == "SHORT_INTEGER":
            out[c - 1] *= float(header.get(f"SCALE.CHAN_{c}", "1.0"))
        names.append(header.get(f"DESC.CHAN_{c}", f"CH{c}").strip('"'))
        units.append(header.get(f"UNITS.CHAN_{c}", "").strip('"'))
    rate = 1.0 / float(header["DELTA_T"])
    return {"records": records, "rate": rate, "names": names, "units": units, "data": out}


def test_value(kind, channel, i):
    """Sample i (from 0) of channel (from 1): int16 counts for SHORT_INTEGER, float32 otherwise."""
    if kind == "int":
        return ((i * 7 + channel * 1000) % 20001) - 10000
    return np.float32(100.0 * math.sin(0.01 * i * channel) + channel)


def write_test_file(path, *, fmt, data_type, ppf, fpg, frames, channels, last, time_type, extra=(),
                    scales=None, write_data_type=True):
    """last: 'zeros' or 'last' pads the last group, 'short' cuts it to its frames."""
    endian = ">" if fmt == "BINARY_IEEE_BIG_END" else "<"
    kind = "int" if data_type == "SHORT_INTEGER" else "float"
    dt = np.dtype(endian + ("i2" if kind == "int" else "f4"))
    n = frames * ppf
    records = [("FORMAT", fmt), ("NUM_HEADER_BLOCKS", "?"), ("NUM_PARAMS", "?"), ("FILE_TYPE", "TIME_HISTORY"),
               ("TIME_TYPE", time_type), ("DELTA_T", "1.953125E-03"), ("CHANNELS", str(channels)),
               ("PTS_PER_FRAME", str(ppf)), ("PTS_PER_GROUP", str(ppf * fpg)), ("FRAMES", str(frames))]
    if write_data_type:
        records.append(("DATA_TYPE", data_type))
    for c in range(1, channels + 1):
        records += [(f"DESC.CHAN_{c}", f'"Channel {c} test"'), (f"UNITS.CHAN_{c}", "kN")]
        if kind == "int":
            records.append((f"SCALE.CHAN_{c}", scales[c - 1]))
    records += list(extra)
    blocks = math.ceil(len(records) / 4)
    records[1] = ("NUM_HEADER_BLOCKS", str(blocks))
    records[2] = ("NUM_PARAMS", str(len(records)))
    header = b"".join(k.encode().ljust(32, b"\0") + v.encode().ljust(96, b"\0") for k, v in records)
    header = header.ljust(blocks * 512, b"\0")
    ppg = ppf * fpg
    groups = math.ceil(frames / fpg)
    chunks = []
    for g in range(groups):
        stored = ppg if last != "short" or g < groups - 1 else (frames - g * fpg) * ppf
        for c in range(1, channels + 1):
            vals = [test_value(kind, c, g * ppg + i) if g * ppg + i < n else
                    (0 if last == "zeros" else test_value(kind, c, n - 1)) for i in range(stored)]
            chunks.append(np.asarray(vals).astype(dt).tobytes())
    with open(path, "wb") as f:
        f.write(header + b"".join(chunks))


def make_test_files(directory):
    write_test_file(f"{directory}/py-big-float-short.tim", fmt="BINARY_IEEE_BIG_END", data_type="FLOATING_POINT",
                    ppf=256, fpg=4, frames=5, channels=3, last="short", time_type="RESPONSE")
    write_test_file(f"{directory}/py-little-int-zeros.rsp", fmt="BINARY_IEEE_LITTLE_END", data_type="SHORT_INTEGER",
                    ppf=512, fpg=2, frames=3, channels=5, last="zeros", time_type="RESPONSE",
                    scales=["1.0E-03", "2.0E-03", "3.0E-03", "4.0E-03", "5.0E-03"], write_data_type=False,
                    extra=[("INT_FULL_SCALE", "32767"), ("PARENT_1", "C:/TEST/DATA/POT.RSP"), ("REPEATS", "1"),
                           ("HALF_FRAMES", "0"), ("VENDOR_KEY", "kept as is")])
    write_test_file(f"{directory}/py-binary-int-lastvalue.drv", fmt="BINARY", data_type="SHORT_INTEGER",
                    ppf=256, fpg=8, frames=3, channels=1, last="last", time_type="DRIVE", scales=["2.5E-05"])


def summary(path):
    f = read_rpc3(path)
    print(f"rate {f['rate']!r} samples {f['data'].shape[1]} channels {f['data'].shape[0]}")
    for name, unit, x in zip(f["names"], f["units"], f["data"]):
        print(f"{name}\t{unit}\t{x.max()!r}\t{x.min()!r}\t{x.mean()!r}\t{math.sqrt(np.mean(x * x))!r}")


def compare(path, dump):
    f = read_rpc3(path)
    with open(dump + ".txt", encoding="latin-1") as t:
        lines = t.read().split("\n")
    rate, samples, channels = float(lines[0]), int(lines[1]), int(lines[2])
    expected = np.fromfile(dump + ".bin", dtype="<f8").reshape(channels, samples)
    problems = []
    if f["rate"] != rate:
        problems.append(f"rate {f['rate']!r} != {rate!r}")
    if f["data"].shape != expected.shape:
        problems.append(f"shape {f['data'].shape} != {expected.shape}")
    for c in range(min(channels, f["data"].shape[0])):
        name, unit = lines[3 + c].split("\t")
        if (f["names"][c], f["units"][c]) != (name, unit):
            problems.append(f"channel {c + 1}: {f['names'][c]!r} [{f['units'][c]!r}] != {name!r} [{unit!r}]")
        if f["data"].shape == expected.shape:
            diff = np.abs(f["data"][c] - expected[c])
            if diff.max() > 0.0:
                i = int(diff.argmax())
                problems.append(f"channel {c + 1}: sample {i} is {f['data'][c][i]!r}, expected {expected[c][i]!r}")
    for p in problems:
        print(p)
    print("rpc3_reference: " + ("MISMATCH" if problems else "same values"))
    return 1 if problems else 0


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "make-test-files":
        make_test_files(sys.argv[2])
        sys.exit(0)
    if len(sys.argv) == 3 and sys.argv[1] == "summary":
        summary(sys.argv[2])
        sys.exit(0)
    if len(sys.argv) >= 4 and len(sys.argv) % 2 == 0 and sys.argv[1] == "compare":
        status = 0
        for i in range(2, len(sys.argv), 2):
            print(sys.argv[i] + ":")
            status |= compare(sys.argv[i], sys.argv[i + 1])
        sys.exit(status)
    print(__doc__)
    sys.exit(2)

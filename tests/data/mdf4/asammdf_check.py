"""The MDF4 cross-check of tests/recording_mdf4.rs, with asammdf (a test-only dependency,
installed by .ci/run): files written by asammdf for hydronet to read, and hydronet's files
read back by asammdf.

    python3 asammdf_check.py write DIR   # writes DIR/*.mf4 and DIR/expected.json
    python3 asammdf_check.py read FILE   # prints FILE's channels as JSON

expected.json: per file, per channel, the unit and the physical values as asammdf reads
them (its own reading of its own file), or the error hydronet must give ("refuse").
"""
import json
import sys

import numpy as np
from asammdf import MDF, Signal


def signals(t, phase=0.0):
    x = np.sin(2 * np.pi * 1.3 * t + phase) * 40.0
    return [
        Signal(x, t, name="FL.cylinder.x", unit="mm"),
        Signal((100.0 + 20.0 * np.cos(7 * t)).astype(np.float32), t, name="FL.accumulator.p", unit="bar"),
        # an integer channel with a linear conversion (a logger's ADC counts): 0.01 mm per count
        Signal(np.round(x / 0.01).astype(np.int16), t, name="FL.cylinder.x_counts", unit="mm",
               conversion={"a": 0.01, "b": 0.0}),
        Signal((np.arange(len(t)) % 200).astype(np.uint8), t, name="rig.counter", unit=""),
        Signal(50.0 * np.sin(3 * t), t, name="FL.line.q", unit="L/min"),
    ]


def physical(path):
    out = {}
    m = MDF(path)
    for g, group in enumerate(m.groups):
        for c, ch in enumerate(group.channels):
            s = m.get(ch.name, group=g, index=c)
            if c == 0 or ch.name == "time" or ch.name == "t":
                out.setdefault("time", [float(v) for v in s.timestamps])
                continue
            out[ch.name] = {"unit": s.unit, "samples": [float(v) for v in s.samples]}
    return out


def write(d):
    t = np.arange(0, 2000) * 0.001
    expected = {}
    for name, compression in [("plain", 0), ("deflate", 1), ("transposed", 2)]:
        m = MDF(version="4.10")
        m.append(signals(t))
        p = f"{d}/{name}.mf4"
        m.save(p, overwrite=True, compression=compression)
        expected[name] = physical(p)
    # a long recording: asammdf splits its data into a list of blocks (##DL), compressed
    tl = np.arange(0, 400_000) * 0.0005
    m = MDF(version="4.10")
    m.append(signals(tl)[:2])
    m.save(f"{d}/long.mf4", overwrite=True, compression=2)
    full = physical(f"{d}/long.mf4")
    # every 997th sample is compared, and the count
    expected["long"] = {
        "time": full["time"][::997],
        "count": len(full["time"]),
        **{k: {"unit": v["unit"], "samples": v["samples"][::997]} for k, v in full.items() if k != "time"},
    }
    # two channel groups on one time base: one recording
    m = MDF(version="4.10")
    s = signals(t)
    m.append(s[:2])
    m.append(s[2:])
    m.save(f"{d}/two_groups.mf4", overwrite=True)
    expected["two_groups"] = physical(f"{d}/two_groups.mf4")
    # two time bases: refused
    m = MDF(version="4.10")
    m.append(signals(t)[:2])
    m.append(signals(np.arange(0, 500) * 0.004)[2:])
    m.save(f"{d}/two_bases.mf4", overwrite=True)
    expected["two_bases"] = "refuse"
    # a string channel: refused, named
    m = MDF(version="4.10")
    m.append(signals(t)[:1] + [Signal(np.array([b"ok"] * len(t)), t, name="rig.status", encoding="utf-8")])
    m.save(f"{d}/string.mf4", overwrite=True)
    expected["string"] = "refuse"
    with open(f"{d}/expected.json", "w") as f:
        json.dump(expected, f)


if __name__ == "__main__":
    if sys.argv[1] == "write":
        write(sys.argv[2])
    else:
        print(json.dumps(physical(sys.argv[2])))

"""NRMSE of one recording against another, channel by channel (no hydronet code: it reads two
CSV files, e.g. the generator's noise-free baseline and `hydronet simulate`'s output).

    python3 refgen/compare.py REFERENCE.csv OTHER.csv [CHANNEL ...]

NRMSE = rms(other - reference) / std(reference) on the common channels; the 40 dB noise of
the suite is 0.01 on this scale.
"""
import sys

import numpy as np


def read(path):
    with open(path) as f:
        head = [h.strip() for h in f.readline().split(",")]
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return {h.split(" [")[0]: data[:, i] for i, h in enumerate(head)}


def main():
    ref, other = read(sys.argv[1]), read(sys.argv[2])
    names = sys.argv[3:] or [k for k in ref if k in other and k != "time"]
    n = min(len(ref["time"]), len(other["time"]))
    assert np.allclose(ref["time"][:n], other["time"][:n]), "different time bases"
    worst = 0.0
    for k in names:
        r, o = ref[k][:n], other[k][:n]
        e = float(np.sqrt(np.mean((o - r) ** 2)) / np.std(r))
        worst = max(worst, e)
        print(f"{k:16s} NRMSE {e:.3e}   max |diff| {np.max(np.abs(o - r)):.3e}")
    print(f"worst NRMSE {worst:.3e}")


if __name__ == "__main__":
    main()

# %% [markdown]
# # The parameter study of thesis chapter 6, from Python
#
# The GINAF truck over the ramp at 77 km/h (section 6.1), each chapter-6 parameter varied on
# its own against the shipped baseline, as `hydronet sweep` does from the command line. A
# notebook in the percent format: open it in Jupyter (jupytext) or VS Code and run the cells,
# or run it whole: `python3 examples/python/chapter6_study.py [OUT_DIR]` (with the package
# installed: `pip install ./python`). It writes `chapter6.csv`, and `chapter6.png` when
# matplotlib is installed. `HYDRONET_STUDY_DURATION` shortens the runs (the test does).
#
# The thesis's observations (chapter 6), which docs/ginaf.md's fidelity table checks one by one:
# snubbing (6.2) lowers the spikes at the maxima; static friction (6.4) damps the movements;
# the centre of gravity's height (6.3) changes the amplitude by less than 5 %; a larger pitch
# inertia (6.5) gives more movements; the free fuel (6.6) changes nothing visible; the tyre
# stiffness (6.7) moves the rear's second compression.

# %%
import csv
import os
import sys
from concurrent.futures import ThreadPoolExecutor

import hydronet

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
VEHICLE = os.path.join(ROOT, "vehicles", "ginaf_dakar_2008.yaml")
RAMP = os.path.join(ROOT, "roads", "ramp.yaml")
DURATION = os.environ.get("HYDRONET_STUDY_DURATION", "6 s")
OUT = sys.argv[1] if len(sys.argv) > 1 and not sys.argv[1].startswith("-") else "out/chapter6"

# %% [markdown]
# Each section's variation as `--param` values: the first value is the baseline's. The high
# centre of gravity is the frame's height raised so that the whole truck's is 150 % of 1.25 m
# (the frame carries 7500 of the 11200 kg).

# %%
SECTIONS = [
    ("6.2 position-dependent damping", "snubber_damping=0,100kN*s/m"),
    ("6.3 centre of gravity 150 %", "chassis.cog_z=1.5117m,2.445m"),
    ("6.4 static friction", "friction_force=0N,2kN"),
    ("6.5 pitch inertia x1.92", "chassis.inertia_scale=1,1.92"),
    ("6.6 fuel free on its spring", "fuel.mode=welded,free"),
    ("6.7 softer tyres", "tyre_stiffness=600kN/m,400kN/m"),
    ("6.7 stiffer tyres", "tyre_stiffness=600kN/m,1000kN/m"),
]

# %% [markdown]
# The runs release the GIL, so a thread pool runs them side by side (a Dask client's `map`
# distributes them over processes or machines the same way: python/README.md).

# %%
def study(sections=SECTIONS, duration=DURATION):
    """Per section the baseline row and the varied row of `sweep.csv` (dicts of text)."""
    rows = []
    with ThreadPoolExecutor() as pool:
        for title, param in sections:
            base, varied = hydronet.sweep(VEHICLE, RAMP, [param], duration=duration, map=pool.map)
            rows.append((title, param, base, varied))
    return rows


MEASURES = ["front.peak_compression [-]", "rear.peak_compression [-]", "front.oscillations [-]", "rear.oscillations [-]"]


def table(rows):
    """One line per section: each measure at the baseline and with the variation."""
    out = []
    for title, param, base, varied in rows:
        line = {"section": title, "param": param}
        for m in MEASURES:
            line[m + " baseline"] = base[m]
            line[m + " varied"] = varied[m]
        out.append(line)
    return out


# %%
def plot(lines, path):
    """Peak compression per section, baseline against varied (matplotlib, if installed)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    for ax, axle in zip(axes, ["front", "rear"]):
        key = f"{axle}.peak_compression [-]"
        names = [l["section"] for l in lines]
        y = range(len(names))
        ax.barh([i + 0.2 for i in y], [float(l[key + " baseline"]) for l in lines], 0.4, label="baseline")
        ax.barh([i - 0.2 for i in y], [float(l[key + " varied"]) for l in lines], 0.4, label="varied")
        ax.set_yticks(list(y), names)
        ax.set_xlabel(f"{axle} peak compression (displacement rate)")
        ax.axvline(0.6, color="grey", linestyle="--", linewidth=1, label="compression bump stop")
    axes[0].legend(loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


# %%
if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    lines = table(study())
    with open(os.path.join(OUT, "chapter6.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(lines[0]))
        w.writeheader()
        w.writerows(lines)
    for l in lines:
        print(
            f"{l['section']:34s} front peak {l['front.peak_compression [-] baseline']} -> "
            f"{l['front.peak_compression [-] varied']}, rear peak {l['rear.peak_compression [-] baseline']} -> "
            f"{l['rear.peak_compression [-] varied']}"
        )
    png = plot(lines, os.path.join(OUT, "chapter6.png"))
    print(f"wrote {os.path.join(OUT, 'chapter6.csv')}" + (f" and {png}" if png else ""))

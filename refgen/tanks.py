"""Cascaded tanks with the structure of the Schoukens-Mattsson-Wigren-Noel benchmark, written
from the physics (no hydronet code).

A pump driven by a voltage u fills the upper tank (q_in = k_p u); the upper tank empties by
a free jet into the lower tank (Torricelli, q_1 = Cd a_1 sqrt(2 g h_1)), the lower one into a
drain (q_2 = Cd a_2 sqrt(2 g h_2)). Above its rim H the upper tank spills over a sharp weir,
q_s = C_w (h_1 - H)^(3/2), and a share phi of the spill reaches the lower tank (the rest is
lost). The level sensor of the lower tank reads y = k_s h_2 (V) and saturates at 10 V.

    A_1 dh_1/dt = k_p u - q_1 - q_s
    A_2 dh_2/dt = q_1 + phi q_s - q_2

The input is held at u_0 before t = 0 (both tanks at rest at their steady levels for u_0)
and is a random-phase multisine about it, held constant over each 4 s sample (zero-order
hold, as a DAQ outputs it); 1024 samples of 4 s for estimation and another record with new
phases for the test. Integrated by scipy's LSODA at rtol 1e-10.
"""
import json
import math
import os
import time

import numpy as np
from scipy.integrate import solve_ivp

G0 = 9.80665
AREA = 0.006            # m^2, each tank's free surface (8.7 cm diameter)
CD = 0.6
A1 = 4.86e-6            # m^2, upper outlet
A2 = 4.43e-6            # m^2, lower outlet
K_PUMP = 1.0e-6         # m^3/s per V
WEIR = 0.177            # m^(3/2)/s: (2/3) Cd b sqrt(2 g) with a 0.1 m crest and Cd 0.6
TS = 4.0
N = 1024
U0 = 5.0                # V, the input before the record starts
RHO = 1000.0

CASES = [
    dict(name="tanks_clean", description="cascaded tanks, small input: no overflow, no saturation; the Torricelli circuit is right",
         amp=0.8, rim=0.5, fraction=0.6, sensor=30.0, seeds=(11, 12), hidden=[]),
    dict(name="tanks_overflow", description="cascaded tanks, the upper tank overflows (rim 0.21 m, 60 % of the spill into the lower tank); sensor never saturates",
         amp=2.0, rim=0.21, fraction=0.6, sensor=30.0, seeds=(21, 22),
         hidden=[("tank_overflow", "upper", "upper.height", 0.21), ("tank_overflow", "upper", "upper.overflow_fraction", 0.6)]),
    dict(name="tanks_saturation", description="cascaded tanks, the level sensor saturates at 10 V; the upper tank never reaches its rim (0.5 m)",
         amp=1.6, rim=0.5, fraction=0.6, sensor=48.0, seeds=(31, 32),
         hidden=[("sensor_saturation", "lower.p", "lower.p.saturation", 10.0)]),
    dict(name="tanks_benchmark", description="cascaded tanks as the benchmark: overflow (rim 0.21 m, 60 % into the lower tank) and the sensor saturating at 10 V",
         amp=2.0, rim=0.21, fraction=0.6, sensor=46.0, seeds=(41, 42),
         hidden=[("tank_overflow", "upper", "upper.height", 0.21), ("tank_overflow", "upper", "upper.overflow_fraction", 0.6),
                 ("sensor_saturation", "lower.p", "lower.p.saturation", 10.0)]),
]


def steady(u):
    q = K_PUMP * u
    return (q / (CD * A1)) ** 2 / (2 * G0), (q / (CD * A2)) ** 2 / (2 * G0)


def input_record(seed, amp):
    """Random-phase multisine on the DFT grid of the record, 1 to 12 periods per record
    (up to 2.9 mHz), scaled to rms `amp` about U0, faded in over the first 10 samples,
    clipped to 0-10 V, zero-order hold."""
    rng = np.random.default_rng(seed)
    k = np.arange(1, 13)
    ph = rng.uniform(0, 2 * np.pi, len(k))
    t = np.arange(N) * TS
    s = np.sum(np.sin(2 * np.pi * np.outer(t, k) / (N * TS) + ph), axis=1)
    s *= amp / np.std(s)
    s *= np.clip(t / (10 * TS), 0.0, 1.0)
    return np.clip(U0 + s, 0.0, 10.0)


def simulate(u, rim, fraction):
    h0 = np.array(steady(U0))

    def rhs(t, h, uk):
        h1, h2 = max(h[0], 0.0), max(h[1], 0.0)
        q1 = CD * A1 * math.sqrt(2 * G0 * h1)
        q2 = CD * A2 * math.sqrt(2 * G0 * h2)
        qs = WEIR * (h1 - rim) ** 1.5 if h1 > rim else 0.0
        return [(K_PUMP * uk - q1 - qs) / AREA, (q1 + fraction * qs - q2) / AREA]

    hs = np.empty((N, 2))
    h = h0
    for i in range(N):           # zero-order hold: one integration per sample interval
        hs[i] = h
        sol = solve_ivp(rhs, (0.0, TS), h, method="LSODA", args=(u[i],), rtol=1e-10, atol=1e-12)
        h = sol.y[:, -1]
    return hs


def write_case(case, rec, truth_dir, exp_dir, write_csv, snr_db):
    t0 = time.time()
    name = case["name"]
    files = []
    sensors = []
    peaks = {}
    for part, seed in zip(("estimation", "test"), case["seeds"]):
        u = input_record(seed, case["amp"])
        h = simulate(u, case["rim"], case["fraction"])
        y = case["sensor"] * h[:, 1]
        rng = np.random.default_rng(seed + 1000)
        sigma = 10 ** (-snr_db / 20) * float(np.std(np.minimum(y, 10.0)))
        ym = np.minimum(y + sigma * rng.standard_normal(N), 10.0)
        t = np.arange(N) * TS
        # the drive: the pump's flow from the voltage with the known pump constant, at the
        # sample instants (held), and the level sensor's voltage
        fname = f"{name}.csv" if part == "estimation" else f"{name}_test.csv"
        write_csv(os.path.join(rec, fname), t, [("pump.flow [L/min]", K_PUMP * u * 60e3), ("lower.p [-]", ym)])
        files.append(fname)
        sensors.append(dict(channel="lower.p", record=part, gain_v_per_m=case["sensor"], noise=sigma))
        peaks[part] = dict(upper_level_max=float(h[:, 0].max()), lower_level_max=float(h[:, 1].max()),
                           samples_clipped=int(np.sum(y >= 10.0)), samples_over_rim=int(np.sum(h[:, 0] > case["rim"])))
    h10, h20 = steady(U0)
    truth = dict(case=name, description=case["description"], kind="tanks", generator="refgen/tanks.py",
                 effects=[dict(effect=e, component=c, parameter=p, value=v) for e, c, p, v in case["hidden"]],
                 allowed=[], unexplained=False, sensors=sensors, snr_db=snr_db, records=peaks,
                 settings=dict(rim=case["rim"], overflow_fraction=case["fraction"], sensor_v_per_m=case["sensor"], weir=WEIR,
                               initial_levels=[h10, h20], input_rms=case["amp"]))
    with open(os.path.join(truth_dir, name + ".json"), "w") as f:
        json.dump(truth, f, indent=2, sort_keys=True)
        f.write("\n")
    lines = [
        "# Generated by `python3 refgen/make_cases.py` (refgen/tanks.py, docs/independent.md).",
        "# Cascaded tanks with the benchmark's structure; the model is the Torricelli circuit.",
        "# Needs the drivable pump, the `outfall` kind and `tank_overflow`/`sensor_saturation`",
        "# (CONTRACT.md); the level sensor's voltage is compared with the lower tank's pressure",
        "# through a free gain and offset.",
        f"experiment: {name}",
        "description: \"cascaded tanks, recorded by the independent generator\"",
        "model:",
        "  circuit: ../../networks/cascaded_tanks.yaml",
        f"recording: ../../recordings/independent/{files[0]}",
        f"validation: ../../recordings/independent/{files[1]}",
        "drive: [pump.flow]",
        "outputs:",
        "  lower.p: { gain: free, offset: free }",
        "parameters:",
        "  upper_outfall.area: { min: 3 mm^2, max: 7 mm^2 }",
        "  lower_outfall.area: { min: 3 mm^2, max: 7 mm^2 }",
        "effects: all",
        "",
    ]
    with open(os.path.join(exp_dir, name + ".yaml"), "w") as f:
        f.write("\n".join(lines))
    return time.time() - t0

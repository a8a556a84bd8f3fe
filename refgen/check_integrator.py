"""Is the generator's integration converged? Runs the stiffest strut cases with LSODA (what
make_cases.py uses) and with Radau at the same tolerances, and prints the NRMSE between the
two on every channel (a converged integration gives far less than the suite's 0.01 noise).

    python3 refgen/check_integrator.py
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import strut  # noqa: E402

CASES = {
    "baseline": {},
    "compliance 0.3 GPa": dict(beta_static=0.3e9),
    "rig mount": dict(mount_stiffness=1e7, mount_damping=2e3),
    "heat 0.15 s": dict(tau=0.15),
    "leak 3e-10": dict(leak=3e-10),
}


def main():
    t = np.round(np.arange(0.0, 6.0 + 1e-9, 0.002), 9)
    d = strut.standard_drive()
    for name, kw in CASES.items():
        out = {}
        for m in ("LSODA", "Radau"):
            s = strut.Strut(**kw)
            s.method = m
            out[m] = s.run(t, d)
        worst = max(float(np.sqrt(np.mean((out["LSODA"][k] - out["Radau"][k]) ** 2)) / np.std(out["Radau"][k])) for k in ("F", "p_p", "p_r", "p_a"))
        print(f"{name:20s} LSODA vs Radau: worst channel NRMSE {worst:.2e}", flush=True)


if __name__ == "__main__":
    main()

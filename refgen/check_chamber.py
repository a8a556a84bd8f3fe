"""Closed-form checks of the generator's compliant piston chamber (strut.Strut: the oil it
holds is the state, its pressure the root of `content v(p) = volume`).

1. RC charging through a linear resistance R from a fixed pressure p_f, chamber volume V
   fixed, constant modulus beta (`v(p) = exp(-(p - p_s)/beta)`): the content
   m = V exp((p - p_s)/beta) obeys dm/dt = (p_f - p)/R, so
       t(p) = (R V / beta) exp((p_f - p_s)/beta) [E1((p_f - p)/beta) - E1((p_f - p0)/beta)]
   (E1 the exponential integral); for small (p - p_s)/beta the familiar
   p_f - p = (p_f - p0) exp(-t beta / (R V)).
2. The same through a turbulent orifice q = c sqrt(p_f - p) (no laminar core):
       t(p) = V/(c sqrt(beta)) exp((p_f - p_s)/beta) sqrt(pi) [erf(sqrt((p_f - p0)/beta)) - erf(sqrt((p_f - p)/beta))].
3. Oil conservation on the standard drive (0-4 s, entrained air 0.3 GPa): the oil in the
   gas side, in P and in R is constant; and the old pressure form
   dp/dt = beta/V (q_in - dV/dt) loses int q_out (p - p_s)/beta dt (printed for contrast).

    python3 refgen/check_chamber.py
"""
import math
import os
import sys

import numpy as np
from scipy.integrate import solve_ivp
from scipy.special import erf, exp1

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import strut  # noqa: E402
from laws import Opening  # noqa: E402


def charge(s, feed, p_f, p0, vol, t_end):
    """Integrate the chamber's content fed through `feed(dp)` from p_f, as strut.py does."""
    m0 = vol / s.specific_volume(p0)
    rhs = lambda t, y: [feed(p_f - s.chamber_pressure(y[0], vol))]
    t = np.linspace(0.0, t_end, 201)
    sol = solve_ivp(rhs, (0.0, t_end), [m0], method="LSODA", t_eval=t, rtol=1e-9, atol=1e-14, max_step=2e-3)
    return t, np.array([s.chamber_pressure(m, vol) for m in sol.y[0]])


def main():
    beta, vol, p_f, p0 = 0.6e9, 0.6e-3, 130e5, 100e5
    s = strut.Strut(beta_static=beta, beta_law="constant")
    worst = 0.0
    # 1. linear resistance: tau = R V / beta = 10 ms
    r = 0.01 * beta / vol
    t, p = charge(s, lambda dp: dp / r, p_f, p0, vol, 0.05)
    ps = s.p_s
    t_exact = r * vol / beta * math.exp((p_f - ps) / beta) * (exp1((p_f - p[1:]) / beta) - exp1((p_f - p0) / beta))
    e1 = float(np.max(np.abs(t_exact - t[1:]) / 0.01))
    lin = p_f - (p_f - p0) * np.exp(-t * beta / (r * vol))
    print(f"RC charging, linear R (tau 10 ms): time error {e1:.1e} tau; the small-signal exponential differs by {np.max(np.abs(lin - p)) / 1e5:.3f} bar")
    worst = max(worst, e1)
    # 2. turbulent orifice without a laminar core
    o = Opening(0.65 * 2e-6, 0.0, strut.RHO)
    t, p = charge(s, o.flow, p_f, p0, vol, 0.05)
    c = o.c
    k = vol / (c * math.sqrt(beta)) * math.exp((p_f - ps) / beta) * math.sqrt(math.pi)
    ok = p_f - p[1:] > 1e3
    t_exact = k * (erf(math.sqrt((p_f - p0) / beta)) - erf(np.sqrt((p_f - p[1:][ok]) / beta)))
    e2 = float(np.max(np.abs(t_exact - t[1:][ok])) / t[-1])
    print(f"orifice charging: time error {e2:.1e} of the run (reaches p_f in {k * erf(math.sqrt((p_f - p0) / beta)) * 1e3:.2f} ms)")
    worst = max(worst, e2)
    # 3. oil conservation on the drive
    tt = np.round(np.arange(0.0, 4.0 + 1e-9, 0.002), 9)
    d = strut.standard_drive()
    st = strut.Strut(beta_static=0.3e9)
    sol = solve_ivp(st.rhs, (0.0, 4.0), st.y0(), method="LSODA", t_eval=tt, args=(d,), rtol=1e-9, atol=np.array([1e-12, 1e-14]), max_step=2e-3)
    x = d.x(tt)
    oil = (st.v_s - sol.y[0]) + sol.y[1] + strut.A_R * x
    drift = float(np.max(np.abs(oil - oil[0])))
    qp = []
    for i, ti in enumerate(tt):
        q = st.solve(ti, sol.y[:, i], d)
        qp.append(((q["q_line"] + q["q_rod"]) * (q["p_p"] - st.p_s) / st.beta(q["p_p"])))
    lost = float(np.trapezoid(np.array(qp), tt))
    print(f"oil conservation over 4 s (0.3 GPa with air): drift {drift:.1e} m^3; the pressure form would lose {lost * 1e6:.2f} mL")
    worst = max(worst, drift / 1e-9)
    assert e1 < 1e-5 and e2 < 1e-5 and drift < 1e-10, (e1, e2, drift)
    print("ok")


if __name__ == "__main__":
    main()

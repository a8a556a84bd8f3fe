"""How well can a constant bulk modulus (the catalogue's oil_compliance) explain the
generator's pressure-dependent one? Fits a constant beta to the compliance recordings (gains
and offsets as the experiments declare them, estimation part) and prints it with its
weighted cost (n = 8000 residuals: a cost of n is the noise floor).

    python3 refgen/check_constant_beta.py
"""
import sys; import os; HERE = os.path.dirname(os.path.abspath(__file__)); sys.path.insert(0, HERE)
import numpy as np, strut
from compare import read
from scipy.optimize import minimize_scalar
t = np.round(np.arange(0.0, 6.0 + 1e-9, 0.002), 9)
d = strut.standard_drive()
for case, b0 in [("strut_compliance_0.6GPa", 0.6e9), ("strut_compliance_0.3GPa", 0.3e9)]:
    rec = read(os.path.join(HERE, '..', 'recordings', 'independent', case + '.csv'))
    def cost(b):
        s = strut.Strut(beta_static=b, beta_law="constant")
        o = s.run(t, d)
        tot = 0
        for ch, key, sc, mode in [("strut.F","F",1e-3,"none"),("piston.p","p_p",1e-5,"none"),("rod.p","p_r",1e-5,"g"),("accumulator.p","p_a",1e-5,"go")]:
            sim = o[key]*sc; y = rec[ch]; est = slice(0,2000)
            A = sim[:,None] if mode=="g" else np.c_[sim, np.ones_like(sim)] if mode=="go" else None
            fit = sim if A is None else A @ np.linalg.lstsq(A[est], y[est], rcond=None)[0]
            sig = 0.01*np.std(y)
            tot += np.sum(((y-fit)[est]/sig)**2)
        return tot
    r = minimize_scalar(lambda lb: cost(np.exp(lb)), bracket=(np.log(0.7*b0), np.log(b0)), tol=1e-3, options=dict(maxiter=12))
    b = np.exp(r.x); print(case, "best constant beta %.3e (truth at 100 bar %.3e, %+.1f %%), cost %.0f (n=8000)" % (b, b0, 100*(b/b0-1), r.fun), flush=True)

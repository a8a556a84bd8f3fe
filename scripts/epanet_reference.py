#!/usr/bin/env python3
"""EPANET 2.3 (owa-epanet) heads of an .inp file, as the reference fixture of hydronet's
importer test (tests/solver_epanet_import.rs). Computed once and committed; not a test
dependency.

    pip install owa-epanet
    python3 scripts/epanet_reference.py tests/fixtures/epanet/looped.inp > tests/fixtures/epanet/looped_heads.csv
"""
import os
import sys

from epanet import toolkit as en

ph = en.createproject()
en.open(ph, sys.argv[1], os.devnull, "")
en.solveH(ph)
print("node,head_m,pressure_m")
for i in range(1, en.getcount(ph, en.NODECOUNT) + 1):
    print(f"{en.getnodeid(ph, i)},{en.getnodevalue(ph, i, en.HEAD):.6f},{en.getnodevalue(ph, i, en.PRESSURE):.6f}")
en.close(ph)
en.deleteproject(ph)

#!/usr/bin/env python3
"""Generate NASA CEA reference rocket points for Mg + CO2 / Mars air.

Reference tool: NASA's `cea` package on PyPI (CEA 3.x, `pip install cea`), shifting
equilibrium, infinite-area combustor. Fuel Mg(cr) at 298.15 K; oxidizer CO2 (or Mars air:
95.32 % CO2, 2.7 % N2, 1.6 % Ar, 0.13 % O2 by volume) at 200 K.

CEA's known failure modes on this system, each checked per case before a row is kept:
  * without `insert` hints the solve lands on absurd temperatures (~5 K) or NaN, so every case
    uses insert=["MgO(L)"]; with other hints (e.g. MgO(cr)) CEA reports "converged" exits with
    I_SP of 10^6 s, so each kept case must also pass physical checks:
    T_exit < T_throat <= T_chamber, P_exit < P_throat < P_chamber, 1 <= A_e/A_t, I_SP < 400 s,
    and a second solve with insert=["MgO(L)", "C(gr)"] must agree (T, I_SP within 1e-5);
  * non-finite or non-positive outputs, "converged" flags false: rejected;
  * the UV (constant-volume) solve is wrong with condensed products: not used here.

Output: tests/reference/cea_mg_co2.csv (one row per chamber pressure / exit pressure / O/F).
Run:   python3 tests/reference/gen_cea_mg_co2.py
"""
import csv
import math
import os
import sys

import numpy as np
import cea

MARS = [("CO2", 0.9532), ("N2", 0.027), ("Ar", 0.016), ("O2", 0.0013)]
MW = {"CO2": 44.0095, "N2": 28.0134, "Ar": 39.948, "O2": 31.9988, "Mg(cr)": 24.305}


def solve(oxidizer, of, pc_bar, pe_bar, insert):
    if oxidizer == "co2":
        names = ["Mg(cr)", "CO2"]
        fuel_w = np.array([1.0, 0.0])
        ox_w = np.array([0.0, 1.0])
        temps = np.array([298.15, 200.0])
    else:
        names = ["Mg(cr)"] + [s for s, _ in MARS]
        xs = np.array([x for _, x in MARS])
        xs = xs / xs.sum()
        mass = xs * np.array([MW[s] for s, _ in MARS])
        mass = mass / mass.sum()
        fuel_w = np.array([1.0] + [0.0] * len(MARS))
        ox_w = np.concatenate([[0.0], mass])
        temps = np.array([298.15] + [200.0] * len(MARS))
    reac = cea.Mixture(names)
    prod = cea.Mixture(names, products_from_reactants=True)
    solver = cea.RocketSolver(prod, reactants=reac, insert=insert)
    sol = cea.RocketSolution(solver)
    w = reac.of_ratio_to_weights(ox_w, fuel_w, of)
    hc = reac.calc_property(cea.ENTHALPY, w, temps) / cea.R
    solver.solve(sol, w, pc_bar, [pc_bar / pe_bar], iac=True, hc=hc)
    if not sol.converged:
        return None
    cond = 0.0
    mf = sol.mass_fractions
    for k, v in mf.items():
        if "(" in k:
            cond += float(np.asarray(v)[0])
    out = dict(
        tc_k=float(sol.T[0]),
        tt_k=float(sol.T[1]),
        te_k=float(sol.T[2]),
        pt_bar=float(sol.P[1]),
        isp_s=float(sol.Isp[2]) / 9.80665,
        cstar_m_s=float(sol.c_star[0]),
        ae_at=float(sol.ae_at[2]),
        cond_frac=cond,
    )
    if not all(math.isfinite(v) and v > 0 for k, v in out.items() if k != "cond_frac"):
        return None
    if out["tc_k"] < 300.0:
        return None
    return out


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    rows = []
    rejected = 0
    for oxidizer in ["co2", "mars"]:
        for of in [1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0, 20.0]:
            for pc_bar in [0.1, 1.0, 10.0, 50.0]:
                for ratio in [10.0, 100.0, 1000.0]:
                    pe_bar = pc_bar / ratio
                    a = solve(oxidizer, of, pc_bar, pe_bar, ["MgO(L)"])
                    b = solve(oxidizer, of, pc_bar, pe_bar, ["MgO(L)", "C(gr)"])
                    ok = a is not None and b is not None
                    if ok:
                        ok = (a["te_k"] < a["tt_k"] <= a["tc_k"] * (1 + 1e-9)
                              and pe_bar < a["pt_bar"] < pc_bar
                              and a["ae_at"] >= 1.0 and a["isp_s"] < 400.0)
                    if ok:
                        for k in ["tc_k", "isp_s", "te_k"]:
                            if abs(a[k] - b[k]) > 1e-5 * abs(a[k]):
                                ok = False
                    if not ok:
                        rejected += 1
                        continue
                    rows.append(dict(oxidizer=oxidizer, of=of, pc_pa=pc_bar * 1e5, pe_pa=pe_bar * 1e5, **a))
    path = os.path.join(here, "cea_mg_co2.csv")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.8g}" if isinstance(v, float) else v) for k, v in r.items()})
    print(f"wrote {len(rows)} rows to {path}; rejected {rejected} cases", file=sys.stderr)


if __name__ == "__main__":
    main()

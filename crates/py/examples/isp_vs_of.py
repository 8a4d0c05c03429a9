# %% [markdown]
# # Mg/CO2 I_SP against O/F (thesis Fig 20) from Python
#
# The thesis validates its equilibrium code (§2.3.2, Fig 20) against the Mg/CO2 literature
# at a 10 bar chamber and a 10 mbar exit with the gas at 200 K. This reproduces that curve
# with `absrp.rocket`, which runs the same code as `absrp-map point`.
#
# Run: `python crates/py/examples/isp_vs_of.py --out out/python` (the plot needs matplotlib).

# %%
import argparse
import csv
import os

import numpy as np

import absrp

parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument("--out", default="out/python")
args, _ = parser.parse_known_args()
os.makedirs(args.out, exist_ok=True)

# %% [markdown]
# One point per O/F: shifting equilibrium, and frozen at the chamber for comparison. A frozen
# nozzle keeps the chamber's phases, so where the chamber holds liquid MgO that the
# expansion would cool below its data, the frozen point does not exist (`ComputationError`).

# %%
ofs = np.round(np.arange(0.5, 12.01, 0.25), 2)
rows = []
for of in ofs:
    shifting = absrp.rocket(of=float(of), p_comb=1e6, p_exp=1e3, t_fuel=298.15, t_ox=200.0)
    try:
        frozen_isp = absrp.rocket(
            of=float(of), p_comb=1e6, p_exp=1e3, t_fuel=298.15, t_ox=200.0, frozen=True
        ).isp_s
    except absrp.ComputationError:
        frozen_isp = float("nan")
    rows.append(
        {
            "of": float(of),
            "isp_s_1MPa": shifting.isp_s,
            "isp_frozen_s_1MPa": frozen_isp,
            "t_chamber_k": shifting.chamber.t_k,
            "condensed_fraction_exit": shifting.exit.condensed_mass_fraction,
        }
    )
best = max(rows, key=lambda r: r["isp_s_1MPa"])
print(f"peak I_SP {best['isp_s_1MPa']:.1f} s at O/F {best['of']} (chamber {best['t_chamber_k']:.0f} K)")

# %%
with open(os.path.join(args.out, "isp_vs_of.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)

# %% [markdown]
# The figure: I_SP against O/F, shifting and frozen.

# %%
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    plt = None
    print("matplotlib is not installed: wrote the CSV only")
if plt is not None:
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot([r["of"] for r in rows], [r["isp_s_1MPa"] for r in rows], label="shifting equilibrium")
    ax.plot([r["of"] for r in rows], [r["isp_frozen_s_1MPa"] for r in rows], "--", label="frozen at the chamber")
    ax.set_xlabel("O/F (mass)")
    ax.set_ylabel("I_SP (s)")
    ax.set_title("Mg/CO2, 10 bar to 10 mbar, CO2 at 200 K (thesis Fig 20)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "isp_vs_of.png"), dpi=120)

"""Speed of the Python package against the Rust it calls (issue targets: a map lookup costs at
most 2 µs per element above the Rust lookup in a 1e6-element batch; a rocket point from
Python within 10 % of the Rust time). Compare with `cargo bench -p absrp-propmap` (lookups)
and `cargo bench -p absrp-thermo` (rocket point):

    python crates/py/bench/bench.py
"""

import time

import numpy as np

import absrp


def best(f, n):
    t = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        t.append(time.perf_counter() - t0)
    return min(t)


m = absrp.Map.default_grid(12.0, "mean")
rng = np.random.default_rng(1)
n = 1_000_000
pc = np.exp(rng.uniform(np.log(2e4), np.log(1.5e6), n))
pe = pc * np.exp(rng.uniform(np.log(2e-3), np.log(0.5), n))
t = best(lambda: m.isp(pc, pe), 5)
print(f"Map.isp, {n:.0e} elements: {t * 1e3:.1f} ms = {t / n * 1e9:.1f} ns per element")
t1 = best(lambda: m.isp(pc[0], pe[0]), 2000)
print(f"Map.isp, one element: {t1 * 1e6:.2f} us per call")
flux = m.mdot_per_area_choke(pc)
t = best(lambda: m.p_exp(pc, 0.5 * flux), 5)
print(f"Map.p_exp, {n:.0e} elements: {t / n * 1e9:.1f} ns per element")

kw = dict(of=4.0, p_comb=1e6, p_exp=1e3, t_fuel=298.15, t_ox=200.0)
t = best(lambda: absrp.rocket(**kw), 200)
print(f"rocket(of=4, 1 MPa -> 1 kPa): {t * 1e3:.3f} ms per call")

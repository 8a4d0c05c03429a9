"""The Python package against the command-line tools: every call returns the numbers the CLI
prints as JSON or CSV for the same input, vectorised map lookups equal scalar ones, and bad
input raises the CLI's one-line message. Needs the release binaries (cargo build --release
--bins) or ABSRP_BIN_DIR pointing at them."""

import csv
import json
import math
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import absrp

ROOT = Path(__file__).resolve().parents[3]
BIN = Path(os.environ.get("ABSRP_BIN_DIR", ROOT / "target" / "release"))
DATA = ROOT / "data" / "config"


def cli(tool, *args, check=True):
    p = subprocess.run([str(BIN / tool), *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"{tool} {args}: {p.stderr}")
    return p


def same(a, b, path="$"):
    """Equal JSON-like trees; floats to the bit (both sides run the same code)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), f"{path}: keys {set(a) ^ set(b)}"
        for k in a:
            same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{path}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        if a is None or b is None:
            assert a is b, f"{path}: {a} != {b}"
        else:
            assert float(a) == float(b) or (math.isnan(a) and math.isnan(b)), f"{path}: {a} != {b}"
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


def test_the_documented_call_and_both_accessors():
    r = absrp.rocket(of=4.0, p_comb=1e6, p_exp=1e3, t_fuel=298.15, t_ox=200.0)
    assert r["isp_s"] == r.isp_s
    assert 150.0 < r.isp_s < 400.0
    assert r.chamber.t_k == r["chamber"]["t_k"]


@pytest.mark.parametrize(
    "kw",
    [
        dict(of=4.0, p_comb=1e6, p_exp=1e3),
        dict(of=12.0, p_comb=2e5, p_exp=500.0, model="cv", oxidizer="mars"),
        dict(of=8.0, p_comb=1e6, p_exp=2e4, frozen=True, t_fuel=900.0, t_ox=600.0),
    ],
)
def test_rocket_equals_the_cli_json(kw):
    args = ["point", "--json", "--of", kw["of"], "--p-comb", kw["p_comb"], "--p-exp", kw["p_exp"]]
    for k, flag in [("t_fuel", "--t-fuel"), ("t_ox", "--t-ox"), ("model", "--model"), ("oxidizer", "--oxidizer")]:
        if k in kw:
            args += [flag, kw[k]]
    if kw.get("frozen"):
        args.append("--frozen")
    want = json.loads(cli("absrp-map", *args).stdout)
    same(dict(absrp.rocket(**kw)), want)


def test_rocket_by_area_ratio_equals_the_cli_json():
    want = json.loads(
        cli("absrp-map", "point", "--json", "--of", 4.0, "--p-comb", 1e6, "--area-ratio", 20.0).stdout
    )
    got = absrp.rocket(of=4.0, p_comb=1e6, area_ratio=20.0)
    same(dict(got), want)
    assert abs(got.exit.area_ratio - 20.0) < 1e-9
    # solved back by pressure, the exit has that area ratio
    by_p = absrp.rocket(of=4.0, p_comb=1e6, p_exp=got.exit.p_pa)
    assert abs(by_p.exit.area_ratio - 20.0) < 1e-7 * 20.0
    assert abs(by_p.isp_s - got.isp_s) < 1e-9 * got.isp_s


def test_rocket_vectorised_broadcasts_and_equals_the_points():
    of = np.array([2.0, 4.0, 8.0])[:, None]
    pc = np.array([2e5, 1e6])[None, :]
    t = absrp.rocket(of, pc, p_exp=1e3, oxidizer="mars")
    assert t.isp_s.shape == (3, 2) and t.supersonic.dtype == bool
    for i in range(3):
        for j in range(2):
            one = absrp.rocket(float(of[i, 0]), float(pc[0, j]), p_exp=1e3, oxidizer="mars")
            assert t.isp_s[i, j] == one.isp_s
            assert t.t_chamber_k[i, j] == one.chamber.t_k
            assert t.area_ratio[i, j] == one.exit.area_ratio
    # by area ratio: a sweep of nozzles on one chamber, I_SP rising with the expansion
    eps = absrp.rocket(4.0, 1e6, area_ratio=np.array([1.0, 5.0, 20.0, 80.0]))
    assert np.all(np.diff(eps.isp_s) > 0) and np.all(np.diff(eps.p_exit_pa) < 0)
    assert abs(eps.p_exit_pa[0] - eps.p_throat_pa[0]) < 1e-9 * eps.p_throat_pa[0]
    assert np.allclose(eps.area_ratio, [1.0, 5.0, 20.0, 80.0], rtol=0, atol=1e-12)


def test_rocket_vectorised_bad_points_raise_naming_the_index():
    with pytest.raises(absrp.AbsrpError, match=r"rocket point 1: invalid --of = -1"):
        absrp.rocket(np.array([4.0, -1.0]), 1e6, p_exp=1e3)
    with pytest.raises(absrp.AbsrpError, match=r"rocket point 2: invalid area_ratio = NaN"):
        absrp.rocket(4.0, 1e6, area_ratio=[2.0, 3.0, float("nan")])
    with pytest.raises(absrp.AbsrpError, match="area ratio must be in"):
        absrp.rocket(4.0, 1e6, area_ratio=0.5)
    with pytest.raises(absrp.AbsrpError, match="give one of p_exp"):
        absrp.rocket(4.0, 1e6)
    with pytest.raises(absrp.AbsrpError, match="give one of p_exp"):
        absrp.rocket(4.0, 1e6, p_exp=1e3, area_ratio=10.0)


def test_equilibrium_hp_and_tp_reproduce_the_rocket_chamber():
    r = absrp.rocket(of=4.0, p_comb=1e6, p_exp=1e3)
    hp = absrp.equilibrium("hp", 4.0, p_pa=1e6)
    assert abs(hp.t_k - r.chamber.t_k) <= 1e-9 * r.chamber.t_k
    tp = absrp.equilibrium("tp", 4.0, t_k=hp.t_k, p_pa=1e6)
    assert abs(tp.props.h_j_kg - hp.props.h_j_kg) <= 1e-6 * abs(hp.props.h_j_kg) + 1e-3
    for name, x in r.chamber.composition.items():
        assert abs(hp.mole_fractions[name] - x) <= 1e-9 + 1e-7 * x, name
    assert abs(sum(hp.mole_fractions.values()) - 1.0) < 1e-4
    uv = absrp.equilibrium("uv", 4.0, v_m3_kg=hp.v_m3_kg)
    assert uv.t_k > 0 and uv.convergence.iterations > 0


@pytest.fixture(scope="module")
def map_file(tmp_path_factory):
    d = tmp_path_factory.mktemp("maps")
    cfg = d / "maps.toml"
    cfg.write_text(
        """
[grid]
p_comb_min_pa = 1e4
p_comb_max_pa = 2e6
n_p_comb = 12
p_exp_ratio_min = 1e-3
n_p_exp = 16
n_mdot = 24
[propellant]
of = [8.0]
models = ["cp"]
[output]
plots = false
"""
    )
    cli("absrp-map", "generate", "--quiet", "--config", cfg, "--out", d / "out")
    (f,) = list((d / "out").glob("*.map"))
    return f


def test_map_header_equals_inspect_and_vector_lookups_equal_scalar_ones(map_file):
    m = absrp.Map.open(map_file)
    same(dict(m.header), json.loads(cli("absrp-map", "inspect", "--json", map_file).stdout))
    assert m.of == 8.0
    ax = m.axes()
    assert ax["p_comb_pa"].shape == (12,) and ax["p_comb_pa"][0] == pytest.approx(1e4)
    tables = m.tables()
    assert "isp_s" in tables and tables["isp_s"].shape == (12, 16)
    rng = np.random.default_rng(1)
    pc = np.exp(rng.uniform(np.log(2e4), np.log(1.5e6), 500))
    pe = pc * np.exp(rng.uniform(np.log(2e-3), np.log(0.5), 500))
    v = m.isp(pc, pe)
    assert v.shape == (500,)
    assert all(v[i] == m.isp(pc[i], pe[i]) for i in range(0, 500, 7))
    grid = m.isp(pc.reshape(20, 25), pe.reshape(20, 25))
    assert grid.shape == (20, 25) and np.array_equal(grid.ravel(), v)
    flux = m.mdot_per_area_choke(pc)
    assert np.all(flux > 0)
    back = m.p_exp(pc, 0.5 * flux)
    assert np.all(back < pc)
    # outside the map: an error naming the element, or clamped on request
    with pytest.raises(absrp.AbsrpError, match="element 1"):
        m.isp([1e5, 1e9], [1e3, 1e3])
    assert np.isfinite(m.isp([1e5, 1e9], [1e3, 1e3], clamp=True)).all()


def test_fly_equals_the_cli_summary_and_csv(tmp_path):
    cfg = DATA / "fly_rocket_only.toml"
    out = tmp_path / "fly"
    cli("absrp-sweep", "fly", "--config", cfg, "--out", out)
    want = json.loads((out / "rocket_only_blunt_table10_summary.json").read_text())
    f = absrp.fly(cfg)
    got = dict(f.summary)
    want.pop("files"), got.pop("files")
    same(got, want)
    rows = list(csv.DictReader((out / "rocket_only_blunt_table10.csv").open()))
    assert len(rows) == len(f.samples["t_s"])
    for col in ["t_s", "altitude_m", "speed_m_s", "mass_kg", "thrust_n"]:
        assert np.array_equal(f.samples[col], np.array([float(r[col]) for r in rows])), col
    # the same mission as a dict and as TOML text
    as_dict = tomllib.loads(cfg.read_text())
    same(dict(absrp.fly(as_dict).summary), dict(f.summary))
    same(dict(absrp.fly(cfg.read_text()).summary), dict(f.summary))
    assert f.events[-1].phase_name == f.summary.events[-1].phase_name


SMALL_SWEEP = """
name = "py small"
architectures = ["rocket_only"]
aeroshells = ["blunt"]
[study]
kind = "table10"
[ga]
population = 12
generations = 4
seed = 3
[staging]
altitude_km = { min = 2.0, max = 14.0, n = 4 }
speed_m_s = { min = 400.0, max = 1400.0, n = 4 }
gamma_deg = { min = -30.0, max = 10.0, n = 3 }
"""


def test_sweep_rows_equal_the_cli_summary_csv(tmp_path):
    cfg = tmp_path / "sweep.toml"
    cfg.write_text(SMALL_SWEEP)
    cli("absrp-sweep", "run", "--quiet", "--config", cfg, "--out", tmp_path / "out")
    want = list(csv.DictReader((tmp_path / "out" / "summary.csv").open()))
    got = absrp.sweep(SMALL_SWEEP, threads=1)
    assert len(got) == len(want) == 1
    for k, v in want[0].items():
        g = got[0][k]
        if isinstance(g, bool):
            assert str(g).lower() == v, k
        elif isinstance(g, (int, float)) or g is None:
            fv = float(v) if v not in ("", "NaN") else math.nan
            gv = math.nan if g is None else float(g)
            assert gv == fv or (math.isnan(gv) and math.isnan(fv)), f"{k}: {g} vs {v}"
        else:
            assert str(g) == v, k


def test_land_equals_the_cli_json():
    cfg = DATA / "land_example.toml"
    want = json.loads(cli("absrp-sweep", "land", "--json", "--config", cfg, check=False).stdout)
    same(dict(absrp.land(cfg)), want)


@pytest.mark.parametrize(
    "call, cli_args",
    [
        (lambda: absrp.rocket(of=-1.0, p_comb=1e6, p_exp=1e3), ["absrp-map", "point", "--of", "-1", "--p-comb", "1e6", "--p-exp", "1e3"]),
        (lambda: absrp.rocket(of=4.0, p_comb=1e6, p_exp=2e6), ["absrp-map", "point", "--of", "4", "--p-comb", "1e6", "--p-exp", "2e6"]),
    ],
)
def test_bad_input_raises_the_cli_message(call, cli_args):
    p = cli(*cli_args, check=False)
    assert p.returncode == 2
    with pytest.raises(absrp.AbsrpError) as e:
        call()
    assert p.stderr.strip() == f"error: {e.value}"


def test_bad_configs_and_files_raise_one_line(tmp_path):
    with pytest.raises(absrp.AbsrpError, match="model"):
        absrp.rocket(of=4.0, p_comb=1e6, p_exp=1e3, model="cq")
    with pytest.raises(absrp.AbsrpError, match="expected a dict"):
        absrp.fly(42)
    bad = tomllib.loads((DATA / "fly_rocket_only.toml").read_text())
    bad["vehicle"]["mass_kg"] = -5.0
    with pytest.raises(absrp.AbsrpError, match="mass_kg") as e:
        absrp.fly(bad)
    assert "\n" not in str(e.value)
    junk = tmp_path / "junk.map"
    junk.write_bytes(b"not a map at all")
    with pytest.raises(absrp.AbsrpError):
        absrp.Map.open(junk)
    with pytest.raises(absrp.AbsrpError, match="needs p_pa"):
        absrp.equilibrium("tp", 4.0, t_k=3000.0)
    # missing files raise Python's own FileNotFoundError, naming the argument and the file
    missing = tmp_path / "nowhere.toml"
    for call, arg in [
        (lambda: absrp.fly(missing), "config"),
        (lambda: absrp.fly(DATA / "fly_rocket_only.toml", map=tmp_path / "no.map"), "map"),
        (lambda: absrp.Map.open(tmp_path / "no.map"), "path"),
    ]:
        with pytest.raises(FileNotFoundError, match=arg) as e:
            call()
        assert e.value.filename and "no" in e.value.filename
    # NaN and infinite arguments raise with the Python argument's name
    for name in ["of", "p_comb", "p_exp", "t_fuel", "t_ox"]:
        kw = dict(of=4.0, p_comb=1e6, p_exp=1e3)
        kw[name] = float("nan")
        with pytest.raises(absrp.AbsrpError, match=f"invalid {name} = NaN"):
            absrp.rocket(**kw)
    with pytest.raises(absrp.AbsrpError, match="invalid p_comb = inf"):
        absrp.rocket(of=4.0, p_comb=float("inf"), p_exp=1e3)
    for t in [float("nan"), -1e-6, 1.0]:
        with pytest.raises(absrp.AbsrpError, match="threshold"):
            absrp.equilibrium("tp", 4.0, t_k=3000.0, p_pa=1e6, threshold=t)
    # a config that contains itself, or is nested 100k deep, used to overflow the stack
    loop = {"vehicle": {}}
    loop["vehicle"]["self"] = loop
    with pytest.raises(absrp.AbsrpError, match="nested deeper than"):
        absrp.fly(loop)
    deep = {}
    d = deep
    for _ in range(100_000):
        d["x"] = {}
        d = d["x"]
    with pytest.raises(absrp.AbsrpError, match="nested deeper than") as e:
        absrp.fly(deep)
    assert len(str(e.value)) < 1000


def test_the_example_reproduces_its_thesis_figure(tmp_path):
    ex = ROOT / "crates" / "py" / "examples" / "isp_vs_of.py"
    p = subprocess.run([sys.executable, str(ex), "--out", str(tmp_path)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    rows = list(csv.DictReader((tmp_path / "isp_vs_of.csv").open()))
    assert len(rows) > 10
    # the figure's claim: I_SP peaks at a fuel-rich O/F and falls toward lean mixtures
    isp = [float(r["isp_s_1MPa"]) for r in rows]
    of = [float(r["of"]) for r in rows]
    best = of[isp.index(max(isp))]
    assert 1.0 <= best <= 6.0, best
    assert isp[-1] < 0.8 * max(isp)
    if (tmp_path / "isp_vs_of.png").exists():
        assert (tmp_path / "isp_vs_of.png").stat().st_size > 1000
    # the notebook in docs/ is generated from this script and is up to date
    nb = ROOT / "docs" / "python_isp_vs_of.ipynb"
    gen = ROOT / "crates" / "py" / "examples" / "make_notebook.py"
    q = subprocess.run([sys.executable, str(gen), "--check", str(ex), str(nb)], capture_output=True, text=True)
    assert q.returncode == 0, q.stdout + q.stderr


def test_long_calls_release_the_gil_and_pandas_gets_a_frame():
    import threading

    ticks = 0
    done = threading.Event()
    out = {}

    def work():
        out["f"] = absrp.fly(DATA / "fly_rocket_only.toml")
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        ticks += 1
        done.wait(0.001)
    t.join()
    # the main thread kept running while the flight ran in Rust
    assert ticks > 20, ticks
    pd = pytest.importorskip("pandas")
    df = out["f"].to_pandas()
    assert isinstance(df, pd.DataFrame) and len(df) == len(out["f"].samples["t_s"])
    assert {"t_s", "altitude_m", "mach", "thrust_n"} <= set(df.columns)


def test_subsystem_models_equal_the_cli_json():
    want = json.loads(
        cli("absrp-sweep", "subsystems", "compressor", "--mdot-kg-s", "300", "--t-in-k", "800",
            "--pressure-ratio", "400", "--json").stdout
    )
    same(dict(absrp.compressor_power(300.0, 800.0, 400.0)), want)
    want = json.loads(
        cli("absrp-sweep", "subsystems", "tank", "--mass-kg", "24000", "--json").stdout
    )
    t = absrp.oxidizer_tank(24000.0)
    same(dict(t), want)
    assert 20.0 < t.tank.volume_m3 < 30.0
    with pytest.raises(absrp.AbsrpError, match="pressure_pa"):
        absrp.oxidizer_tank(1000.0, state="gas")
    with pytest.raises(absrp.AbsrpError, match="polytropic_efficiency"):
        absrp.compressor_power(1.0, 300.0, 2.0, efficiency=-1.0)


def manifest_files(d):
    """A set's files by path → SHA-256, from its manifest."""
    m = json.loads((Path(d) / "manifest.json").read_text())
    return {f["path"]: f["sha256"] for f in m["files"]}


def test_monte_carlo_writes_the_cli_set_and_returns_its_runs(tmp_path):
    cfg = DATA / "mc_rocket_only.toml"
    cli("absrp-sweep", "mc", "--config", cfg, "--runs", "4", "--seed", "5", "--quiet",
        "--out", tmp_path / "cli")
    mc = absrp.monte_carlo(cfg, tmp_path / "py", runs=4, seed=5, threads=2)
    assert mc.kind == "set" and mc.seed == 5
    # the same job through the library writes the same bytes as the command
    assert manifest_files(tmp_path / "py") == manifest_files(tmp_path / "cli")
    rows = list(csv.DictReader((tmp_path / "cli" / "runs.csv").open()))
    assert list(mc.runs["run"]) == [int(r["run"]) for r in rows]
    for col in ["propellant_kg", "touchdown_speed_m_s", "density_scale"]:
        assert np.array_equal(mc.runs[col], np.array([float(r[col]) for r in rows])), col
    assert list(mc.runs["landed"]) == [r["landed"] == "true" for r in rows]
    assert mc.summary.landed == int(np.sum(mc.runs["landed"]))
    assert mc.landed_fraction() == mc.summary.landed / 4
    assert mc.nominal.landed
    # resume: the verified set is there, nothing runs, nothing changes
    again = absrp.monte_carlo(cfg, tmp_path / "py", runs=4, seed=5, resume=True)
    assert again.kind == "resumed" and manifest_files(tmp_path / "py") == manifest_files(tmp_path / "cli")
    # one shard of the same job: its runs are the set's
    s = absrp.monte_carlo(cfg, tmp_path / "s2", runs=4, seed=5, shard="2/2")
    assert s.kind == "shard" and list(s.runs["run"]) == [1, 3]
    assert np.array_equal(s.runs["propellant_kg"], mc.runs["propellant_kg"][[1, 3]])
    with pytest.raises(absrp.AbsrpError, match="--shard"):
        absrp.monte_carlo(cfg, tmp_path / "bad", runs=4, shard="3/2")


TINY_EXPLORE = """name = "py explore"
inlet_area_m2 = 22.0
folds = 2
seed = 7
[levels]
of = [4.0, 12.0]
expansion_ratio = [5.0, 20.0]
exit_area_m2 = [10.0]
pressure_ratio = [5.0, 40.0]
altitude_km = [4.0, 14.0]
speed_m_s = [500.0, 1100.0]
"""


def test_explore_and_map_generation_write_the_cli_sets(tmp_path, monkeypatch):
    cfg = tmp_path / "explore.toml"
    cfg.write_text(TINY_EXPLORE)
    cli("absrp-sweep", "explore", "--config", cfg, "--quiet", "--out", tmp_path / "cli")
    e = absrp.explore(tmp_path / "py", config=cfg)
    assert manifest_files(tmp_path / "py") == manifest_files(tmp_path / "cli")
    assert len(e.points["index"]) == 2 * 2 * 1 * 2 * 2 * 2
    assert "variance" in e.text or "R²" in e.text
    maps = {"grid": {"n_p_comb": 5, "n_p_exp": 5, "n_mdot": 5},
            "propellant": {"of": [4.0], "models": ["cp"]},
            "output": {"dir": "unused", "plots": False}}
    # a map's header records the set directory as given: both write "maps" from their own cwd
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    monkeypatch.chdir(tmp_path / "b")
    m = absrp.generate_maps("maps", config=maps)
    assert m.kind == "set" and len(m.maps) == 1
    assert m.open(0).of == 4.0
    tcfg = tmp_path / "maps.toml"
    tcfg.write_text(tomllib_dumps(maps))
    p = subprocess.run([str(BIN / "absrp-map"), "generate", "--config", str(tcfg), "--quiet",
                        "--out", "maps"], cwd=tmp_path / "a", capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    got, want = manifest_files(tmp_path / "b" / "maps"), manifest_files(tmp_path / "a" / "maps")
    for name in m.maps:
        f = Path(name).name
        assert got[f] == want[f], f
    with pytest.raises(absrp.AbsrpError, match="n_p_comb"):
        absrp.generate_maps(tmp_path / "bad", config={"grid": {"n_p_comb": 1}})


def test_jobs_report_progress_and_raise_the_callbacks_exception(tmp_path):
    maps = {"grid": {"n_p_comb": 5, "n_p_exp": 5, "n_mdot": 5},
            "propellant": {"of": [4.0, 8.0], "models": ["cp"]},
            "output": {"dir": "unused", "plots": False}}
    seen = []
    absrp.generate_maps(tmp_path / "m", config=maps, progress=lambda d, t: seen.append((d, t)))
    totals = {t for _, t in seen}
    assert len(totals) == 1 and seen[0][0] == 0, seen
    total = totals.pop()
    assert total > 0 and max(d for d, _ in seen) == total, seen
    # a callback that raises: the job still ends with a whole set, then the exception surfaces
    def boom(done, total):
        raise ValueError(f"stop at {done}")
    with pytest.raises(ValueError, match="stop at 0"):
        absrp.generate_maps(tmp_path / "m2", config=maps, progress=boom)
    assert (tmp_path / "m2" / "manifest.json").is_file()
    calls = []
    mc = absrp.monte_carlo(DATA / "mc_rocket_only.toml", tmp_path / "mc", runs=2, seed=3,
                           progress=lambda d, t: calls.append((d, t)))
    done, total = max(calls)
    assert mc.kind == "set" and done == total >= 2, calls


def tomllib_dumps(d):
    """A two-level dict of scalars and lists as TOML (enough for a map config)."""
    out = []
    for table, kv in d.items():
        out.append(f"[{table}]")
        for k, v in kv.items():
            out.append(f"{k} = {json.dumps(v)}")
    return "\n".join(out) + "\n"


def test_droplet_and_kinetics_studies_write_the_cli_files(tmp_path):
    cfg = DATA / "droplet_fig26.toml"
    cli("absrp-map", "droplet", "--config", cfg, "--out", tmp_path / "cli")
    r = absrp.droplet(cfg, tmp_path / "py")
    assert r.text and "fig26" in r.text
    name = "fig26_burn_time_200kPa.csv"
    assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    # each study is an output set: the same manifest from Python and the CLI
    assert (tmp_path / "py" / "manifest.json").read_bytes() == \
        (tmp_path / "cli" / "manifest.json").read_bytes()
    burn = (DATA / "kinetics_fig23.toml").read_text()
    burn = burn.replace("temperatures_k = [2029.0, 2250.0, 2500.0, 2750.0, 3000.0]",
                        "temperatures_k = [2500.0]").replace("n = 31", "n = 3")
    bcfg = tmp_path / "burn.toml"
    bcfg.write_text(burn)
    k = absrp.kinetics("burn", bcfg, tmp_path / "k")
    assert (tmp_path / "k" / "kinetics_fig23.csv").is_file() and k.text
    with pytest.raises(absrp.AbsrpError, match="study"):
        absrp.kinetics("melt", bcfg, tmp_path / "k2")

"""absrp: atmospheric-breathing supersonic retropropulsion for Mars EDL, from Python.

Every function runs the same Rust code as the command-line tools (``absrp-map``,
``absrp-sweep``) and returns the numbers they print as JSON; bad input raises
:class:`AbsrpError` with the CLI's one-line message. SI units throughout (Pa, K, kg, m, s).

>>> import absrp
>>> r = absrp.rocket(of=4.0, p_comb=1e6, p_exp=1e3, t_fuel=298.15, t_ox=200.0)
>>> round(r.isp_s)  # doctest: +SKIP
"""

from __future__ import annotations

import os
from typing import Any, Callable, Dict, List, Optional, Union

import numpy as np

from . import _absrp
from ._absrp import AbsrpError, ComputationError

__version__ = _absrp.__version__
__all__ = [
    "AbsrpError",
    "ComputationError",
    "Result",
    "Map",
    "Flight",
    "rocket",
    "equilibrium",
    "fly",
    "sweep",
    "land",
    "compressor_power",
    "oxidizer_tank",
    "JobRun",
    "MonteCarlo",
    "Exploration",
    "MapSet",
    "monte_carlo",
    "explore",
    "generate_maps",
    "droplet",
    "kinetics",
]


class Result(dict):
    """A dict whose keys also read as attributes (``r["isp_s"]`` or ``r.isp_s``); nested
    dicts read as Results too (wrapped when first read, so building one costs nothing)."""

    def __getitem__(self, key: str) -> Any:
        v = dict.__getitem__(self, key)
        w = _wrap(v)
        if w is not v:
            dict.__setitem__(self, key, w)
        return w

    def get(self, key: str, default: Any = None) -> Any:
        return self[key] if key in self else default

    def __getattr__(self, name: str) -> Any:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None

    def __dir__(self):
        return list(self.keys()) + list(super().__dir__())


def _wrap(v: Any) -> Any:
    if type(v) is dict:
        return Result(v)
    if type(v) is list and v and type(v[0]) is dict:
        return [Result(x) if type(x) is dict else x for x in v]
    return v


def rocket(
    of: Any,
    p_comb: Any,
    p_exp: Any = None,
    t_fuel: float = 298.15,
    t_ox: float = 200.0,
    model: str = "cp",
    oxidizer: str = "co2",
    frozen: bool = False,
    fuel_phase: str = "condensed",
    *,
    area_ratio: Any = None,
) -> Result:
    """Mg/CO2 rocket performance.

    of: oxidizer-to-fuel mass ratio; p_comb: chamber pressure (Pa); the exit by ``p_exp``
    (exit pressure, Pa) or by ``area_ratio`` (A_e/A_t ≥ 1 on the supersonic branch, CEA's
    ``supar``: the exit pressure is solved for), exactly one of them; t_fuel, t_ox:
    reactant temperatures (K); model: "cp" or "cv" chamber; oxidizer: "co2" or "mars";
    frozen: frozen instead of shifting expansion; fuel_phase: "condensed" or "gas".

    With scalar ``of``, ``p_comb`` and exit: one point, as ``absrp-map point --json``:
    ``inputs``, ``chamber``, ``throat`` and ``exit`` stations (T, P, ρ, h, s, M, γ_s, a, u,
    Mach, ṁ/A, composition), ``isp_s``, ``isp_eff_s``, ``isp_vac_s``, ``cstar_m_s``, ``cf``.

    With arrays (broadcast together, any shape): every point, computed in parallel, as numpy
    arrays of the broadcast shape: ``isp_s``, ``isp_eff_s``, ``isp_vac_s``, ``cstar_m_s``,
    ``cf``, ``t_chamber_k``, ``t_throat_k``, ``t_exit_k``, ``p_chamber_pa``,
    ``p_throat_pa``, ``p_exit_pa``, ``area_ratio``, ``mach_exit``, ``velocity_exit_m_s``,
    ``mdot_per_area_throat_kg_m2s``, ``gamma_s_chamber``, ``molar_mass_chamber_kg_mol``,
    ``condensed_fraction_chamber``, ``condensed_fraction_exit``, ``supersonic``. A point
    with bad input or no solution raises, naming its flat index.
    """
    if (p_exp is None) == (area_ratio is None):
        raise AbsrpError("give one of p_exp (exit pressure, Pa) and area_ratio (A_e/A_t)")
    options = dict(
        t_fuel=t_fuel, t_ox=t_ox, model=model, oxidizer=oxidizer, frozen=frozen,
        fuel_phase=fuel_phase,
    )
    exit_ = p_exp if area_ratio is None else area_ratio
    if all(np.ndim(x) == 0 for x in (of, p_comb, exit_)):
        return Result(
            _absrp.rocket(
                float(of), float(p_comb), None if p_exp is None else float(p_exp),
                None if area_ratio is None else float(area_ratio), options,
            )
        )
    a, b, c = np.broadcast_arrays(
        np.asarray(of, dtype=np.float64),
        np.asarray(p_comb, dtype=np.float64),
        np.asarray(exit_, dtype=np.float64),
    )
    shape = a.shape
    cols = _absrp.rocket_table(
        _vector(a), _vector(b), _vector(c), area_ratio is not None, options
    )
    return Result({k: v.reshape(shape) for k, v in cols.items()})


def compressor_power(
    mdot_kg_s: float, t_in_k: float, pressure_ratio: float, efficiency: float = 0.90
) -> Result:
    """The ABSRP engine's on-board compressor at one state (docs/SUBSYSTEMS.md): ``shaft_w``
    (real CO2, polytropic efficiency ``efficiency``), ``specific_work_j_kg``, ``t_out_k``, and
    the thesis's ``eq81_w`` (isentropic, γ 1.30) and ``eq82_w`` (isothermal)."""
    return Result(_absrp.compressor_power(mdot_kg_s, t_in_k, pressure_ratio, efficiency))


def oxidizer_tank(
    mass_kg: float,
    state: str = "liquid",
    temperature_k: float = 250.0,
    pressure_pa: Optional[float] = None,
) -> Result:
    """The tank for ``mass_kg`` of stored CO2 (docs/SUBSYSTEMS.md): ``store`` (state,
    temperature, pressure, density) and ``tank`` (volume_m3, meop_pa, mass_kg, diameter_m).
    state: "liquid" (saturated at temperature_k) or "gas" (at pressure_pa, required)."""
    return Result(_absrp.oxidizer_tank(mass_kg, state, temperature_k, pressure_pa))


def equilibrium(
    problem: str,
    of: float,
    *,
    p_pa: Optional[float] = None,
    t_k: Optional[float] = None,
    h_j_kg: Optional[float] = None,
    s_j_kg_k: Optional[float] = None,
    u_j_kg: Optional[float] = None,
    v_m3_kg: Optional[float] = None,
    t_fuel: float = 298.15,
    t_ox: float = 200.0,
    oxidizer: str = "co2",
    fuel_phase: str = "condensed",
    threshold: float = 1e-6,
) -> Result:
    """Chemical equilibrium of Mg + oxidizer at O/F ``of``.

    problem: "tp" (t_k, p_pa), "hp" (p_pa; h_j_kg defaults to the reactants'), "sp"
    (s_j_kg_k, p_pa), "tv" (t_k, v_m3_kg) or "uv" (v_m3_kg; u_j_kg defaults to the
    reactants'). t_fuel, t_ox: reactant temperatures (K); oxidizer: "co2" or "mars";
    fuel_phase: "condensed" or "gas"; threshold: smallest mole fraction listed. Returns t_k,
    p_pa, v_m3_kg, props (h, s, u, ρ, M, cp, γ_s, ...), ``mole_fractions`` (name →
    fraction), convergence (iterations and residuals).
    """
    return Result(
        _absrp.equilibrium(
            problem,
            of,
            dict(
                p_pa=p_pa, t_k=t_k, h_j_kg=h_j_kg, s_j_kg_k=s_j_kg_k, u_j_kg=u_j_kg,
                v_m3_kg=v_m3_kg, t_fuel=t_fuel, t_ox=t_ox, oxidizer=oxidizer,
                fuel_phase=fuel_phase, threshold=threshold,
            ),
        )
    )


def _vector(x: Any) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(x, dtype=np.float64).ravel())


class Map:
    """A propulsion map: ``Map.open(path)`` for a file of ``absrp-map generate``, or
    ``Map.default_grid(of, model="mean")`` for the map sweeps use (from the map cache).

    Lookups take scalars or arrays of any shape (broadcast together) and return arrays of
    that shape; outside the tables they raise unless ``clamp=True``.
    """

    def __init__(self, inner: "_absrp.Map"):
        self._m = inner

    @classmethod
    def open(cls, path: Union[str, os.PathLike]) -> "Map":
        return cls(_absrp.Map.open(os.fspath(path)))

    @classmethod
    def default_grid(cls, of: float, model: str = "mean") -> "Map":
        return cls(_absrp.Map.default_grid(of, model))

    @property
    def header(self) -> Result:
        return Result(self._m.header)

    @property
    def of(self) -> float:
        return self._m.of

    def axes(self) -> Dict[str, np.ndarray]:
        return self._m.axes()

    def tables(self) -> Dict[str, np.ndarray]:
        return self._m.tables()

    def _two(self, f, a, b, clamp):
        a, b = np.broadcast_arrays(np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64))
        return f(_vector(a), _vector(b), clamp).reshape(a.shape)

    def isp(self, p_comb_pa, p_exp_pa, clamp: bool = False) -> np.ndarray:
        """I_SP (s) at combustion pressure P_comb and exit pressure P_exp (Pa)."""
        return self._two(self._m.isp, p_comb_pa, p_exp_pa, clamp)

    def p_exp(self, p_comb_pa, mdot_per_area, clamp: bool = False) -> np.ndarray:
        """Exit pressure (Pa) at P_comb (Pa) and exit mass flux ṁ/A (kg/(m² s))."""
        return self._two(self._m.p_exp, p_comb_pa, mdot_per_area, clamp)

    def mdot_per_area_choke(self, p_comb_pa, clamp: bool = False) -> np.ndarray:
        """Choked throat mass flux (kg/(m² s)) at P_comb (Pa)."""
        a = np.asarray(p_comb_pa, dtype=np.float64)
        return self._m.mdot_per_area_choke(_vector(a), clamp).reshape(a.shape)

    def __repr__(self) -> str:
        return repr(self._m)


class Flight:
    """A flown mission: ``summary`` (as ``<name>_summary.json``), ``events`` (phase ends) and
    ``samples`` (name → numpy array, one entry per logged point)."""

    def __init__(self, data: Dict[str, Any]):
        self.summary = Result(data["summary"])
        self.events = [Result(e) for e in data["events"]]
        self.samples: Dict[str, np.ndarray] = data["samples"]

    def __getitem__(self, column: str) -> np.ndarray:
        return self.samples[column]

    def to_pandas(self):
        """The samples as a pandas DataFrame (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.samples)

    def __repr__(self) -> str:
        n = len(next(iter(self.samples.values()), []))
        return f"absrp.Flight({self.summary.get('name')!r}, {n} samples, landed={self.summary.get('landed')})"


Config = Union[str, os.PathLike, Dict[str, Any]]


def _config(c: Config):
    return os.fspath(c) if isinstance(c, os.PathLike) else c


def fly(config: Config, map: Optional[Union[str, os.PathLike]] = None) -> Flight:
    """Fly a mission (an ``absrp-sweep fly`` config as a dict, a TOML file path or TOML
    text); ``map``: a map file instead of the engine's. Nothing is written."""
    return Flight(_absrp.fly(_config(config), None if map is None else os.fspath(map)))


def sweep(
    config: Config, threads: Optional[int] = None, maps: Optional[Union[str, os.PathLike]] = None
) -> List[Result]:
    """Run a design sweep (an ``absrp-sweep run`` config) and return its ``summary.csv`` rows.
    ``pandas.DataFrame(absrp.sweep(...))`` makes a table of them."""
    rows = _absrp.sweep(_config(config), threads, None if maps is None else os.fspath(maps))
    return [Result(r) for r in rows]


def land(config: Config) -> Result:
    """One fuel-optimal landing-guidance solve (an ``absrp-sweep land`` config), as
    ``absrp-sweep land --json``; ``status`` is "solved" or "infeasible"."""
    return Result(_absrp.land(_config(config)))


class JobRun:
    """What a job wrote into its output directory: ``kind`` ("set": a whole output set,
    "shard": one shard for a later merge, "resumed": ``resume=True`` found this job's
    verified set already there and ran nothing), ``out`` (the directory), ``files`` (the
    published files of a whole set), ``seconds`` (the work), ``text`` (what the command
    prints, where the job has one)."""

    def __init__(self, data: Dict[str, Any]):
        self.kind: str = data.get("kind", "set")
        self.out: str = data["out"]
        self.files: List[str] = list(data.get("files", []))
        self.seconds: float = float(data.get("seconds", 0.0))
        self.text: Optional[str] = data.get("text")

    def __repr__(self) -> str:
        return f"absrp.{type(self).__name__}({self.kind!r}, out={self.out!r}, {len(self.files)} files)"


class MonteCarlo(JobRun):
    """A Monte Carlo set or shard: ``summary`` (as ``mc_summary.json``: landed count, failure
    taxonomy, percentiles, rank correlations; whole sets only), ``nominal`` (the undispersed
    run) and ``runs`` (name → numpy array: each run's drawn inputs and outcome)."""

    def __init__(self, data: Dict[str, Any]):
        super().__init__(data)
        self.name: Optional[str] = data.get("name")
        self.seed: Optional[int] = data.get("seed")
        self.summary: Optional[Result] = _wrap(data["summary"]) if "summary" in data else None
        self.nominal: Optional[Result] = _wrap(data["nominal"]) if "nominal" in data else None
        self.runs: Dict[str, np.ndarray] = data.get("runs", {})

    def landed_fraction(self) -> float:
        """The fraction of the runs here that landed."""
        landed = self.runs.get("landed")
        return float(np.mean(landed)) if landed is not None and len(landed) else float("nan")

    def to_pandas(self):
        """The runs as a pandas DataFrame (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.runs)


class Exploration(JobRun):
    """The §4.3 exploration: ``points`` (name → numpy array, one entry per factorial point) and
    ``text`` (variance shares per factor, response-surface fits)."""

    def __init__(self, data: Dict[str, Any]):
        super().__init__(data)
        self.name: Optional[str] = data.get("name")
        self.points: Dict[str, np.ndarray] = data.get("points", {})

    def to_pandas(self):
        """The points as a pandas DataFrame (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.points)


class MapSet(JobRun):
    """A generated map set: ``maps`` (the map files written), ``text`` (the summary)."""

    def __init__(self, data: Dict[str, Any]):
        super().__init__(data)
        self.maps: List[str] = list(data.get("maps", []))

    def open(self, k: int = 0) -> Map:
        """Map ``k`` of the set."""
        return Map.open(self.maps[k])


def _path(p: Optional[Union[str, os.PathLike]]) -> Optional[str]:
    return None if p is None else os.fspath(p)


def _run(threads, maps, shard, resume, progress) -> Dict[str, Any]:
    """Where and how a job runs, as the extension takes it."""
    return dict(
        threads=threads, maps=_path(maps), shard=shard, resume=bool(resume), progress=progress
    )


def monte_carlo(
    config: Union[str, os.PathLike],
    out: Union[str, os.PathLike],
    runs: Optional[int] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    maps: Optional[Union[str, os.PathLike]] = None,
    shard: Optional[str] = None,
    resume: bool = False,
    progress: Optional[Callable[[int, int], None]] = None,
) -> MonteCarlo:
    """Monte Carlo of one mission (an ``absrp-sweep mc`` config file; its ``mission`` path is
    relative to it), written as the output set ``out`` exactly as ``absrp-sweep mc`` writes
    it. ``runs``/``seed`` override the config's; ``shard``: "I/N" for one shard (``None``: the
    Slurm array task when one is set); ``resume``: do nothing if ``out`` holds this job's
    verified set; ``progress``: called as ``progress(done, total)`` as runs finish (from
    worker threads; an exception it raises is raised once the job has ended)."""
    return MonteCarlo(
        _absrp.monte_carlo(
            os.fspath(config), os.fspath(out), runs, seed,
            _run(threads, maps, shard, resume, progress),
        )
    )


def explore(
    out: Union[str, os.PathLike],
    config: Optional[Union[str, os.PathLike]] = None,
    threads: Optional[int] = None,
    maps: Optional[Union[str, os.PathLike]] = None,
    shard: Optional[str] = None,
    resume: bool = False,
    progress: Optional[Callable[[int, int], None]] = None,
) -> Exploration:
    """The §4.3 propulsion-system exploration (an ``absrp-sweep explore`` config file;
    ``None``: the bundled study) written as the output set ``out``; ``progress`` as for
    :func:`monte_carlo`."""
    return Exploration(
        _absrp.explore(
            os.fspath(out), _path(config), _run(threads, maps, shard, resume, progress)
        )
    )


def generate_maps(
    out: Union[str, os.PathLike],
    config: Optional[Config] = None,
    thermo: Optional[Union[str, os.PathLike]] = None,
    shard: Optional[str] = None,
    resume: bool = False,
    progress: Optional[Callable[[int, int], None]] = None,
) -> MapSet:
    """Generate a propulsion-map set (an ``absrp-map generate`` config as a dict, a TOML path
    or TOML text; ``None``: the default set) into ``out``, as ``absrp-map generate`` does;
    ``progress`` as for :func:`monte_carlo`."""
    return MapSet(
        _absrp.generate_maps(
            os.fspath(out), None if config is None else _config(config), _path(thermo), shard,
            resume, progress,
        )
    )


def droplet(config: Union[str, os.PathLike], out: Union[str, os.PathLike]) -> JobRun:
    """The Mg-particle burn-time study (an ``absrp-map droplet`` config file) into ``out``."""
    return JobRun(_absrp.droplet(os.fspath(config), os.fspath(out)))


def kinetics(study: str, config: Union[str, os.PathLike], out: Union[str, os.PathLike]) -> JobRun:
    """A kinetics study, ``study`` "ignition" or "burn" (``absrp-map kinetics ignition|burn``
    config files), into ``out``."""
    return JobRun(_absrp.kinetics(study, os.fspath(config), os.fspath(out)))

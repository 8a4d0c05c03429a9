import os
from typing import Any, Callable, Dict, List, Optional, Union

import numpy as np
import numpy.typing as npt

__version__: str

class AbsrpError(ValueError):
    """Bad input: the one-line message of the command-line tools."""

class ComputationError(RuntimeError):
    """A computation that failed on valid input."""

class Result(Dict[str, Any]):
    def __getattr__(self, name: str) -> Any: ...

ArrayLike = Union[float, npt.ArrayLike]
Config = Union[str, os.PathLike, Dict[str, Any]]

def rocket(
    of: ArrayLike,
    p_comb: ArrayLike,
    p_exp: Optional[ArrayLike] = ...,
    t_fuel: float = ...,
    t_ox: float = ...,
    model: str = ...,
    oxidizer: str = ...,
    frozen: bool = ...,
    fuel_phase: str = ...,
    *,
    area_ratio: Optional[ArrayLike] = ...,
) -> Result:
    """One point (scalars: a dict of stations and performance) or many (arrays, broadcast:
    numpy columns of the broadcast shape); the exit by ``p_exp`` (Pa) or ``area_ratio``
    (A_e/A_t, CEA's ``supar``)."""
    ...
def equilibrium(
    problem: str,
    of: float,
    *,
    p_pa: Optional[float] = ...,
    t_k: Optional[float] = ...,
    h_j_kg: Optional[float] = ...,
    s_j_kg_k: Optional[float] = ...,
    u_j_kg: Optional[float] = ...,
    v_m3_kg: Optional[float] = ...,
    t_fuel: float = ...,
    t_ox: float = ...,
    oxidizer: str = ...,
    fuel_phase: str = ...,
    threshold: float = ...,
) -> Result: ...

class Map:
    @classmethod
    def open(cls, path: Union[str, os.PathLike]) -> Map: ...
    @classmethod
    def default_grid(cls, of: float, model: str = ...) -> Map: ...
    @property
    def header(self) -> Result: ...
    @property
    def of(self) -> float: ...
    def axes(self) -> Dict[str, np.ndarray]: ...
    def tables(self) -> Dict[str, np.ndarray]: ...
    def isp(self, p_comb_pa: ArrayLike, p_exp_pa: ArrayLike, clamp: bool = ...) -> np.ndarray: ...
    def p_exp(self, p_comb_pa: ArrayLike, mdot_per_area: ArrayLike, clamp: bool = ...) -> np.ndarray: ...
    def mdot_per_area_choke(self, p_comb_pa: ArrayLike, clamp: bool = ...) -> np.ndarray: ...

class Flight:
    summary: Result
    events: List[Result]
    samples: Dict[str, np.ndarray]
    def __getitem__(self, column: str) -> np.ndarray: ...
    def to_pandas(self) -> Any: ...

def fly(config: Config, map: Optional[Union[str, os.PathLike]] = ...) -> Flight: ...
def sweep(
    config: Config, threads: Optional[int] = ..., maps: Optional[Union[str, os.PathLike]] = ...
) -> List[Result]: ...
def land(config: Config) -> Result: ...
def compressor_power(
    mdot_kg_s: float, t_in_k: float, pressure_ratio: float, efficiency: float = ...
) -> Result: ...
def oxidizer_tank(
    mass_kg: float,
    state: str = ...,
    temperature_k: float = ...,
    pressure_pa: Optional[float] = ...,
) -> Result: ...

class JobRun:
    kind: str
    out: str
    files: List[str]
    seconds: float
    text: Optional[str]

class MonteCarlo(JobRun):
    name: Optional[str]
    seed: Optional[int]
    summary: Optional[Result]
    nominal: Optional[Result]
    runs: Dict[str, np.ndarray]
    def landed_fraction(self) -> float: ...
    def to_pandas(self) -> Any: ...

class Exploration(JobRun):
    name: Optional[str]
    points: Dict[str, np.ndarray]
    def to_pandas(self) -> Any: ...

class MapSet(JobRun):
    maps: List[str]
    def open(self, k: int = ...) -> Map: ...

PathLike = Union[str, os.PathLike]

def monte_carlo(
    config: PathLike,
    out: PathLike,
    runs: Optional[int] = ...,
    seed: Optional[int] = ...,
    threads: Optional[int] = ...,
    maps: Optional[PathLike] = ...,
    shard: Optional[str] = ...,
    resume: bool = ...,
    progress: Optional[Callable[[int, int], None]] = ...,
) -> MonteCarlo: ...
def explore(
    out: PathLike,
    config: Optional[PathLike] = ...,
    threads: Optional[int] = ...,
    maps: Optional[PathLike] = ...,
    shard: Optional[str] = ...,
    resume: bool = ...,
    progress: Optional[Callable[[int, int], None]] = ...,
) -> Exploration: ...
def generate_maps(
    out: PathLike,
    config: Optional[Config] = ...,
    thermo: Optional[PathLike] = ...,
    shard: Optional[str] = ...,
    resume: bool = ...,
    progress: Optional[Callable[[int, int], None]] = ...,
) -> MapSet: ...
def droplet(config: PathLike, out: PathLike) -> JobRun: ...
def kinetics(study: str, config: PathLike, out: PathLike) -> JobRun: ...

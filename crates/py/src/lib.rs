//! `absrp._absrp`: the Python extension of the ABSRP toolkit. Every call runs the same code
//! as the command-line tools (rocket points, flights, sweeps and landing solves produce the
//! values the CLI prints as JSON) and raises the CLI's one-line message on bad input.
//! Long calls release the GIL. The `absrp` Python package wraps these in friendlier types.

use absrp_jobs::JobError;
use absrp_propmap::{MapModel, MapSource, OutOfRange, PropMap};
use absrp_thermo::{ChemicalSystem, Constraint, FuelPhase, Oxidizer, Propellant, ThermoDb};
use numpy::{IntoPyArray, PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString};
use std::path::PathBuf;
use std::sync::Arc;

mod jobs;
mod rocket;
use jobs::columns;

pyo3::create_exception!(
    _absrp,
    AbsrpError,
    PyValueError,
    "Bad input: the same one-line message the command-line tools print."
);
pyo3::create_exception!(
    _absrp,
    ComputationError,
    PyRuntimeError,
    "A computation that failed on valid input (no convergence, no landing)."
);

fn err(e: JobError) -> PyErr {
    if e.is_input() {
        AbsrpError::new_err(e.message)
    } else {
        ComputationError::new_err(e.message)
    }
}

fn bad(msg: String) -> PyErr {
    AbsrpError::new_err(msg)
}

/// `FileNotFoundError` (Python's own, with errno and filename) when `path` is not there, as
/// `open()` raises; `what` names the argument.
fn must_exist(path: &std::path::Path, what: &str) -> PyResult<()> {
    if path.exists() {
        return Ok(());
    }
    Err(pyo3::exceptions::PyFileNotFoundError::new_err((
        2,
        format!("{what}: no such file or directory"),
        path.display().to_string(),
    )))
}

/// A float argument that must be finite (NaN and infinities raise, naming it).
fn finite(name: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(bad(format!(
            "invalid {name} = {v}: expected a finite number"
        )))
    }
}

/// A JSON value as Python objects (objects → dict, arrays → list, null → None).
fn to_py(py: Python<'_>, v: &serde_json::Value) -> PyResult<PyObject> {
    use serde_json::Value as V;
    Ok(match v {
        V::Null => py.None(),
        V::Bool(b) => PyBool::new(py, *b).to_owned().into_any().unbind(),
        V::Number(n) => match (n.as_i64(), n.is_f64()) {
            (Some(i), false) => i.into_pyobject(py)?.into_any().unbind(),
            _ => PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN))
                .into_any()
                .unbind(),
        },
        V::String(s) => PyString::new(py, s).into_any().unbind(),
        V::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(to_py(py, x)?)?;
            }
            l.into_any().unbind()
        }
        V::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_any().unbind()
        }
    })
}

/// Deepest nesting of dicts and lists a config may have (the deepest bundled config has 4):
/// a dict that contains itself, or one nested 100k deep, is refused instead of overflowing
/// the stack.
const MAX_CONFIG_DEPTH: usize = 32;

/// A Python dict/list/str/bool/int/float as a TOML value.
fn to_toml(obj: &Bound<'_, PyAny>, at: &str) -> PyResult<toml::Value> {
    to_toml_at(obj, at, 0)
}

fn to_toml_at(obj: &Bound<'_, PyAny>, at: &str, depth: usize) -> PyResult<toml::Value> {
    if depth > MAX_CONFIG_DEPTH {
        return Err(bad(format!(
            "config{at}: nested deeper than {MAX_CONFIG_DEPTH} levels (a dict or list that \
             contains itself?)"
        )));
    }
    let to_toml = |v: &Bound<'_, PyAny>, sub: &str| to_toml_at(v, sub, depth + 1);
    if let Ok(d) = obj.downcast::<PyDict>() {
        let mut t = toml::map::Map::new();
        for (k, v) in d.iter() {
            let k: String = k
                .extract()
                .map_err(|_| bad(format!("config{at}: keys must be strings")))?;
            let sub = format!("{at}.{k}");
            t.insert(k, to_toml(&v, &sub)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if let Ok(l) = obj.downcast::<PyList>() {
        return l
            .iter()
            .enumerate()
            .map(|(i, v)| to_toml(&v, &format!("{at}[{i}]")))
            .collect::<PyResult<Vec<_>>>()
            .map(toml::Value::Array);
    }
    if let Ok(b) = obj.downcast::<PyBool>() {
        return Ok(toml::Value::Boolean(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(obj.extract()?));
    }
    if let Ok(x) = obj.extract::<f64>() {
        return Ok(toml::Value::Float(x));
    }
    if let Ok(s) = obj.extract::<String>() {
        return Ok(toml::Value::String(s));
    }
    if let Ok(t) = obj.extract::<Vec<PyObject>>() {
        let py = obj.py();
        return t
            .iter()
            .enumerate()
            .map(|(i, v)| to_toml(v.bind(py), &format!("{at}[{i}]")))
            .collect::<PyResult<Vec<_>>>()
            .map(toml::Value::Array);
    }
    Err(bad(format!(
        "config{at}: a {} cannot be written in TOML (use dict, list, str, bool, int, float)",
        obj.get_type().name()?
    )))
}

/// A config given as a dict, a path to a TOML file, or TOML text: (text, name for errors,
/// path when it is a file).
fn config_text(obj: &Bound<'_, PyAny>) -> PyResult<(String, String, Option<PathBuf>)> {
    if obj.downcast::<PyDict>().is_ok() {
        let v = to_toml(obj, "")?;
        let text = toml::to_string(&v).map_err(|e| bad(format!("config: {e}")))?;
        return Ok((text, "config (dict)".into(), None));
    }
    if let Ok(p) = obj.extract::<PathBuf>() {
        let s = p.to_string_lossy().to_string();
        let looks_like_path = !s.contains('\n') && (s.ends_with(".toml") || p.is_file());
        if looks_like_path {
            must_exist(&p, "config")?;
            let text = absrp_jobs::read_text(&p).map_err(err)?;
            return Ok((text, p.display().to_string(), Some(p)));
        }
        return Ok((s, "config (TOML text)".into(), None));
    }
    Err(bad(
        "config: expected a dict, a path to a TOML file, or TOML text".into(),
    ))
}

fn choice<T: Copy>(field: &str, v: &str, options: &[(&str, T)]) -> PyResult<T> {
    options
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case(v))
        .map(|(_, t)| *t)
        .ok_or_else(|| {
            let names: Vec<String> = options.iter().map(|(n, _)| format!("\"{n}\"")).collect();
            bad(format!(
                "invalid {field} = \"{v}\": expected {}",
                names.join(" or ")
            ))
        })
}

/// Chemical equilibrium of Mg + oxidizer at O/F `of`: `problem` "tp" (t_k, p_pa), "hp"
/// (p_pa; h_j_kg defaults to the reactants'), "sp" (s_j_kg_k, p_pa), "tv" (t_k, v_m3_kg) or
/// "uv" (v_m3_kg; u_j_kg defaults to the reactants'). Returns the state with the species mole
/// fractions above `threshold`.
/// The keywords of [`equilibrium`] (the Python wrapper passes every one).
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
struct EquilibriumArgs {
    p_pa: Option<f64>,
    t_k: Option<f64>,
    h_j_kg: Option<f64>,
    s_j_kg_k: Option<f64>,
    u_j_kg: Option<f64>,
    v_m3_kg: Option<f64>,
    t_fuel: f64,
    t_ox: f64,
    oxidizer: String,
    fuel_phase: String,
    threshold: f64,
}

#[pyfunction]
fn equilibrium(
    py: Python<'_>,
    problem: &str,
    of: f64,
    args: EquilibriumArgs,
) -> PyResult<PyObject> {
    let EquilibriumArgs {
        p_pa,
        t_k,
        h_j_kg,
        s_j_kg_k,
        u_j_kg,
        v_m3_kg,
        t_fuel,
        t_ox,
        oxidizer,
        fuel_phase,
        threshold,
    } = args;
    let ox = choice(
        "oxidizer",
        &oxidizer,
        &[("co2", Oxidizer::Co2), ("mars", Oxidizer::Mars)],
    )?;
    let fp = choice(
        "fuel_phase",
        &fuel_phase,
        &[("condensed", FuelPhase::Condensed), ("gas", FuelPhase::Gas)],
    )?;
    let need = |name: &str, v: Option<f64>| {
        v.ok_or_else(|| bad(format!("equilibrium \"{problem}\" needs {name}")))
    };
    // a NaN threshold compares false with every fraction and returned no species at all
    if !(0.0..1.0).contains(&threshold) {
        return Err(bad(format!(
            "invalid threshold = {}: the smallest mole fraction listed must be in [0, 1)",
            absrp_thermo::display_number(threshold)
        )));
    }
    if !(absrp_thermo::OF_MIN..=absrp_thermo::OF_MAX).contains(&of) {
        return Err(bad(format!(
            "invalid of = {}: the oxidizer-to-fuel mass ratio must be in {}..={}",
            absrp_thermo::display_number(of),
            absrp_thermo::OF_MIN,
            absrp_thermo::OF_MAX
        )));
    }
    let db = ThermoDb::embedded();
    let th = |e: absrp_thermo::ThermoError| err(JobError::from(e));
    let prop = Propellant::magnesium(&db, fp, t_fuel, ox, t_ox, of).map_err(th)?;
    let r = prop.reactants(&db).map_err(th)?;
    let c = match problem.to_ascii_lowercase().as_str() {
        "tp" => Constraint::Tp {
            t_k: need("t_k", t_k)?,
            p_pa: need("p_pa", p_pa)?,
        },
        "hp" => Constraint::Hp {
            h_j_kg: h_j_kg.unwrap_or(r.h_j_kg),
            p_pa: need("p_pa", p_pa)?,
        },
        "sp" => Constraint::Sp {
            s_j_kg_k: need("s_j_kg_k", s_j_kg_k)?,
            p_pa: need("p_pa", p_pa)?,
        },
        "tv" => Constraint::Tv {
            t_k: need("t_k", t_k)?,
            v_m3_kg: need("v_m3_kg", v_m3_kg)?,
        },
        "uv" => Constraint::Uv {
            u_j_kg: u_j_kg.unwrap_or(r.u_j_kg()),
            v_m3_kg: need("v_m3_kg", v_m3_kg)?,
        },
        other => {
            return Err(bad(format!(
                "invalid problem = \"{other}\": expected \"tp\", \"hp\", \"sp\", \"tv\" or \"uv\""
            )))
        }
    };
    let elements: Vec<&str> = r.elements.iter().map(String::as_str).collect();
    let (state, fractions) = py
        .allow_threads(|| -> absrp_thermo::Result<_> {
            let sys = ChemicalSystem::new(&db, &elements)?;
            let st = sys.equilibrate(&r.b0_mol_kg, c)?;
            let x = sys.mole_fractions(&st, threshold);
            Ok((st, x))
        })
        .map_err(th)?;
    let mut v =
        serde_json::to_value(&state).map_err(|e| ComputationError::new_err(e.to_string()))?;
    if let Some(m) = v.as_object_mut() {
        m.insert(
            "mole_fractions".into(),
            serde_json::Value::Object(
                fractions
                    .into_iter()
                    .map(|(k, x)| (k, serde_json::json!(x)))
                    .collect(),
            ),
        );
        m.insert(
            "problem".into(),
            serde_json::json!(problem.to_ascii_lowercase()),
        );
        m.insert("of".into(), serde_json::json!(of));
    }
    to_py(py, &v)
}

/// A propulsion map (`absrp-map generate` file, or generated/cached on the default grid).
#[pyclass(frozen, module = "absrp._absrp")]
struct Map {
    m: Arc<PropMap>,
}

fn policy(clamp: bool) -> OutOfRange {
    if clamp {
        OutOfRange::Clamp
    } else {
        OutOfRange::Error
    }
}

#[pymethods]
impl Map {
    /// Open a map file (checksum and header checked).
    #[staticmethod]
    fn open(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        must_exist(&path, "path")?;
        let m = py
            .allow_threads(|| PropMap::open(&path))
            .map_err(|e| err(JobError::from(e)))?;
        Ok(Self { m: Arc::new(m) })
    }

    /// The default-grid map at `of` and `model` ("cp", "cv", "mean"), from the map cache
    /// (generated once, as the sweeps use it).
    #[staticmethod]
    #[pyo3(signature = (of, model="mean"))]
    fn default_grid(py: Python<'_>, of: f64, model: &str) -> PyResult<Self> {
        let model = choice(
            "model",
            model,
            &[
                ("cp", MapModel::Cp),
                ("cv", MapModel::Cv),
                ("mean", MapModel::Mean),
            ],
        )?;
        let m = py
            .allow_threads(|| MapSource::default_cache().map(&ThermoDb::embedded(), of, model))
            .map_err(|e| err(JobError::from(e)))?;
        Ok(Self { m: Arc::new(m) })
    }

    /// The header (O/F, model, P–T relation, thermo hash, generation config, axes, arrays).
    #[getter]
    fn header(&self, py: Python<'_>) -> PyResult<PyObject> {
        let v = serde_json::to_value(&self.m.header)
            .map_err(|e| ComputationError::new_err(e.to_string()))?;
        to_py(py, &v)
    }

    #[getter]
    fn of(&self) -> f64 {
        self.m.of_ratio()
    }

    /// Axis node values: "p_comb_pa" (combustion pressure), "p_exp_ratio" (P_exp / P_ref)
    /// and "mdot_ratio" (u of the inverted table, 0–1).
    fn axes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let h = &self.m.header;
        let d = PyDict::new(py);
        let log = |a: &absrp_propmap::axis::LogAxis| -> Vec<f64> {
            (0..a.n).map(|k| a.value_at(k)).collect()
        };
        d.set_item("p_comb_pa", log(&h.p_comb_axis).into_pyarray(py))?;
        d.set_item("p_exp_ratio", log(&h.p_exp_ratio_axis).into_pyarray(py))?;
        let n = h.mdot_ratio_axis.n;
        let u: Vec<f64> = (0..n).map(|k| k as f64 / (n.max(2) - 1) as f64).collect();
        d.set_item("mdot_ratio", u.into_pyarray(py))?;
        Ok(d)
    }

    /// Every table as a numpy array of its stored shape, by name.
    fn tables<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (desc, t) in self.m.header.arrays.iter().zip(self.m.tables()) {
            let a = t.to_vec().into_pyarray(py);
            let a = a.reshape(desc.shape.clone())?;
            d.set_item(&desc.name, a)?;
        }
        Ok(d)
    }

    /// I_SP (s) at each (P_comb, P_exp) pair (1-D float arrays of one length).
    #[pyo3(signature = (p_comb_pa, p_exp_pa, clamp=false))]
    fn isp<'py>(
        &self,
        py: Python<'py>,
        p_comb_pa: PyReadonlyArray1<'py, f64>,
        p_exp_pa: PyReadonlyArray1<'py, f64>,
        clamp: bool,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let m = self.m.clone();
        let pol = policy(clamp);
        map2(py, p_comb_pa, p_exp_pa, "p_exp_pa", move |a, b| {
            m.isp_with(a, b, pol).map(|l| l.value)
        })
    }

    /// Exit pressure (Pa) at each (P_comb, ṁ/A) pair.
    #[pyo3(signature = (p_comb_pa, mdot_per_area, clamp=false))]
    fn p_exp<'py>(
        &self,
        py: Python<'py>,
        p_comb_pa: PyReadonlyArray1<'py, f64>,
        mdot_per_area: PyReadonlyArray1<'py, f64>,
        clamp: bool,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let m = self.m.clone();
        let pol = policy(clamp);
        map2(
            py,
            p_comb_pa,
            mdot_per_area,
            "mdot_per_area",
            move |a, b| m.p_exp_with(a, b, pol).map(|l| l.value),
        )
    }

    /// Choked mass flux (kg/(m² s)) at each P_comb.
    #[pyo3(signature = (p_comb_pa, clamp=false))]
    fn mdot_per_area_choke<'py>(
        &self,
        py: Python<'py>,
        p_comb_pa: PyReadonlyArray1<'py, f64>,
        clamp: bool,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let m = self.m.clone();
        let pol = policy(clamp);
        let a = p_comb_pa.as_slice()?.to_vec();
        let out = py.allow_threads(|| {
            a.iter()
                .enumerate()
                .map(|(i, &x)| {
                    m.mdot_per_area_choke_with(x, pol)
                        .map(|l| l.value)
                        .map_err(|e| (i, e))
                })
                .collect::<Result<Vec<f64>, _>>()
        });
        lookup_result(py, out)
    }

    fn __repr__(&self) -> String {
        format!(
            "absrp.Map(of={}, model={}, p_comb {:.3e}..{:.3e} Pa)",
            self.m.of_ratio(),
            self.m.model().name(),
            self.m.p_comb_range_pa().0,
            self.m.p_comb_range_pa().1
        )
    }
}

fn lookup_result<'py>(
    py: Python<'py>,
    out: Result<Vec<f64>, (usize, absrp_propmap::PropMapError)>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    match out {
        Ok(v) => Ok(v.into_pyarray(py)),
        Err((i, e)) => Err(bad(format!(
            "element {i}: {e} (pass clamp=True to clamp to the map)"
        ))),
    }
}

fn map2<'py>(
    py: Python<'py>,
    a: PyReadonlyArray1<'py, f64>,
    b: PyReadonlyArray1<'py, f64>,
    b_name: &str,
    f: impl Fn(f64, f64) -> absrp_propmap::error::Result<f64> + Send + Sync,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let a = a.as_slice()?.to_vec();
    let b = b.as_slice()?.to_vec();
    if a.len() != b.len() {
        return Err(bad(format!(
            "p_comb_pa has {} elements but {b_name} has {}",
            a.len(),
            b.len()
        )));
    }
    let out = py.allow_threads(|| {
        a.iter()
            .zip(&b)
            .enumerate()
            .map(|(i, (&x, &y))| f(x, y).map_err(|e| (i, e)))
            .collect::<Result<Vec<f64>, _>>()
    });
    lookup_result(py, out)
}

/// Fly a mission (`absrp-sweep fly` configs: a dict, a TOML path or TOML text); `map`: a map
/// file instead of the engine's. Returns {"summary", "events", "samples"} with the samples as
/// numpy columns; nothing is written.
#[pyfunction]
#[pyo3(signature = (config, map=None))]
fn fly(py: Python<'_>, config: &Bound<'_, PyAny>, map: Option<PathBuf>) -> PyResult<PyObject> {
    let (text, source, _) = config_text(config)?;
    if let Some(m) = &map {
        must_exist(m, "map")?;
    }
    let (cfg, res) = py
        .allow_threads(|| absrp_jobs::fly::fly_mission(&text, &source, map.as_deref()))
        .map_err(err)?;
    let summary = absrp_jobs::fly::summary_value(&cfg, &res, vec![]).map_err(err)?;
    let out = PyDict::new(py);
    out.set_item("summary", to_py(py, &summary)?)?;
    let events = serde_json::to_value(&res.trajectory.events)
        .map_err(|e| ComputationError::new_err(e.to_string()))?;
    out.set_item("events", to_py(py, &events)?)?;
    let rows: Vec<serde_json::Value> = res
        .trajectory
        .samples
        .iter()
        .map(|s| serde_json::to_value(s).unwrap_or_default())
        .collect();
    let cols = columns(py, &rows)?;
    out.set_item("samples", cols)?;
    Ok(out.into_any().unbind())
}

/// Run a design sweep (`absrp-sweep run` configs) and return its `summary.csv` rows as
/// dicts; nothing is written. `maps`: a directory of `absrp-map generate` maps.
#[pyfunction]
#[pyo3(signature = (config, threads=None, maps=None))]
fn sweep(
    py: Python<'_>,
    config: &Bound<'_, PyAny>,
    threads: Option<usize>,
    maps: Option<PathBuf>,
) -> PyResult<PyObject> {
    let (text, source, path) = config_text(config)?;
    if let Some(m) = &maps {
        must_exist(m, "maps")?;
    }
    let res = py
        .allow_threads(|| {
            absrp_jobs::sweep::sweep_text(&text, &source, path.as_deref(), maps.as_deref(), threads)
        })
        .map_err(err)?;
    let rows = absrp_jobs::sweep::summary_rows(&res).map_err(err)?;
    to_py(py, &serde_json::Value::Array(rows))
}

/// One fuel-optimal landing-guidance solve (`absrp-sweep land --json` configs). Returns the
/// solution dict; `status` is "solved" or "infeasible".
#[pyfunction]
fn land(py: Python<'_>, config: &Bound<'_, PyAny>) -> PyResult<PyObject> {
    let (text, source, _) = config_text(config)?;
    let (v, _) = py
        .allow_threads(|| absrp_jobs::land::land_value(&text, &source))
        .map_err(err)?;
    to_py(py, &v)
}

/// A library error as the CLI would map it (input → AbsrpError, numerics → ComputationError).
fn sizing_err(e: absrp_sizing::SizingError) -> PyErr {
    err(JobError::from(e))
}

/// The on-board compressor at one state (the sizing library's subsystem model): shaft power
/// on real CO2 at polytropic efficiency `efficiency`, beside the thesis's Eqs 81 and 82.
#[pyfunction]
#[pyo3(signature = (mdot_kg_s, t_in_k, pressure_ratio, efficiency = 0.90))]
fn compressor_power(
    py: Python<'_>,
    mdot_kg_s: f64,
    t_in_k: f64,
    pressure_ratio: f64,
    efficiency: f64,
) -> PyResult<PyObject> {
    let c =
        absrp_sizing::subsystems::compressor_point(mdot_kg_s, t_in_k, pressure_ratio, efficiency)
            .map_err(sizing_err)?;
    to_py(
        py,
        &serde_json::to_value(c).map_err(|e| bad(e.to_string()))?,
    )
}

/// The tank that stores `mass_kg` of CO2: `state` "liquid" (saturated at `temperature_k`) or
/// "gas" (at `pressure_pa`), the default storage settings otherwise.
#[pyfunction]
#[pyo3(signature = (mass_kg, state = "liquid", temperature_k = 250.0, pressure_pa = None))]
fn oxidizer_tank(
    py: Python<'_>,
    mass_kg: f64,
    state: &str,
    temperature_k: f64,
    pressure_pa: Option<f64>,
) -> PyResult<PyObject> {
    use absrp_sizing::subsystems::storage::{StorageConfig, StoredState};
    let state = choice(
        "state",
        state,
        &[("liquid", StoredState::Liquid), ("gas", StoredState::Gas)],
    )?;
    let cfg = StorageConfig {
        state,
        temperature_k,
        ..StorageConfig::default()
    };
    let t =
        absrp_sizing::subsystems::oxidizer_tank(&cfg, mass_kg, pressure_pa).map_err(sizing_err)?;
    to_py(
        py,
        &serde_json::to_value(t).map_err(|e| bad(e.to_string()))?,
    )
}

#[pymodule]
fn _absrp(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("AbsrpError", m.py().get_type::<AbsrpError>())?;
    m.add("ComputationError", m.py().get_type::<ComputationError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(rocket::rocket, m)?)?;
    m.add_function(wrap_pyfunction!(rocket::rocket_table, m)?)?;
    m.add_function(wrap_pyfunction!(equilibrium, m)?)?;
    m.add_function(wrap_pyfunction!(fly, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(land, m)?)?;
    m.add_function(wrap_pyfunction!(compressor_power, m)?)?;
    m.add_function(wrap_pyfunction!(oxidizer_tank, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::monte_carlo, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::explore, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::generate_maps, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::droplet, m)?)?;
    m.add_function(wrap_pyfunction!(jobs::kinetics, m)?)?;
    m.add_class::<Map>()?;
    Ok(())
}

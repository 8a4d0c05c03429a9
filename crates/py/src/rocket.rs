//! Rocket points from Python: one point as `absrp-map point --json` computes it, or many at
//! once as numpy columns (the same computation per point, in parallel).

use crate::{bad, choice, err, finite, to_py};
use absrp_jobs::point::{FuelPhaseArg, ModelArg, OxidizerArg, PointArgs};
use absrp_thermo::{RocketPerformance, ThermoDb};
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

/// The keywords of a rocket point besides O/F and the pressures (the Python wrapper passes
/// every one).
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub(crate) struct RocketOptions {
    t_fuel: f64,
    t_ox: f64,
    model: String,
    oxidizer: String,
    frozen: bool,
    fuel_phase: String,
}

/// How the exit is given: `p_exp` (Pa) or `area_ratio` (A_e/A_t), exactly one.
fn exit_of(p_exp: Option<f64>, area_ratio: Option<f64>) -> PyResult<(Option<f64>, Option<f64>)> {
    match (p_exp, area_ratio) {
        (Some(p), None) => Ok((Some(finite("p_exp", p)?), None)),
        (None, Some(e)) => Ok((None, Some(finite("area_ratio", e)?))),
        _ => Err(bad(
            "give one of p_exp (exit pressure, Pa) and area_ratio (A_e/A_t)".into(),
        )),
    }
}

/// The point's arguments with the choices checked (messages name the Python arguments).
fn point_args(
    of: f64,
    p_comb: f64,
    (p_exp, area_ratio): (Option<f64>, Option<f64>),
    o: &RocketOptions,
) -> PyResult<PointArgs> {
    Ok(PointArgs {
        of: finite("of", of)?,
        p_comb: finite("p_comb", p_comb)?,
        p_exp,
        area_ratio,
        t_fuel: finite("t_fuel", o.t_fuel)?,
        t_ox: finite("t_ox", o.t_ox)?,
        fuel_phase: choice(
            "fuel_phase",
            &o.fuel_phase,
            &[
                ("condensed", FuelPhaseArg::Condensed),
                ("gas", FuelPhaseArg::Gas),
            ],
        )?,
        oxidizer: choice(
            "oxidizer",
            &o.oxidizer,
            &[("co2", OxidizerArg::Co2), ("mars", OxidizerArg::Mars)],
        )?,
        model: choice(
            "model",
            &o.model,
            &[("cp", ModelArg::Cp), ("cv", ModelArg::Cv)],
        )?,
        frozen: o.frozen,
        thermo: None,
        json: true,
    })
}

/// One rocket point (`absrp-map point --json`): chamber, throat and exit stations, I_SP,
/// I_SP,eff, I_SP,vac, c*, C_F, as a dict. SI units: Pa, K. The exit by `p_exp` (Pa) or by
/// `area_ratio` (A_e/A_t, CEA's `supar`).
#[pyfunction]
#[pyo3(signature = (of, p_comb, p_exp, area_ratio, options))]
pub(crate) fn rocket(
    py: Python<'_>,
    of: f64,
    p_comb: f64,
    p_exp: Option<f64>,
    area_ratio: Option<f64>,
    options: RocketOptions,
) -> PyResult<PyObject> {
    let args = point_args(of, p_comb, exit_of(p_exp, area_ratio)?, &options)?;
    let v = py
        .allow_threads(|| absrp_jobs::point::point_value(&args))
        .map_err(err)?;
    to_py(py, &v)
}

/// One scalar of a point's performance.
type Column = fn(&RocketPerformance) -> f64;

/// The scalar columns of [`rocket_table`], each from one point's performance.
const COLUMNS: [(&str, Column); 19] = [
    ("isp_s", |p| p.isp_s),
    ("isp_eff_s", |p| p.isp_eff_s),
    ("isp_vac_s", |p| p.isp_vac_s),
    ("cstar_m_s", |p| p.cstar_m_s),
    ("cf", |p| p.cf),
    ("t_chamber_k", |p| p.chamber.t_k),
    ("t_throat_k", |p| p.throat.t_k),
    ("t_exit_k", |p| p.exits[0].t_k),
    ("p_chamber_pa", |p| p.chamber.p_pa),
    ("p_throat_pa", |p| p.throat.p_pa),
    ("p_exit_pa", |p| p.exits[0].p_pa),
    ("area_ratio", |p| p.exits[0].area_ratio),
    ("mach_exit", |p| p.exits[0].mach),
    ("velocity_exit_m_s", |p| p.exits[0].velocity_m_s),
    ("mdot_per_area_throat_kg_m2s", |p| {
        p.throat.mdot_per_area_kg_m2s
    }),
    ("gamma_s_chamber", |p| p.chamber.gamma_s),
    ("molar_mass_chamber_kg_mol", |p| p.chamber.molar_mass_kg_mol),
    ("condensed_fraction_chamber", |p| {
        p.chamber.condensed_mass_fraction
    }),
    ("condensed_fraction_exit", |p| {
        p.exits[0].condensed_mass_fraction
    }),
];

/// Many rocket points at once: `of`, `p_comb` and `exit` (exit pressures, Pa, or with
/// `by_area_ratio` A_e/A_t) of equal length, the other inputs shared. Returns a dict of
/// numpy columns (I_SP, c*, temperatures, pressures, area ratio, ...), the points computed
/// in parallel with the GIL released. A point with bad input or no solution raises, naming
/// its index.
#[pyfunction]
#[pyo3(signature = (of, p_comb, exit, by_area_ratio, options))]
pub(crate) fn rocket_table<'py>(
    py: Python<'py>,
    of: PyReadonlyArray1<'py, f64>,
    p_comb: PyReadonlyArray1<'py, f64>,
    exit: PyReadonlyArray1<'py, f64>,
    by_area_ratio: bool,
    options: RocketOptions,
) -> PyResult<Bound<'py, PyDict>> {
    let (of, p_comb, exit) = (of.as_slice()?, p_comb.as_slice()?, exit.as_slice()?);
    if of.len() != p_comb.len() || of.len() != exit.len() {
        return Err(bad(format!(
            "of, p_comb and the exit have {}, {} and {} points: broadcast them to one shape",
            of.len(),
            p_comb.len(),
            exit.len()
        )));
    }
    let args: Vec<PointArgs> = (0..of.len())
        .map(|i| {
            let e = if by_area_ratio {
                (None, Some(exit[i]))
            } else {
                (Some(exit[i]), None)
            };
            exit_of(e.0, e.1)
                .and_then(|x| point_args(of[i], p_comb[i], x, &options))
                .map_err(|e| bad(format!("rocket point {i}: {}", e.value(py))))
        })
        .collect::<PyResult<_>>()?;
    let db = ThermoDb::embedded();
    // every point, then the first failure in index order (the same one on any thread count)
    let perf: Vec<RocketPerformance> = py
        .allow_threads(|| {
            let all: Vec<_> = args
                .par_iter()
                .map(|a| absrp_jobs::point::performance(a, &db))
                .collect();
            all.into_iter()
                .enumerate()
                .map(|(i, r)| {
                    r.map_err(|mut e| {
                        e.message = format!("rocket point {i}: {}", e.message);
                        e
                    })
                })
                .collect::<Result<Vec<_>, _>>()
        })
        .map_err(err)?;
    let d = PyDict::new(py);
    for (name, f) in COLUMNS {
        let v: Vec<f64> = perf.iter().map(f).collect();
        d.set_item(name, v.into_pyarray(py))?;
    }
    let supersonic: Vec<bool> = perf.iter().map(|p| p.supersonic).collect();
    d.set_item("supersonic", supersonic.into_pyarray(py))?;
    Ok(d)
}

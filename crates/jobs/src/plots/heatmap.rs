//! Heat maps on log axes with a Viridis colour bar (thesis Figs 22, 35–37).

use super::{perr, render, FLAGGED_COLOR};
use crate::JobError;
use absrp_propmap::PropMap;
use plotters::prelude::*;
use std::path::Path;

/// A heat map of `values[i][j]` on cells bounded by `x_edges` (log axis) and per-row
/// `y_edges(i)` (log axis), like thesis Figs 35–37.
pub struct Heatmap<'a> {
    pub title: String,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub colorbar_label: String,
    pub x_nodes: Vec<f64>,
    /// y node values of row i (absolute, > 0)
    pub y_nodes: Vec<Vec<f64>>,
    /// `values[i][j]`; NaN cells are left blank
    pub values: Vec<Vec<f64>>,
}

/// Smallest and largest finite value of a grid (±inf when there is none).
fn finite_range(values: &[Vec<f64>]) -> (f64, f64) {
    values
        .iter()
        .flat_map(|r| r.iter().copied())
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        })
}

fn edges(nodes: &[f64]) -> Vec<f64> {
    // geometric mid-points, extended by half a cell at both ends
    let n = nodes.len();
    let mut e = Vec::with_capacity(n + 1);
    e.push(nodes[0] * (nodes[0] / nodes[1]).sqrt());
    for k in 0..n - 1 {
        e.push((nodes[k] * nodes[k + 1]).sqrt());
    }
    e.push(nodes[n - 1] * (nodes[n - 1] / nodes[n - 2]).sqrt());
    e
}

pub fn heatmap(path: &Path, h: &Heatmap) -> Result<(), JobError> {
    super::init_font();
    let xe = edges(&h.x_nodes);
    let ye: Vec<Vec<f64>> = h.y_nodes.iter().map(|r| edges(r)).collect();
    let (ymin, ymax) = ye
        .iter()
        .flat_map(|r| r.iter().copied())
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let (vmin, vmax) = finite_range(&h.values);
    if !(vmin.is_finite() && vmax.is_finite() && ymin < ymax) {
        return Err(JobError::failed(format!(
            "plot {}: no finite data",
            path.display()
        )));
    }
    let span = (vmax - vmin).max(1e-300);
    render!(path, (1000, 720), |root| {
        let (plot, bar) = root.split_horizontally(PLOT_WIDTH);
        let mut chart = ChartBuilder::on(&plot)
            .caption(&h.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(
                (xe[0]..xe[xe.len() - 1]).log_scale(),
                (ymin..ymax).log_scale(),
            )
            .map_err(perr)?;
        chart
            .configure_mesh()
            .x_desc(h.x_label)
            .y_desc(h.y_label)
            .x_label_formatter(&|v| format!("{v:.0e}"))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(perr)?;
        let cells = h.values.iter().enumerate().flat_map(|(i, row)| {
            let (xe, ye) = (&xe, &ye);
            row.iter()
                .enumerate()
                .filter(|(_, v)| v.is_finite())
                .map(move |(j, v)| {
                    let c = ViridisRGB::get_color((v - vmin) / span);
                    Rectangle::new([(xe[i], ye[i][j]), (xe[i + 1], ye[i][j + 1])], c.filled())
                })
        });
        chart.draw_series(cells).map_err(perr)?;
        colorbar(&bar, &h.colorbar_label, vmin, vmax, None)?;
    })
}

/// Width of the plot panel of a 1000 px heat map; the colour bar gets the rest, enough for
/// its tick labels and a vertical label.
const PLOT_WIDTH: u32 = 820;

/// Vertical Viridis colour bar from `vmin` to `vmax` in `area`, labelled along its axis, with
/// an optional swatch for a flagged cell class below it.
fn colorbar<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    label: &str,
    vmin: f64,
    vmax: f64,
    flagged: Option<&str>,
) -> Result<(), JobError>
where
    DB::ErrorType: 'static,
{
    let span = (vmax - vmin).max(1e-300);
    let (w, h) = area.dim_in_pixel();
    let (bar, swatch) = area.split_vertically(h.saturating_sub(90));
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(50)
        .margin_bottom(10)
        .margin_right(w.saturating_sub(130).min(60))
        .y_label_area_size(85)
        .build_cartesian_2d(0.0..1.0, vmin..vmax)
        .map_err(perr)?;
    cb.configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .y_desc(label)
        .y_label_formatter(&|v| {
            let s = format!("{v:.3}");
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        })
        .label_style(("sans-serif", 12))
        .axis_desc_style(("sans-serif", 13))
        .draw()
        .map_err(perr)?;
    let steps = 100;
    cb.draw_series((0..steps).map(|k| {
        let a = vmin + span * k as f64 / steps as f64;
        let b = vmin + span * (k + 1) as f64 / steps as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            ViridisRGB::get_color(k as f64 / steps as f64).filled(),
        )
    }))
    .map_err(perr)?;
    if let Some(name) = flagged {
        let x0 = 85;
        swatch
            .draw(&Rectangle::new(
                [(x0, 10), (x0 + 22, 32)],
                FLAGGED_COLOR.filled(),
            ))
            .map_err(perr)?;
        swatch
            .draw(&Rectangle::new([(x0, 10), (x0 + 22, 32)], BLACK))
            .map_err(perr)?;
        swatch
            .draw(&Text::new(
                name.to_string(),
                (x0 - 70, 42),
                ("sans-serif", 12).into_font().color(&BLACK),
            ))
            .map_err(perr)?;
    }
    Ok(())
}

/// A heat map on a log x axis and a linear y axis (nodes at cell centres), e.g. ignition
/// delay over compression pressure ratio and fuel preheat ratio (thesis Fig 22).
pub struct GridHeatmap<'a> {
    pub title: String,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub colorbar_label: String,
    /// x nodes (> 0, increasing, log axis)
    pub x_nodes: Vec<f64>,
    /// y nodes (increasing, linear axis)
    pub y_nodes: Vec<f64>,
    /// `values[i][j]` at (x_i, y_j); NaN cells are left blank
    pub values: Vec<Vec<f64>>,
    /// fixed colour range; None = the data's range
    pub value_range: Option<(f64, f64)>,
    /// Cells of a class drawn in grey instead of by value (e.g. no ignition), named in a
    /// swatch under the colour bar.
    pub flagged: Option<FlaggedCells>,
}

/// A class of heat-map cells shown apart from the colour scale.
pub struct FlaggedCells {
    pub label: String,
    /// `cells[i][j]` at (x_i, y_j)
    pub cells: Vec<Vec<bool>>,
}

fn linear_edges(nodes: &[f64]) -> Vec<f64> {
    let n = nodes.len();
    let mut e = Vec::with_capacity(n + 1);
    e.push(nodes[0] - 0.5 * (nodes[1] - nodes[0]));
    for k in 0..n - 1 {
        e.push(0.5 * (nodes[k] + nodes[k + 1]));
    }
    e.push(nodes[n - 1] + 0.5 * (nodes[n - 1] - nodes[n - 2]));
    e
}

pub fn grid_heatmap(path: &Path, h: &GridHeatmap) -> Result<(), JobError> {
    super::init_font();
    if h.x_nodes.len() < 2 || h.y_nodes.len() < 2 {
        return Err(JobError::failed(format!(
            "plot {}: a heat map needs at least 2 x 2 nodes",
            path.display()
        )));
    }
    let xe = edges(&h.x_nodes);
    let ye = linear_edges(&h.y_nodes);
    let is_flagged = |i: usize, j: usize| {
        h.flagged
            .as_ref()
            .is_some_and(|f| f.cells.get(i).and_then(|r| r.get(j)) == Some(&true))
    };
    let shown: Vec<Vec<f64>> = h
        .values
        .iter()
        .enumerate()
        .map(|(i, r)| {
            r.iter()
                .enumerate()
                .map(|(j, &v)| if is_flagged(i, j) { f64::NAN } else { v })
                .collect()
        })
        .collect();
    let (vmin, vmax) = h.value_range.unwrap_or_else(|| finite_range(&shown));
    let any_flagged = (0..h.x_nodes.len()).any(|i| (0..h.y_nodes.len()).any(|j| is_flagged(i, j)));
    if !(any_flagged || vmin.is_finite() && vmax.is_finite()) {
        return Err(JobError::failed(format!(
            "plot {}: no finite data",
            path.display()
        )));
    }
    let (vmin, vmax) = if vmin.is_finite() {
        (vmin, vmax)
    } else {
        (0.0, 1.0)
    };
    let vmax = if vmax > vmin { vmax } else { vmin + 1.0 };
    let span = vmax - vmin;
    render!(path, (1000, 720), |root| {
        let (plot, bar) = root.split_horizontally(PLOT_WIDTH);
        let mut chart = ChartBuilder::on(&plot)
            .caption(&h.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(60)
            .build_cartesian_2d(
                (xe[0]..xe[xe.len() - 1]).log_scale(),
                ye[0]..ye[ye.len() - 1],
            )
            .map_err(perr)?;
        chart
            .configure_mesh()
            .x_desc(h.x_label)
            .y_desc(h.y_label)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(perr)?;
        let cells = shown.iter().enumerate().flat_map(|(i, row)| {
            let (xe, ye) = (&xe, &ye);
            row.iter().enumerate().filter_map(move |(j, v)| {
                let c = if is_flagged(i, j) {
                    FLAGGED_COLOR
                } else if v.is_finite() {
                    ViridisRGB::get_color(((v - vmin) / span).clamp(0.0, 1.0))
                } else {
                    return None;
                };
                Some(Rectangle::new(
                    [(xe[i], ye[j]), (xe[i + 1], ye[j + 1])],
                    c.filled(),
                ))
            })
        });
        chart.draw_series(cells).map_err(perr)?;
        colorbar(
            &bar,
            &h.colorbar_label,
            vmin,
            vmax,
            h.flagged.as_ref().map(|f| f.label.as_str()),
        )?;
    })
}

/// The three figures of one map: I_SP and ṁ/A over (P_comb, P_exp) on the supersonic branch
/// (thesis Fig 36) and the inverted P_exp over (P_comb, ṁ/A) (Fig 37).
pub fn map_figures(
    dir: &Path,
    stem: &str,
    m: &PropMap,
) -> Result<Vec<std::path::PathBuf>, JobError> {
    let h = &m.header;
    let (n1, n2, n3) = (h.p_comb_axis.n, h.p_exp_ratio_axis.n, h.mdot_ratio_axis.n);
    let pc: Vec<f64> = (0..n1).map(|i| h.p_comb_axis.value_at(i)).collect();
    let pe_rows: Vec<Vec<f64>> = (0..n1)
        .map(|i| {
            (0..n2)
                .map(|j| m.p_ref_pa[i] * h.p_exp_ratio_axis.value_at(j))
                .collect()
        })
        .collect();
    let tag = format!("O/F {}, {} model", h.of_ratio, h.model.name());
    let mut out = Vec::new();
    let isp: Vec<Vec<f64>> = (0..n1)
        .map(|i| m.isp_s[i * n2..(i + 1) * n2].to_vec())
        .collect();
    let p = dir.join(format!("{stem}_isp.png"));
    heatmap(
        &p,
        &Heatmap {
            title: format!("I_SP, supersonic branch ({tag})"),
            x_label: "combustion pressure P_comb (Pa)",
            y_label: "expansion pressure P_exp (Pa)",
            colorbar_label: "I_SP (s)".into(),
            x_nodes: pc.clone(),
            y_nodes: pe_rows.clone(),
            values: isp,
        },
    )?;
    out.push(p);
    let flux: Vec<Vec<f64>> = (0..n1)
        .map(|i| {
            m.mdot_per_area[i * n2..(i + 1) * n2]
                .iter()
                .map(|v| v.log10())
                .collect()
        })
        .collect();
    let p = dir.join(format!("{stem}_mdot.png"));
    heatmap(
        &p,
        &Heatmap {
            title: format!("exit mass flux, supersonic branch ({tag})"),
            x_label: "combustion pressure P_comb (Pa)",
            y_label: "expansion pressure P_exp (Pa)",
            colorbar_label: "log10 mdot/A (kg/(m^2 s))".into(),
            x_nodes: pc.clone(),
            y_nodes: pe_rows,
            values: flux,
        },
    )?;
    out.push(p);
    // inverted table on absolute ṁ/A: node k of row i sits at φ(u_k) · choke_i
    let flux_rows: Vec<Vec<f64>> = (0..n1)
        .map(|i| {
            (0..n3)
                .map(|k| {
                    let w = h.mdot_ratio_axis.u_at(k) * m.w_max[i];
                    let s = 1.0 - (-w).exp();
                    m.mdot_per_area_choke[i] * (1.0 - s * s)
                })
                .rev()
                .collect()
        })
        .collect();
    let pexp: Vec<Vec<f64>> = (0..n1)
        .map(|i| {
            m.p_exp_inv_pa[i * n3..(i + 1) * n3]
                .iter()
                .rev()
                .map(|v| v.log10())
                .collect()
        })
        .collect();
    let p = dir.join(format!("{stem}_pexp.png"));
    heatmap(
        &p,
        &Heatmap {
            title: format!("expansion pressure map ({tag})"),
            x_label: "combustion pressure P_comb (Pa)",
            y_label: "exit mass flux mdot/A (kg/(m^2 s))",
            colorbar_label: "log10 P_exp (Pa)".into(),
            x_nodes: pc,
            y_nodes: flux_rows,
            values: pexp,
        },
    )?;
    out.push(p);
    Ok(out)
}

//! PNG plots with plotters' bitmap backend and the bundled DejaVu Sans font.

use crate::CliError;
use absrp_propmap::PropMap;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();

/// Register the bundled font once per process (plotters' ab_glyph backend has no system fonts).
pub fn init_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../../data/fonts/DejaVuSans.ttf");
        // the font is embedded and valid; a failure here would only mean it was registered
        let _ = register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

fn perr(e: impl std::fmt::Display) -> CliError {
    CliError::failed(format!("plot: {e}"))
}

/// A PNG drawn under a temporary name in its directory and renamed into place by
/// [`TempPng::commit`] (removed when dropped uncommitted): a plot is whole or absent.
struct TempPng {
    tmp: std::path::PathBuf,
    dest: std::path::PathBuf,
    done: bool,
}

impl TempPng {
    fn new(dest: &Path) -> Self {
        let name = dest
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        Self {
            // ends in .png: plotters picks the encoder by extension
            tmp: dest.with_file_name(format!(
                ".{name}{}{}.png",
                crate::TEMP_MARK,
                std::process::id()
            )),
            dest: dest.to_path_buf(),
            done: false,
        }
    }
    fn path(&self) -> std::path::PathBuf {
        self.tmp.clone()
    }
    fn commit(mut self) -> Result<(), CliError> {
        std::fs::rename(&self.tmp, &self.dest)
            .map_err(|e| CliError::failed(format!("cannot write {}: {e}", self.dest.display())))?;
        self.done = true;
        Ok(())
    }
}

impl Drop for TempPng {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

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
    /// values[i][j]; NaN cells are left blank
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

pub fn heatmap(path: &Path, h: &Heatmap) -> Result<(), CliError> {
    init_font();
    let png = TempPng::new(path);
    let png_path = png.path();
    let root = BitMapBackend::new(&png_path, (960, 720)).into_drawing_area();
    root.fill(&WHITE).map_err(perr)?;
    let (plot, bar) = root.split_horizontally(820);
    let xe = edges(&h.x_nodes);
    let ye: Vec<Vec<f64>> = h.y_nodes.iter().map(|r| edges(r)).collect();
    let (ymin, ymax) = ye
        .iter()
        .flat_map(|r| r.iter().copied())
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let (vmin, vmax) = finite_range(&h.values);
    if !(vmin.is_finite() && vmax.is_finite() && ymin < ymax) {
        return Err(CliError::failed(format!(
            "plot {}: no finite data",
            path.display()
        )));
    }
    let span = (vmax - vmin).max(1e-300);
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
    colorbar(&bar, &h.colorbar_label, vmin, vmax)?;
    root.present().map_err(perr)?;
    drop(root);
    png.commit()
}

/// Vertical Viridis colour bar from `vmin` to `vmax` in `area`.
fn colorbar<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    label: &str,
    vmin: f64,
    vmax: f64,
) -> Result<(), CliError>
where
    DB::ErrorType: 'static,
{
    let span = (vmax - vmin).max(1e-300);
    let mut cb = ChartBuilder::on(area)
        .margin_top(50)
        .margin_bottom(62)
        .margin_right(10)
        .y_label_area_size(60)
        .caption(label, ("sans-serif", 13))
        .build_cartesian_2d(0.0..1.0, vmin..vmax)
        .map_err(perr)?;
    cb.configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .y_label_formatter(&|v| {
            let s = format!("{v:.3}");
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        })
        .label_style(("sans-serif", 12))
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
    /// values[i][j] at (x_i, y_j); NaN cells are left blank
    pub values: Vec<Vec<f64>>,
    /// fixed colour range; None = the data's range
    pub value_range: Option<(f64, f64)>,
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

pub fn grid_heatmap(path: &Path, h: &GridHeatmap) -> Result<(), CliError> {
    init_font();
    if h.x_nodes.len() < 2 || h.y_nodes.len() < 2 {
        return Err(CliError::failed(format!(
            "plot {}: a heat map needs at least 2 x 2 nodes",
            path.display()
        )));
    }
    let png = TempPng::new(path);
    let png_path = png.path();
    let root = BitMapBackend::new(&png_path, (960, 720)).into_drawing_area();
    root.fill(&WHITE).map_err(perr)?;
    let (plot, bar) = root.split_horizontally(820);
    let xe = edges(&h.x_nodes);
    let ye = linear_edges(&h.y_nodes);
    let (vmin, vmax) = h.value_range.unwrap_or_else(|| finite_range(&h.values));
    if !(vmin.is_finite() && vmax.is_finite()) {
        return Err(CliError::failed(format!(
            "plot {}: no finite data",
            path.display()
        )));
    }
    let vmax = if vmax > vmin { vmax } else { vmin + 1.0 };
    let span = vmax - vmin;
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
    let cells = h.values.iter().enumerate().flat_map(|(i, row)| {
        let (xe, ye) = (&xe, &ye);
        row.iter()
            .enumerate()
            .filter(|(_, v)| v.is_finite())
            .map(move |(j, v)| {
                let c = ViridisRGB::get_color(((v - vmin) / span).clamp(0.0, 1.0));
                Rectangle::new([(xe[i], ye[j]), (xe[i + 1], ye[j + 1])], c.filled())
            })
    });
    chart.draw_series(cells).map_err(perr)?;
    colorbar(&bar, &h.colorbar_label, vmin, vmax)?;
    root.present().map_err(perr)?;
    drop(root);
    png.commit()
}

/// Tick label of a log axis: plain numbers between 0.01 and 1e5, powers of ten elsewhere.
fn log_label(v: f64) -> String {
    if (0.01..1e5).contains(&v) {
        let t = format!("{v:.3}");
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.0e}")
    }
}

/// Lines on log-log axes (non-positive points dropped), e.g. burning time against pressure
/// (thesis Fig 23).
pub fn log_log_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(&str, Vec<(f64, f64)>)],
) -> Result<(), CliError> {
    log_x_lines(path, title, x_label, y_label, series, true)
}

/// Lines on a log x axis and a linear y axis, e.g. temperature against time.
pub fn log_x_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(&str, Vec<(f64, f64)>)],
) -> Result<(), CliError> {
    log_x_lines(path, title, x_label, y_label, series, false)
}

fn log_x_lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(&str, Vec<(f64, f64)>)],
    y_log: bool,
) -> Result<(), CliError> {
    init_font();
    let ok =
        |(x, y): &(f64, f64)| x.is_finite() && y.is_finite() && *x > 0.0 && (*y > 0.0 || !y_log);
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in series
        .iter()
        .flat_map(|(_, v)| v.iter().copied())
        .filter(ok)
    {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return Err(CliError::failed(format!(
            "plot {}: no plottable data",
            path.display()
        )));
    }
    if !(x0 < x1) {
        x1 = x0 * 10.0;
    }
    let (y0, y1) = match (y_log, y0 < y1) {
        (true, true) => (y0 / 1.5, y1 * 1.5),
        (true, false) => (y0 / 10.0, y0 * 10.0),
        (false, true) => (y0 - 0.05 * (y1 - y0), y1 + 0.05 * (y1 - y0)),
        (false, false) => (y0 - 1.0, y0 + 1.0),
    };
    let png = TempPng::new(path);
    let png_path = png.path();
    let root = BitMapBackend::new(&png_path, (960, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(perr)?;
    let colors = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
    // the two y axes are different coordinate types: one body, instantiated twice
    macro_rules! draw {
        ($y_range:expr) => {{
            let mut chart = ChartBuilder::on(&root)
                .caption(title, ("sans-serif", 20))
                .margin(12)
                .x_label_area_size(45)
                .y_label_area_size(70)
                .build_cartesian_2d((x0..x1).log_scale(), $y_range)
                .map_err(perr)?;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .x_label_formatter(&|v| log_label(*v))
                .y_label_formatter(&|v| log_label(*v))
                .label_style(("sans-serif", 14))
                .draw()
                .map_err(perr)?;
            for (k, (name, v)) in series.iter().enumerate() {
                let c = colors[k % colors.len()];
                let pts: Vec<(f64, f64)> = v.iter().copied().filter(ok).collect();
                chart
                    .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                    .map_err(perr)?
                    .label(*name)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()
                .map_err(perr)?;
        }};
    }
    if y_log {
        draw!((y0..y1).log_scale());
    } else {
        draw!(y0..y1);
    }
    root.present().map_err(perr)?;
    drop(root);
    png.commit()
}

/// The three figures of one map: I_SP and ṁ/A over (P_comb, P_exp) on the supersonic branch
/// (thesis Fig 36) and the inverted P_exp over (P_comb, ṁ/A) (Fig 37).
pub fn map_figures(
    dir: &Path,
    stem: &str,
    m: &PropMap,
) -> Result<Vec<std::path::PathBuf>, CliError> {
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

/// Line plot of named (x, y) series.
pub fn line_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(&str, Vec<(f64, f64)>)],
) -> Result<(), CliError> {
    init_font();
    let pts = series
        .iter()
        .flat_map(|(_, v)| v.iter().copied())
        .filter(|(x, y)| x.is_finite() && y.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !(x0 < x1) {
        x1 = x0 + 1.0;
    }
    if !(y0 < y1) {
        y1 = y0 + 1.0;
    }
    let png = TempPng::new(path);
    let png_path = png.path();
    let root = BitMapBackend::new(&png_path, (960, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(perr)?;
    let colors = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70);
    let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(perr)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(perr)?;
    for (k, (name, v)) in series.iter().enumerate() {
        let c = colors[k % colors.len()];
        chart
            .draw_series(LineSeries::new(v.iter().copied(), c.stroke_width(2)))
            .map_err(perr)?
            .label(*name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(perr)?;
    root.present().map_err(perr)?;
    drop(root);
    png.commit()
}

/// Stacked bars (one bar per design, one segment per named component) with a second series
/// of markers on the same axis, like the mass breakdowns of thesis Figs 46–48.
pub fn stacked_bars(
    path: &Path,
    title: &str,
    y_label: &str,
    components: &[(&str, Vec<f64>)],
    markers: Option<(&str, Vec<f64>)>,
) -> Result<(), CliError> {
    init_font();
    let n = components.first().map_or(0, |c| c.1.len());
    let top = (0..n)
        .map(|i| components.iter().map(|c| c.1[i].max(0.0)).sum::<f64>())
        .chain(markers.iter().flat_map(|m| m.1.iter().copied()))
        .filter(|v| v.is_finite())
        .fold(1.0f64, f64::max);
    let png = TempPng::new(path);
    let png_path = png.path();
    let root = BitMapBackend::new(&png_path, (1100, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(perr)?;
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70);
    let mut chart = builder
        .build_cartesian_2d(-0.5f64..(n.max(1) as f64 - 0.5), 0.0..1.08 * top)
        .map_err(perr)?;
    chart
        .configure_mesh()
        .x_desc("design (best payload fraction first)")
        .y_desc(y_label)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(perr)?;
    let colors = [BLUE, RED, GREEN, MAGENTA, CYAN, full_palette::ORANGE, BLACK];
    let mut base = vec![0.0; n];
    for (k, (name, v)) in components.iter().enumerate() {
        let c = colors[k % colors.len()];
        let bars: Vec<_> = (0..n)
            .map(|i| {
                let (y0, y1) = (base[i], base[i] + v[i].max(0.0));
                base[i] = y1;
                Rectangle::new([(i as f64 - 0.4, y0), (i as f64 + 0.4, y1)], c.filled())
            })
            .collect();
        chart
            .draw_series(bars)
            .map_err(perr)?
            .label(*name)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], c.filled()));
    }
    if let Some((name, v)) = markers {
        chart
            .draw_series(
                v.iter()
                    .enumerate()
                    .filter(|(_, y)| y.is_finite())
                    .map(|(i, &y)| Circle::new((i as f64, y), 5, BLACK.filled())),
            )
            .map_err(perr)?
            .label(name)
            .legend(|(x, y)| Circle::new((x + 7, y), 5, BLACK.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(perr)?;
    root.present().map_err(perr)?;
    drop(root);
    png.commit()
}

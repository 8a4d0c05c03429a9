//! Line plots on linear or logarithmic axes: data series in distinct colours, reference
//! lines dashed in colours of their own, and labelled event markers.

use super::{perr, render, REFERENCE_COLORS, SERIES_COLORS};
use crate::JobError;
use plotters::prelude::*;
use std::path::Path;

/// A labelled point, e.g. a trajectory event.
#[derive(Debug, Clone)]
pub struct Marker {
    pub x: f64,
    pub y: f64,
    pub label: String,
}

/// The content of a line plot.
#[derive(Debug, Clone, Default)]
pub struct Lines<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    /// Named data series.
    pub series: Vec<(&'a str, Vec<(f64, f64)>)>,
    /// Named reference lines (thresholds, equilibrium values, limits), drawn dashed.
    pub references: Vec<(&'a str, Vec<(f64, f64)>)>,
    pub markers: Vec<Marker>,
    /// Legend name of the markers (default "events").
    pub markers_name: &'a str,
}

impl<'a> Lines<'a> {
    pub fn new(
        title: &'a str,
        x_label: &'a str,
        y_label: &'a str,
        series: Vec<(&'a str, Vec<(f64, f64)>)>,
    ) -> Self {
        Self {
            title,
            x_label,
            y_label,
            series,
            ..Self::default()
        }
    }

    pub fn reference(mut self, name: &'a str, points: Vec<(f64, f64)>) -> Self {
        self.references.push((name, points));
        self
    }

    pub fn markers(mut self, markers: Vec<Marker>) -> Self {
        self.markers = markers;
        self
    }

    /// Markers under another legend name than "events".
    pub fn markers_named(mut self, name: &'a str, markers: Vec<Marker>) -> Self {
        self.markers_name = name;
        self.markers = markers;
        self
    }
}

/// Lines on linear axes.
pub fn line_plot(path: &Path, l: &Lines) -> Result<(), JobError> {
    draw_lines(path, l, false, false)
}

/// Lines on log-log axes (non-positive points dropped), e.g. burning time against pressure
/// (thesis Fig 23).
pub fn log_log_plot(path: &Path, l: &Lines) -> Result<(), JobError> {
    draw_lines(path, l, true, true)
}

/// Lines on a log x axis and a linear y axis, e.g. temperature against time.
pub fn log_x_plot(path: &Path, l: &Lines) -> Result<(), JobError> {
    draw_lines(path, l, true, false)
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

/// Tick label of a linear axis: the shortest decimal of the tick to 6 decimals ("20", not
/// "20.0"; "0.25").
fn lin_label(v: f64) -> String {
    let r = (v * 1e6).round() / 1e6;
    if r == 0.0 {
        "0".into()
    } else {
        format!("{r}")
    }
}

/// Axis range of the finite values `v` (positive ones on a log axis), padded.
fn axis_range(v: impl Iterator<Item = f64>, log: bool) -> Option<(f64, f64)> {
    let (lo, hi) = v
        .filter(|x| x.is_finite() && (!log || *x > 0.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if !lo.is_finite() {
        return None;
    }
    Some(match (log, lo < hi) {
        (true, true) => (lo / 1.2, hi * 1.2),
        (true, false) => (lo / 10.0, lo * 10.0),
        (false, true) => (lo - 0.04 * (hi - lo), hi + 0.04 * (hi - lo)),
        (false, false) => (lo - 1.0, lo + 1.0),
    })
}

/// The numbered marker labels, one per line in a box at the top left of the plot area.
fn event_list<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    markers: &[Marker],
) -> Result<(), JobError>
where
    DB::ErrorType: 'static,
{
    if markers.is_empty() {
        return Ok(());
    }
    let (x0, y0, dy) = (100, 56, 17);
    let width = markers
        .iter()
        .map(|m| m.label.chars().count() + 4)
        .max()
        .unwrap_or(0) as i32
        * 7
        + 12;
    let height = dy * markers.len() as i32 + 8;
    root.draw(&Rectangle::new(
        [(x0, y0), (x0 + width, y0 + height)],
        WHITE.mix(0.85).filled(),
    ))
    .map_err(perr)?;
    root.draw(&Rectangle::new(
        [(x0, y0), (x0 + width, y0 + height)],
        BLACK,
    ))
    .map_err(perr)?;
    for (k, m) in markers.iter().enumerate() {
        root.draw(&Text::new(
            format!("{}  {}", k + 1, m.label),
            (x0 + 6, y0 + 5 + dy * k as i32),
            ("sans-serif", 13).into_font().color(&BLACK),
        ))
        .map_err(perr)?;
    }
    Ok(())
}

fn draw_lines(path: &Path, l: &Lines, x_log: bool, y_log: bool) -> Result<(), JobError> {
    super::init_font();
    let ok = |&(x, y): &(f64, f64)| {
        x.is_finite() && y.is_finite() && (!x_log || x > 0.0) && (!y_log || y > 0.0)
    };
    let all = || {
        l.series
            .iter()
            .chain(&l.references)
            .flat_map(|(_, v)| v.iter().copied())
            .chain(l.markers.iter().map(|m| (m.x, m.y)))
            .filter(ok)
    };
    let (Some((x0, x1)), Some((y0, y1))) = (
        axis_range(all().map(|p| p.0), x_log),
        axis_range(all().map(|p| p.1), y_log),
    ) else {
        return Err(JobError::failed(format!(
            "plot {}: no plottable data",
            path.display()
        )));
    };
    // the axis kinds are different coordinate types: one body, instantiated per kind
    macro_rules! chart_body {
        ($root:ident, $x:expr, $y:expr) => {{
            let mut chart = ChartBuilder::on(&$root)
                .caption(l.title, ("sans-serif", 20))
                .margin(14)
                .x_label_area_size(45)
                .y_label_area_size(75)
                .build_cartesian_2d($x, $y)
                .map_err(perr)?;
            let mut mesh = chart.configure_mesh();
            mesh.x_desc(l.x_label)
                .y_desc(l.y_label)
                .label_style(("sans-serif", 14));
            if x_log {
                mesh.x_label_formatter(&|v| log_label(*v));
            } else {
                mesh.x_label_formatter(&|v| lin_label(*v));
            }
            if y_log {
                mesh.y_label_formatter(&|v| log_label(*v));
            } else {
                mesh.y_label_formatter(&|v| lin_label(*v));
            }
            mesh.draw().map_err(perr)?;
            for (k, (name, v)) in l.series.iter().enumerate() {
                let c = SERIES_COLORS[k % SERIES_COLORS.len()];
                let pts: Vec<(f64, f64)> = v.iter().copied().filter(ok).collect();
                chart
                    .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                    .map_err(perr)?
                    .label(*name)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
            }
            for (k, (name, v)) in l.references.iter().enumerate() {
                let c = REFERENCE_COLORS[k % REFERENCE_COLORS.len()];
                let pts: Vec<(f64, f64)> = v.iter().copied().filter(ok).collect();
                chart
                    .draw_series(DashedLineSeries::new(pts, 8, 5, c.stroke_width(2)))
                    .map_err(perr)?
                    .label(*name)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 8, y)], c.stroke_width(2))
                    });
            }
            if !l.markers.is_empty() {
                // numbered dots; the numbers are explained in a box at the top left
                let pts: Vec<(usize, &Marker)> = l
                    .markers
                    .iter()
                    .enumerate()
                    .filter(|(_, m)| ok(&(m.x, m.y)))
                    .collect();
                chart
                    .draw_series(pts.iter().map(|&(k, m)| {
                        // alternate sides so coincident events stay readable
                        let dy = if k % 2 == 0 { -20 } else { 6 };
                        EmptyElement::at((m.x, m.y))
                            + Circle::new((0, 0), 5, BLACK.filled())
                            + Text::new(
                                format!("{}", k + 1),
                                (7, dy),
                                ("sans-serif", 14).into_font().color(&BLACK),
                            )
                    }))
                    .map_err(perr)?
                    .label(format!(
                        "{} (numbered, listed top left)",
                        if l.markers_name.is_empty() {
                            "events"
                        } else {
                            l.markers_name
                        }
                    ))
                    .legend(|(x, y)| Circle::new((x + 10, y), 5, BLACK.filled()));
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()
                .map_err(perr)?;
        }};
    }
    render!(path, (960, 640), |root| {
        match (x_log, y_log) {
            (false, false) => chart_body!(root, x0..x1, y0..y1),
            (true, false) => chart_body!(root, (x0..x1).log_scale(), y0..y1),
            (true, true) => chart_body!(root, (x0..x1).log_scale(), (y0..y1).log_scale()),
            (false, true) => chart_body!(root, x0..x1, (y0..y1).log_scale()),
        }
        event_list(&root, &l.markers)?;
    })
}

/// Scatter of named point groups (e.g. landed and failed runs against one input).
pub fn scatter(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    groups: &[(&str, Vec<(f64, f64)>)],
) -> Result<(), JobError> {
    super::init_font();
    let ok = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let all = || groups.iter().flat_map(|g| g.1.iter().copied()).filter(ok);
    let (Some((x0, x1)), Some((y0, y1))) = (
        axis_range(all().map(|p| p.0), false),
        axis_range(all().map(|p| p.1), false),
    ) else {
        return Err(JobError::failed(format!(
            "plot {}: no plottable data",
            path.display()
        )));
    };
    render!(path, (960, 640), |root| {
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(14)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(perr)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(perr)?;
        for (k, (name, pts)) in groups.iter().enumerate() {
            let c = SERIES_COLORS[k % SERIES_COLORS.len()];
            chart
                .draw_series(
                    pts.iter()
                        .filter(|p| ok(p))
                        .map(|&p| Circle::new(p, 3, c.filled())),
                )
                .map_err(perr)?
                .label(format!("{name} ({})", pts.len()))
                .legend(move |(x, y)| Circle::new((x + 8, y), 4, c.filled()));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(perr)?;
    })
}

#[cfg(test)]
mod tests {
    use super::{lin_label, log_label};

    #[test]
    fn tick_labels_are_the_shortest_decimal() {
        assert_eq!(lin_label(20.0), "20");
        assert_eq!(lin_label(0.25), "0.25");
        assert_eq!(lin_label(0.1 + 0.2), "0.3");
        assert_eq!(lin_label(-0.0), "0");
        assert_eq!(lin_label(-2.5), "-2.5");
        assert_eq!(log_label(1e6), "1e6");
        assert_eq!(log_label(0.5), "0.5");
    }
}

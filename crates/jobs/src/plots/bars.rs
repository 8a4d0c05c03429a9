//! Stacked bars per design with a secondary-axis marker series (thesis Figs 46–48).

use super::{perr, render, SERIES_COLORS};
use crate::JobError;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// One bar per item (labelled on the x axis), one stacked segment per named component, and
/// optionally one marker per bar on a right-hand axis of its own.
#[derive(Debug, Clone)]
pub struct Bars<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    /// Bar labels, one per bar.
    pub labels: Vec<String>,
    pub components: Vec<(&'a str, Vec<f64>)>,
    /// (series name, right axis label, one value per bar).
    pub secondary: Option<(&'a str, &'a str, Vec<f64>)>,
}

/// More bars than this get their labels written vertically.
const HORIZONTAL_LABELS_MAX: usize = 10;

pub fn stacked_bars(path: &Path, b: &Bars) -> Result<(), JobError> {
    super::init_font();
    let n = b.labels.len();
    if n == 0 || b.components.iter().any(|c| c.1.len() != n) {
        return Err(JobError::failed(format!(
            "plot {}: every component needs one value per bar ({n} bars)",
            path.display()
        )));
    }
    let top = (0..n)
        .map(|i| b.components.iter().map(|c| c.1[i].max(0.0)).sum::<f64>())
        .filter(|v| v.is_finite())
        .fold(1e-9f64, f64::max);
    let sec_top = b
        .secondary
        .as_ref()
        .map(|s| {
            s.2.iter()
                .copied()
                .filter(|v| v.is_finite())
                .fold(1e-9f64, f64::max)
        })
        .unwrap_or(1.0);
    let vertical = n > HORIZONTAL_LABELS_MAX;
    let label_area = if vertical {
        30 + 8 * b
            .labels
            .iter()
            .map(|l| l.chars().count())
            .max()
            .unwrap_or(0) as u32
    } else {
        50
    };
    render!(path, (1100, 680), |root| {
        let x_range = -0.5f64..(n as f64 - 0.5);
        let mut chart = ChartBuilder::on(&root)
            .caption(b.title, ("sans-serif", 22))
            .margin(14)
            .x_label_area_size(label_area)
            .y_label_area_size(70)
            .right_y_label_area_size(if b.secondary.is_some() { 70 } else { 0 })
            .build_cartesian_2d(x_range.clone(), 0.0..1.4 * top)
            .map_err(perr)?
            .set_secondary_coord(x_range, 0.0..1.4 * sec_top);
        let label_of = |v: &f64| {
            let i = v.round();
            if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < n {
                b.labels[i as usize].clone()
            } else {
                String::new()
            }
        };
        let text = ("sans-serif", 13).into_font();
        let x_style = if vertical {
            text.transform(FontTransform::Rotate90)
                .into_text_style(&root)
                .pos(Pos::new(HPos::Left, VPos::Center))
        } else {
            text.into_text_style(&root)
        };
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n + 1)
            .x_label_formatter(&label_of)
            .x_label_style(x_style)
            .x_desc(b.x_label)
            .y_desc(b.y_label)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(perr)?;
        let mut base = vec![0.0; n];
        for (k, (name, v)) in b.components.iter().enumerate() {
            let c = SERIES_COLORS[k % SERIES_COLORS.len()];
            let rects: Vec<_> = (0..n)
                .map(|i| {
                    let (y0, y1) = (base[i], base[i] + v[i].max(0.0));
                    base[i] = y1;
                    Rectangle::new([(i as f64 - 0.38, y0), (i as f64 + 0.38, y1)], c.filled())
                })
                .collect();
            chart
                .draw_series(rects)
                .map_err(perr)?
                .label(*name)
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], c.filled()));
        }
        if let Some((name, axis, v)) = &b.secondary {
            chart
                .configure_secondary_axes()
                .y_desc(*axis)
                .label_style(("sans-serif", 14))
                .draw()
                .map_err(perr)?;
            chart
                .draw_secondary_series(v.iter().enumerate().filter(|(_, y)| y.is_finite()).map(
                    |(i, &y)| {
                        EmptyElement::at((i as f64, y))
                            + TriangleMarker::new((0, 0), 7, BLACK.filled())
                    },
                ))
                .map_err(perr)?
                .label(format!("{name} (right axis)"))
                .legend(|(x, y)| TriangleMarker::new((x + 7, y), 6, BLACK.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(perr)?;
    })
}

/// Histogram of `values` (finite ones) in `bins` equal bins, with the count on the y axis.
pub fn histogram(
    path: &Path,
    title: &str,
    x_label: &str,
    values: &[f64],
    bins: usize,
) -> Result<(), JobError> {
    super::init_font();
    let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() || bins == 0 {
        return Err(JobError::failed(format!(
            "plot {}: no finite values",
            path.display()
        )));
    }
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5 * lo.abs().max(1.0), hi + 0.5 * hi.abs().max(1.0))
    };
    let w = (hi - lo) / bins as f64;
    let mut counts = vec![0usize; bins];
    for x in &v {
        counts[(((x - lo) / w) as usize).min(bins - 1)] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64;
    render!(path, (960, 600), |root| {
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(14)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(lo..hi, 0.0..1.1 * top)
            .map_err(perr)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc("runs")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(perr)?;
        let c = SERIES_COLORS[0];
        chart
            .draw_series(counts.iter().enumerate().map(|(k, &n)| {
                let x0 = lo + k as f64 * w;
                Rectangle::new([(x0, 0.0), (x0 + w, n as f64)], c.mix(0.8).filled())
            }))
            .map_err(perr)?;
    })
}

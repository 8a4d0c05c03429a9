//! Plots with plotters and the bundled DejaVu Sans font: PNG always, SVG beside it on
//! request (`--svg`). Every figure is drawn under a temporary name and renamed into place
//! only when it is whole.

use crate::JobError;
use plotters::drawing::DrawingAreaErrorKind;
use plotters::style::{register_font, FontStyle, RGBColor};
use plotters_backend::DrawingErrorKind;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Once;

mod bars;
mod heatmap;
mod lines;

pub use bars::{histogram, stacked_bars, Bars};
pub use heatmap::{grid_heatmap, heatmap, map_figures, FlaggedCells, GridHeatmap, Heatmap};
pub use lines::{line_plot, log_log_plot, log_x_plot, scatter, Lines, Marker};

static FONT: Once = Once::new();
static SVG: AtomicBool = AtomicBool::new(false);

/// Register the bundled font once per process (plotters' ab_glyph backend has no system fonts).
pub fn init_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../data/fonts/DejaVuSans.ttf");
        // the font is embedded and valid; a failure here would only mean it was registered
        let _ = register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

/// Also write every plot as SVG beside its PNG (same name, `.svg`), for the rest of the
/// process.
pub fn set_svg(on: bool) {
    SVG.store(on, Ordering::Relaxed);
}

pub(crate) fn svg_enabled() -> bool {
    SVG.load(Ordering::Relaxed)
}

fn perr(e: impl std::fmt::Display) -> JobError {
    JobError::failed(format!("plot: {e}"))
}

/// A plot that could not be written (full disk, read-only or missing directory): the file it
/// was for and the operating system's reason (plotters formats its backend errors with
/// `Debug`, naming no file).
pub(crate) fn write_err<E: WriteReason>(dest: &Path, e: &DrawingAreaErrorKind<E>) -> JobError {
    let why = match e {
        DrawingAreaErrorKind::BackendError(DrawingErrorKind::DrawingError(x)) => x.reason(),
        other => other.to_string(),
    };
    JobError::failed(format!("cannot write {}: {why}", dest.display()))
}

/// The readable reason of a backend's write error.
pub(crate) trait WriteReason: std::error::Error + Send + Sync {
    fn reason(&self) -> String;
}

impl WriteReason for plotters_bitmap::BitMapBackendError {
    fn reason(&self) -> String {
        match self {
            plotters_bitmap::BitMapBackendError::IOError(io) => io.to_string(),
            plotters_bitmap::BitMapBackendError::ImageError(img) => img.to_string(),
            other => other.to_string(),
        }
    }
}

impl WriteReason for std::io::Error {
    fn reason(&self) -> String {
        self.to_string()
    }
}

/// Data-series colours (the Tableau 10 palette without its grey): distinct from each other
/// and from the reference-line colours.
const SERIES_COLORS: [RGBColor; 9] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Reference lines (dashed): black, then greys, never a data colour.
const REFERENCE_COLORS: [RGBColor; 3] = [
    RGBColor(0, 0, 0),
    RGBColor(110, 110, 110),
    RGBColor(170, 170, 170),
];

/// Colour of heat-map cells in a flagged class (e.g. "no ignition"): outside Viridis.
const FLAGGED_COLOR: RGBColor = RGBColor(200, 200, 200);

/// A file drawn under a temporary name in its directory and renamed into place by
/// [`TempFile::commit`] (removed when dropped uncommitted): a plot is whole or absent.
struct TempFile {
    tmp: PathBuf,
    dest: PathBuf,
    done: bool,
}

impl TempFile {
    fn new(dest: &Path, ext: &str) -> Self {
        let name = dest
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        Self {
            // keeps the extension: plotters picks the bitmap encoder by it
            tmp: dest.with_file_name(format!(
                ".{name}{}{}.{ext}",
                crate::TEMP_MARK,
                std::process::id()
            )),
            dest: dest.to_path_buf(),
            done: false,
        }
    }
    fn path(&self) -> PathBuf {
        self.tmp.clone()
    }
    fn commit(mut self) -> Result<(), JobError> {
        std::fs::rename(&self.tmp, &self.dest)
            .map_err(|e| JobError::failed(format!("cannot write {}: {e}", self.dest.display())))?;
        self.done = true;
        Ok(())
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Draw `$body` on a white drawing area `$root` of `$size` pixels: once on the PNG at
/// `$path` and, with SVG output on, once more on an SVG beside it. Both files are renamed
/// into place only after every drawing succeeded. Evaluates to `Result<(), JobError>`.
macro_rules! render {
    ($path:expr, $size:expr, |$root:ident| $body:block) => {{
        let path: &std::path::Path = $path;
        let png = $crate::plots::TempFile::new(path, "png");
        {
            let tmp = png.path();
            let $root = BitMapBackend::new(&tmp, $size).into_drawing_area();
            $root.fill(&WHITE).map_err(perr)?;
            $body
            $root
                .present()
                .map_err(|e| $crate::plots::write_err(path, &e))?;
        }
        let svg = if $crate::plots::svg_enabled() {
            let svg = $crate::plots::TempFile::new(&path.with_extension("svg"), "svg");
            {
                let tmp = svg.path();
                let $root = SVGBackend::new(&tmp, $size).into_drawing_area();
                $root.fill(&WHITE).map_err(perr)?;
                $body
                $root
                    .present()
                    .map_err(|e| $crate::plots::write_err(&path.with_extension("svg"), &e))?;
            }
            Some(svg)
        } else {
            None
        };
        png.commit()?;
        if let Some(s) = svg {
            s.commit()?;
        }
        Ok::<(), JobError>(())
    }};
}
pub(crate) use render;

#[cfg(test)]
mod tests;

//! The figures are checked through their SVG twins, which are text: what a reader needs
//! (labels, markers, flagged cells, reference colours) must be in the drawing.

use super::*;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("absrp-plots-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// Draw with SVG on, return the SVG text and check both files exist and nothing temporary
/// is left behind.
fn drawn(dir: &Path, png: &Path, draw: impl FnOnce() -> Result<(), JobError>) -> String {
    // the SVG switch is process-wide: one drawing test at a time
    static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    set_svg(true);
    let r = draw();
    set_svg(false);
    r.unwrap();
    assert!(png.is_file());
    let leftovers: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().contains(crate::TEMP_MARK))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    std::fs::read_to_string(png.with_extension("svg")).unwrap()
}

#[test]
fn line_plot_numbers_events_and_dashes_references_in_their_own_colours() {
    let d = scratch("lines");
    let p = d.join("l.png");
    let l = Lines::new(
        "t",
        "x",
        "y",
        vec![
            ("a", vec![(0.0, 0.0), (1.0, 1.0)]),
            ("b", vec![(0.0, 1.0), (1.0, 0.0)]),
        ],
    )
    .reference("limit", vec![(0.0, 0.5), (1.0, 0.5)])
    .markers(vec![
        Marker {
            x: 0.5,
            y: 0.5,
            label: "ignition".into(),
        },
        Marker {
            x: 1.0,
            y: 0.0,
            label: "touchdown".into(),
        },
    ]);
    let svg = drawn(&d, &p, || line_plot(&p, &l));
    assert!(svg.contains("1  ignition") && svg.contains("2  touchdown"));
    let reference = hex(REFERENCE_COLORS[0]);
    assert!(
        svg.contains(&reference),
        "reference colour {reference} missing"
    );
    assert!(!SERIES_COLORS.contains(&REFERENCE_COLORS[0]));
    for c in &SERIES_COLORS[..2] {
        assert!(svg.contains(&hex(*c)));
    }
}

#[test]
fn stacked_bars_label_designs_and_put_the_fraction_on_a_right_axis() {
    let d = scratch("bars");
    let p = d.join("b.png");
    let b = Bars {
        title: "t",
        x_label: "design",
        y_label: "mass (t)",
        labels: vec!["#3".into(), "#7".into(), "#1".into()],
        components: vec![
            ("payload", vec![20.0, 15.0, 5.0]),
            ("rest", vec![30.0, 40.0, 50.0]),
        ],
        secondary: Some((
            "payload fraction",
            "payload fraction (%)",
            vec![40.0, 27.3, 9.1],
        )),
    };
    let svg = drawn(&d, &p, || stacked_bars(&p, &b));
    for s in [
        "#3",
        "#7",
        "#1",
        "payload fraction (%)",
        "payload fraction (right axis)",
    ] {
        assert!(svg.contains(s), "{s} missing");
    }
    // mismatched lengths are an error, not a panic
    let bad = Bars {
        labels: vec!["#3".into()],
        ..b.clone()
    };
    assert!(stacked_bars(&d.join("bad.png"), &bad).is_err());
    assert!(!d.join("bad.png").exists());
}

#[test]
fn flagged_cells_are_drawn_apart_from_the_colour_scale() {
    let d = scratch("heat");
    let p = d.join("h.png");
    // 3 x 2 cells; two never ignite
    let cells = vec![vec![true, false], vec![false, false], vec![true, false]];
    let h = GridHeatmap {
        title: "t".into(),
        x_label: "x",
        y_label: "y",
        colorbar_label: "log10 delay (s)".into(),
        x_nodes: vec![1.0, 10.0, 100.0],
        y_nodes: vec![0.0, 1.0],
        values: vec![vec![-1.0, -3.0], vec![-4.0, -5.0], vec![-1.0, -6.0]],
        value_range: Some((-9.0, -1.0)),
        flagged: Some(FlaggedCells {
            label: "no ignition within 0.1 s".into(),
            cells,
        }),
    };
    let svg = drawn(&d, &p, || grid_heatmap(&p, &h));
    let grey = hex(FLAGGED_COLOR);
    // two cells plus the legend swatch
    assert_eq!(
        svg.matches(&format!("fill=\"{grey}\"")).count(),
        3,
        "{grey}"
    );
    assert!(svg.contains("no ignition within 0.1 s") && svg.contains("log10 delay (s)"));
}

#[test]
fn a_plot_that_cannot_be_written_names_its_file_and_the_reason() {
    let d = scratch("unwritable");
    let p = d.join("missing-dir").join("l.png");
    let l = Lines::new("t", "x", "y", vec![("a", vec![(0.0, 0.0), (1.0, 1.0)])]);
    let e = line_plot(&p, &l).unwrap_err().message;
    assert!(e.contains(&p.display().to_string()), "{e}");
    assert!(!e.contains("ImageError(") && !e.contains("Custom {"), "{e}");
    assert!(e.contains("No such file"), "{e}");
    assert!(!p.exists());
}

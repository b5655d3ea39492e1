//! Paper-ready figures: SVG from the same figure code (parsed by an XML parser, one `<path>` per
//! series, text as `<text>`), PNG at the asked size and DPI (pHYs), the tube-ratio figure, and
//! `render`'s figure flags (bad values refused with one line, exit 2; SVG written without a
//! GPU).
//!
//! Run: `cargo test --release --test integration figures::` (the PNG test needs a wgpu adapter: lavapipe
//! with `WGPU_BACKEND=vulkan`).

use crate::common::fixtures::bin;
use std::collections::BTreeMap;

use quick_xml::events::Event;
use safe_lirl::figures::export::{
    FigureFormat, FigureOptions, FigureSize, FigureWriter, figure_svg,
};
use safe_lirl::figures::{Figure, controller_colour};
use safe_lirl::render::GpuContext;
use safe_lirl::sim::run::trace::{Sample, Trace};

/// A smooth synthetic trace of `n` samples at 50 ms (no simulation needed).
fn trace(label: &str, k: f64, n: usize) -> Trace {
    Trace {
        label: label.into(),
        task_switches: vec![10.0],
        plant: Default::default(),
        samples: (0..n)
            .map(|i| {
                let t = i as f64 * 0.05;
                let d = (-t / (3.0 * k)).exp();
                Sample {
                    t,
                    x: 2.0 * (0.3 * t).cos(),
                    y: 2.0 * (0.3 * t).sin(),
                    x_ref: 2.0 * (0.3 * t).cos() + 0.05,
                    y_ref: 2.0 * (0.3 * t).sin(),
                    e1: 0.3 * k * d * (2.0 * t).sin(),
                    e2: 0.2 * k * d * (1.3 * t).cos(),
                    e3: 0.4 * k * d * (0.9 * t).sin(),
                    z1_norm: 0.3 * k * d + 0.01,
                    kappa1: 0.5 * (-t / 10.0).exp() + 0.2,
                    z2_v: 0.1 * k * d * (3.0 * t).sin(),
                    z2_omega: 0.1 * k * d * (2.5 * t).cos(),
                    z2_norm: 0.1 * k * d + 0.01,
                    kappa2: 0.3 * (-t / 8.0).exp() + 0.05,
                    // lit's kind of spike at t = 0.
                    tau_r: if i == 0 {
                        -15.0
                    } else {
                        0.5 + 0.3 * (1.1 * t).sin()
                    },
                    tau_l: 0.5 - 0.3 * (1.1 * t).cos(),
                    iae: t * 0.1 * k,
                    cumulative_cost: t * k,
                    critic1_norm: 3.0 + (1.0 - d) * k,
                    actor1_norm: 1.0 - 0.5 * d,
                    critic2_norm: 2.0 + 0.5 * (0.2 * t).sin() * k,
                    actor2_norm: 0.5 + 0.1 * t.sqrt(),
                    ..Default::default()
                }
            })
            .collect(),
    }
}

fn hex(c: egui::Color32) -> String {
    format!("#{:02x}{:02x}{:02x}", c.r(), c.g(), c.b())
}

/// Parse `svg` with an XML parser (panics if it is not well formed): for every stroke colour,
/// the `<path>`s with more than 20 vertices (data series, not ticks or legend samples); and
/// the text of every `<text>`.
fn parse(svg: &str) -> (BTreeMap<String, usize>, Vec<String>) {
    let mut reader = quick_xml::Reader::from_str(svg);
    let mut long_paths = BTreeMap::new();
    let mut texts = Vec::new();
    let mut in_text = false;
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Eof => break,
            Event::Start(e) | Event::Empty(e) if e.name().as_ref() == b"path" => {
                let mut stroke = None;
                let mut vertices = 0;
                for a in e.attributes() {
                    let a = a.expect("attribute");
                    let v = String::from_utf8_lossy(&a.value).into_owned();
                    match a.key.as_ref() {
                        b"stroke" => stroke = Some(v),
                        b"d" => vertices = v.matches(['M', 'L']).count(),
                        _ => {}
                    }
                }
                if let Some(s) = stroke
                    && vertices > 20
                {
                    *long_paths.entry(s).or_insert(0) += 1;
                }
            }
            Event::Start(e) if e.name().as_ref() == b"text" => in_text = true,
            Event::End(e) if e.name().as_ref() == b"text" => in_text = false,
            Event::Text(t) if in_text => {
                texts.push(String::from_utf8_lossy(&t).into_owned());
            }
            _ => {}
        }
    }
    (long_paths, texts)
}

#[test]
fn svg_parses_with_one_path_per_series_and_text_as_text() {
    let a = trace("proposed", 1.0, 600);
    let b = trace("lit", 1.6, 600);
    let opts = FigureOptions::new(
        Some(FigureSize::Inches(6.0, 4.0)),
        Some(300.0),
        FigureFormat::Svg,
    )
    .expect("valid options");
    let (proposed, lit) = (
        hex(controller_colour("proposed", 0)),
        hex(controller_colour("lit", 1)),
    );
    // (figure, series per controller): the tube ratios have two panels (ζ1, ζ2); the tracking
    // errors e1 and e2 (one panel, solid and dashed) and e3 (another).
    for (fig, per_controller) in [
        (Figure::TubeRatios, 2),
        (Figure::TrackingErrors, 3),
        (Figure::CumulativeCost, 1),
    ] {
        let svg = figure_svg(fig, &[&a, &b], &opts);
        assert!(svg.contains(r#"width="6.000in" height="4.000in""#));
        let (paths, texts) = parse(&svg);
        assert_eq!(
            paths.get(&proposed),
            Some(&per_controller),
            "{}: {paths:?}",
            fig.stem()
        );
        assert_eq!(
            paths.get(&lit),
            Some(&per_controller),
            "{}: {paths:?}",
            fig.stem()
        );
        assert!(
            texts.iter().any(|t| t.contains(fig.title())),
            "{}: title not a <text>: {texts:?}",
            fig.stem()
        );
        for name in ["proposed", "lit", "task switch"] {
            assert!(
                texts.iter().any(|t| t == name),
                "{}: legend {name}",
                fig.stem()
            );
        }
    }
    // Six controllers (the ablations): each quantity in its own panel, six colours.
    let names = [
        "proposed",
        "lit",
        "no-barrier",
        "no-ll",
        "no-svd",
        "nominal",
    ];
    let traces: Vec<Trace> = names.iter().map(|n| trace(n, 1.2, 300)).collect();
    let refs: Vec<&Trace> = traces.iter().collect();
    let (paths, _) = parse(&figure_svg(Figure::TrackingErrors, &refs, &opts));
    for (i, n) in names.iter().enumerate() {
        assert_eq!(
            paths.get(&hex(controller_colour(n, i))),
            Some(&3),
            "{n}: one path in each of the e1, e2, e3 panels"
        );
    }
}

#[test]
fn png_has_the_asked_size_and_dpi() {
    let gpu = GpuContext::new_headless().expect("a wgpu adapter (lavapipe)");
    let a = trace("proposed", 1.0, 300);
    for (size, dpi, px) in [
        (FigureSize::Inches(3.0, 2.0), 150.0, (450, 300)),
        (FigureSize::Pixels(500, 400), 200.0, (500, 400)),
    ] {
        let opts = FigureOptions::new(Some(size), Some(dpi), FigureFormat::Png).expect("valid");
        let mut w = FigureWriter::new(Some(&gpu), opts);
        let png = w.bytes(Figure::TubeRatios, &[&a]).expect("render");
        let reader = png::Decoder::new(std::io::Cursor::new(&png))
            .read_info()
            .expect("PNG");
        let info = reader.info();
        assert_eq!((info.width, info.height), px);
        let dims = info.pixel_dims.expect("a pHYs chunk");
        assert_eq!(dims.unit, png::Unit::Meter);
        let read_dpi = f64::from(dims.xppu) * 0.0254;
        assert!((read_dpi - dpi).abs() < 0.05, "{read_dpi} dpi, asked {dpi}");
        // The proposed curve is drawn (its colour covers part of the page).
        let (_, _, rgba) = safe_lirl::render::decode_png(&png).expect("decode");
        let c = controller_colour("proposed", 0);
        let n = rgba
            .chunks_exact(4)
            .filter(|p| {
                (i32::from(p[0]) - i32::from(c.r())).abs() < 30
                    && (i32::from(p[1]) - i32::from(c.g())).abs() < 30
                    && (i32::from(p[2]) - i32::from(c.b())).abs() < 30
            })
            .count();
        assert!(n > 300, "{n} curve pixels");
    }
}

#[test]
fn bad_figure_flags_are_refused_with_one_line() {
    for (args, needles) in [
        (
            &["--figure-size", "6x4cm"][..],
            &["--figure-size", "6x4cm", "in or px"][..],
        ),
        (
            &["--figure-size", "0x4in"],
            &["--figure-size", "1 to 40 in"],
        ),
        (
            &["--figure-size", "50x50px"],
            &["--figure-size", "200 to 10000 px"],
        ),
        (&["--dpi", "0"], &["--dpi", "50 to 1200"]),
        (&["--dpi", "abc"], &["--dpi", "abc"]),
        (
            &["--figure-format", "pdf"],
            &["--figure-format", "png or svg"],
        ),
        (
            &["--figure-size", "40x30in", "--dpi", "1200"],
            &["--figure-size", "48000x36000 px"],
        ),
        (
            &["--figure-size", "400x300px", "--dpi", "600"],
            &["--figure-size", "points"],
        ),
    ] {
        let dir = std::env::temp_dir().join(format!("safe-lirl-fig-bad-{}", std::process::id()));
        let out = bin()
            .arg("render")
            .args(args)
            .arg("--out")
            .arg(&dir)
            .output()
            .expect("run the binary");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        for n in needles {
            assert!(err.contains(n), "{args:?}: `{n}` not in {err}");
        }
        assert!(!dir.exists(), "{args:?}: wrote output before refusing");
    }
}

#[test]
fn render_writes_svg_figures_without_a_gpu() {
    let dir = std::env::temp_dir().join(format!("safe-lirl-fig-svg-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = bin()
        .args([
            "render",
            "--quiet",
            "--figures-only",
            "--figure-format",
            "svg",
            "--figure-size",
            "6x4in",
            "--set",
            "duration=2.0",
            "--out",
        ])
        .arg(&dir)
        // No adapter is visible: SVG needs none.
        .env("WGPU_BACKEND", "gl")
        .env("VK_ICD_FILENAMES", "/nonexistent")
        .output()
        .expect("run the binary");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for fig in Figure::ALL {
        let svg = std::fs::read_to_string(dir.join("figures").join(format!("{}.svg", fig.stem())))
            .unwrap_or_else(|e| panic!("{}: {e}", fig.stem()));
        let (paths, _) = parse(&svg);
        assert!(
            paths.contains_key(&hex(controller_colour("proposed", 0))),
            "{}: no proposed series",
            fig.stem()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn compare_reports_the_tube_ratio_maxima_after_the_first_second() {
    let dir = std::env::temp_dir().join(format!("safe-lirl-fig-cmp-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = bin()
        .args(["compare", "--quiet", "--set", "duration=3.0", "--out"])
        .arg(&dir)
        .output()
        .expect("run the binary");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let md = std::fs::read_to_string(dir.join("comparison.md")).expect("comparison.md");
    let rows: Vec<Vec<String>> = md
        .lines()
        .filter(|l| l.starts_with("| "))
        .map(|l| l.split('|').map(|c| c.trim().to_string()).collect())
        .collect();
    let col = |name: &str| {
        rows[0]
            .iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("no column {name}: {:?}", rows[0]))
    };
    let (whole, after) = (col("max ‖ζ1‖/κ1"), col("max ‖ζ1‖/κ1 (t ≥ 1 s)"));
    assert_eq!(after, whole + 1, "side by side");
    let proposed = rows
        .iter()
        .find(|r| r[1] == "proposed")
        .expect("proposed row");
    let (w, a): (f64, f64) = (
        proposed[whole].parse().expect("number"),
        proposed[after].parse().expect("number"),
    );
    // The whole-run maximum is the start's; after the first second it is lower.
    assert!(a > 0.0 && a < w, "after 1 s {a}, whole run {w}");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("proposed").join("summary.json")).expect("summary"),
    )
    .expect("JSON");
    assert!(
        summary["max_tube_ratio_1_after_1s"]
            .as_f64()
            .is_some_and(|v| (v - a).abs() < 1e-3)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

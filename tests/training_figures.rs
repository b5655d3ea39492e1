//! The training figures (assets/docs/TRAINING.md, "The landscape"): the evaluation-cost
//! landscape and the learning curve against checked-in references (synthetic data, so that
//! they test the drawing and not the simulation), their SVG (every cell a `<rect>`, the legend
//! as text), the Learning panel's figures after a real training run (the Landscape button), and
//! `train --landscape`'s files and refusals.
//!
//! Run: `cargo test --release --test integration training_figures::` (the PNG tests need a wgpu adapter:
//! lavapipe with `WGPU_BACKEND=vulkan`).

use crate::common::fixtures::{QUICK_TRAINING, bin, fresh_path, paper, refused};
use egui_kittest::kittest::Queryable;

use safe_lirl::figures::export::{FigureFormat, FigureOptions, FigureWriter, ui_svg};
use safe_lirl::figures::training::{
    Law, TrainingFigures, UNSAFE_COLOUR, show_landscape, show_learning_curve,
};
use safe_lirl::scenario::ControllerKind;
use safe_lirl::sim::training::landscape::{Cell, Landscape, LandscapeGrid};
use safe_lirl::sim::training::{self, Evaluation};

/// A nominal law at `gains` of cost `cost`.
fn law(gains: [f64; 3], cost: f64) -> Law {
    Law {
        gains,
        off_family: 0.0,
        cost,
    }
}

fn cell(gains: [f64; 3], cost: f64, violations: usize) -> Cell {
    Cell {
        gains,
        eval: Evaluation {
            cost_feedback: cost,
            violations,
            ..Default::default()
        },
    }
}

/// A bowl over k2, k3 ∈ 1 … 13 (13 × 13) at k1 = 2 with its bottom at (3, 3), 3 % below the
/// tuned law's 4.0 at (4, 4), and a corner of cells that touched a tube.
fn synthetic_landscape() -> Landscape {
    let grid = LandscapeGrid::default();
    let (k2, k3) = (grid.k2.values(), grid.k3.values());
    let cost = |b: f64, c: f64| 3.88 + 0.06 * ((b - 3.0).powi(2) + (c - 3.0).powi(2));
    let tuned = cell([2.0, 4.0, 4.0], 4.0, 0);
    let mut cells = Vec::new();
    for &c in &k3 {
        for &b in &k2 {
            let bad = b >= 12.0 && c >= 12.0;
            cells.push(cell([2.0, b, c], cost(b, c), usize::from(bad)));
        }
    }
    Landscape {
        task: 0,
        v_r: 0.5,
        k_velocity: 10.0,
        grid,
        k1: 2.0,
        k2,
        k3,
        optimum: Some(cell([2.0, 3.0, 3.0], cost(3.0, 3.0), 0)),
        cells,
        scan: Vec::new(),
        tuned,
    }
}

/// An `irl-pi` run of 5 iterations from the tuned law: the policies drift to (3, 7.5), the LQR
/// projects to (2.6, 6.5), one fit rejected.
fn synthetic_run() -> TrainingFigures {
    let path: Vec<Law> = [
        ([2.0, 4.0, 4.0], 4.0),
        ([3.1, 3.1, 7.6], 4.8),
        ([3.1, 2.9, 7.3], 4.7),
        ([3.1, 3.1, 7.6], 4.75),
        ([3.1, 3.2, 8.0], 4.72),
    ]
    .into_iter()
    .map(|(g, c)| law(g, c))
    .collect();
    let curve: Vec<[f64; 2]> = [4.0, 4.8, 4.7, 4.75, 4.72, 4.72]
        .iter()
        .enumerate()
        .map(|(i, c)| [i as f64, *c])
        .collect();
    TrainingFigures {
        controller: "irl-pi".into(),
        task: 0,
        curves: vec![(0, curve)],
        rejected: vec![[5.0, 4.72]],
        start: law([2.0, 4.0, 4.0], 4.0),
        tuned: law([2.0, 4.0, 4.0], 4.0),
        lqr: Law {
            gains: [3.11, 2.6, 6.54],
            off_family: 0.08,
            cost: 4.588,
        },
        path,
        search_optimum: Some(Law {
            gains: [1.35, 3.4, 3.7],
            off_family: 0.35,
            cost: 3.9,
        }),
    }
}

/// The figures' size in the references (small, as the other figure references).
const SIZE: (u32, u32) = (640, 420);

fn png_rgba(draw: &dyn Fn(&mut egui::Ui)) -> Vec<u8> {
    let (_g, gpu) = crate::common::gpu::gpu();
    let opts = FigureOptions {
        size_px: SIZE,
        ..FigureOptions::default()
    };
    let png = FigureWriter::new(Some(gpu), opts)
        .png(draw)
        .expect("render");
    let (w, h, rgba) = safe_lirl::render::decode_png(&png).expect("decode");
    assert_eq!((w, h), SIZE);
    rgba
}

#[test]
fn golden_landscape_and_learning_curve() {
    let (f, l) = (synthetic_run(), synthetic_landscape());
    let rgba = png_rgba(&|ui| show_landscape(ui, &f, &l));
    // The unsafe corner is grey on the page (geometry, exact: the colour is drawn as given).
    let grey = rgba
        .chunks_exact(4)
        .filter(|p| p[..3] == [UNSAFE_COLOUR.r(), UNSAFE_COLOUR.g(), UNSAFE_COLOUR.b()])
        .count();
    assert!(grey > 1000, "{grey} grey pixels for the 4 unsafe cells");
    crate::common::golden::check_golden("landscape", SIZE.0, SIZE.1, &rgba);
    let rgba = png_rgba(&|ui| show_learning_curve(ui, &f, Some(&l)));
    crate::common::golden::check_golden("learning-curve", SIZE.0, SIZE.1, &rgba);
}

/// The texts of every `<text>` of `svg`, and its `<rect>`s.
fn svg_texts_and_rects(svg: &str) -> (Vec<String>, usize) {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(svg);
    let (mut texts, mut rects, mut in_text) = (Vec::new(), 0, false);
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Eof => break,
            Event::Start(e) | Event::Empty(e) if e.name().as_ref() == b"rect" => rects += 1,
            Event::Start(e) if e.name().as_ref() == b"text" => in_text = true,
            Event::End(e) if e.name().as_ref() == b"text" => in_text = false,
            Event::Text(t) if in_text => texts.push(String::from_utf8_lossy(&t).into_owned()),
            _ => {}
        }
    }
    (texts, rects)
}

#[test]
fn svg_has_a_rect_per_cell_and_the_legend_as_text() {
    let (f, l) = (synthetic_run(), synthetic_landscape());
    let opts = FigureOptions {
        format: FigureFormat::Svg,
        ..FigureOptions::default()
    };
    let (texts, rects) = svg_texts_and_rects(&ui_svg(&|ui| show_landscape(ui, &f, &l), &opts));
    // 169 cells and the colour bar's 48 bands (and the legend's square sample, a polygon).
    assert!(rects >= 169 + 48, "{rects} rects");
    let joined = texts.join(" | ");
    for needle in [
        "start law = tuned nominal (2, 4, 4)",
        "step-1 LQR (k1 3.11, 8 % off the family): +14.7 %",
        "irl-pi policies (5), last +18.0 %",
        "gain-search optimum (k1 1.35, 35 % off): -2.5 %",
        "grid optimum (2, 3, 3): -3.0 %",
        "touched a tube or diverged",
        "projected",
    ] {
        assert!(joined.contains(needle), "`{needle}` not in: {joined}");
    }
    let (texts, _) =
        svg_texts_and_rects(&ui_svg(&|ui| show_learning_curve(ui, &f, Some(&l)), &opts));
    let joined = texts.join(" | ");
    for needle in [
        "start law = tuned nominal: 4.000",
        "step-1 LQR: +14.7 %",
        "grid optimum (2, 3, 3): -3.0 %",
        "gain-search optimum: -2.5 %",
        "rejected fit (policy kept)",
    ] {
        assert!(joined.contains(needle), "`{needle}` not in: {joined}");
    }
}

/// After a real (quick) training run the Learning panel's figures show the learning curve with
/// its lines, and "Landscape" adds the landscape.
#[test]
fn the_panel_shows_the_learning_curve_and_the_landscape_on_demand() {
    let sets: Vec<&str> = QUICK_TRAINING
        .chunks(2)
        .map(|kv| kv[1])
        .chain(["training.eval_length=0.2"])
        .collect();
    let s = paper(&sets);
    let result = training::train(&s, ControllerKind::IrlPi, 1, &mut |_, _| {}).expect("trains");
    let mut h = egui_kittest::Harness::builder()
        .with_size(egui::vec2(1100.0, 900.0))
        .build_ui(|ui| {
            safe_lirl::ui::learning_figures::show_learning_figures(ui, &s, &result);
        });
    h.run();
    h.get_by_label_contains("Learning curve of irl-pi");
    h.get_by_label_contains("step-1 LQR");
    h.get_by_label_contains("start law = tuned nominal");
    assert!(
        h.query_by_label_contains("Evaluation cost of the nominal law")
            .is_none()
    );
    assert!(h.query_by_label_contains("grid optimum").is_none());
    h.get_by_label("Landscape").click();
    // Computed on a thread of its own: the frames go on meanwhile.
    let started = std::time::Instant::now();
    h.step();
    h.get_by_label_contains("computing the landscape");
    while h
        .query_by_label_contains("Evaluation cost of the nominal law over k2 × k3")
        .is_none()
    {
        assert!(
            started.elapsed().as_secs() < 300,
            "the landscape never arrived"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
        h.step();
    }
    h.run();
    // The grid optimum's line in the learning curve, its point in the landscape and the
    // summary beside the button.
    assert_eq!(h.get_all_by_label_contains("grid optimum (").count(), 3);
    h.get_by_label_contains("cells touched a tube or diverged");
}

#[test]
fn train_writes_the_landscape_and_refuses_a_bad_grid_in_one_line() {
    let dir = fresh_path("training-figures", "landscape");
    let mut args = vec!["train", "--quiet", "--iterations", "1"];
    args.extend(QUICK_TRAINING);
    args.extend([
        "--landscape-k1",
        "1:2:2",
        "--landscape-k2",
        "2:6:3",
        "--landscape-k3",
        "2:6:3",
        "--landscape-stride",
        "1",
    ]);
    let out = bin()
        .args(&args)
        .arg("--out")
        .arg(&dir)
        // No adapter: the SVGs are still written (the PNGs are not).
        .env("WGPU_BACKEND", "gl")
        .env("VK_ICD_FILENAMES", "/nonexistent")
        .output()
        .expect("run the binary");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for name in ["landscape.svg", "learning-curve.svg"] {
        assert!(dir.join(name).is_file(), "{name}");
    }
    let csv = std::fs::read_to_string(dir.join("landscape.csv")).expect("landscape.csv");
    let rows: Vec<&str> = csv.lines().collect();
    assert!(rows[0].starts_with("part,k1,k2,k3,k_velocity,eval_cost_feedback,relative_to_tuned"));
    // The tuned law, the scan (2 × 3 × 3) and the slice (3 × 3).
    assert_eq!(rows.len(), 1 + 1 + 18 + 9);
    assert!(rows[1].starts_with("tuned,2,4,4,10,"));
    let _ = std::fs::remove_dir_all(&dir);
    let d = "/nonexistent-safe-lirl-out";
    refused(
        &["train", "--landscape-k2", "1:13:500", "--out", d],
        &["--landscape-k2 `1:13:500`", "2 to 64"],
    );
    refused(
        &["train", "--landscape-k3", "0:13:5", "--out", d],
        &["--landscape-k3 `0:13:5`", "0 < LO < HI"],
    );
    refused(
        &[
            "train",
            "--landscape-k1",
            "1:4:64",
            "--landscape-k2",
            "1:13:64",
            "--landscape-k3",
            "1:13:64",
            "--landscape-stride",
            "1",
            "--out",
            d,
        ],
        &["--landscape-k2 `1:13:64`", "cells", "at most 5000"],
    );
}

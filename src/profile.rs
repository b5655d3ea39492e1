//! Where a frame's time goes: the CPU time of each part of a frame (simulation, scene,
//! egui layout, egui tessellation, upload, GPU), kept per frame and summarised as
//! min/median/max (`gui --profile-frames N`, `render --profile-frames N`, and the window's
//! frame-time breakdown in the status bar).
//!
//! The GPU part is CPU time around the submit and the wait for the device to finish (the
//! window waits only while it profiles), so on a software adapter (lavapipe) it is the
//! rasterization itself. Where the adapter has timestamp queries
//! ([`crate::render::timestamps`]), the GPU time of the scene pass and of the egui pass is
//! kept beside it ([`FrameTimes::passes`]); the table says when it is not.

use crate::clock::Instant;

/// One part of a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// Stepping the simulation.
    Sim,
    /// Building the scene and tessellating it into the scene's mesh.
    Scene,
    /// egui's layout: the panels and the overlay, as shapes.
    Layout,
    /// egui's tessellation of those shapes into meshes.
    Tessellate,
    /// Uploads: egui's textures and buffers and the recording of its pass.
    Upload,
    /// Submitting the frame and waiting for the device (and presenting, in the window).
    Gpu,
}

impl Part {
    /// Every part, in frame order.
    pub const ALL: [Part; 6] = [
        Part::Sim,
        Part::Scene,
        Part::Layout,
        Part::Tessellate,
        Part::Upload,
        Part::Gpu,
    ];

    /// The part's name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Part::Sim => "simulation",
            Part::Scene => "scene",
            Part::Layout => "egui layout",
            Part::Tessellate => "egui tessellation",
            Part::Upload => "upload",
            Part::Gpu => "GPU (submit + wait)",
        }
    }
}

/// The milliseconds of each part of one frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameTimes {
    ms: [f64; 6],
    /// The scene pass's and the egui pass's GPU time (ms) from timestamp queries, where the
    /// adapter has them (part of [`Part::Gpu`], not added to [`FrameTimes::total`]).
    pub passes: Option<[f64; 2]>,
}

impl FrameTimes {
    /// The time of `part` (ms).
    pub fn get(&self, part: Part) -> f64 {
        self.ms[part as usize]
    }

    /// Add `ms` to `part`.
    pub fn add(&mut self, part: Part, ms: f64) {
        self.ms[part as usize] += ms;
    }

    /// All parts together (ms).
    pub fn total(&self) -> f64 {
        self.ms.iter().sum()
    }

    /// One line: each part's time, e.g. for the status bar (with the passes' GPU time where
    /// timestamps gave it).
    pub fn line(&self) -> String {
        let mut line = Part::ALL
            .iter()
            .map(|p| format!("{} {:.1}", p.name(), self.get(*p)))
            .collect::<Vec<_>>()
            .join(" · ");
        if let Some([scene, egui]) = self.passes {
            line += &format!(" (scene pass {scene:.1}, egui pass {egui:.1})");
        }
        line
    }
}

/// A clock for timing the parts of a frame one after another.
pub struct Stopwatch {
    last: Instant,
}

impl Stopwatch {
    /// Start timing now.
    pub fn start() -> Stopwatch {
        Stopwatch {
            last: Instant::now(),
        }
    }

    /// Add the time since the last lap (or the start) to `part` of `times`.
    pub fn lap(&mut self, times: &mut FrameTimes, part: Part) {
        let now = Instant::now();
        times.add(part, now.duration_since(self.last).as_secs_f64() * 1e3);
        self.last = now;
    }
}

/// The parts of a run of frames.
#[derive(Clone, Debug, Default)]
pub struct Profile {
    frames: Vec<FrameTimes>,
    /// Wall time between frames (ms), when known (the window).
    intervals: Vec<f64>,
}

impl Profile {
    /// No frames yet.
    pub fn new() -> Profile {
        Profile::default()
    }

    /// Frames profiled so far.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Whether no frame was profiled.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Record one frame's parts, and the wall time since the frame before (ms) if known.
    pub fn push(&mut self, times: FrameTimes, interval_ms: Option<f64>) {
        self.frames.push(times);
        self.intervals.extend(interval_ms);
    }

    /// A Markdown table: min, median and max (ms) of each part, of their sum, and of the wall
    /// time between frames when it was recorded; the GPU part's two passes when every frame
    /// has them from timestamp queries, else a line saying it is not split.
    pub fn table(&self) -> String {
        let stats = |mut v: Vec<f64>| -> String {
            if v.is_empty() {
                return "| — | — | — |".to_string();
            }
            v.sort_by(f64::total_cmp);
            let median = if v.len() % 2 == 1 {
                v[v.len() / 2]
            } else {
                0.5 * (v[v.len() / 2 - 1] + v[v.len() / 2])
            };
            format!("| {:.2} | {:.2} | {:.2} |", v[0], median, v[v.len() - 1])
        };
        let mut out = format!(
            "{} frames\n\n| part (ms) | min | median | max |\n|---|---:|---:|---:|\n",
            self.frames.len()
        );
        for p in Part::ALL {
            let v = self.frames.iter().map(|f| f.get(p)).collect();
            out += &format!("| {} {}\n", p.name(), stats(v));
            if p == Part::Gpu {
                let passes: Option<Vec<[f64; 2]>> = self.frames.iter().map(|f| f.passes).collect();
                if let Some(passes) = passes.filter(|v| !v.is_empty()) {
                    for (k, name) in ["scene pass", "egui pass"].into_iter().enumerate() {
                        let v = passes.iter().map(|p| p[k]).collect();
                        out += &format!("| ↳ {name} (GPU timestamps) {}\n", stats(v));
                    }
                }
            }
        }
        let v = self.frames.iter().map(FrameTimes::total).collect();
        out += &format!("| all parts {}\n", stats(v));
        if !self.intervals.is_empty() {
            out += &format!(
                "| wall time between frames {}\n",
                stats(self.intervals.clone())
            );
        }
        if self.frames.iter().any(|f| f.passes.is_none()) {
            out += "\nGPU part not split into passes: no timestamp queries on this adapter\n";
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_has_each_part_and_the_median() {
        let mut p = Profile::new();
        for k in [3.0, 1.0, 2.0] {
            let mut t = FrameTimes::default();
            t.add(Part::Gpu, k);
            t.add(Part::Sim, 1.0);
            p.push(t, Some(10.0 * k));
        }
        let table = p.table();
        assert!(table.starts_with("3 frames"), "{table}");
        assert!(
            table.contains("| GPU (submit + wait) | 1.00 | 2.00 | 3.00 |"),
            "{table}"
        );
        assert!(
            table.contains("| all parts | 2.00 | 3.00 | 4.00 |"),
            "{table}"
        );
        assert!(
            table.contains("| wall time between frames | 10.00 | 20.00 | 30.00 |"),
            "{table}"
        );
        assert_eq!(p.len(), 3);
        assert!(table.contains("not split into passes"), "{table}");
        assert!(!table.contains("scene pass"), "{table}");
    }

    #[test]
    fn timestamps_split_the_gpu_part_into_its_passes() {
        let mut p = Profile::new();
        for k in [1.0, 3.0, 2.0] {
            let mut t = FrameTimes::default();
            t.add(Part::Gpu, 10.0 * k);
            t.passes = Some([k, 4.0 * k]);
            p.push(t, None);
        }
        let table = p.table();
        assert!(
            table.contains("| ↳ scene pass (GPU timestamps) | 1.00 | 2.00 | 3.00 |"),
            "{table}"
        );
        assert!(
            table.contains("| ↳ egui pass (GPU timestamps) | 4.00 | 8.00 | 12.00 |"),
            "{table}"
        );
        // The passes are inside the GPU part, not added to the frame's total.
        assert!(
            table.contains("| all parts | 10.00 | 20.00 | 30.00 |"),
            "{table}"
        );
        assert!(!table.contains("not split"), "{table}");
        let t = FrameTimes {
            passes: Some([1.0, 2.5]),
            ..FrameTimes::default()
        };
        assert!(
            t.line().ends_with("(scene pass 1.0, egui pass 2.5)"),
            "{}",
            t.line()
        );
    }
}

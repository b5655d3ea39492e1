//! `safe-lirl sweep`: rows equal single runs, the same rows on 1 and 2 threads and from merged
//! shards, `--resume` finishes an interrupted sweep without re-running its rows, bad input is
//! refused before any run, and the figures render headless. Short runs (2-3 s simulated).

use crate::common::fixtures::fresh_path;
use safe_lirl::exit::Failure;
use safe_lirl::scenario::{ControllerKind, PAPER_TOML, Scenario};
use safe_lirl::sim::Simulation;
use safe_lirl::sweep::{self, Row, SweepOptions};
use std::path::{Path, PathBuf};
use std::process::Command;

/// A small sweep: two λ1 values × proposed, lit, nominal × seeds 1..2 × 2 random starts,
/// 2 s each (24 rows).
fn small(out: &Path) -> SweepOptions {
    let mut o = SweepOptions::new(out);
    o.sets = vec!["duration=2".into()];
    o.vary = vec!["step1.lambda=0.13,0.3".into()];
    o.controllers = Some("proposed,lit,nominal".into());
    o.seeds = Some("2".into());
    o.random_starts = Some(2);
    o
}

/// runs.csv with the wall-time column blanked.
fn runs_without_wall(dir: &Path) -> String {
    let text = read(dir, "runs.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let wall = header
        .iter()
        .position(|h| *h == "wall_s")
        .expect("a wall_s column");
    let mut out = header.join(",") + "\n";
    for l in lines {
        let mut cells: Vec<&str> = l.split(',').collect();
        cells[wall] = "";
        out += &(cells.join(",") + "\n");
    }
    out
}

fn read(dir: &Path, file: &str) -> String {
    std::fs::read_to_string(dir.join(file)).expect("an output file")
}

fn without_wall(rows: &[Row]) -> Vec<Row> {
    rows.iter()
        .map(|r| Row {
            wall_s: 0.0,
            ..r.clone()
        })
        .collect()
}

#[test]
fn rows_equal_single_runs_and_threads_and_shards_give_the_same_rows() {
    let one = fresh_path("sweep", "threads1");
    let mut o = small(&one);
    o.threads = Some(1);
    let a = sweep::sweep(&o).unwrap();
    assert_eq!(a.rows.len(), 2 * 3 * 2 * 2);
    assert_eq!((a.threads, a.ran), (1, 24));

    // A row is its own run: the pose and seed it prints give the same digest (two in-process
    // rows of different grid points and controllers, one through the CLI's `run`).
    for i in [1, 20] {
        let r = &a.rows[i];
        let sets = vec![
            "duration=2".to_string(),
            format!("step1.lambda={}", r.values[0]),
            format!("seed={}", r.seed),
            format!(
                "initial_pose=[{:?},{:?},{:?}]",
                r.pose[0], r.pose[1], r.pose[2]
            ),
        ];
        let s = Scenario::from_toml_str(PAPER_TOML, &sets).unwrap();
        let mut sim = Simulation::new(&s, ControllerKind::parse(&r.controller).unwrap());
        sim.run();
        assert_eq!(sim.trace_digest(), r.trace_digest, "row {i}");
    }
    let r = &a.rows[a.rows.len() - 1];
    let dir = fresh_path("sweep", "single-run");
    let out = Command::new(env!("CARGO_BIN_EXE_safe-lirl"))
        .args(["run", "--quiet", "--set", "duration=2", "--controller"])
        .arg(&r.controller)
        .arg("--seed")
        .arg(r.seed.to_string())
        .arg("--set")
        .arg(format!("step1.lambda={}", r.values[0]))
        .arg("--set")
        .arg(format!(
            "initial_pose=[{:?},{:?},{:?}]",
            r.pose[0], r.pose[1], r.pose[2]
        ))
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(read(&dir, "summary.json").contains(&r.trace_digest));

    // Two threads, and two shards merged: the same rows and byte-identical summaries.
    let two = fresh_path("sweep", "threads2");
    let mut o2 = small(&two);
    o2.threads = Some(2);
    let b = sweep::sweep(&o2).unwrap();
    assert_eq!(b.threads, 2);
    assert_eq!(without_wall(&a.rows), without_wall(&b.rows));
    let shards: Vec<PathBuf> = (1..=2)
        .map(|k| {
            let d = fresh_path("sweep", &format!("shard{k}"));
            let mut o = small(&d);
            o.shard = Some(format!("{k}/2"));
            let s = sweep::sweep(&o).unwrap();
            assert_eq!(s.rows.len(), 12);
            d
        })
        .collect();
    let merged = fresh_path("sweep", "merged");
    let m = sweep::merge(&shards, &merged, "test", false).unwrap();
    assert_eq!(without_wall(&a.rows), without_wall(&m));
    for d in [&two, &merged] {
        assert_eq!(runs_without_wall(&one), runs_without_wall(d));
        assert_eq!(read(&one, "summary.md"), read(d, "summary.md"));
        assert_eq!(read(&one, "summary.csv"), read(d, "summary.csv"));
    }
    // A shard left out is named, not merged silently.
    let Err(Failure::BadInput(e)) =
        sweep::merge(&shards[..1], &fresh_path("sweep", "half"), "test", false)
    else {
        panic!("a missing shard must be refused")
    };
    assert!(e.contains("12 of 24 rows missing"), "{e}");

    // --resume after an interruption: keep 5 rows and half of the 6th, as a killed sweep
    // leaves them; the rest is run, the 5 are not, and the result is the same sweep.
    let resumed = fresh_path("sweep", "resumed");
    std::fs::create_dir_all(&resumed).unwrap();
    std::fs::copy(one.join("sweep.json"), resumed.join("sweep.json")).unwrap();
    let text = read(&one, "runs.csv");
    let lines: Vec<&str> = text.lines().collect();
    // (cut inside the digest, the last field, so the line still has every column)
    let partial = format!(
        "{}\n{}",
        lines[..6].join("\n"),
        &lines[6][..lines[6].len() - 20]
    );
    std::fs::write(resumed.join("runs.csv"), partial).unwrap();
    let mut o3 = small(&resumed);
    o3.resume = true;
    let c = sweep::sweep(&o3).unwrap();
    assert_eq!(c.ran, 24 - 5, "the 5 complete rows are not run again");
    assert_eq!(runs_without_wall(&one), runs_without_wall(&resumed));
    assert_eq!(read(&one, "summary.md"), read(&resumed, "summary.md"));
    // The kept rows keep their own wall times: they were not re-run.
    assert_eq!(c.rows[..5], a.rows[..5]);
    // --resume of a different sweep is refused.
    let mut o4 = small(&resumed);
    o4.resume = true;
    o4.seeds = Some("3".into());
    assert!(matches!(sweep::sweep(&o4), Err(Failure::BadInput(_))));
}

#[test]
fn bad_input_is_one_line_before_any_run() {
    let dir = fresh_path("sweep", "bad");
    for (tweak, needle) in [
        (
            &(|o: &mut SweepOptions| o.vary = vec!["step1.lambda".into()])
                as &dyn Fn(&mut SweepOptions),
            "--vary `step1.lambda`",
        ),
        (
            &|o| o.vary = vec!["critic.beta_w=1:4:0".into()],
            "empty range",
        ),
        (&|o| o.vary = vec!["step1.lambdax=1,2".into()], "lambdax"),
        (
            &|o| o.vary = vec!["step1.lambda=0.1,-2".into()],
            "grid point step1.lambda=-2",
        ),
        (&|o| o.shard = Some("3/2".into()), "--shard `3/2`"),
        (
            &|o| o.controllers = Some("proposed,best".into()),
            "--controllers `best`",
        ),
        (&|o| o.seeds = Some("9..3".into()), "--seeds `9..3`"),
        (&|o| o.start_fraction = Some(1.5), "--start-fraction"),
        (
            &|o| o.preset = Some("everything".into()),
            "--preset `everything`",
        ),
        (&|o| o.sets.push("dt=-1".into()), "dt"),
    ] {
        let mut o = small(&dir);
        tweak(&mut o);
        match sweep::sweep(&o) {
            Err(Failure::BadInput(e)) => {
                assert!(e.contains(needle), "`{needle}` not in: {e}");
                assert_eq!(e.lines().count(), 1, "{e}");
            }
            Err(e) => panic!("{needle}: not bad input: {e}"),
            Ok(_) => panic!("{needle}: accepted"),
        }
        assert!(!dir.exists(), "{needle}: output written before the check");
    }
    // Through the CLI: exit 2, one line, nothing written.
    let out = Command::new(env!("CARGO_BIN_EXE_safe-lirl"))
        .args([
            "sweep",
            "--vary",
            "step1.lambda=0.1:0.3:2",
            "--shard",
            "3/2",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("--shard `3/2`"), "{err}");
    assert!(!dir.exists());
}

#[test]
fn figures_render_headless() {
    let dir = fresh_path("sweep", "figures");
    let mut o = small(&dir);
    o.vary.push("svd.delta0=0,0.01".into());
    o.controllers = Some("proposed,nominal".into());
    o.seeds = Some("1".into());
    o.random_starts = Some(2);
    o.figures = true;
    sweep::sweep(&o).unwrap();
    let mut stems: Vec<String> = std::fs::read_dir(dir.join("figures"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    stems.sort();
    assert_eq!(
        stems,
        [
            "box-cost-feedback.png",
            "box-cost.png",
            "box-iae.png",
            "heatmap-cost-feedback-nominal.png",
            "heatmap-cost-feedback-proposed.png",
            "violation-rate.png",
        ]
    );
    for s in &stems {
        let bytes = std::fs::read(dir.join("figures").join(s)).unwrap();
        let (w, h, rgba) = safe_lirl::render::decode_png(&bytes).unwrap();
        assert_eq!((w, h), (960, 640), "{s}");
        // Series are drawn in saturated colours; axes and text are grey.
        let coloured = rgba
            .chunks_exact(4)
            .filter(|p| {
                let (r, g, b) = (p[0] as i32, p[1] as i32, p[2] as i32);
                (r - g).abs().max((g - b).abs()).max((r - b).abs()) > 60
            })
            .count();
        assert!(coloured > 200, "{s}: {coloured} coloured pixels");
    }
    // The same rows draw the same figure.
    let again = fresh_path("sweep", "figures-again");
    sweep::merge(std::slice::from_ref(&dir), &again, "test", true).unwrap();
    assert_eq!(
        std::fs::read(dir.join("figures/box-iae.png")).unwrap(),
        std::fs::read(again.join("figures/box-iae.png")).unwrap()
    );
}

/// The portable build of the vector loops and the AVX2 build (where this CPU has AVX2 and FMA)
/// give the same rows bit for bit: every controller, the paper scenario and the paper-literal
/// one (other input sizes), two seeds, two random starts. On a CPU without AVX2 both sweeps run
/// the portable build and the test says so.
#[test]
fn portable_and_avx2_builds_give_the_same_rows() {
    let sweep = |name: &str, scenario: &str, portable: bool| {
        let dir = fresh_path("sweep", &format!("isa-{name}"));
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_safe-lirl"));
        cmd.args(["sweep", "--quiet", "--threads", "1", "--set", "duration=2"])
            .args([
                "--scenario",
                scenario,
                "--seeds",
                "2",
                "--random-starts",
                "2",
            ])
            .arg("--out")
            .arg(&dir);
        if portable {
            cmd.env("SAFE_LIRL_ISA", "portable");
        } else {
            cmd.env_remove("SAFE_LIRL_ISA");
        }
        let out = cmd.output().unwrap();
        // Exit 3 (a run diverged) still writes every row.
        assert!(
            matches!(out.status.code(), Some(0 | 3)),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let json = read(&dir, "sweep.json");
        let isa = if json.contains("\"instruction_set\": \"avx2\"") {
            "avx2"
        } else {
            "portable"
        };
        (runs_without_wall(&dir), isa)
    };
    for scenario in ["paper", "paper-literal"] {
        let (portable, isa_p) = sweep(&format!("{scenario}-p"), scenario, true);
        let (native, isa_n) = sweep(&format!("{scenario}-n"), scenario, false);
        assert_eq!(isa_p, "portable");
        if isa_n == "portable" {
            eprintln!("this CPU has no AVX2 + FMA: both sweeps ran the portable build");
        }
        assert_eq!(
            portable.lines().count(),
            25,
            "{scenario}: 6 controllers × 2 × 2 rows"
        );
        assert_eq!(portable, native, "{scenario}: portable vs {isa_n}");
    }
}

/// A sweep process killed mid-run (SIGKILL, then SIGINT on the resumed one) and resumed gives
/// the rows and the summaries of the sweep run in one piece (wall times aside).
#[test]
fn a_killed_sweep_resumes_to_the_uninterrupted_one() {
    let args = |out: &Path| -> Vec<String> {
        [
            "sweep",
            "--quiet",
            "--threads",
            "1",
            "--set",
            "duration=3",
            "--controllers",
            "proposed,lit,nominal",
            "--seeds",
            "1..4",
            "--random-starts",
            "2",
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([out.display().to_string()])
        .collect()
    };
    let bin = env!("CARGO_BIN_EXE_safe-lirl");
    let whole = fresh_path("sweep", "kill-whole");
    let st = Command::new(bin).args(args(&whole)).status().unwrap();
    assert!(st.success());
    let rows_of = |dir: &Path| {
        std::fs::read_to_string(dir.join("runs.csv"))
            .map(|t| t.lines().count().saturating_sub(1))
            .unwrap_or(0)
    };
    assert_eq!(rows_of(&whole), 24);

    let cut = fresh_path("sweep", "kill-cut");
    // Kill once with SIGKILL after a few rows, resume, and interrupt the resumed one with SIGINT.
    for (signal, resume) in [("KILL", false), ("INT", true)] {
        let before = rows_of(&cut);
        let mut a = args(&cut);
        if resume {
            a.push("--resume".into());
        }
        let mut child = Command::new(bin).args(&a).spawn().unwrap();
        let t0 = std::time::Instant::now();
        while rows_of(&cut) < before + 4 && t0.elapsed().as_secs() < 60 {
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let st = Command::new("kill")
            .args([format!("-{signal}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(st.success());
        let st = child.wait().unwrap();
        assert!(!st.success(), "{signal}: the sweep was interrupted");
        let n = rows_of(&cut);
        assert!(n > before && n < 24, "{signal}: {n} rows written");
    }
    let mut a = args(&cut);
    a.push("--resume".into());
    let st = Command::new(bin).args(&a).status().unwrap();
    assert!(st.success());
    assert_eq!(runs_without_wall(&whole), runs_without_wall(&cut));
    for file in ["summary.md", "summary.csv"] {
        assert_eq!(read(&whole, file), read(&cut, file), "{file}");
    }
}

/// A tiny sweep: nominal and lit × 1 seed × 3 starts, 0.5 s each (6 rows).
fn tiny(out: &Path) -> SweepOptions {
    let mut o = SweepOptions::new(out);
    o.sets = vec!["duration=0.5".into()];
    o.controllers = Some("nominal,lit".into());
    o.seeds = Some("1".into());
    o.random_starts = Some(3);
    o
}

fn bad_input(o: &SweepOptions, needles: &[&str]) {
    match sweep::sweep(o) {
        Err(Failure::BadInput(e)) => {
            assert_eq!(e.lines().count(), 1, "{e}");
            for n in needles {
                assert!(e.contains(n), "`{n}` not in: {e}");
            }
        }
        Err(e) => panic!("{needles:?}: not bad input (exit 2): {e}"),
        Ok(_) => panic!("{needles:?}: accepted"),
    }
}

/// `--resume` on a damaged folder is bad input (exit 2), duplicated rows are kept once (or
/// refused when they differ), sweep.json records the real thread count, and a folder of
/// another sweep is not overwritten without --resume.
#[test]
fn resume_and_the_out_folder_are_checked_as_input() {
    let dir = fresh_path("sweep", "resume-checks");
    let mut o = tiny(&dir);
    o.threads = Some(3);
    let a = sweep::sweep(&o).unwrap();
    assert_eq!((a.rows.len(), a.threads), (6, 3));
    let json = read(&dir, "sweep.json");
    assert!(json.contains("\"threads\": 3"), "{json}");
    let runs = read(&dir, "runs.csv");
    let lines: Vec<&str> = runs.lines().collect();

    // Duplicated rows (8 lines for 6 planned rows): kept once, summary of 6.
    let dup = format!("{}\n{}\n{}\n", lines.join("\n"), lines[1], lines[2]);
    std::fs::write(dir.join("runs.csv"), &dup).unwrap();
    let mut r = o.clone();
    r.resume = true;
    let b = sweep::sweep(&r).unwrap();
    assert_eq!((b.rows.len(), b.ran), (6, 0));
    assert_eq!(read(&dir, "runs.csv").lines().count(), 7);
    assert!(read(&dir, "summary.md").contains("6 runs of 6 planned"));

    // A duplicate that differs is refused.
    let mut changed: Vec<String> = lines[1].split(',').map(String::from).collect();
    let digest = changed.len() - 1;
    changed[digest] = "0".repeat(64);
    let conflict = format!("{}\n{}\n", lines.join("\n"), changed.join(","));
    std::fs::write(dir.join("runs.csv"), &conflict).unwrap();
    bad_input(&r, &["runs.csv", "row 0", "twice"]);

    // Garbage in runs.csv, and runs.csv without sweep.json: bad input, not a failed write.
    std::fs::write(dir.join("runs.csv"), b"\x00\xffnot,a\nsweep\n").unwrap();
    bad_input(&r, &["runs.csv"]);
    std::fs::write(dir.join("runs.csv"), &runs).unwrap();
    let json_path = dir.join("sweep.json");
    std::fs::rename(&json_path, dir.join("kept.json")).unwrap();
    bad_input(&r, &["--resume", "sweep.json"]);
    std::fs::rename(dir.join("kept.json"), &json_path).unwrap();

    // Another sweep into this folder without --resume: refused, nothing touched.
    let mut other = o.clone();
    other.seeds = Some("2".into());
    bad_input(&other, &["--out", "another sweep", "--resume"]);
    assert_eq!(read(&dir, "runs.csv"), runs);
    // The same sweep again is a re-run.
    assert_eq!(sweep::sweep(&o).unwrap().ran, 6);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Through the CLI: the bounds, negative values, `--start-fraction` alone, a line break in
/// `--vary` and an unparsable RAYON_NUM_THREADS are one line, exit 2, before anything.
#[test]
fn sweep_flags_are_refused_in_one_line_naming_the_option() {
    let dir = fresh_path("sweep", "flags");
    let out = dir.to_str().unwrap().to_string();
    let max = u64::MAX.to_string();
    let cases: Vec<(Vec<String>, &[&str])> = vec![
        (
            vec!["--vary".into(), "step1.lambda=0.1:0.3:1000000000".into()],
            &["--vary", "at most 100000"],
        ),
        (
            vec!["--seeds".into(), "1..1000000000".into()],
            &["--seeds", "at most 1000000"],
        ),
        (
            vec!["--seeds".into(), format!("0..{max}")],
            &["--seeds", "at most 1000000"],
        ),
        (
            vec!["--random-starts".into(), "1000000000".into()],
            &["--random-starts", "0 to 100000"],
        ),
        (
            vec!["--random-starts".into(), max.clone()],
            &["--random-starts", "0 to 100000"],
        ),
        (
            vec![
                "--vary".into(),
                "step1.lambda=0.1:0.3:100000".into(),
                "--vary".into(),
                "step2.lambda=0.1:0.3:100000".into(),
            ],
            &["--vary", "grid points", "at most 10000"],
        ),
        (
            vec!["--threads".into(), "100000000".into()],
            &["--threads `100000000`", "1 to 256"],
        ),
        (vec!["--threads".into(), "-1".into()], &["--threads `-1`"]),
        (vec!["--seeds".into(), "-3".into()], &["--seeds `-3`"]),
        (
            vec!["--random-starts".into(), "-1".into()],
            &["--random-starts `-1`"],
        ),
        (
            vec!["--start-fraction".into(), "0.5".into()],
            &["--start-fraction", "--random-starts"],
        ),
        (
            vec!["--start-fraction".into(), "-0.5".into()],
            &["--start-fraction"],
        ),
        (
            vec!["--vary".into(), "step1.lambda=0.1,\n0.2".into()],
            &["--vary", "line break"],
        ),
        (
            vec!["--resume".into(), "--traces".into()],
            &["--traces with --resume"],
        ),
        (
            vec!["--controllers".into(), "best".into()],
            &["--controllers `best`", "irl-pi"],
        ),
    ];
    let run = |args: &[String], env: Option<&str>| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_safe-lirl"));
        c.arg("sweep").args(args).arg("--out").arg(&out);
        if let Some(v) = env {
            c.env("RAYON_NUM_THREADS", v);
        }
        c.output().unwrap()
    };
    let check = |o: std::process::Output, needles: &[&str], what: &str| {
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{what}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{what}: not one line: {err}");
        for n in needles {
            assert!(err.contains(n), "{what}: `{n}` not in: {err}");
        }
    };
    for (args, needles) in &cases {
        check(run(args, None), needles, &format!("{args:?}"));
        assert!(!dir.exists(), "{args:?}: wrote {out}");
    }
    check(
        run(&[], Some("abc")),
        &["RAYON_NUM_THREADS `abc`"],
        "RAYON_NUM_THREADS=abc",
    );
    assert!(!dir.exists());
}

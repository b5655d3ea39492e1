//! Property tests (proptest) of loading: random edits of the built-in scenarios (numbers set to
//! extremes, values of the wrong type, keys removed or added, lists emptied or lengthened) and
//! random `--set` strings. Loading never panics; it either validates, and then the run's needs
//! are inside every bound and building and stepping it allocates nothing past
//! [`LARGEST_ALLOCATION`], or it returns one line naming a field. `PROPTEST_CASES` sets the
//! case count (default 256 per property); `tests/fuzz/corpus.txt` keeps every case that ever
//! failed, checked on every run.

use proptest::prelude::*;
use safe_lirl::scenario::{BUILTINS, ControllerKind, Needs, Scenario};
use safe_lirl::sim::Simulation;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// No single allocation of loading, building or stepping a run may pass this (the largest a
/// valid scenario can ask for is a 2000 × 2000 Jacobian, 32 MB).
const LARGEST_ALLOCATION: usize = 64 << 20;

/// The system allocator, noting the largest request.
struct Counting;

static LARGEST: AtomicUsize = AtomicUsize::new(0);

#[expect(
    unsafe_code,
    reason = "a global allocator is an unsafe trait; this one forwards to System"
)]
// SAFETY: every method forwards its arguments unchanged to the system allocator.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LARGEST.fetch_max(new_size, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// A key or an index on the way to a value.
#[derive(Clone, Debug)]
enum Part {
    Key(String),
    Index(usize),
}

/// Every value of `v` (tables and arrays too) with its path.
fn paths(v: &toml::Value, at: &mut Vec<Part>, out: &mut Vec<Vec<Part>>) {
    if !at.is_empty() {
        out.push(at.clone());
    }
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                at.push(Part::Key(k.clone()));
                paths(x, at, out);
                at.pop();
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                at.push(Part::Index(i));
                paths(x, at, out);
                at.pop();
            }
        }
        _ => {}
    }
}

fn dotted(path: &[Part]) -> String {
    path.iter()
        .map(|p| match p {
            Part::Key(k) => k.clone(),
            Part::Index(i) => i.to_string(),
        })
        .collect::<Vec<_>>()
        .join(".")
}

/// The built-in scenarios as TOML documents, with every path in each.
fn documents() -> Vec<(toml::Value, Vec<Vec<Part>>)> {
    BUILTINS
        .iter()
        .map(|(_, text)| {
            let doc = toml::Value::Table(text.parse().expect("a built-in parses"));
            let mut all = Vec::new();
            paths(&doc, &mut Vec::new(), &mut all);
            (doc, all)
        })
        .collect()
}

/// Numbers at the extremes: zero, negative, non-finite, the ends of f64 and of the integers.
fn extreme() -> impl Strategy<Value = toml::Value> {
    use toml::Value::{Float, Integer};
    prop_oneof![
        prop::sample::select(vec![
            Float(0.0),
            Float(-0.0),
            Float(-1.0),
            Float(f64::INFINITY),
            Float(f64::NEG_INFINITY),
            Float(f64::NAN),
            Float(1e308),
            Float(-1e308),
            Float(1e-308),
            Float(5e-324),
            Float(1e-12),
            Float(1e12),
            Float(0.5),
            Integer(0),
            Integer(1),
            Integer(-1),
            Integer(i64::MAX),
            Integer(i64::MIN),
            Integer(65_536),
            Integer(1 << 32),
            Integer(1_000_000_000),
        ]),
        any::<f64>().prop_map(Float),
        any::<i64>().prop_map(Integer),
    ]
}

/// Values of every other type, and structures.
fn wrong_type() -> impl Strategy<Value = toml::Value> {
    use toml::Value;
    prop_oneof![
        "[a-z_]{0,8}".prop_map(Value::String),
        any::<bool>().prop_map(Value::Boolean),
        Just(Value::Array(vec![])),
        prop::collection::vec(extreme(), 1..5).prop_map(Value::Array),
        Just(Value::Table(toml::Table::new())),
        extreme().prop_map(|x| {
            let mut t = toml::Table::new();
            t.insert("kind".into(), Value::String("circle".into()));
            t.insert("x".into(), x);
            Value::Table(t)
        }),
    ]
}

/// One edit of a document at the path with this index (taken modulo the path count).
#[derive(Clone, Debug)]
enum Edit {
    Set(usize, toml::Value),
    Remove(usize),
    AddKey(usize, toml::Value),
    /// An array: emptied, or its first element repeated this many more times.
    Resize(usize, usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        4 => (any::<usize>(), extreme()).prop_map(|(i, v)| Edit::Set(i, v)),
        2 => (any::<usize>(), wrong_type()).prop_map(|(i, v)| Edit::Set(i, v)),
        1 => any::<usize>().prop_map(Edit::Remove),
        1 => (any::<usize>(), extreme()).prop_map(|(i, v)| Edit::AddKey(i, v)),
        1 => (any::<usize>(), 0usize..40).prop_map(|(i, n)| Edit::Resize(i, n)),
    ]
}

fn at_mut<'a>(v: &'a mut toml::Value, path: &[Part]) -> Option<&'a mut toml::Value> {
    let mut cur = v;
    for p in path {
        cur = match (cur, p) {
            (toml::Value::Table(t), Part::Key(k)) => t.get_mut(k)?,
            (toml::Value::Array(a), Part::Index(i)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

fn apply(doc: &mut toml::Value, all: &[Vec<Part>], e: &Edit) {
    let pick = |i: usize| &all[i % all.len()];
    match e {
        Edit::Set(i, v) => {
            if let Some(slot) = at_mut(doc, pick(*i)) {
                *slot = v.clone();
            }
        }
        Edit::Remove(i) => {
            let path = pick(*i);
            let (last, parent) = path.split_last().expect("paths are not empty");
            match (at_mut(doc, parent), last) {
                (Some(toml::Value::Table(t)), Part::Key(k)) => {
                    t.remove(k);
                }
                (Some(toml::Value::Array(a)), Part::Index(i)) if *i < a.len() => {
                    a.remove(*i);
                }
                _ => {}
            }
        }
        Edit::AddKey(i, v) => {
            if let Some(toml::Value::Table(t)) = at_mut(doc, pick(*i)) {
                t.insert("no_such_key".into(), v.clone());
            } else if let toml::Value::Table(t) = doc {
                t.insert("no_such_key".into(), v.clone());
            }
        }
        Edit::Resize(i, n) => {
            if let Some(toml::Value::Array(a)) = at_mut(doc, pick(*i)) {
                match (a.first().cloned(), n) {
                    (_, 0) | (None, _) => a.clear(),
                    (Some(first), n) => a.extend(std::iter::repeat_n(first, *n)),
                }
            }
        }
    }
}

/// The property of every load: no panic (proptest reports one), and either a valid scenario
/// whose needs are inside the bounds and whose first steps allocate nothing past the limit,
/// or one line naming a field.
fn check(
    loaded: Result<Scenario, safe_lirl::scenario::ScenarioError>,
) -> Result<(), TestCaseError> {
    match loaded {
        Ok(s) => {
            let n = Needs::of(&s);
            prop_assert!(
                n.steps.is_some_and(|x| x <= safe_lirl::scenario::MAX_STEPS),
                "{n:?}"
            );
            for kind in [ControllerKind::Proposed, ControllerKind::Lit] {
                let mut sim = Simulation::new(&s, kind);
                for _ in 0..3 {
                    if !sim.step() {
                        break;
                    }
                }
            }
        }
        Err(e) => {
            let e = e.to_string();
            prop_assert!(!e.contains('\n'), "not one line: {e}");
            prop_assert!(e.contains('`'), "names no field: {e}");
        }
    }
    let largest = LARGEST.load(Ordering::Relaxed);
    prop_assert!(
        largest <= LARGEST_ALLOCATION,
        "an allocation of {largest} bytes"
    );
    Ok(())
}

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(256);
    ProptestConfig {
        cases,
        ..ProptestConfig::default()
    }
}

/// A `--set` value as text: extremes, other types, structures, line breaks, junk.
fn set_value() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "nan",
            "inf",
            "-inf",
            "+inf",
            "1e308",
            "-1e308",
            "1e-308",
            "5e-324",
            "-0",
            "0",
            "-1",
            "9223372036854775807",
            "9223372036854775808",
            "18446744073709551616",
            "99999999999999999999",
            "0x10",
            "1_000",
            "[]",
            "[1, 2, 3]",
            "[nan, inf]",
            "{ a = 1 }",
            "\"text\"",
            "true",
            "",
            "=",
            "[",
            "\"",
            "1\nseed = 7",
            "2\r\n",
            "[[1]]",
            "1979-05-27",
        ])
        .prop_map(str::to_string),
        extreme().prop_map(|v| v.to_string()),
        "[ -~]{0,12}",
    ]
}

fn set_key(all: &[Vec<Part>]) -> impl Strategy<Value = String> {
    let keys: Vec<String> = all.iter().map(|p| dotted(p)).collect();
    prop_oneof![
        8 => prop::sample::select(keys),
        1 => "[a-z0-9._]{0,14}",
    ]
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn random_scenario_edits_validate_or_name_a_field(
        which in 0usize..BUILTINS.len(),
        edits in prop::collection::vec(edit(), 1..5),
    ) {
        let docs = documents();
        let (doc, all) = &docs[which];
        let mut doc = doc.clone();
        for e in &edits {
            apply(&mut doc, all, e);
        }
        // Some edits cannot be written back as TOML (a table after plain keys is fine; a
        // value the serializer refuses is not a loading case).
        let Ok(text) = toml::to_string(&doc) else { return Ok(()) };
        check(Scenario::from_toml_str(&text, &[]))?;
    }

    #[test]
    fn random_set_strings_validate_or_name_a_field(
        sets in prop::collection::vec((set_key(&documents()[0].1), set_value()), 1..4),
    ) {
        let sets: Vec<String> = sets.iter().map(|(k, v)| format!("{k}={v}")).collect();
        check(Scenario::from_toml_str(safe_lirl::scenario::PAPER_TOML, &sets))?;
    }
}

/// Every case that ever failed (the examples among them), one `--set` list per line
/// (`;`-separated, `\n` for a line break), checked on every run.
#[test]
fn the_regression_corpus_still_validates_or_names_a_field() {
    let corpus = include_str!("fuzz/corpus.txt");
    let mut n = 0;
    for line in corpus
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let sets: Vec<String> = line
            .split(';')
            .map(|s| s.trim().replace("\\n", "\n"))
            .collect();
        if let Err(e) = check(Scenario::from_toml_str(
            safe_lirl::scenario::PAPER_TOML,
            &sets,
        )) {
            panic!("{line}: {e}");
        }
        n += 1;
    }
    assert!(n >= 10, "the corpus holds {n} cases");
}

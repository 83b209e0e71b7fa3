//! Fuzzing the scenario loader with proptest.
//!
//! (a) Arbitrary bytes, and valid scenarios with bytes inserted, deleted or replaced, go to
//!     `scenario::parse` and (through a file) `scenario::load`: they must return, never panic,
//!     and an error must name the file.
//! (b) Well-formed TOML that is wrong: each scenario in `scenarios/` with keys deleted, renamed
//!     or added, values replaced by values of other types or by awkward floats (NaN, ±inf, -0,
//!     1e308, subnormals), list entries duplicated and ranges reversed. `parse` must return;
//!     an error must name the file, a place and a key; a success must be a usable scenario.
//!
//! The default case count keeps this file under a few seconds in release; search harder with
//! `PROPTEST_CASES=20000 cargo test --release --test fuzz`. Inputs that once failed are kept
//! in `tests/fuzz_corpus/` (replayed by `fuzz_corpus_replays`) and in
//! `tests/fuzz.proptest-regressions` (replayed by proptest itself).

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence};
use suspviz::{self as scenario, AnyScenario, Plan, Scenario, ScenarioError, VehicleScenario};
use toml::{Table, Value};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The valid scenarios shipped in `scenarios/`, as (file name, text).
fn scenarios() -> &'static [(String, String)] {
    static ALL: std::sync::OnceLock<Vec<(String, String)>> = std::sync::OnceLock::new();
    ALL.get_or_init(|| {
        let mut v: Vec<(String, String)> = std::fs::read_dir(repo().join("scenarios"))
            .expect("scenarios/")
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .map(|p| {
                (
                    format!("scenarios/{}", p.file_name().unwrap().to_string_lossy()),
                    std::fs::read_to_string(&p).unwrap(),
                )
            })
            .collect();
        v.sort();
        assert!(
            v.len() >= 6,
            "expected the six example scenarios, found {}",
            v.len()
        );
        v
    })
}

/// How long one parse may take (it takes microseconds): longer is a hang, reported as such.
const HANG: std::time::Duration = std::time::Duration::from_secs(10);

/// Runs `f` on its own thread and fails the case if it does not return within [`HANG`]
/// (the stuck thread is abandoned). A panic in `f` fails the case too.
fn within<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> Result<T, TestCaseError> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    match rx.recv_timeout(HANG) {
        Ok(v) => Ok(v),
        Err(std::sync::mpsc::RecvTimeoutError::Timeout) => Err(TestCaseError::fail(format!(
            "no answer within {HANG:?}: a hang"
        ))),
        Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
            Err(TestCaseError::fail("panicked (see the message above)"))
        }
    }
}

fn parse_within(
    file: &str,
    text: &str,
) -> Result<Result<AnyScenario, ScenarioError>, TestCaseError> {
    let (owned_file, owned_text) = (file.to_owned(), text.to_owned());
    within(move || scenario::parse_any(Path::new(&owned_file), &owned_text))
        .map_err(|e| TestCaseError::fail(format!("{e}\n--- text:\n{text}")))
}

/// Case count: `PROPTEST_CASES` if set, else `default` (small: the suite must stay fast).
fn config(default: u32) -> Config {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default);
    // Shrinking a hang costs HANG per step: bound it.
    Config {
        cases,
        max_shrink_iters: 1024,
        max_shrink_time: 120_000,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/fuzz.proptest-regressions"
        )))),
        ..Config::default()
    }
}

/// What every error must satisfy, whatever the input: it names the file and is one line.
fn check_error_shape(
    e: &ScenarioError,
    file: &str,
    text_lines: usize,
) -> Result<(), TestCaseError> {
    let shown = e.to_string();
    prop_assert!(
        shown.starts_with(file),
        "error does not start with the file name {file:?}: {shown}"
    );
    prop_assert!(
        !shown.contains('\n') && !shown.contains('\r'),
        "error is not one line: {shown:?}"
    );
    prop_assert!(!e.message.is_empty(), "error has no message: {shown}");
    prop_assert!(
        e.line <= text_lines + 1,
        "line {} is past the end of a {text_lines}-line text: {shown}",
        e.line
    );
    if e.line > 0 {
        prop_assert!(e.column >= 1, "column 0 with a line: {shown}");
        prop_assert!(
            shown.starts_with(&format!("{file}:{}:{}: ", e.line, e.column)),
            "place not shown: {shown}"
        );
    }
    if !e.key.is_empty() {
        prop_assert!(
            shown.contains(&format!(": {}: ", e.key)),
            "key {:?} not shown: {shown}",
            e.key
        );
    }
    Ok(())
}

/// What an accepted scenario must satisfy: everything the simulation relies on.
/// What an accepted scenario of either layout must hold.
fn check_accepted(s: &AnyScenario) -> Result<(), TestCaseError> {
    match s {
        AnyScenario::Quarter(s) => check_accepted_quarter(s),
        AnyScenario::TwoAxle(s) => check_accepted_two_axle(s),
    }
}

/// An accepted two-axle scenario: a vehicle whose every mass, inertia and stiffness is
/// physical at both loads, and a step that resolves it.
fn check_accepted_two_axle(s: &VehicleScenario) -> Result<(), TestCaseError> {
    prop_assert!(s.vehicle.validate().is_ok(), "accepted {:?}", s.vehicle);
    prop_assert!(s.sim.dt_s <= 0.01 && s.sim.steps() >= 2);
    prop_assert!(!s.speeds_kmh.is_empty() && !s.seeds.is_empty());
    for load in suspviz::physics::Load::BOTH {
        let b = s.vehicle.body(load);
        prop_assert!(
            b.body_mass_kg > 0.0 && b.body_pitch_inertia_kg_m2 > 0.0,
            "{b:?}"
        );
        prop_assert!(b.cg_from_front_axle_m.is_finite());
    }
    Ok(())
}

fn check_accepted_quarter(s: &Scenario) -> Result<(), TestCaseError> {
    let v = &s.vehicle;
    for (what, x) in [
        ("sprung_mass_empty_kg", v.sprung_mass_empty_kg),
        ("sprung_mass_full_kg", v.sprung_mass_full_kg),
        ("unsprung_mass_kg", v.unsprung_mass_kg),
        ("tire_stiffness", v.tire_stiffness_n_per_m),
        ("travel_limit_m", s.travel_limit_m),
        ("dt_s", s.sim.dt_s),
        ("duration_s", s.sim.duration_s),
        ("k0", s.initial.stiffness_n_per_m),
        ("c0", s.initial.damping_ns_per_m),
    ] {
        prop_assert!(x.is_finite() && x > 0.0, "accepted {what} = {x}");
    }
    prop_assert!(v.tire_damping_ns_per_m.is_finite() && v.tire_damping_ns_per_m >= 0.0);
    prop_assert!(v.sprung_mass_full_kg >= v.sprung_mass_empty_kg);
    prop_assert!(
        s.sim.warmup_s.is_finite() && s.sim.warmup_s >= 0.0 && s.sim.warmup_s < s.sim.duration_s
    );
    prop_assert!(s.sim.dt_s <= 0.01 && s.sim.steps() >= 2);
    prop_assert!(!s.speeds_kmh.is_empty() && !s.seeds.is_empty());
    prop_assert!(
        s.speeds_kmh.iter().all(|v| v / 3.6 > 0.0),
        "accepted a speed of 0 m/s: {:?}",
        s.speeds_kmh
    );
    for (i, x) in s.speeds_kmh.iter().enumerate() {
        prop_assert!(
            x.is_finite() && *x > 0.0 && !s.speeds_kmh[..i].contains(x),
            "accepted speeds {:?}",
            s.speeds_kmh
        );
    }
    for (i, x) in s.seeds.iter().enumerate() {
        prop_assert!(!s.seeds[..i].contains(x), "accepted seeds {:?}", s.seeds);
    }
    prop_assert!(
        s.total_runs() >= 1 && s.total_runs() <= s.max_runs,
        "{} runs, cap {}",
        s.total_runs(),
        s.max_runs
    );
    match &s.plan {
        Plan::Matching {
            stiffness_coefficients,
            damping_coefficients,
            ratios,
            weights,
        } => {
            for g in [stiffness_coefficients, damping_coefficients, ratios] {
                prop_assert!(!g.is_empty(), "accepted an empty grid");
                prop_assert!(
                    g.iter().all(|x| x.is_finite() && *x > 0.0),
                    "accepted grid {g:?}"
                );
                prop_assert!(
                    g.windows(2).all(|w| w[0] < w[1]),
                    "grid not strictly increasing: {g:?}"
                );
            }
            prop_assert!(
                weights.iter().all(|w| w.is_finite() && *w >= 0.0)
                    && weights.iter().sum::<f64>() > 0.0
            );
        }
        Plan::Design(d) => {
            prop_assert!(d.stiffness_n_per_m.is_finite() && d.stiffness_n_per_m > 0.0);
            for c in [d.tension_damping_ns_per_m, d.compression_damping_ns_per_m] {
                prop_assert!(c.is_finite() && c >= 0.0);
            }
            prop_assert!(s.map.is_none(), "accepted a [map] with a [design]");
        }
        Plan::MapOnly { weights } => {
            prop_assert!(s.map.is_some(), "a map-only plan without a map");
            prop_assert!(
                weights.iter().all(|w| w.is_finite() && *w >= 0.0)
                    && weights.iter().sum::<f64>() > 0.0
            );
        }
    }
    if let Some(m) = &s.map {
        prop_assert!(m.x != m.y, "accepted a map with one parameter on both axes");
        for g in [&m.x_coefficients, &m.y_coefficients] {
            prop_assert!(
                !g.is_empty()
                    && g.iter().all(|x| x.is_finite() && *x > 0.0)
                    && g.windows(2).all(|w| w[0] < w[1]),
                "accepted map grid {g:?}"
            );
        }
        prop_assert!(m.fixed.is_none_or(|v| v.is_finite() && v > 0.0));
    }
    prop_assert!(
        s.feasible_share > 0.0 && s.feasible_share <= 1.0,
        "accepted feasible_share {}",
        s.feasible_share
    );
    Ok(())
}

// ---------------------------------------------------------------------------------------
// (a) bytes

/// Parses `bytes` as text (lossily) and loads them from a file: neither may panic.
fn bytes_in(bytes: &[u8]) -> Result<(), TestCaseError> {
    let text = String::from_utf8_lossy(bytes);
    let lines = text.lines().count();
    match parse_within("fuzz.toml", &text)? {
        Ok(s) => check_accepted(&s)?,
        Err(e) => check_error_shape(&e, "fuzz.toml", lines)?,
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fuzz.toml");
    std::fs::write(&path, bytes).unwrap();
    let file = path.display().to_string();
    let path = path.clone();
    if let Err(e) = within(move || scenario::load_any(&path))? {
        check_error_shape(&e, &file, bytes.split(|&b| b == b'\n').count())?;
    }
    Ok(())
}

/// A byte edit of a valid file: position (as a fraction of its length), kind, byte.
#[derive(Debug, Clone)]
enum ByteEdit {
    Insert(f64, u8),
    Delete(f64, usize),
    Replace(f64, u8),
}

fn byte_edit() -> impl Strategy<Value = ByteEdit> {
    // Bytes that matter to TOML more often than chance, and any byte (invalid UTF-8 too).
    let byte = prop_oneof![
        3 => prop::sample::select(b"[]{}=\"'#.,\n -+_0123456789eEinfa\\".to_vec()),
        1 => any::<u8>(),
    ];
    prop_oneof![
        (0.0..1.0f64, byte.clone()).prop_map(|(p, b)| ByteEdit::Insert(p, b)),
        (0.0..1.0f64, 1..8usize).prop_map(|(p, n)| ByteEdit::Delete(p, n)),
        (0.0..1.0f64, byte).prop_map(|(p, b)| ByteEdit::Replace(p, b)),
    ]
}

fn apply_bytes(text: &str, edits: &[ByteEdit]) -> Vec<u8> {
    let mut b = text.as_bytes().to_vec();
    for e in edits {
        let at = |p: f64, len: usize| ((p * len as f64) as usize).min(len);
        match *e {
            ByteEdit::Insert(p, x) => {
                let i = at(p, b.len());
                b.insert(i, x);
            }
            ByteEdit::Delete(p, n) => {
                let i = at(p, b.len());
                let j = (i + n).min(b.len());
                b.drain(i..j);
            }
            ByteEdit::Replace(p, x) => {
                if !b.is_empty() {
                    let i = at(p, b.len() - 1);
                    b[i] = x;
                }
            }
        }
    }
    b
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..512)) {
        bytes_in(&bytes)?;
    }

    #[test]
    fn toml_like_text_never_panics(text in "([a-z_]{1,12}|[\\[\\]{}=\",.#\\n ]|[0-9.e+-]{1,8}|\"[A-Za-z_ ]{0,6}\"|inf|nan){0,60}") {
        bytes_in(text.as_bytes())?;
    }

    #[test]
    fn edited_scenarios_never_panic(which in 0..64usize, edits in prop::collection::vec(byte_edit(), 1..6)) {
        let (_, text) = &scenarios()[which % scenarios().len()];
        bytes_in(&apply_bytes(text, &edits))?;
    }
}

// ---------------------------------------------------------------------------------------
// (b) well-formed TOML that is wrong

/// One step of a path into a TOML document.
#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Key(String),
    Idx(usize),
}

/// Every value's path, depth first (tables and arrays included, the root excluded).
fn paths(v: &Value, prefix: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    match v {
        Value::Table(t) => {
            for (k, x) in t {
                prefix.push(Seg::Key(k.clone()));
                out.push(prefix.clone());
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                prefix.push(Seg::Idx(i));
                out.push(prefix.clone());
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

fn get_mut<'a>(v: &'a mut Value, path: &[Seg]) -> Option<&'a mut Value> {
    let mut cur = v;
    for s in path {
        cur = match (s, cur) {
            (Seg::Key(k), Value::Table(t)) => t.get_mut(k)?,
            (Seg::Idx(i), Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

#[derive(Debug, Clone)]
enum Mutation {
    /// Remove the key (or list entry) at a path.
    Delete(usize),
    /// Replace the value at a path.
    Replace(usize, Value),
    /// Append a copy of one entry of a list.
    DuplicateEntry(usize, usize),
    /// Swap `from` and `to` of a range.
    ReverseRange(usize),
    /// Add a key to a table.
    AddKey(usize, String, Value),
    /// Rename a key.
    RenameKey(usize, String),
}

fn awkward_float() -> impl Strategy<Value = f64> {
    prop_oneof![
        prop::sample::select(vec![
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -0.0,
            0.0,
            1e308,
            -1e308,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            1e-300,
            1e-12,
            1e-9,
            1e9,
            1e15,
            1e20,
            -1.0,
            0.5,
            1.0,
            2.0,
        ]),
        any::<f64>(),
        -1e4..1e4f64,
        0.0..200.0f64,
    ]
}

/// A value of any TOML type, with the scenario's own words among the strings.
fn any_value() -> impl Strategy<Value = Value> {
    let words = prop::sample::select(vec![
        "A",
        "C",
        "H",
        "Z",
        "c",
        "",
        "random",
        "hybrid",
        "single_pulse",
        "sine",
        "pulse_train",
        "random_pulse",
        "cosine",
        "triangle",
        "half_sine",
        "square",
        "x y",
        "../up",
        "1.0",
        "nan",
    ]);
    let leaf = prop_oneof![
        4 => awkward_float().prop_map(Value::Float),
        2 => prop_oneof![any::<i64>(), -3..40_000i64].prop_map(Value::Integer),
        1 => any::<bool>().prop_map(Value::Boolean),
        2 => words.prop_map(|s| Value::String(s.to_owned())),
        1 => "[ -~]{0,10}".prop_map(Value::String),
        1 => Just(Value::Datetime("1979-05-27T07:32:00Z".parse().unwrap())),
    ];
    leaf.prop_recursive(2, 12, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::Array),
            prop::collection::btree_map(
                prop::sample::select(vec![
                    "from",
                    "to",
                    "step",
                    "grade",
                    "duration_s",
                    "index1",
                    "x",
                    "kind"
                ])
                .prop_map(str::to_owned),
                inner,
                0..4
            )
            .prop_map(|m| Value::Table(m.into_iter().collect())),
        ]
    })
}

fn new_key() -> impl Strategy<Value = String> {
    prop_oneof![
        "[a-z_]{1,12}",
        prop::sample::select(vec![
            "dt",
            "speed_kmh",
            "wheelbase_m",
            "colour",
            "step",
            "from",
            "count",
            "grade",
            "segments"
        ])
        .prop_map(str::to_owned),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let sel = any::<usize>();
    prop_oneof![
        3 => sel.prop_map(Mutation::Delete),
        5 => (sel, any_value()).prop_map(|(s, v)| Mutation::Replace(s, v)),
        5 => (sel, awkward_float()).prop_map(|(s, f)| Mutation::Replace(s, Value::Float(f))),
        2 => (sel, any::<usize>()).prop_map(|(s, e)| Mutation::DuplicateEntry(s, e)),
        2 => sel.prop_map(Mutation::ReverseRange),
        1 => (sel, new_key(), any_value()).prop_map(|(s, k, v)| Mutation::AddKey(s, k, v)),
        1 => (sel, new_key()).prop_map(|(s, k)| Mutation::RenameKey(s, k)),
    ]
}

/// Applies a mutation; returns the top-level names it introduced (an added or renamed key).
fn apply(doc: &mut Value, m: &Mutation) -> Vec<String> {
    let mut all = Vec::new();
    paths(doc, &mut Vec::new(), &mut all);
    let pick = |s: usize, of: &[Vec<Seg>]| -> Option<Vec<Seg>> {
        (!of.is_empty()).then(|| of[s % of.len()].clone())
    };
    let mut introduced = Vec::new();
    match m {
        Mutation::Delete(s) => {
            if let Some(p) = pick(*s, &all) {
                let (last, parent) = p.split_last().unwrap();
                match (get_mut(doc, parent), last) {
                    (Some(Value::Table(t)), Seg::Key(k)) => {
                        t.remove(k);
                    }
                    (Some(Value::Array(a)), Seg::Idx(i)) => {
                        a.remove(*i);
                    }
                    _ => {}
                }
            }
        }
        Mutation::Replace(s, v) => {
            if let Some(p) = pick(*s, &all)
                && let Some(slot) = get_mut(doc, &p)
            {
                *slot = v.clone();
            }
        }
        Mutation::DuplicateEntry(s, e) => {
            let lists: Vec<Vec<Seg>> =
                all.iter().filter(|p| matches!(get_mut(&mut doc.clone(), p), Some(Value::Array(a)) if !a.is_empty())).cloned().collect();
            if let Some(p) = pick(*s, &lists)
                && let Some(Value::Array(a)) = get_mut(doc, &p)
            {
                let x = a[e % a.len()].clone();
                a.push(x);
            }
        }
        Mutation::ReverseRange(s) => {
            let ranges: Vec<Vec<Seg>> = all
                .iter()
                .filter(|p| matches!(get_mut(&mut doc.clone(), p), Some(Value::Table(t)) if t.contains_key("from") && t.contains_key("to")))
                .cloned()
                .collect();
            if let Some(p) = pick(*s, &ranges)
                && let Some(Value::Table(t)) = get_mut(doc, &p)
            {
                let from = t.remove("from").unwrap();
                let to = t.remove("to").unwrap();
                t.insert("from".into(), to);
                t.insert("to".into(), from);
            }
        }
        Mutation::AddKey(s, k, v) => {
            let mut tables: Vec<Vec<Seg>> = vec![vec![]];
            tables.extend(
                all.iter()
                    .filter(|p| matches!(get_mut(&mut doc.clone(), p), Some(Value::Table(_))))
                    .cloned(),
            );
            let p = pick(*s, &tables).unwrap();
            if p.is_empty() {
                introduced.push(k.clone());
            }
            if let Some(Value::Table(t)) = get_mut(doc, &p) {
                t.insert(k.clone(), v.clone());
            }
        }
        Mutation::RenameKey(s, k) => {
            let keys: Vec<Vec<Seg>> = all
                .iter()
                .filter(|p| matches!(p.last(), Some(Seg::Key(_))))
                .cloned()
                .collect();
            if let Some(p) = pick(*s, &keys) {
                let (last, parent) = p.split_last().unwrap();
                if parent.is_empty() {
                    introduced.push(k.clone());
                }
                if let (Some(Value::Table(t)), Seg::Key(old)) = (get_mut(doc, parent), last)
                    && let Some(v) = t.remove(old)
                {
                    t.insert(k.clone(), v);
                }
            }
        }
    }
    introduced
}

/// Top-level names of the format: an error's key must start with one of these (or with a
/// name the mutation added).
const ROOTS: [&str; 17] = [
    "axle",
    "seat",
    "name",
    "description",
    "vehicle",
    "limits",
    "initial",
    "road",
    "run",
    "matching",
    "design",
    "tire",
    "bump_stop",
    "rebound_stop",
    "damper",
    "spring",
    "map",
];

fn mutated_scenario_in(which: usize, mutations: &[Mutation]) -> Result<(), TestCaseError> {
    let (file, text) = &scenarios()[which % scenarios().len()];
    let mut doc = Value::Table(text.parse::<Table>().expect("example scenarios are TOML"));
    let mut introduced = Vec::new();
    for m in mutations {
        introduced.extend(apply(&mut doc, m));
    }
    let Value::Table(table) = doc else {
        unreachable!()
    };
    let Ok(mutated) = toml::to_string(&table) else {
        // A value toml cannot write (none known): nothing to test.
        return Ok(());
    };
    match parse_within(file, &mutated)? {
        Ok(s) => check_accepted(&s)
            .map_err(|e| TestCaseError::fail(format!("{e}\n--- accepted text:\n{mutated}"))),
        Err(e) => {
            let lines = mutated.lines().count();
            check_error_shape(&e, file, lines)
                .map_err(|f| TestCaseError::fail(format!("{f}\n--- text:\n{mutated}")))?;
            prop_assert!(
                e.line >= 1,
                "no place in the file: {e}\n--- text:\n{mutated}"
            );
            prop_assert!(!e.key.is_empty(), "no key: {e}\n--- text:\n{mutated}");
            let root = e.key.split(['.', '[']).next().unwrap_or_default();
            prop_assert!(
                ROOTS.contains(&root)
                    || introduced
                        .iter()
                        .any(|k| k == root || e.key.starts_with(k.as_str())),
                "key {:?} is not a key of the format: {e}\n--- text:\n{mutated}",
                e.key
            );
            Ok(())
        }
    }
}

proptest! {
    #![proptest_config(config(1024))]

    #[test]
    fn wrong_scenarios_are_refused_with_file_place_and_key(which in 0..64usize, mutations in prop::collection::vec(mutation(), 1..4)) {
        mutated_scenario_in(which, &mutations)?;
    }
}

// ---------------------------------------------------------------------------------------
// Fixed inputs

#[test]
fn every_example_scenario_is_valid() {
    for (file, text) in scenarios() {
        if let Err(e) = scenario::parse_any(Path::new(file), text) {
            panic!("{e}");
        }
    }
}

#[test]
fn one_mutation_of_each_kind_is_caught() {
    // The harness itself: a few mutations that must be refused, with the key they break.
    let c_grade = scenarios()
        .iter()
        .position(|(f, _)| f.ends_with("c_grade.toml"))
        .unwrap();
    let cases: Vec<(Mutation, &str)> = vec![
        (
            Mutation::ReverseRange(0),
            "matching.damping_coefficients.to",
        ),
        (
            Mutation::AddKey(0, "colour".into(), Value::Integer(1)),
            "colour",
        ),
    ];
    for (m, key) in cases {
        let (file, text) = &scenarios()[c_grade];
        let mut doc = Value::Table(text.parse::<Table>().unwrap());
        apply(&mut doc, &m);
        let Value::Table(t) = doc else { unreachable!() };
        let e = scenario::parse(Path::new(file), &toml::to_string(&t).unwrap())
            .expect_err("mutated scenario accepted");
        assert_eq!(e.key, key, "{m:?}: {e}");
    }
}

#[test]
fn deep_nesting_is_refused_not_a_stack_overflow() {
    for (open, close) in [("[", "]"), ("{a=", "}")] {
        let text = format!(
            "name = \"x\"\nz = {}1{}\n",
            open.repeat(50_000),
            close.repeat(50_000)
        );
        let e = scenario::parse(Path::new("deep.toml"), &text).expect_err("accepted");
        assert!(e.to_string().starts_with("deep.toml:2:"), "{e}");
    }
}

#[test]
fn fuzz_corpus_replays() {
    // Inputs found by fuzzing that once panicked or gave a poor error (one file each).
    let dir = repo().join("tests/fuzz_corpus");
    let entries = std::fs::read_dir(&dir).expect("tests/fuzz_corpus/");
    let mut n = 0;
    for e in entries.flatten().filter(|e| {
        e.file_name() != "README.md" && !e.file_name().to_string_lossy().starts_with('.')
    }) {
        let bytes = std::fs::read(e.path()).unwrap();
        if let Err(f) = bytes_in(&bytes) {
            panic!("{}: {f}", e.path().display());
        }
        n += 1;
    }
    assert!(n >= 5, "tests/fuzz_corpus/ lost files: {n} left");
}

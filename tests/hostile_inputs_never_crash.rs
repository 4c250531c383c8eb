//! Hostile input, bounded and seeded: graph files, parameter files and `--set` values
//! with the special values (0, −0, ±1e308, 1e-320, NaN, ±inf, 2⁶⁴ − 1 and others) put
//! into every parameter of every component of the shipped graphs, and mangled graph
//! files. Each input that loads is run for a short stop. Whatever happens: no panic,
//! no abort, the exit code is 0, 1 or 2, and whenever a run started its record is
//! readable.

mod common;

use shipland_framework::record::Record;
use std::path::Path;
use std::process::Output;

/// The special values, as RON text.
const SPECIAL: [&str; 16] = [
    "0.0",
    "-0.0",
    "1e308",
    "-1e308",
    "1e-320",
    "NaN",
    "inf",
    "-inf",
    "18446744073709551615",
    "-1",
    "1e9",
    "(1e308, -1e308, NaN)",
    "\"x\"",
    "true",
    "()",
    "[]",
];

/// A small deterministic generator (the test must be the same every time).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// The graph with its stop replaced by a short one, written beside the original so
/// that its relative paths still resolve.
fn short(graph: &str, stop_s: f64, tag: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(common::root().join(graph)).unwrap();
    let start = text.find("stop:").expect("a stop");
    let end = start + text[start..].find("),").expect("the stop ends") + 2;
    let text = format!("{}stop: (time_s: {stop_s}),{}", &text[..start], &text[end..]);
    let p = common::root()
        .join(Path::new(graph).parent().unwrap())
        .join(format!(".hostile-{tag}.ron"));
    std::fs::write(&p, text).unwrap();
    p
}

/// How many cases ended with each exit code (0, 1, 2), and how many were stopped slow.
#[derive(Default, Debug)]
struct Tally([usize; 4]);

impl Tally {
    fn add(&mut self, o: Option<Output>) {
        match o.and_then(|o| o.status.code()) {
            Some(c @ 0..=2) => self.0[c as usize] += 1,
            _ => self.0[3] += 1,
        }
    }
    /// The inputs must have exercised both sides: runs that ran, and refusals.
    fn both_sides(&self, what: &str) {
        println!(
            "{what}: exit 0: {}, exit 1: {}, exit 2: {}, stopped slow: {}",
            self.0[0], self.0[1], self.0[2], self.0[3]
        );
        assert!(self.0[0] + self.0[1] > 0 && self.0[2] > 0, "{what}: {self:?}");
    }
}

/// Runs `shipland` and checks the outcome holds up whatever it was. A run still going
/// after 20 s (a mangled base rate of 1e9 Hz, say: slow, not broken) is stopped and
/// not judged.
fn check(args: &[&str], out: &Path, what: &str) -> Option<Output> {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_shipland"))
        .args(args)
        .current_dir(common::root())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let t = std::time::Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if t.elapsed().as_secs() > 20 {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let o = child.wait_with_output().unwrap();
    let code = o.status.code();
    let stderr = common::text(&o.stderr);
    assert!(
        matches!(code, Some(0..=2)),
        "{what}: exit {code:?} (a crash?)\n{stderr}"
    );
    assert!(!stderr.contains("panicked at"), "{what}: a panic escaped\n{stderr}");
    assert!(stderr.len() < 20_000, "{what}: a {} byte message", stderr.len());
    if matches!(code, Some(0 | 1)) && out.join("record").exists() {
        Record::open(&out.join("record")).unwrap_or_else(|e| panic!("{what}: the record is unreadable: {e}"));
    }
    Some(o)
}

/// Every parameter of every component of the graph, as `path.param` keys (from the
/// schemas `shipland kinds` prints, through the library).
fn parameters(graph: &Path) -> Vec<String> {
    use shipland_framework::graph::build::{LoadOptions, load};
    let reg = common::registry();
    let model = load(graph, &reg, &LoadOptions::default()).unwrap();
    let mut keys = Vec::new();
    for b in &model.blocks {
        let schema = reg.get(&b.kind).unwrap().schema().unwrap();
        for f in &schema.fields {
            keys.push(format!("{}.{}", b.path, f.name));
        }
        keys.push(format!("{}.rate_hz", b.path));
    }
    keys
}

#[test]
fn special_values_in_any_parameter_never_crash_a_run() {
    let d = common::scratch("hostile_sets");
    let mut rng = Lcg(7);
    let mut cases = 0;
    let mut tally = Tally::default();
    for (graph, stop, tries) in [
        ("models/examples/signal_chain.ron", 0.5, 60),
        ("models/autoland_sea_state_3.ron", 0.3, 120),
        ("models/flight_past_ship.ron", 0.3, 60),
    ] {
        let g = short(graph, stop, &format!("sets-{cases}"));
        let keys = parameters(&g);
        for t in 0..tries {
            let key = &keys[rng.below(keys.len())];
            let value = SPECIAL[rng.below(SPECIAL.len())];
            let set = format!("{key}={value}");
            let out = d.join(format!("r{cases}-{t}"));
            tally.add(check(
                &[
                    "run",
                    g.to_str().unwrap(),
                    "--set",
                    &set,
                    "--out",
                    out.to_str().unwrap(),
                ],
                &out,
                &format!("{graph} --set {set}"),
            ));
            cases += 1;
        }
        std::fs::remove_file(&g).unwrap();
    }
    assert!(cases >= 240);
    tally.both_sides("--set");
}

#[test]
fn special_values_in_a_parameter_file_never_crash_a_run() {
    let d = common::scratch("hostile_params_files");
    let mut rng = Lcg(11);
    let mut tally = Tally::default();
    let fields = [
        "mass_kg",
        "wing_area_m2",
        "cd0",
        "k_induced",
        "cl_max",
        "cl_min",
        "cl_alpha_per_rad",
        "alpha_zero_lift_deg",
        "position_m",
        "airspeed_mps",
        "gamma_deg",
        "mu_deg",
    ];
    for t in 0..40 {
        let f = fields[rng.below(fields.len())];
        let v = SPECIAL[rng.below(SPECIAL.len())];
        std::fs::write(d.join("airframe.ron"), format!("({f}: {v})")).unwrap();
        let g = d.join("g.ron");
        std::fs::write(
            &g,
            r#"Graph(base_rate_hz: 100, stop: (time_s: 0.3), components: [
                (name: "air", kind: "point_mass_aircraft", params_file: "airframe.ron"),
                (name: "engine", kind: "engine"),
                (name: "autopilot", kind: "autopilot"),
            ], connections: [
                "autopilot.phi -> air.phi", "autopilot.n_z -> air.n_z", "autopilot.delta_t -> engine.delta_t",
                "air.trim_thrust -> engine.trim_thrust", "engine.thrust -> air.thrust", "engine.fuel_flow -> air.fuel_flow",
                "air.airspeed -> autopilot.airspeed", "air.gamma -> autopilot.gamma", "air.position -> autopilot.position",
            ], record: [(signals: ["*"])])"#,
        )
        .unwrap();
        let out = d.join(format!("r{t}"));
        tally.add(check(
            &["run", g.to_str().unwrap(), "--out", out.to_str().unwrap()],
            &out,
            &format!("params_file ({f}: {v})"),
        ));
    }
    tally.both_sides("params_file");
}

#[test]
fn mangled_graph_files_are_refused_or_run_never_crash() {
    let d = common::scratch("hostile_graph_files");
    let mut rng = Lcg(3);
    let mut tally = Tally::default();
    let sources = [
        "models/examples/signal_chain.ron",
        "models/examples/lag_campaign.ron",
        "models/examples/sensor_fleet.ron",
    ];
    for t in 0..150 {
        let src = sources[rng.below(sources.len())];
        let mut bytes = std::fs::read(common::root().join(src)).unwrap();
        match rng.below(5) {
            // Truncate.
            0 => {
                let n = rng.below(bytes.len());
                bytes.truncate(n);
            }
            // Flip a few bytes.
            1 => {
                for _ in 0..1 + rng.below(4) {
                    let i = rng.below(bytes.len());
                    bytes[i] ^= 1 << rng.below(8);
                }
            }
            // Put a special value in place of a number.
            2 => {
                let text = String::from_utf8_lossy(&bytes).into_owned();
                let nums: Vec<usize> = text
                    .char_indices()
                    .filter(|(i, c)| c.is_ascii_digit() && (*i == 0 || !text.as_bytes()[i - 1].is_ascii_alphanumeric()))
                    .map(|(i, _)| i)
                    .collect();
                if let Some(&at) = nums.get(rng.below(nums.len().max(1))) {
                    let end = at
                        + text[at..]
                            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
                            .unwrap_or(0);
                    let v = SPECIAL[rng.below(SPECIAL.len())];
                    bytes = format!("{}{v}{}", &text[..at], &text[end..]).into_bytes();
                }
            }
            // A huge count.
            3 => {
                let text = String::from_utf8_lossy(&bytes).into_owned();
                let n = ["0", "18446744073709551615", "4294967297", "100000000", "100001"][rng.below(5)];
                bytes = text
                    .replacen("kind: \"", &format!("count: {n}, kind: \""), 1)
                    .into_bytes();
            }
            // Deep nesting.
            _ => {
                let depth = 100 + rng.below(1000);
                let text = String::from_utf8_lossy(&bytes).into_owned();
                let deep = format!("{}1{}", "[".repeat(depth), "]".repeat(depth));
                bytes = text
                    .replacen("params: (", &format!("params: (x: {deep}, "), 1)
                    .into_bytes();
            }
        }
        let g = common::root()
            .join("models/examples")
            .join(format!(".hostile-file-{t}.ron"));
        std::fs::write(&g, &bytes).unwrap();
        let out = d.join(format!("r{t}"));
        tally.add(check(
            &["run", g.to_str().unwrap(), "--out", out.to_str().unwrap()],
            &out,
            &format!("mangled {src} (case {t})"),
        ));
        std::fs::remove_file(&g).unwrap();
    }
    tally.both_sides("mangled files");
}

/// A component that panics mid-run: the run stops with the block, the call and the
/// time, and its record and summary are closed and readable.
#[test]
fn a_panicking_component_stops_its_run_with_the_record_kept() {
    use shipland_framework::graph::build::{LoadOptions, load_def};
    use shipland_framework::graph::def::GraphDef;
    use shipland_framework::graph::file::StopSpec;
    let mut g = GraphDef::new("panics");
    g.set_base_rate_hz(10.0).set_stop(StopSpec {
        time_s: Some(5.0),
        when: vec![],
    });
    g.add("bug", "test_panic", "(at_s: 1.0)");
    g.record(&["*"], None);
    let model = load_def(&g, &common::registry(), &LoadOptions::default()).unwrap();
    let d = common::scratch("hostile_panic");
    let r = shipland_framework::run::run_to_dir(model, Path::new("(built in Rust)"), &d, &mut |_| {}).unwrap();
    let e = r.outcome.error.expect("the run stopped on the panic").to_string();
    assert!(
        e.starts_with("at t = 1 s: component bug: panicked in update(): index out of bounds"),
        "{e}"
    );
    let rec = Record::open(&d.join("record")).unwrap();
    assert_eq!(rec.end().stop_time, shipland_framework::time::Time(1_000_000_000));
    assert_eq!(
        rec.samples(0).unwrap().len(),
        11,
        "samples up to and including the stop"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["stop"]["kind"], "error");
    assert!(summary["error"].as_str().unwrap().contains("panicked in update()"));
}

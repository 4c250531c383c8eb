//! The `shipland` command line, end to end: help, `check`, `graph`, `run --set`,
//! `compare` (identical, different, truncated and corrupted records, with their
//! exit codes 0, 1 and 2), `kinds` and `export-csv` (and, when `SHIPLAND_PYTHON`
//! names a Python with pandas, that `pandas.read_csv` reads the export).
//!
//! Expected values come from the example graph `signal_chain.ron` and the
//! components' documented behaviour; error messages are pinned.

mod common;

use shipland_framework::math;
use shipland_framework::record::{Record, ulp_distance};
use shipland_framework::rng::RngStream;
use shipland_framework::time::Time;
use shipland_framework::value::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const GRAPH: &str = "models/examples/signal_chain.ron";
/// signal_chain: 20 s at 100 Hz, both ends included.
const SAMPLES: usize = 2001;
/// Its outputs, in path order, with their units (the integrator's is `m s`, the
/// others follow the sine's `m`); the probe has none.
const SIGNALS: [(&str, &str); 6] = [
    ("area.y", "m s"),
    ("jitter.y", "m"),
    ("mix.y", "m"),
    ("scale.y", "m"),
    ("smooth.y", "m"),
    ("wave.y", "m"),
];
/// The kinds of `components/src/generic`, in name order.
const GENERIC_KINDS: [&str; 9] = [
    "constant",
    "first_order_lag",
    "gain",
    "gaussian_noise",
    "integrator",
    "probe",
    "sine",
    "step",
    "sum",
];
/// One sample of its one record group: tag, group, time, six f64 values.
const SAMPLE_LEN: usize = 1 + 2 + 8 + 6 * 8;

fn ok(out: &Output) -> String {
    assert_eq!(out.status.code(), Some(0), "stderr: {}", common::text(&out.stderr));
    common::text(&out.stdout)
}

/// Runs signal_chain into a scratch folder with extra arguments; gives the folder
/// relative to the repository root (so that messages name it the same everywhere).
fn run_chain(name: &str, extra: &[&str]) -> String {
    let dir = common::rel(&common::scratch(name));
    let mut args = vec!["run", GRAPH, "--out", &dir];
    args.extend_from_slice(extra);
    ok(&common::shipland(&args));
    dir
}

fn f64_of(v: &Value) -> f64 {
    match v {
        Value::F64(x) => *x,
        other => panic!("not an f64: {other:?}"),
    }
}

/// The sine of signal_chain with amplitude `a`, at time `t`, as the block computes it.
fn wave(a: f64, t: Time) -> f64 {
    0.0 + a * math::sin(math::TAU * 0.25 * t.as_secs_f64() + 0.0)
}

#[test]
fn help_lists_every_command_and_each_command_its_arguments() {
    let top = ok(&common::shipland(&["--help"]));
    assert!(top.contains("Usage: shipland <COMMAND>"), "{top}");
    let commands: [(&str, &[&str]); 6] = [
        ("run", &["<GRAPH>", "--out <OUT>", "--seed <SEED>", "--set <K=V>"]),
        ("check", &["<GRAPH>", "--set <K=V>"]),
        ("graph", &["<GRAPH>", "--set <K=V>"]),
        ("compare", &["<A>", "<B>"]),
        ("export-csv", &["<RECORD>", "--signals <SIGNALS>", "--out <OUT>"]),
        ("kinds", &["[KIND]"]),
    ];
    for (cmd, args) in commands {
        assert!(
            top.lines().any(|l| l.split_whitespace().next() == Some(cmd)),
            "`shipland --help` does not list {cmd}:\n{top}"
        );
        let help = ok(&common::shipland(&[cmd, "--help"]));
        assert!(help.contains(&format!("Usage: shipland {cmd}")), "{help}");
        for a in args {
            assert!(
                help.contains(a),
                "`shipland {cmd} --help` does not mention {a}:\n{help}"
            );
        }
    }
}

#[test]
fn check_lists_each_component_with_its_rate_and_place() {
    let out = ok(&common::shipland(&["check", GRAPH]));
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(
        lines[0],
        "graph signal_chain: 7 components, 6 connections, base rate 100 Hz, seed 42"
    );
    assert_eq!(lines[1], "stop: at t = 20 s");
    assert_eq!(*lines.last().unwrap(), "ok");
    // The output pass: feedthrough edges wave → scale → mix and jitter → mix; the
    // lag, integrator and probe inputs add none. Kahn's algorithm taking the smallest
    // ready path: area, jitter, smooth, watch, wave (all ready), then scale, mix.
    let expected = [
        ("area", "integrator", 100, 1, ""),
        ("jitter", "gaussian_noise", 50, 2, ""),
        ("smooth", "first_order_lag", 10, 10, ""),
        ("watch", "probe", 10, 10, ""),
        ("wave", "sine", 100, 1, ""),
        ("scale", "gain", 100, 1, "after wave"),
        ("mix", "sum", 100, 1, "after jitter, scale"),
    ];
    let places: Vec<&str> = lines
        .iter()
        .copied()
        .filter(|l| {
            l.trim_start()
                .split_once(". ")
                .is_some_and(|(n, _)| n.parse::<usize>().is_ok())
        })
        .collect();
    assert_eq!(places.len(), expected.len(), "{out}");
    for (i, (line, (path, kind, hz, every, after))) in places.iter().zip(expected).enumerate() {
        let words: Vec<&str> = line.split_whitespace().collect();
        let place = format!("{}.", i + 1);
        let every = every.to_string();
        let hz = hz.to_string();
        let want = [
            place.as_str(),
            path,
            kind,
            hz.as_str(),
            "Hz",
            "(every",
            every.as_str(),
            "base",
            "steps)",
        ];
        assert_eq!(words[..9], want, "{line}");
        assert_eq!(words[9..].join(" "), after, "{line}");
    }
}

#[test]
fn graph_prints_dot_with_port_labels() {
    let dot = ok(&common::shipland(&["graph", GRAPH]));
    assert!(
        dot.starts_with("digraph \"signal_chain\" {\n") && dot.ends_with("}\n"),
        "{dot}"
    );
    // Nodes are numbered in path order; each shows its inputs left, outputs right.
    let paths = ["area", "jitter", "mix", "scale", "smooth", "watch", "wave"];
    let n = |p: &str| paths.iter().position(|q| *q == p).unwrap();
    for (p, ports) in [
        ("area", "{<i0> u}|area\\nintegrator @ 100 Hz|{<o0> y}"),
        ("mix", "{<i0> u1|<i1> u2}|mix\\nsum @ 100 Hz|{<o0> y}"),
        ("wave", "{}|wave\\nsine @ 100 Hz|{<o0> y}"),
        ("watch", "{<i0> u}|watch\\nprobe @ 10 Hz|{}"),
    ] {
        let node = format!("  n{} [label=\"{{{ports}}}\"];\n", n(p));
        assert!(dot.contains(&node), "no {node} in\n{dot}");
    }
    // One edge per connection, port to port, labelled with type and unit; dashed
    // where the input is not feedthrough.
    let edges = [
        ("wave", 0, "scale", 0, "f64 [m]", true),
        ("scale", 0, "mix", 0, "f64 [m]", true),
        ("jitter", 0, "mix", 1, "f64 [m]", true),
        ("mix", 0, "smooth", 0, "f64 [m]", false),
        ("smooth", 0, "area", 0, "f64 [m]", false),
        ("area", 0, "watch", 0, "f64 [m s]", false),
    ];
    for (from, o, to, i, label, ft) in edges {
        let style = if ft { "" } else { ", style=dashed" };
        let edge = format!("  n{}:o{o} -> n{}:i{i} [label=\"{label}\"{style}];\n", n(from), n(to));
        assert!(dot.contains(&edge), "no {edge} in\n{dot}");
    }
    assert_eq!(dot.matches(" -> ").count(), edges.len());
}

#[test]
fn compare_says_identical_or_names_the_first_divergence() {
    let a = run_chain("cli_compare_a", &[]);
    let b = run_chain("cli_compare_b", &[]);
    let same = common::shipland(&["compare", &a, &b]);
    assert_eq!(ok(&same), format!("identical ({SAMPLES} samples × 6 signals)\n"));

    // Another seed: the first difference is the noise at t = 0 (area.y comes first
    // in path order but starts at 0 in both), a draw of each seed's stream.
    let c = run_chain("cli_compare_seed", &["--seed", "43"]);
    let differ = common::shipland(&["compare", &a, &c]);
    assert_eq!(differ.status.code(), Some(1), "{}", common::text(&differ.stderr));
    let x = RngStream::new(42, "jitter", "noise").gaussian(0.0, 0.1);
    let y = RngStream::new(43, "jitter", "noise").gaussian(0.0, 0.1);
    assert!(ulp_distance(x, y).unwrap() > 1 << 20, "two seeds' draws are far apart");
    let d = y - x;
    let rel = d.abs() / x.abs().max(y.abs());
    assert_eq!(
        common::text(&differ.stdout),
        format!("differ at t = 0 s: signal jitter.y: {x:?} vs {y:?} (b − a = {d}, relative {rel})\n")
    );
}

/// A copy of a run's record, changed by `edit`, written next to it as `name`.
fn damaged_copy(run_dir: &str, name: &str, edit: impl FnOnce(&mut Vec<u8>)) -> String {
    let mut bytes = std::fs::read(Path::new(run_dir).join("record")).unwrap();
    edit(&mut bytes);
    let path = format!("{run_dir}/{name}");
    std::fs::write(&path, &bytes).unwrap();
    path
}

/// Where the samples start: after magic (8), version (4), header length (4) and header.
fn samples_start(record: &[u8]) -> usize {
    16 + u32::from_le_bytes(record[12..16].try_into().unwrap()) as usize
}

fn refused(a: &str, b: &str) -> String {
    let out = common::shipland(&["compare", a, b]);
    assert_eq!(out.status.code(), Some(2), "stdout: {}", common::text(&out.stdout));
    assert_eq!(common::text(&out.stdout), "");
    common::text(&out.stderr)
}

#[test]
fn compare_refuses_a_truncated_record() {
    let good = run_chain("cli_compare_truncated", &[]);
    let record = format!("{good}/record");
    let start = samples_start(&std::fs::read(&record).unwrap());

    // Cut inside the 11th sample: 10 whole samples, the last at t = 0.09 s.
    let len = start + 10 * SAMPLE_LEN + 20;
    let cut = damaged_copy(&good, "cut-in-sample", |b| b.truncate(len));
    assert_eq!(
        refused(&record, &cut),
        format!(
            "error: {cut}: truncated after 10 samples (last at t = 0.09 s): the file ends at byte {len}, inside sample 11; the run that wrote it did not finish; re-run it\n"
        )
    );
    // Cut after the last sample: the end block is missing.
    let len = start + SAMPLES * SAMPLE_LEN;
    let cut = damaged_copy(&good, "cut-before-end", |b| b.truncate(len));
    assert_eq!(
        refused(&cut, &record),
        format!(
            "error: {cut}: truncated after 2001 samples (last at t = 20 s): the file ends at byte {len}, where the next sample or the end block should start; the run that wrote it did not finish; re-run it\n"
        )
    );
}

#[test]
fn compare_refuses_a_corrupted_record() {
    let good = run_chain("cli_compare_corrupted", &[]);
    let record = format!("{good}/record");
    let bytes = std::fs::read(&record).unwrap();
    let start = samples_start(&bytes);

    // The tag byte of the 6th sample flipped: not a tag the format knows.
    let at = start + 5 * SAMPLE_LEN;
    assert_eq!(bytes[at], 0x53);
    let bad = damaged_copy(&good, "bad-tag", |b| b[at] ^= 0xff);
    assert_eq!(
        refused(&record, &bad),
        format!(
            "error: {bad}: corrupted at byte {at} (after sample 5 at t = 0.04 s): unknown tag byte 0xac (a sample starts with 0x53, the end block with 0x45); the file is damaged: restore it from a copy or re-run the simulation that wrote it\n"
        )
    );

    // A bit of a value flipped: every field still parses, only the checksum (the
    // last 32 bytes, a SHA-256 of all before them) catches it.
    let at = start + 7 * SAMPLE_LEN + 11 + 3;
    let bad = damaged_copy(&good, "bad-value", |b| b[at] ^= 0x01);
    let stored: String = bytes[bytes.len() - 32..].iter().map(|b| format!("{b:02x}")).collect();
    let body = format!("{good}/bad-value-body");
    let flipped = std::fs::read(&bad).unwrap();
    std::fs::write(&body, &flipped[..flipped.len() - 32]).unwrap();
    let message = refused(&bad, &record);
    match Command::new("sha256sum").arg(&body).output() {
        Ok(sum) if sum.status.success() => {
            let found = common::text(&sum.stdout).split_whitespace().next().unwrap().to_string();
            assert_eq!(
                message,
                format!(
                    "error: {bad}: checksum mismatch: the file is corrupted (expected {stored}, found {found}); restore it from a copy or re-run the simulation that wrote it\n"
                )
            );
        }
        _ => {
            println!("note: no sha256sum on this machine; checking the checksum message without its found hash");
            assert!(
                message.starts_with(&format!(
                    "error: {bad}: checksum mismatch: the file is corrupted (expected {stored}, found "
                )),
                "{message}"
            );
        }
    }
}

#[test]
fn run_set_changes_the_parameter_it_names() {
    let plain = run_chain("cli_set_plain", &[]);
    let set = run_chain("cli_set_amplitude", &["--set", "wave.amplitude=3"]);
    for (dir, a) in [(&plain, 2.0), (&set, 3.0)] {
        let r = Record::open(&Path::new(dir).join("record")).unwrap();
        let (w, s) = (r.series("wave.y").unwrap(), r.series("scale.y").unwrap());
        assert_eq!(w.len(), SAMPLES);
        for ((t, wv), (_, sv)) in w.iter().zip(&s) {
            assert_eq!(
                f64_of(wv).to_bits(),
                wave(a, *t).to_bits(),
                "amplitude {a}: wave.y at t = {t}"
            );
            assert_eq!(
                f64_of(sv).to_bits(),
                (0.5 * wave(a, *t)).to_bits(),
                "amplitude {a}: scale.y at t = {t}"
            );
        }
    }
    let differ = common::shipland(&["compare", &plain, &set]);
    assert_eq!(differ.status.code(), Some(1));
    // At t = 0 the sine is 0 whatever its amplitude; at 10 ms the mix is the first
    // signal, in path order, that depends on it.
    assert!(
        common::text(&differ.stdout).starts_with("differ at t = 0.01 s: signal mix.y: "),
        "{}",
        common::text(&differ.stdout)
    );
}

#[test]
fn kinds_lists_the_kinds_and_describes_one() {
    let list = ok(&common::shipland(&["kinds"]));
    let names: Vec<&str> = list.lines().map(|l| l.split_whitespace().next().unwrap()).collect();
    // Sorted, and holding every generic kind (model kinds join them as they come).
    assert!(names.is_sorted(), "{names:?}");
    for kind in GENERIC_KINDS {
        assert!(names.contains(&kind), "`shipland kinds` does not list {kind}:\n{list}");
    }
    assert!(
        list.lines().all(|l| l.split_whitespace().count() > 1),
        "a kind without a summary:\n{list}"
    );

    let sine = ok(&common::shipland(&["kinds", "sine"]));
    assert!(
        sine.starts_with(
            "sine: Sine source: y = offset + amplitude sin(2π f t + phase) (built in)\n\
             parameters (name, type [unit] = default, range):\n"
        ),
        "{sine}"
    );
    // The parameters with the types, units, defaults and ranges the sine's
    // documentation states, each followed by its description.
    for (row, description) in [
        (
            "amplitude     f64 = 1.0",
            "The wave's peak deviation from `offset`, in `unit`.",
        ),
        ("frequency_hz  f64 [Hz] = 1.0, in [0, inf)", "The wave's frequency."),
        ("phase_rad     f64 [rad] = 0.0", "The wave's phase at t = 0."),
        ("offset        f64 = 0.0", "The wave's mean value, in `unit`."),
        (
            "unit          string = \"1\"",
            "The unit of `y` (and of `amplitude` and `offset`); `\"1\"`: dimensionless.",
        ),
    ] {
        let lines: Vec<&str> = sine.lines().map(str::trim).collect();
        let at = lines.iter().position(|l| *l == row);
        assert!(at.is_some(), "no `{row}` in\n{sine}");
        assert_eq!(lines.get(at.unwrap() + 1), Some(&description), "{sine}");
    }
    let port = |text: &str, dir: &str| -> Vec<String> {
        let line = text
            .lines()
            .find(|l| l.split_whitespace().next() == Some(dir))
            .unwrap_or_else(|| panic!("no {dir} port in\n{text}"));
        line.split_whitespace().map(String::from).collect()
    };
    assert_eq!(port(&sine, "out")[..4], ["out", "y", "f64", "1"]);
    assert!(
        !sine.lines().any(|l| l.split_whitespace().next() == Some("in")),
        "the sine has no inputs:\n{sine}"
    );
    // The gain's input feeds straight through to its output.
    let gain = ok(&common::shipland(&["kinds", "gain"]));
    assert_eq!(port(&gain, "in")[..6], ["in", "u", "f64", "$u", "→", "y"]);

    let unknown = common::shipland(&["kinds", "sinee"]);
    assert_eq!(unknown.status.code(), Some(2));
    assert_eq!(
        common::text(&unknown.stderr),
        "error: unknown kind `sinee`; did you mean `sine`?\n"
    );
}

#[test]
fn export_csv_writes_a_header_with_units_and_a_row_per_sample() {
    let run = run_chain("cli_export_csv", &[]);
    let csv = ok(&common::shipland(&["export-csv", &run]));
    let lines: Vec<&str> = csv.lines().collect();
    let header: Vec<String> = std::iter::once("time_s".to_string())
        .chain(SIGNALS.iter().map(|(n, u)| format!("{n} [{u}]")))
        .collect();
    assert_eq!(lines[0], header.join(","));
    assert_eq!(lines.len(), 1 + SAMPLES);
    let record = Record::open(&Path::new(&run).join("record")).unwrap();
    let samples = record.samples(0).unwrap();
    for (n, (line, (t, values))) in lines[1..].iter().zip(samples).enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), 1 + SIGNALS.len(), "{line}");
        assert_eq!(*t, Time(n as u64 * 10_000_000));
        assert_eq!(cells[0].parse::<f64>().unwrap(), t.as_secs_f64(), "{line}");
        // Each cell parses back to the recorded bits; the sine's are its formula's.
        for (cell, v) in cells[1..].iter().zip(values) {
            assert_eq!(cell.parse::<f64>().unwrap().to_bits(), f64_of(v).to_bits(), "{line}");
        }
        assert_eq!(
            cells[6].parse::<f64>().unwrap().to_bits(),
            wave(2.0, *t).to_bits(),
            "{line}"
        );
    }

    // A selection, into a file.
    let out = format!("{run}/wave.csv");
    assert_eq!(
        ok(&common::shipland(&[
            "export-csv",
            &run,
            "--signals",
            "wave.*",
            "--out",
            &out
        ])),
        ""
    );
    let wave_csv = std::fs::read_to_string(common::root().join(&out)).unwrap();
    assert_eq!(wave_csv.lines().next(), Some("time_s,wave.y [m]"));
    assert_eq!(wave_csv.lines().count(), 1 + SAMPLES);

    pandas_reads(&common::root().join(format!("{run}/all.csv")), &csv, &header);
}

/// When `SHIPLAND_PYTHON` names a Python with pandas: `pandas.read_csv` gives one
/// row per sample, the header's columns, and floats throughout.
fn pandas_reads(path: &PathBuf, csv: &str, header: &[String]) {
    let Some(python) = std::env::var_os("SHIPLAND_PYTHON") else {
        println!("note: SHIPLAND_PYTHON is not set; skipping the pandas.read_csv check");
        return;
    };
    std::fs::write(path, csv).unwrap();
    let script = "import json, sys, pandas\n\
                  df = pandas.read_csv(sys.argv[1])\n\
                  print(json.dumps({'shape': list(df.shape), 'columns': list(df.columns), 'dtypes': sorted(set(str(t) for t in df.dtypes))}))\n";
    let out = Command::new(&python)
        .args(["-c", script])
        .arg(path)
        .output()
        .unwrap_or_else(|e| panic!("SHIPLAND_PYTHON={}: {e}", python.to_string_lossy()));
    let stderr = common::text(&out.stderr);
    if !out.status.success() && stderr.contains("No module named 'pandas'") {
        println!(
            "note: {} has no pandas; skipping the pandas.read_csv check",
            python.to_string_lossy()
        );
        return;
    }
    assert!(out.status.success(), "pandas.read_csv failed: {stderr}");
    let got: serde_json::Value = serde_json::from_str(&common::text(&out.stdout)).unwrap();
    assert_eq!(got["shape"], serde_json::json!([SAMPLES, header.len()]));
    assert_eq!(got["columns"], serde_json::json!(header));
    assert_eq!(got["dtypes"], serde_json::json!(["float64"]));
}

/// A graph whose record would be enormous is refused up front, with the estimate,
/// unless `--force`.
#[test]
fn an_enormous_record_is_refused_up_front() {
    let d = common::scratch("cli_huge_record");
    let g = d.join("huge.ron");
    std::fs::write(
        &g,
        r#"Graph(base_rate_hz: 1e9, stop: (time_s: 20.0), components: [(name: "w", kind: "sine")], record: [(signals: ["*"])])"#,
    )
    .unwrap();
    let out = common::shipland(&["run", g.to_str().unwrap(), "--out", d.join("r").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        common::text(&out.stderr).trim(),
        format!(
            "error: {}: its record would take up to 380.0 GB (its groups' rates up to the stop at 20 s); record fewer signals or at lower rates, stop sooner, or give --force",
            g.display()
        )
    );
    assert!(!d.join("r").exists(), "nothing is written for a refused run");
}

/// `shipland replay` and `compare --signals` as a user types them: the UAV replayed
/// from the calm autoland's run is identical where it was recorded.
#[test]
fn replay_and_compare_signals_on_the_command_line() {
    let d = common::scratch("cli_replay");
    let (run_dir, rep) = (d.join("run"), d.join("replay"));
    let r = common::shipland(&["run", "models/autoland_calm.ron", "--out", run_dir.to_str().unwrap()]);
    assert!(r.status.success(), "{}", common::text(&r.stderr));
    let r = common::shipland(&[
        "replay",
        "models/uav/silver_fox_uav.ron",
        "--from",
        run_dir.to_str().unwrap(),
        "--out",
        rep.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", common::text(&r.stderr));
    let said = common::text(&r.stdout);
    assert!(
        said.starts_with("replayed models/uav/silver_fox_uav.ron as `uav` from "),
        "{said}"
    );
    assert!(said.contains("compare: shipland compare --signals 'uav/*' "), "{said}");
    let c = common::shipland(&[
        "compare",
        "--signals",
        "uav/*",
        run_dir.to_str().unwrap(),
        rep.to_str().unwrap(),
    ]);
    assert_eq!(
        c.status.code(),
        Some(0),
        "{}{}",
        common::text(&c.stdout),
        common::text(&c.stderr)
    );
    assert!(common::text(&c.stdout).starts_with("identical ("));
    // The whole records differ (the run holds the ship, the replay does not).
    let all = common::shipland(&["compare", run_dir.to_str().unwrap(), rep.to_str().unwrap()]);
    assert_eq!(all.status.code(), Some(1));
    // A pattern that matches nothing is bad input.
    let bad = common::shipland(&[
        "compare",
        "--signals",
        "nosuch.*",
        run_dir.to_str().unwrap(),
        rep.to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(common::text(&bad.stderr).contains("no signal matches `nosuch.*`"));
}

//! `shipland montecarlo` and `merge`: the same `runs.csv`, byte for byte, for any
//! number of threads and for shards merged versus one process; an interrupted
//! campaign resumes without redoing or losing finished runs.

mod common;

use std::path::Path;

const GRAPH: &str = "models/examples/lag_campaign.ron";

fn mc(args: &[&str]) -> std::process::Output {
    let mut a = vec!["montecarlo", GRAPH];
    a.extend_from_slice(args);
    let out = common::shipland(&a);
    assert!(
        out.status.success(),
        "montecarlo {args:?}: {}",
        common::text(&out.stderr)
    );
    out
}

fn csv(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("runs.csv")).unwrap()
}

#[test]
fn runs_csv_is_identical_for_any_threads_and_for_merged_shards() {
    let d = common::scratch("campaign_threads_shards");
    let (one, two) = (d.join("one"), d.join("two"));
    mc(&["--runs", "40", "--threads", "1", "--out", one.to_str().unwrap()]);
    mc(&["--runs", "40", "--threads", "2", "--out", two.to_str().unwrap()]);
    let reference = csv(&one);
    assert_eq!(reference.lines().count(), 41, "a header and one row per run");
    assert_eq!(csv(&two), reference);

    let shards: Vec<_> = (0..3).map(|i| d.join(format!("shard{i}"))).collect();
    for (i, s) in shards.iter().enumerate() {
        mc(&[
            "--runs",
            "40",
            "--shard",
            &format!("{i}/3"),
            "--out",
            s.to_str().unwrap(),
        ]);
    }
    let merged = d.join("merged");
    let mut args = vec!["merge"];
    args.extend(shards.iter().map(|s| s.to_str().unwrap()));
    args.extend(["--out", merged.to_str().unwrap()]);
    let out = common::shipland(&args);
    assert!(out.status.success(), "{}", common::text(&out.stderr));
    assert_eq!(csv(&merged), reference);
    // The statistics too, to the last bit: they are taken over the rows in run order.
    let json = |dir: &Path| std::fs::read_to_string(dir.join("campaign.json")).unwrap();
    assert_eq!(json(&two), json(&one));
    let strip_shard = |t: String| t.replace("\"shard\": [\n    0,\n    1\n  ]", "");
    assert_eq!(strip_shard(json(&merged)), strip_shard(json(&one)));

    // Each run's row depends only on the campaign seed and its index: the first run of
    // shard 1 is run 13 (40 · 1/3 rounded down) and its row is the reference's.
    let shard1 = csv(&shards[1]);
    assert_eq!(shard1.lines().nth(1), reference.lines().nth(14));
}

#[test]
fn an_interrupted_campaign_resumes_without_redoing_runs() {
    let d = common::scratch("campaign_resume").join("c");
    mc(&["--runs", "30", "--out", d.to_str().unwrap()]);
    let full = csv(&d);
    // Simulate an interruption: keep 12 finished rows and half of the 13th.
    let rows = std::fs::read_to_string(d.join("rows.jsonl")).unwrap();
    let lines: Vec<&str> = rows.lines().collect();
    let kept = lines[..12].join("\n") + "\n" + &lines[12][..lines[12].len() / 2];
    std::fs::write(d.join("rows.jsonl"), kept).unwrap();
    std::fs::remove_file(d.join("runs.csv")).unwrap();
    let out = mc(&["--runs", "30", "--out", d.to_str().unwrap()]);
    let said = common::text(&out.stdout);
    assert!(said.contains("12 runs were already done, 18 run now"), "{said}");
    assert_eq!(csv(&d), full);
    // The kept rows are still the first lines, untouched.
    let after = std::fs::read_to_string(d.join("rows.jsonl")).unwrap();
    assert_eq!(after.lines().take(12).collect::<Vec<_>>(), lines[..12].to_vec());
}

#[test]
fn another_campaign_in_the_same_folder_is_refused() {
    let d = common::scratch("campaign_other").join("c");
    mc(&["--runs", "5", "--out", d.to_str().unwrap()]);
    let out = common::shipland(&["montecarlo", GRAPH, "--runs", "6", "--out", d.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = common::text(&out.stderr);
    assert!(
        err.contains("holds another campaign (graph models/examples/lag_campaign.ron, 5 runs, seed 3, shard 0/1, or the graph, its files or the models changed since); give another --out or delete that folder"),
        "{err}"
    );
}

#[test]
fn merging_incomplete_shards_names_the_missing_runs() {
    let d = common::scratch("campaign_missing");
    let s0 = d.join("s0");
    mc(&["--runs", "10", "--shard", "0/2", "--out", s0.to_str().unwrap()]);
    let out = common::shipland(&["merge", s0.to_str().unwrap(), "--out", d.join("m").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        common::text(&out.stderr).trim(),
        "error: 5 of 10 runs are missing (runs 5, 6, 7, 8, 9); finish their shards first"
    );
}

#[test]
fn drawn_parameters_reach_the_runs() {
    let d = common::scratch("campaign_draws").join("c");
    mc(&["--runs", "20", "--out", d.to_str().unwrap()]);
    let text = csv(&d);
    let head: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let tau = head.iter().position(|h| *h == "lag.tau_s").unwrap();
    let mut seen = std::collections::BTreeSet::new();
    for line in text.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        let t: f64 = cells[tau].parse().unwrap();
        assert!((0.2..1.0).contains(&t), "tau {t} outside Uniform(0.2, 1.0)");
        seen.insert(cells[tau].to_string());
    }
    assert_eq!(seen.len(), 20, "each run draws its own value");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("campaign.json")).unwrap()).unwrap();
    assert_eq!(summary["runs"], 20);
    assert_eq!(summary["runs_stopped_by_error"], 0);
}

#[test]
fn a_changed_parameter_file_is_not_resumed_silently() {
    let d = common::scratch("campaign_changed_file");
    let graph = std::fs::read_to_string(GRAPH).unwrap().replace(
        r#"(name: "lag", kind: "first_order_lag", params: (tau_s: 0.5)),"#,
        r#"(name: "lag", kind: "first_order_lag", params_file: "lag.ron"),"#,
    );
    assert!(
        graph.contains("params_file: \"lag.ron\""),
        "the example graph changed; update this test"
    );
    std::fs::write(d.join("g.ron"), graph).unwrap();
    std::fs::write(d.join("lag.ron"), "(y0: 0.0)").unwrap();
    let g = d.join("g.ron");
    let out_dir = d.join("c");
    let run = || {
        common::shipland(&[
            "montecarlo",
            g.to_str().unwrap(),
            "--runs",
            "4",
            "--out",
            out_dir.to_str().unwrap(),
        ])
    };
    assert!(run().status.success());
    std::fs::write(d.join("lag.ron"), "(y0: 0.5)").unwrap();
    let out = run();
    assert_eq!(
        out.status.code(),
        Some(2),
        "a campaign whose parameter file changed was resumed"
    );
    assert!(common::text(&out.stderr).contains("or the graph, its files or the models changed since"));
}

#[test]
fn set_applies_to_every_run() {
    let d = common::scratch("campaign_set");
    let (a, b) = (d.join("a"), d.join("b"));
    mc(&["--runs", "3", "--out", a.to_str().unwrap()]);
    mc(&["--runs", "3", "--out", b.to_str().unwrap(), "--set", "input.final=2.0"]);
    let last = |dir: &Path| -> Vec<f64> {
        let text = csv(dir);
        let head: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        let col = head.iter().position(|h| *h == "out.last").unwrap();
        text.lines()
            .skip(1)
            .map(|l| l.split(',').nth(col).unwrap().parse().unwrap())
            .collect()
    };
    // The lag settles on the step's final value (5 s ≫ τ ≤ 1 s, plus noise of σ ≈ 0.05).
    for (x, y) in last(&a).into_iter().zip(last(&b)) {
        assert!((x - 1.0).abs() < 0.3 && (y - 2.0).abs() < 0.3, "{x} {y}");
    }
}

/// A campaign is recognised by its model, not by how its graph's path is spelled.
#[test]
fn the_same_campaign_resumes_whatever_the_path_spelling() {
    let d = common::scratch("campaign_spelling").join("c");
    mc(&["--runs", "6", "--out", d.to_str().unwrap()]);
    let other = "./models/examples/../examples/lag_campaign.ron";
    let out = common::shipland(&["montecarlo", other, "--runs", "6", "--out", d.to_str().unwrap()]);
    assert!(out.status.success(), "{}", common::text(&out.stderr));
    assert!(common::text(&out.stdout).contains("6 runs were already done, 0 run now"));
}

/// Runs whose drawn values are refused, or whose component panics, become rows with
/// their reason; the campaign goes on and counts them.
#[test]
fn refused_and_panicking_runs_are_rows_and_the_campaign_goes_on() {
    use shipland_framework::campaign::{output, runner, spec, stats::PoolSpec};
    let d = common::scratch("campaign_failures");
    let graph = d.join("g.ron");
    std::fs::write(
        &graph,
        r#"Graph(
    base_rate_hz: 10, seed: 5, stop: (time_s: 1.0),
    components: [
        (name: "src", kind: "constant", params: (value: 1.0, unit: "m")),
        (name: "lag", kind: "first_order_lag"),
        (name: "bug", kind: "test_panic", params: (at_s: 100.0)),
        (name: "out", kind: "probe"),
    ],
    connections: ["src.y -> lag.u", "lag.y -> out.u"],
    campaign: (runs: 40, vary: [
        (set: "lag.tau_s", dist: Uniform(lo: -0.5, hi: 1.0)),
        (set: "bug.at_s", dist: Choice(["0.5", "100.0"])),
    ]),
)"#,
    )
    .unwrap();
    let c = spec::read(&graph, None, None).unwrap();
    let opts = runner::Options {
        threads: 2,
        shard: (0, 1),
        out: d.join("c"),
        extra_sets: vec![],
    };
    let ran = runner::run(&c, &common::registry(), &opts, &|_, _| {}).unwrap();
    assert_eq!(ran.ran, 40);
    let s = output::write_outputs(&opts.out, &[opts.out.join("rows.jsonl")], &ran.meta, &[] as &[PoolSpec]).unwrap();
    let (refused, errors) = (s.runs_refused, s.runs_stopped_by_error);
    assert!(refused > 3 && errors > 3, "refused {refused}, errors {errors}");
    assert_eq!(s.runs, 40);
    let csv = std::fs::read_to_string(opts.out.join("runs.csv")).unwrap();
    assert_eq!(csv.lines().count(), 41);
    let rows = std::fs::read_to_string(opts.out.join("rows.jsonl")).unwrap();
    assert!(
        rows.contains(r#""stop":"refused""#) && rows.contains("tau_s must be > 0 s"),
        "{rows}"
    );
    assert!(
        rows.contains("at t = 0.5 s: component bug: panicked in update(): index out of bounds"),
        "{rows}"
    );
}

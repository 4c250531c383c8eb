//! The command line never follows a planted link, never overwrites a folder or file
//! that is not its own output, never reads a device or a FIFO as a file, and never
//! lets two campaign processes share one folder.

mod common;

use std::path::Path;
use std::process::Output;

const GRAPH: &str = "models/examples/signal_chain.ron";

fn run(args: &[&str]) -> Output {
    common::shipland(args)
}

fn err(o: &Output) -> String {
    common::text(&o.stderr).trim().to_string()
}

#[test]
fn a_run_refuses_a_folder_of_another_graph_or_of_other_files() {
    let d = common::scratch("outputs_other_run");
    let out = d.join("out");
    let o = out.to_str().unwrap();
    let other = "models/examples/lag_campaign.ron";
    assert!(run(&["run", other, "--out", o]).status.success());
    let before = std::fs::read(out.join("record")).unwrap();
    let refused = run(&["run", GRAPH, "--out", o]);
    assert_eq!(refused.status.code(), Some(2));
    assert_eq!(
        err(&refused),
        format!(
            "error: {o} holds a run of another graph (`lag_campaign`); give another --out, or --force to replace it"
        )
    );
    assert_eq!(
        std::fs::read(out.join("record")).unwrap(),
        before,
        "the other run's record changed"
    );
    // The same graph again replaces its own run; --force replaces another's.
    assert!(run(&["run", other, "--out", o]).status.success());
    assert!(run(&["run", GRAPH, "--out", o, "--force"]).status.success());

    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let refused = run(&["run", GRAPH, "--out", o]);
    assert_eq!(
        err(&refused),
        format!(
            "error: {o} holds files shipland did not write (notes.txt); give another --out, or --force to write there anyway"
        )
    );
    assert_eq!(std::fs::read_to_string(out.join("notes.txt")).unwrap(), "mine");
}

#[test]
#[cfg(unix)]
fn a_planted_link_is_replaced_and_its_target_left_alone() {
    let d = common::scratch("outputs_link");
    let victim = d.join("victim");
    std::fs::write(&victim, "precious").unwrap();
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::os::unix::fs::symlink(&victim, out.join("record")).unwrap();
    std::os::unix::fs::symlink(&victim, out.join("summary.json")).unwrap();
    // A folder holding links is refused: they are not a run of ours.
    let o = run(&["run", GRAPH, "--out", out.to_str().unwrap()]);
    assert_eq!(
        err(&o),
        format!(
            "error: {} holds files shipland did not write (record (a link), summary.json (a link)); give another --out, or --force to write there anyway",
            out.display()
        )
    );
    // Forced, the run replaces the links and leaves what they point at alone.
    let o = run(&["run", GRAPH, "--out", out.to_str().unwrap(), "--force"]);
    assert!(o.status.success(), "{}", err(&o));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    for f in ["record", "summary.json"] {
        let m = std::fs::symlink_metadata(out.join(f)).unwrap();
        assert!(m.is_file(), "{f} is still a link");
    }
}

#[test]
fn an_output_that_is_an_input_is_refused() {
    let d = common::scratch("outputs_same_file");
    let out = d.join("r");
    assert!(run(&["run", GRAPH, "--out", out.to_str().unwrap()]).status.success());
    let record = out.join("record");
    let before = std::fs::read(&record).unwrap();
    let o = run(&["export-csv", out.to_str().unwrap(), "-o", record.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        err(&o),
        format!(
            "error: {}: the CSV would overwrite its own input {}; give another output",
            record.display(),
            record.display()
        )
    );
    assert_eq!(std::fs::read(&record).unwrap(), before);

    // A merge into one of its own shards.
    let (a, b) = (d.join("a"), d.join("b"));
    for (i, s) in [&a, &b].iter().enumerate() {
        let shard = format!("{i}/2");
        let r = run(&[
            "montecarlo",
            "models/examples/lag_campaign.ron",
            "--runs",
            "6",
            "--shard",
            &shard,
            "--out",
            s.to_str().unwrap(),
        ]);
        assert!(r.status.success(), "{}", err(&r));
    }
    let rows = std::fs::read(a.join("rows.jsonl")).unwrap();
    let o = run(&[
        "merge",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--out",
        a.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err(&o).contains("the merged campaign would overwrite its own input"),
        "{}",
        err(&o)
    );
    assert_eq!(std::fs::read(a.join("rows.jsonl")).unwrap(), rows);
}

#[test]
#[cfg(unix)]
fn devices_and_fifos_are_refused_as_files() {
    let d = common::scratch("outputs_devices");
    let fifo = d.join("fifo.ron");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    for (file, what) in [
        ("/dev/zero", "/dev/zero"),
        (fifo.to_str().unwrap(), fifo.to_str().unwrap()),
    ] {
        let g = d.join("g.ron");
        std::fs::write(
            &g,
            format!(r#"Graph(base_rate_hz: 10, stop: (time_s: 1.0), components: [(name: "c", kind: "constant", params_file: "{file}")])"#),
        )
        .unwrap();
        let t = std::time::Instant::now();
        let o = run(&["check", g.to_str().unwrap()]);
        assert!(t.elapsed().as_secs() < 5, "reading {what} hung");
        assert_eq!(o.status.code(), Some(2));
        let want = format!(
            "cannot read {}: not a regular file (a folder, device, FIFO or socket); name a file",
            Path::new(&d).join(file).display()
        );
        assert!(err(&o).ends_with(&want), "{}\nwant …{want}", err(&o));
    }
}

/// While one campaign process works in a folder, a second is refused.
#[test]
fn two_campaign_processes_do_not_share_a_folder() {
    let d = common::scratch("outputs_two_campaigns");
    let out = d.join("c");
    let o = out.to_str().unwrap().to_string();
    let mut first = std::process::Command::new(env!("CARGO_BIN_EXE_shipland"))
        .args([
            "montecarlo",
            "models/autoland_sea_state_3.ron",
            "--runs",
            "400",
            "--threads",
            "1",
            "--out",
            &o,
        ])
        .current_dir(common::root())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait until it has started its runs.
    let t = std::time::Instant::now();
    while !out.join("rows.jsonl").exists() {
        assert!(t.elapsed().as_secs() < 60, "the first campaign did not start");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let second = run(&[
        "montecarlo",
        "models/autoland_sea_state_3.ron",
        "--runs",
        "400",
        "--out",
        &o,
    ]);
    let _ = first.kill();
    let _ = first.wait();
    assert_eq!(second.status.code(), Some(2));
    assert_eq!(
        err(&second),
        format!(
            "error: {o} is in use by another shipland process (it holds {o}/.lock); wait for it to finish, or give another --out"
        )
    );
}

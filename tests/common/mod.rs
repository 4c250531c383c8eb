//! Shared helpers of the end-to-end tests.
#![allow(dead_code, reason = "each test binary uses a different subset")]

pub mod kinds;

use serde::{Deserialize, Serialize};
use shipland_framework::component::{Builder, Component, OutputCtx, OutputPort, StepError, Vec3};
use shipland_framework::registry::{Kind, Registry};
use std::path::{Path, PathBuf};
use std::process::Command;

/// A stateless source of a constant 3-vector, for type-checking tests.
pub struct Vec3Source {
    p: OutputPort<Vec3>,
    value: Vec3,
}

#[derive(Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Vec3SourceParams {
    pub value: Vec3,
    pub unit: String,
}

impl Kind for Vec3Source {
    const NAME: &'static str = "test_vec3_source";
    const SUMMARY: &'static str = "test only: a constant Vec3";
    type Params = Vec3SourceParams;
    fn defaults() -> String {
        shipland_framework::registry::defaults_of::<Vec3SourceParams>()
    }
    fn build(p: Vec3SourceParams, b: &mut Builder) -> Result<Box<dyn Component>, String> {
        let port = b.output::<Vec3>("p", &p.unit, "the value");
        Ok(Box::new(Vec3Source {
            p: port,
            value: p.value,
        }))
    }
}

impl Component for Vec3Source {
    fn output(&mut self, ctx: &mut OutputCtx<'_>) -> Result<(), StepError> {
        ctx.set(self.p, self.value);
        Ok(())
    }
    shipland_framework::stateless!();
}

/// The built-in kinds plus the test-only ones.
pub fn registry() -> Registry {
    let mut r = shipland_components::registry();
    r.register::<Vec3Source>();
    kinds::register(&mut r);
    r
}

/// The repository root (tests run with the root package's folder as cwd).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh empty folder under the target dir for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = root().join("target").join("test-scratch").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs the `shipland` binary with `args` from the repository root.
pub fn shipland(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_shipland"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("run shipland")
}

pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

pub fn rel(p: &Path) -> String {
    p.strip_prefix(root()).unwrap_or(p).display().to_string()
}

/// Builds the workspace's plugin libraries (the test kit, the Silver Fox and the
/// Aerosonde) and the FMU runtime library `shipland fmu export` packs,
/// with the profile of this test, once per test binary, and gives the folder they are
/// in (the `shipland` binary's, where it looks for bare names). `cargo test` builds
/// the `cdylib`s of the workspace only as test harnesses, so the tests build them.
pub fn plugin_dir() -> PathBuf {
    static BUILT: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    BUILT
        .get_or_init(|| {
            let dir = Path::new(env!("CARGO_BIN_EXE_shipland"))
                .parent()
                .unwrap()
                .to_path_buf();
            let mut cmd = Command::new(env!("CARGO"));
            cmd.args([
                "build",
                "--quiet",
                "-p",
                "shipland-plugin-testkit",
                "-p",
                "shipland-silver-fox",
                "-p",
                "shipland-aerosonde-plugin",
                "-p",
                "shipland-fmu-runtime",
            ])
            .current_dir(root());
            if dir.ends_with("release") {
                cmd.arg("--release");
            }
            let out = cmd.output().expect("run cargo build for the plugins");
            assert!(
                out.status.success(),
                "building the plugins failed:\n{}",
                text(&out.stderr)
            );
            dir
        })
        .clone()
}

/// The path of plugin library `lib` (e.g. `shipland_plugin_testkit`), built.
pub fn plugin_lib(lib: &str) -> PathBuf {
    plugin_dir().join(format!(
        "{}{lib}{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    ))
}

/// The test FMUs of `tests/fmu/` (good and broken, FMI 2.0 and 3.0), built once per
/// test binary by `tests/fmu/build.py` with the C compiler, into `target/test-fmus`.
/// `None` (with a note) only when the FMI headers it needs (FMPy's) are missing and
/// `SHIPLAND_PYTHON` is not set: the README's test command sets up the venv that has
/// them, and then a failed build fails the test.
#[allow(dead_code)]
pub fn test_fmus() -> Option<PathBuf> {
    static BUILT: std::sync::OnceLock<Option<PathBuf>> = std::sync::OnceLock::new();
    BUILT
        .get_or_init(|| {
            let dir = root().join("target").join("test-fmus");
            let set = std::env::var_os("SHIPLAND_PYTHON");
            let venv = root().join(".venv/bin/python");
            let python = match &set {
                Some(p) => PathBuf::from(p),
                None if venv.exists() => venv,
                None => PathBuf::from("python3"),
            };
            let out = Command::new(&python)
                .arg(root().join("tests/fmu/build.py"))
                .arg("--out")
                .arg(&dir)
                .current_dir(root())
                .output()
                .unwrap_or_else(|e| panic!("run {} tests/fmu/build.py: {e}", python.display()));
            let stderr = text(&out.stderr);
            if !out.status.success() && set.is_none() && stderr.contains("the FMI headers were not found") {
                println!("note: no FMI headers (install FMPy: scripts/test does); skipping the FMU tests");
                return None;
            }
            assert!(out.status.success(), "tests/fmu/build.py failed:\n{stderr}");
            Some(dir)
        })
        .clone()
}

/// Runs `graph` with the `shipland` binary (`--set` each of `sets`) into the scratch
/// folder `name` and gives its `summary.json` results.
#[allow(dead_code)]
pub fn run_results(graph: &str, name: &str, sets: &[&str]) -> serde_json::Value {
    let args: Vec<&str> = sets.iter().flat_map(|s| ["--set", s]).collect();
    run_results_with(graph, name, &args)
}

/// [`run_results`] with any further arguments of `shipland run` (`--seed S`, say).
#[allow(dead_code)]
pub fn run_results_with(graph: &str, name: &str, extra: &[&str]) -> serde_json::Value {
    let dir = scratch(name);
    let mut args = vec!["run", graph, "--out", dir.to_str().unwrap()];
    args.extend_from_slice(extra);
    let r = shipland(&args);
    assert!(r.status.success(), "{graph}: {}{}", text(&r.stdout), text(&r.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    summary["results"].clone()
}

/// Result `key` of component `block` in a run's results, as a number.
#[allow(dead_code)]
pub fn result_num(results: &serde_json::Value, block: &str, key: &str) -> f64 {
    results[block][key]
        .as_f64()
        .unwrap_or_else(|| panic!("{block}.{key} missing: {}", results[block]))
}

//! What a campaign varies: declared in the graph (`campaign: (…)`) or in a campaign
//! file (`Campaign(graph: "…", …)`).
//!
//! ```ron
//! campaign: (
//!     runs: 1000,              // default for --runs
//!     seed: 1,                 // campaign seed (default: the graph's seed)
//!     vary: [
//!         (set: "uav/airframe.initial_position", dist: UniformVec3(lo: (-50.0, -50.0, -10.0), hi: (50.0, 50.0, 10.0))),
//!         (set: "uav/airframe.mass_kg", dist: Normal(mean: 10.0, sigma: 0.5)),
//!         (set: "ship.wave_direction_deg", dist: Choice(["0.0", "45.0", "90.0"])),
//!     ],
//!     // For `shipland budget`: each error source and the overrides that switch it off.
//!     error_sources: [
//!         (name: "DGPS", off: ["gps_common.sigma_h_m=0.0", "uav*/gps.sigma_h_m=0.0"]),
//!     ],
//! )
//! ```
//!
//! # Per-run draws (stable: campaigns depend on it)
//! Run `i` (0-based) of a campaign with seed `S` gets the master seed
//! `u64::from_le_bytes(SHA-256("shipland-campaign-v1" ‖ 0x00 ‖ S as u64 LE ‖ i as u64 LE)[0..8])`,
//! and each varied value is drawn from the stream `(S, "campaign/run{i}", set)` of
//! [`crate::rng`]. So a run's inputs depend only on the campaign seed, its index and
//! what it varies: never on threads, shards, or the other runs.

use crate::error::Error;
use crate::graph::file::ron_options;
use crate::graph::source::Loc;
use crate::rng::RngStream;
use serde::Deserialize;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// The most runs a campaign may have: its folder's index takes 16 bytes per run.
pub const MAX_RUNS: usize = 100_000_000;

/// A distribution of one parameter.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub enum Dist {
    /// Uniform on [lo, hi).
    Uniform { lo: f64, hi: f64 },
    /// Normal with mean and standard deviation.
    Normal { mean: f64, sigma: f64 },
    /// Each component uniform on [lo, hi) (a `Vec3` parameter).
    UniformVec3 { lo: [f64; 3], hi: [f64; 3] },
    /// One of the given RON values, each equally likely.
    Choice(Vec<String>),
}

/// One varied parameter.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Vary {
    /// `component.parameter`, as for `--set` (globs allowed).
    pub set: String,
    pub dist: Dist,
}

/// An error source and the overrides that switch it off.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ErrorSource {
    pub name: String,
    pub off: Vec<String>,
}

/// The `campaign` section of a graph.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CampaignSpec {
    #[serde(default)]
    pub runs: Option<usize>,
    #[serde(default)]
    pub seed: Option<u64>,
    #[serde(default)]
    pub vary: Vec<Vary>,
    #[serde(default)]
    pub error_sources: Vec<ErrorSource>,
}

#[derive(Debug, Deserialize)]
#[serde(rename = "Campaign", deny_unknown_fields)]
struct CampaignFile {
    graph: String,
    #[serde(default)]
    runs: Option<usize>,
    #[serde(default)]
    seed: Option<u64>,
    #[serde(default)]
    vary: Vec<Vary>,
    #[serde(default)]
    error_sources: Vec<ErrorSource>,
}

struct GraphHead {
    seed: Option<u64>,
    campaign: Option<CampaignSpec>,
}

/// A campaign ready to run: the graph it runs and what varies.
#[derive(Clone, Debug, PartialEq)]
pub struct Campaign {
    pub graph: PathBuf,
    pub runs: usize,
    pub seed: u64,
    pub vary: Vec<Vary>,
    pub error_sources: Vec<ErrorSource>,
}

fn syntax(path: &Path, text: &str, e: ron::error::SpannedError) -> Error {
    let src = crate::graph::source::SourceFile::new(path, text.to_string());
    Error::Syntax {
        loc: Loc {
            file: path.display().to_string(),
            line: e.span.start.line,
            col: e.span.start.col,
        },
        message: crate::graph::file::ron_message(&src, &e),
    }
}

/// Whether RON text starts with the struct name `name` (after comments and blanks).
fn starts_with_name(text: &str, name: &str) -> bool {
    let mut t = text;
    loop {
        t = t.trim_start();
        if let Some(rest) = t.strip_prefix("//") {
            t = rest.split_once('\n').map_or("", |(_, r)| r);
        } else if let Some(rest) = t.strip_prefix("/*") {
            t = rest.split_once("*/").map_or("", |(_, r)| r);
        } else {
            break;
        }
    }
    t.strip_prefix(name).is_some_and(|r| r.trim_start().starts_with('('))
}

/// Reads a campaign from a campaign file or from a graph's `campaign` section.
/// `runs` and `seed` from the command line win over the file's.
pub fn read(path: &Path, runs: Option<usize>, seed: Option<u64>) -> Result<Campaign, Error> {
    use crate::graph::loader::Loader;
    let loader = crate::graph::loader::FileLoader;
    let text = loader
        .read_text(path)
        .map_err(|e| crate::graph::flatten::read_error(path, e, None))?;
    let (graph, spec, graph_seed) = if starts_with_name(&text, "Campaign") {
        let f: CampaignFile = ron_options().from_str(&text).map_err(|e| syntax(path, &text, e))?;
        let graph = path.parent().unwrap_or(Path::new("")).join(&f.graph);
        let head_text = loader
            .read_text(&graph)
            .map_err(|e| crate::graph::flatten::read_error(&graph, e, Some(Loc::whole(path.display().to_string()))))?;
        let head = parse_head(&graph, &head_text)?;
        (
            graph,
            CampaignSpec {
                runs: f.runs,
                seed: f.seed,
                vary: f.vary,
                error_sources: f.error_sources,
            },
            head.seed,
        )
    } else {
        let head = parse_head(path, &text)?;
        (path.to_path_buf(), head.campaign.unwrap_or_default(), head.seed)
    };
    let runs = runs.or(spec.runs).ok_or_else(|| {
        Error::invalid(
            Some(Loc::whole(path.display().to_string())),
            "how many runs? give --runs N or `campaign: (runs: N)`",
        )
    })?;
    if runs == 0 {
        return Err(Error::invalid(None, "a campaign needs at least one run"));
    }
    if runs > MAX_RUNS {
        return Err(Error::invalid(
            None,
            format!(
                "{runs} runs: a campaign holds at most {MAX_RUNS} (10⁸); run several campaigns with their own seeds and pool their rows"
            ),
        ));
    }
    for v in &spec.vary {
        check_dist(path, v)?;
    }
    Ok(Campaign {
        graph,
        runs,
        seed: seed.or(spec.seed).or(graph_seed).unwrap_or(0),
        vary: spec.vary,
        error_sources: spec.error_sources,
    })
}

/// The `seed` and `campaign` of a graph (the rest is checked when each run loads it).
fn parse_head(path: &Path, text: &str) -> Result<GraphHead, Error> {
    let g: crate::graph::file::GraphFile = ron_options().from_str(text).map_err(|e| syntax(path, text, e))?;
    Ok(GraphHead {
        seed: g.seed,
        campaign: g.campaign,
    })
}

fn check_dist(path: &Path, v: &Vary) -> Result<(), Error> {
    let bad = |m: String| {
        Error::invalid(
            Some(Loc::whole(path.display().to_string())),
            format!("vary `{}`: {m}", v.set),
        )
    };
    match &v.dist {
        Dist::Uniform { lo, hi } if !(lo.is_finite() && hi.is_finite() && lo <= hi) => {
            Err(bad(format!("Uniform needs finite lo ≤ hi (got {lo}, {hi})")))
        }
        Dist::Normal { mean, sigma } if !(mean.is_finite() && sigma.is_finite() && *sigma >= 0.0) => Err(bad(format!(
            "Normal needs a finite mean and sigma ≥ 0 (got {mean}, {sigma})"
        ))),
        Dist::UniformVec3 { lo, hi } if !(0..3).all(|i| lo[i].is_finite() && hi[i].is_finite() && lo[i] <= hi[i]) => {
            Err(bad("UniformVec3 needs finite lo ≤ hi in each component".into()))
        }
        Dist::Choice(c) if c.is_empty() => Err(bad("Choice needs at least one value".into())),
        _ => Ok(()),
    }
}

/// The master seed of run `index`.
pub fn run_seed(campaign_seed: u64, index: usize) -> u64 {
    let mut h = Sha256::new();
    h.update(b"shipland-campaign-v1");
    h.update([0u8]);
    h.update(campaign_seed.to_le_bytes());
    h.update((index as u64).to_le_bytes());
    let d = h.finalize();
    u64::from_le_bytes(d[..8].try_into().unwrap_or([0; 8]))
}

/// The value of `vary` in run `index`, as RON text (floats printed to round-trip exactly).
pub fn draw(campaign_seed: u64, index: usize, vary: &Vary) -> String {
    let mut r = RngStream::new(campaign_seed, &format!("campaign/run{index}"), &vary.set);
    match &vary.dist {
        Dist::Uniform { lo, hi } => format!("{:?}", r.uniform_range(*lo, *hi)),
        Dist::Normal { mean, sigma } => format!("{:?}", r.gaussian(*mean, *sigma)),
        Dist::UniformVec3 { lo, hi } => {
            let v: Vec<String> = (0..3).map(|i| format!("{:?}", r.uniform_range(lo[i], hi[i]))).collect();
            format!("({})", v.join(", "))
        }
        Dist::Choice(c) => {
            let k = (r.next_u64() % c.len() as u64) as usize;
            c[k].clone()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_depend_only_on_seed_index_and_name() {
        let v = Vary {
            set: "a.b".into(),
            dist: Dist::Uniform { lo: -1.0, hi: 1.0 },
        };
        assert_eq!(draw(1, 7, &v), draw(1, 7, &v));
        assert_ne!(draw(1, 7, &v), draw(1, 8, &v));
        assert_ne!(draw(1, 7, &v), draw(2, 7, &v));
        let x: f64 = draw(1, 7, &v).parse().unwrap();
        assert!((-1.0..1.0).contains(&x));
        assert_ne!(run_seed(1, 0), run_seed(1, 1));
        let c = Vary {
            set: "c".into(),
            dist: Dist::Choice(vec!["A".into(), "B".into()]),
        };
        let picks: std::collections::BTreeSet<String> = (0..50).map(|i| draw(3, i, &c)).collect();
        assert_eq!(picks.len(), 2);
    }

    #[test]
    fn struct_names_are_found_after_comments() {
        assert!(starts_with_name("// c\n/* x */ Campaign(graph: \"g\")", "Campaign"));
        assert!(!starts_with_name("Graph(", "Campaign"));
    }
}

//! Statistics of a campaign's results, computed as the rows stream by.
//!
//! [`Accumulator::add`] takes one row at a time. Means and standard deviations are
//! running sums (Welford's update, in row order, so the same rows in the same order
//! give the same bits); the median and the other percentiles are exact: each
//! column's values go to a spill file of 8 bytes per value beside the campaign
//! ([`Spill`]), sorted one column at a time at the end. Memory stays at one column's
//! values, whatever the number of rows.
//!
//! # Pools
//! A [`PoolSpec`] pools the results of several components (`*.impact.error_m`, one
//! per UAV) into one population, and says which results mark a member as excluded
//! from the figures that need a point (`missed_plane`, a UAV that never crossed the
//! net's plane), which give its point (`lateral_m`, `vertical_m`) and which its
//! success (`captured`). The framework knows nothing of nets: the caller names the
//! results. See [`PoolStats`] for the definitions.
//!
//! Percentiles are nearest-rank on the sorted values (the ⌈p n / 100⌉-th smallest):
//! exact and deterministic.

use super::rows::Row;
use crate::error::Error;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::{BufWriter, Read, Write};
use std::path::{Path, PathBuf};

/// Nearest-rank percentile `p` (0–100) of sorted values.
pub fn percentile(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let rank = ((p / 100.0) * sorted.len() as f64).ceil().max(1.0) as usize;
    Some(sorted[rank.min(sorted.len()) - 1])
}

/// Running count, mean and sum of squared deviations (Welford), min and max.
#[derive(Clone, Copy, Debug, Default)]
struct Moments {
    n: u64,
    mean: f64,
    m2: f64,
    min: f64,
    max: f64,
}

impl Moments {
    fn add(&mut self, x: f64) {
        if self.n == 0 {
            self.min = x;
            self.max = x;
        }
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
        self.min = self.min.min(x);
        self.max = self.max.max(x);
    }

    fn std(&self) -> f64 {
        if self.n < 2 {
            0.0
        } else {
            (self.m2 / (self.n - 1) as f64).sqrt()
        }
    }
}

/// Values kept on disk, 8 bytes each, to be sorted later.
pub struct Spill {
    path: PathBuf,
    out: BufWriter<std::fs::File>,
    n: u64,
}

impl Spill {
    fn create(path: PathBuf) -> Result<Spill, Error> {
        let f = std::fs::File::create(&path).map_err(Error::io("create", &path))?;
        Ok(Spill {
            path,
            out: BufWriter::new(f),
            n: 0,
        })
    }

    fn push(&mut self, x: f64) -> Result<(), Error> {
        self.n += 1;
        self.out
            .write_all(&x.to_le_bytes())
            .map_err(Error::io("write", &self.path))
    }

    /// The values, sorted (the file is removed).
    fn sorted(mut self) -> Result<Vec<f64>, Error> {
        self.out.flush().map_err(Error::io("write", &self.path))?;
        let mut bytes = Vec::with_capacity(self.n as usize * 8);
        std::fs::File::open(&self.path)
            .and_then(|mut f| f.read_to_end(&mut bytes))
            .map_err(Error::io("read", &self.path))?;
        let _ = std::fs::remove_file(&self.path);
        let mut v: Vec<f64> = bytes
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
            .collect();
        v.sort_by(f64::total_cmp);
        Ok(v)
    }
}

/// The statistics of one result column.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ColumnStats {
    pub n: u64,
    pub mean: f64,
    pub std: f64,
    pub min: f64,
    pub median: f64,
    pub p95: f64,
    pub max: f64,
}

/// Which results make up a pooled population (patterns over `component.key`; the
/// part before the key names the member: `uav1/net` of `uav1/net.impact.error_m`).
#[derive(Clone, Debug)]
pub struct PoolSpec {
    /// What the pool is called in `campaign.json` (`impacts`).
    pub name: String,
    /// The key of each member's value, e.g. `impact.error_m`.
    pub value: String,
    /// The key of a boolean that excludes a member from the point figures when true
    /// (`impact.missed_plane`): its value still counts in the figures over all.
    pub excluded: Option<String>,
    /// What an excluded member is (`never crossed the net's plane`), for the definitions.
    pub excluded_means: String,
    /// The keys of its point, e.g. (`impact.lateral_m`, `impact.vertical_m`).
    pub point: Option<(String, String)>,
    /// The key of its success, e.g. `impact.captured`.
    pub success: Option<String>,
}

/// The figures of a pool.
///
/// - `members`: how many members reported a value; `included` of them have a point
///   (not excluded), `excluded` do not.
/// - `success_rate`: successes / members (an excluded member is not a success).
/// - `over_included`: over the included members, the mean, median and 95th
///   percentile of the value (`r95`), and `cep50`, the median distance of their
///   points from the points' mean (circular error probable about the centre of the
///   points).
/// - `over_all`: the median and 95th percentile of the value over every member,
///   excluded ones counting with the value they reported (for a UAV that never
///   crossed the net: its closest approach).
///
/// Figures are `null` only when no member is in their population.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PoolStats {
    pub members: u64,
    pub included: u64,
    pub excluded: u64,
    pub successes: u64,
    pub success_rate: Option<f64>,
    pub over_included: Figures,
    pub over_all: AllFigures,
    pub definitions: String,
}

/// Over every member: the value's mean, median and 95th percentile (no points: not
/// every member has one).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AllFigures {
    pub n: u64,
    pub mean: Option<f64>,
    pub median: Option<f64>,
    pub r95: Option<f64>,
}

/// Mean, median, 95th percentile of a value, and the CEP50 of the points.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Figures {
    pub n: u64,
    pub mean: Option<f64>,
    pub median: Option<f64>,
    pub r95: Option<f64>,
    pub cep50: Option<f64>,
}

struct Pool {
    spec: PoolSpec,
    all: Spill,
    included: Spill,
    all_m: Moments,
    inc_m: Moments,
    /// Points of the included members, as (x, y) pairs on disk.
    px: Spill,
    py: Spill,
    sx: f64,
    sy: f64,
    members: u64,
    excluded: u64,
    successes: u64,
}

/// Statistics of a campaign, one row at a time.
pub struct Accumulator {
    dir: PathBuf,
    columns: BTreeMap<String, (Moments, Spill)>,
    pools: Vec<Pool>,
    runs: u64,
    stops: BTreeMap<String, u64>,
    next_file: usize,
}

/// What [`Accumulator::finish`] gives.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CampaignStats {
    pub runs: u64,
    /// How runs ended: `time`, `signal`, `error`, `refused`.
    pub stops: BTreeMap<String, u64>,
    /// Per result column (`component.key`), numbers only.
    #[serde(rename = "results")]
    pub columns: BTreeMap<String, ColumnStats>,
    pub pools: BTreeMap<String, PoolStats>,
}

impl Accumulator {
    /// Spill files go to a fresh folder `dir` (removed by [`Accumulator::finish`]).
    pub fn new(dir: &Path, pools: &[PoolSpec]) -> Result<Accumulator, Error> {
        let _ = std::fs::remove_dir_all(dir);
        std::fs::create_dir_all(dir).map_err(Error::io("create the folder", dir))?;
        let mut a = Accumulator {
            dir: dir.to_path_buf(),
            columns: BTreeMap::new(),
            pools: Vec::new(),
            runs: 0,
            stops: BTreeMap::new(),
            next_file: 0,
        };
        for spec in pools {
            let pool = Pool {
                spec: spec.clone(),
                all: a.spill()?,
                included: a.spill()?,
                all_m: Moments::default(),
                inc_m: Moments::default(),
                px: a.spill()?,
                py: a.spill()?,
                sx: 0.0,
                sy: 0.0,
                members: 0,
                excluded: 0,
                successes: 0,
            };
            a.pools.push(pool);
        }
        Ok(a)
    }

    fn spill(&mut self) -> Result<Spill, Error> {
        self.next_file += 1;
        Spill::create(self.dir.join(format!("{}.f64", self.next_file)))
    }

    pub fn add(&mut self, row: &Row) -> Result<(), Error> {
        self.runs += 1;
        *self.stops.entry(row.stop.clone()).or_insert(0) += 1;
        for (k, v) in &row.results {
            let Some(x) = v.as_f64().filter(|_| !v.is_boolean()) else {
                continue;
            };
            if !self.columns.contains_key(k) {
                let s = self.spill()?;
                self.columns.insert(k.clone(), (Moments::default(), s));
            }
            if let Some((m, s)) = self.columns.get_mut(k) {
                m.add(x);
                s.push(x)?;
            }
        }
        for pool in &mut self.pools {
            let suffix = format!(".{}", pool.spec.value);
            for (k, v) in &row.results {
                let (Some(member), Some(x)) = (k.strip_suffix(&suffix), v.as_f64()) else {
                    continue;
                };
                let get = |key: &str| row.results.get(&format!("{member}.{key}"));
                pool.members += 1;
                pool.all.push(x)?;
                pool.all_m.add(x);
                if let Some(s) = &pool.spec.success
                    && get(s).and_then(serde_json::Value::as_bool) == Some(true)
                {
                    pool.successes += 1;
                }
                let excluded = pool
                    .spec
                    .excluded
                    .as_ref()
                    .is_some_and(|e| get(e).and_then(serde_json::Value::as_bool) == Some(true));
                if excluded {
                    pool.excluded += 1;
                    continue;
                }
                pool.included.push(x)?;
                pool.inc_m.add(x);
                if let Some((kx, ky)) = &pool.spec.point
                    && let (Some(px), Some(py)) = (
                        get(kx).and_then(serde_json::Value::as_f64),
                        get(ky).and_then(serde_json::Value::as_f64),
                    )
                {
                    pool.px.push(px)?;
                    pool.py.push(py)?;
                    pool.sx += px;
                    pool.sy += py;
                }
            }
        }
        Ok(())
    }

    /// The statistics; the spill folder is removed.
    pub fn finish(self) -> Result<CampaignStats, Error> {
        let mut columns = BTreeMap::new();
        for (k, (m, s)) in self.columns {
            let v = s.sorted()?;
            columns.insert(
                k,
                ColumnStats {
                    n: m.n,
                    mean: m.mean,
                    std: m.std(),
                    min: m.min,
                    median: percentile(&v, 50.0).unwrap_or(f64::NAN),
                    p95: percentile(&v, 95.0).unwrap_or(f64::NAN),
                    max: m.max,
                },
            );
        }
        let mut pools = BTreeMap::new();
        for p in self.pools {
            let all = p.all.sorted()?;
            let inc = p.included.sorted()?;
            let cep50 = cep50(p.px, p.py, p.sx, p.sy)?;
            let excl = p.spec.excluded_means.clone();
            let definitions = format!(
                "{n} members; the figures over the included leave out the {e} that {excl}; over all, those count with the value they reported; CEP50 is the median distance of the points from their mean; percentiles are nearest-rank",
                n = p.members,
                e = p.excluded
            );
            pools.insert(
                p.spec.name.clone(),
                PoolStats {
                    members: p.members,
                    included: p.members - p.excluded,
                    excluded: p.excluded,
                    successes: p.successes,
                    success_rate: (p.members > 0).then(|| p.successes as f64 / p.members as f64),
                    over_included: Figures {
                        n: inc.len() as u64,
                        mean: (p.inc_m.n > 0).then_some(p.inc_m.mean),
                        median: percentile(&inc, 50.0),
                        r95: percentile(&inc, 95.0),
                        cep50,
                    },
                    over_all: AllFigures {
                        n: all.len() as u64,
                        mean: (p.all_m.n > 0).then_some(p.all_m.mean),
                        median: percentile(&all, 50.0),
                        r95: percentile(&all, 95.0),
                    },
                    definitions,
                },
            );
        }
        let _ = std::fs::remove_dir_all(&self.dir);
        Ok(CampaignStats {
            runs: self.runs,
            stops: self.stops,
            columns,
            pools,
        })
    }
}

/// The median distance of the points from their mean (read back from the spills).
fn cep50(px: Spill, py: Spill, sx: f64, sy: f64) -> Result<Option<f64>, Error> {
    let n = px.n;
    if n == 0 {
        let _ = (px.sorted(), py.sorted());
        return Ok(None);
    }
    let (mx, my) = (sx / n as f64, sy / n as f64);
    // The spills are read back unsorted: the points keep their pairs.
    let xs = unsorted(px)?;
    let ys = unsorted(py)?;
    let mut d: Vec<f64> = xs
        .iter()
        .zip(&ys)
        .map(|(x, y)| crate::math::hypot(x - mx, y - my))
        .collect();
    d.sort_by(f64::total_cmp);
    Ok(percentile(&d, 50.0))
}

fn unsorted(mut s: Spill) -> Result<Vec<f64>, Error> {
    s.out.flush().map_err(Error::io("write", &s.path))?;
    let bytes = std::fs::read(&s.path).map_err(Error::io("read", &s.path))?;
    let _ = std::fs::remove_file(&s.path);
    Ok(bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn row(run: usize, results: &[(&str, serde_json::Value)]) -> Row {
        Row {
            run,
            seed: run as u64,
            varied: vec![],
            stop: "signal".into(),
            stop_time_s: 1.0,
            reason: String::new(),
            results: results.iter().map(|(k, v)| (k.to_string(), v.clone())).collect(),
        }
    }

    fn impact_pool() -> PoolSpec {
        PoolSpec {
            name: "impacts".into(),
            value: "impact.error_m".into(),
            excluded: Some("impact.missed_plane".into()),
            excluded_means: "never crossed the net's plane".into(),
            point: Some(("impact.lateral_m".into(), "impact.vertical_m".into())),
            success: Some("impact.captured".into()),
        }
    }

    #[test]
    fn nearest_rank_percentiles() {
        let v: Vec<f64> = (1..=10).map(f64::from).collect();
        assert_eq!(percentile(&v, 50.0), Some(5.0));
        assert_eq!(percentile(&v, 95.0), Some(10.0));
        assert_eq!(percentile(&v, 0.0), Some(1.0));
        assert_eq!(percentile(&[], 50.0), None);
    }

    /// Four impacts at known places and one UAV that never crossed: the figures
    /// follow from their definitions.
    #[test]
    fn pooled_figures_follow_their_definitions() {
        let imp = |lat: f64, ver: f64, captured: bool| {
            vec![
                ("net.impact.error_m", json!(f64::hypot(lat, ver))),
                ("net.impact.lateral_m", json!(lat)),
                ("net.impact.vertical_m", json!(ver)),
                ("net.impact.captured", json!(captured)),
                ("net.impact.missed_plane", json!(false)),
            ]
        };
        let miss = vec![
            ("net.impact.error_m", json!(30.0)),
            ("net.impact.captured", json!(false)),
            ("net.impact.missed_plane", json!(true)),
        ];
        let rows = [
            row(0, &imp(3.0, 4.0, false)), // 5 m from the centre
            row(1, &imp(1.0, 0.0, true)),
            row(2, &imp(-1.0, 0.0, true)),
            row(3, &imp(0.0, 2.0, true)),
            row(4, &miss),
        ];
        let dir = std::env::temp_dir().join(format!("shipland-stats-{}", std::process::id()));
        let mut a = Accumulator::new(&dir, &[impact_pool()]).unwrap();
        for r in &rows {
            a.add(r).unwrap();
        }
        let s = a.finish().unwrap();
        assert!(!dir.exists(), "the spill folder is left behind");
        let p = &s.pools["impacts"];
        assert_eq!((p.members, p.included, p.excluded, p.successes), (5, 4, 1, 3));
        assert_eq!(p.success_rate, Some(0.6));
        let inc = &p.over_included;
        assert_eq!(inc.mean, Some((5.0 + 1.0 + 1.0 + 2.0) / 4.0));
        assert_eq!(inc.median, Some(1.0)); // sorted 1, 1, 2, 5: nearest rank 2
        assert_eq!(inc.r95, Some(5.0));
        // Mean point (0.75, 1.5); the second of the four sorted distances is the median.
        let mut d: Vec<f64> = [(3.0f64, 4.0f64), (1.0, 0.0), (-1.0, 0.0), (0.0, 2.0)]
            .iter()
            .map(|(a, b)| crate::math::hypot(a - 0.75, b - 1.5))
            .collect();
        d.sort_by(f64::total_cmp);
        assert_eq!(inc.cep50, Some(d[1]));
        // Over all five: 1, 1, 2, 5, 30.
        assert_eq!((p.over_all.median, p.over_all.r95), (Some(2.0), Some(30.0)));
        assert!(
            p.definitions
                .contains("leave out the 1 that never crossed the net's plane")
        );
        // Per-column statistics leave booleans out.
        assert_eq!(s.columns["net.impact.error_m"].n, 5);
        assert!(!s.columns.contains_key("net.impact.captured"));
        assert_eq!(s.stops["signal"], 5);
    }

    #[test]
    fn a_pool_without_members_has_null_figures_and_columns_still_count() {
        let dir = std::env::temp_dir().join(format!("shipland-stats-empty-{}", std::process::id()));
        let mut a = Accumulator::new(&dir, &[impact_pool()]).unwrap();
        a.add(&row(0, &[("out.mean", json!(0.5))])).unwrap();
        a.add(&row(1, &[("out.mean", json!(1.5))])).unwrap();
        let s = a.finish().unwrap();
        let p = &s.pools["impacts"];
        assert_eq!(p.members, 0);
        assert!(p.success_rate.is_none() && p.over_included.cep50.is_none() && p.over_all.median.is_none());
        let c = &s.columns["out.mean"];
        assert_eq!((c.mean, c.median, c.min, c.max), (1.0, 0.5, 0.5, 1.5));
    }
}

//! The rows of a campaign: one JSON line per finished run in `rows.jsonl`, read as a
//! stream.
//!
//! A campaign of 10⁶ runs has 10⁶ rows: nothing here holds them all. [`scan`] reads
//! the files line by line, hands each row to the caller and keeps only an index of
//! 16 bytes per row (its run, its file and its offset), sorted by run, so that
//! [`Index::for_each_in_order`] can read the rows again in run order (for
//! `runs.csv`) one at a time.

use crate::error::Error;
use serde::{Deserialize, Serialize};
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// The results of one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub run: usize,
    pub seed: u64,
    /// The drawn values, in the order of the campaign's `vary`, as RON text.
    pub varied: Vec<String>,
    /// `time`, `signal`, `error` (the run stopped on an error, or panicked) or
    /// `refused` (its drawn values were refused when its model was built).
    pub stop: String,
    pub stop_time_s: f64,
    pub reason: String,
    /// Reported results, `component.key` → value.
    pub results: std::collections::BTreeMap<String, serde_json::Value>,
}

/// Largest line a row may take (64 MiB): a longer one is damage, not a row.
const MAX_LINE: u64 = 64 << 20;

/// Where one row is: 16 bytes (a campaign has at most 10⁸ runs, so its index fits `u32`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Entry {
    run: u32,
    file: u32,
    offset: u64,
}

/// The rows of one or more `rows.jsonl` files, by run.
#[derive(Debug, Default)]
pub struct Index {
    files: Vec<PathBuf>,
    entries: Vec<Entry>,
    /// Files whose last line was half-written (a run killed while appending).
    pub torn: Vec<PathBuf>,
}

impl Index {
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The run indices present, in order.
    pub fn runs(&self) -> impl Iterator<Item = usize> + '_ {
        self.entries.iter().map(|e| e.run as usize)
    }

    /// Reads the rows again, in run order, one at a time.
    pub fn for_each_in_order(&self, mut each: impl FnMut(Row) -> Result<(), Error>) -> Result<(), Error> {
        let mut readers: Vec<Option<BufReader<std::fs::File>>> = self.files.iter().map(|_| None).collect();
        let mut line = String::new();
        for e in &self.entries {
            let path = &self.files[e.file as usize];
            let reader = match &mut readers[e.file as usize] {
                Some(r) => r,
                slot => slot.insert(BufReader::new(
                    std::fs::File::open(path).map_err(Error::io("open", path))?,
                )),
            };
            reader
                .seek(SeekFrom::Start(e.offset))
                .map_err(Error::io("read", path))?;
            line.clear();
            reader
                .by_ref()
                .take(MAX_LINE)
                .read_line(&mut line)
                .map_err(Error::io("read", path))?;
            let row: Row = serde_json::from_str(line.trim_end()).map_err(|err| {
                Error::invalid(
                    None,
                    format!("{} changed while being read ({err}): read it again", path.display()),
                )
            })?;
            each(row)?;
        }
        Ok(())
    }
}

/// Reads every row of `files` (each a `rows.jsonl`, possibly absent), calling `each`
/// on every complete row in file order, and returns the index by run. A half-written
/// last line is left out (and its file listed in [`Index::torn`]); any other bad line
/// is an error naming its file and line. A run present twice is kept once in the
/// index when its rows are the same (shards that overlap) and refused otherwise.
pub fn scan(files: &[PathBuf], mut each: impl FnMut(&Row)) -> Result<Index, Error> {
    let mut index = Index {
        files: files.to_vec(),
        ..Index::default()
    };
    for (fi, path) in files.iter().enumerate() {
        let f = match std::fs::File::open(path) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
            Err(e) => return Err(Error::io("open", path)(e)),
        };
        let mut reader = BufReader::new(f);
        let mut offset = 0u64;
        let mut n = 0usize;
        let mut line = String::new();
        loop {
            line.clear();
            let got = reader
                .by_ref()
                .take(MAX_LINE)
                .read_line(&mut line)
                .map_err(Error::io("read", path))?;
            if got == 0 {
                break;
            }
            n += 1;
            let complete = line.ends_with('\n');
            match serde_json::from_str::<Row>(line.trim_end()) {
                Ok(row) if complete => {
                    let run = u32::try_from(row.run).map_err(|_| {
                        Error::invalid(
                            None,
                            format!("{}:{n}: run {} is beyond any campaign's runs", path.display(), row.run),
                        )
                    })?;
                    index.entries.push(Entry {
                        run,
                        file: fi as u32,
                        offset,
                    });
                    each(&row);
                }
                // The last line, without its end: a run killed while writing it.
                _ if !complete => {
                    index.torn.push(path.clone());
                    break;
                }
                Ok(_) => unreachable!("complete was checked"),
                Err(e) => {
                    return Err(Error::invalid(
                        None,
                        format!(
                            "{}:{n}: not a campaign row ({e}); the folder is damaged: delete the line or the folder",
                            path.display()
                        ),
                    ));
                }
            }
            offset += got as u64;
        }
    }
    index.entries.sort();
    // A run there twice (shards that overlap) is kept once if its rows are the same,
    // and refused otherwise: the sorted index puts the two side by side.
    let mut kept: Vec<Entry> = Vec::with_capacity(index.entries.len());
    for e in std::mem::take(&mut index.entries) {
        if let Some(last) = kept.last()
            && last.run == e.run
        {
            let (a, b) = (
                read_one(&files[last.file as usize], last.offset)?,
                read_one(&files[e.file as usize], e.offset)?,
            );
            if a != b {
                return Err(Error::invalid(
                    None,
                    format!(
                        "run {} is there twice with different results (in {} and {}): the folders are not one campaign",
                        e.run,
                        files[last.file as usize].display(),
                        files[e.file as usize].display()
                    ),
                ));
            }
            continue;
        }
        kept.push(e);
    }
    index.entries = kept;
    Ok(index)
}

fn read_one(path: &Path, offset: u64) -> Result<Row, Error> {
    let mut r = BufReader::new(std::fs::File::open(path).map_err(Error::io("open", path))?);
    r.seek(SeekFrom::Start(offset)).map_err(Error::io("read", path))?;
    let mut line = String::new();
    r.take(MAX_LINE).read_line(&mut line).map_err(Error::io("read", path))?;
    serde_json::from_str(line.trim_end()).map_err(|e| Error::invalid(None, format!("{}: {e}", path.display())))
}

/// Rewrites `path` without its half-written last line, so that appends start on a
/// line of their own.
pub fn drop_torn_line(path: &Path) -> Result<(), Error> {
    let bytes = std::fs::read(path).map_err(Error::io("read", path))?;
    let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let f = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(Error::io("open for writing", path))?;
    f.set_len(keep as u64)
        .map_err(Error::io("cut its torn last line off", path))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(run: usize, x: f64) -> Row {
        Row {
            run,
            seed: 7,
            varied: vec![],
            stop: "time".into(),
            stop_time_s: 1.0,
            reason: String::new(),
            results: std::collections::BTreeMap::from([("a.x".to_string(), serde_json::json!(x))]),
        }
    }

    fn write(path: &Path, rows: &[Row], tail: &str) {
        let mut s: String = rows.iter().map(|r| serde_json::to_string(r).unwrap() + "\n").collect();
        s.push_str(tail);
        std::fs::write(path, s).unwrap();
    }

    #[test]
    fn rows_come_back_in_run_order_and_a_torn_line_is_left_out() {
        let d = std::env::temp_dir().join(format!("shipland-rows-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let (a, b) = (d.join("a.jsonl"), d.join("b.jsonl"));
        write(&a, &[row(3, 3.0), row(0, 0.0)], "{\"run\": 9, \"se");
        write(&b, &[row(1, 1.0), row(0, 0.0), row(2, 2.0)], "");
        let mut seen = 0;
        let idx = scan(&[a.clone(), b.clone()], |_| seen += 1).unwrap();
        assert_eq!(seen, 5, "every complete row is seen");
        assert_eq!(idx.runs().collect::<Vec<_>>(), [0, 1, 2, 3]);
        assert_eq!(idx.torn, std::slice::from_ref(&a));
        let mut order = Vec::new();
        idx.for_each_in_order(|r| {
            order.push(r.results["a.x"].as_f64().unwrap());
            Ok(())
        })
        .unwrap();
        assert_eq!(order, [0.0, 1.0, 2.0, 3.0]);
        drop_torn_line(&a).unwrap();
        assert!(std::fs::read_to_string(&a).unwrap().ends_with("}\n"));

        write(&b, &[row(0, 5.0)], "");
        let e = scan(&[a, b.clone()], |_| {}).unwrap_err().to_string();
        assert!(e.contains("run 0 is there twice with different results"), "{e}");
        write(&b, &[], "not json\n");
        let e = scan(&[b], |_| {}).unwrap_err().to_string();
        assert!(e.contains("b.jsonl:1: not a campaign row"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }
}

//! Writing outputs safely: never through a planted link, never over what is not ours.
//!
//! Every file shipland writes goes to a new temporary file in the target folder,
//! created exclusively (an existing name, link or not, is never opened), and is
//! renamed into place when complete: a rename replaces the directory entry, so a
//! `record` that is a symbolic link to some other file is replaced, not followed,
//! and a reader never sees half a file. Before a run writes into a folder,
//! [`claim_run_dir`] checks that the folder is empty, new, or holds a run of the same
//! graph (which the run then replaces); anything else is refused unless the caller
//! forces it. [`refuse_same_file`] refuses an output that is one of the inputs.

use crate::error::Error;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A file being written under a temporary name beside its final one.
pub struct PendingFile {
    pub file: File,
    temp: PathBuf,
    target: PathBuf,
}

static COUNTER: AtomicU64 = AtomicU64::new(0);

impl PendingFile {
    /// Creates `.<name>.<pid>.<n>.partial` beside `target`, exclusively.
    pub fn create(target: &Path) -> Result<PendingFile, Error> {
        let name = target
            .file_name()
            .map_or("out".into(), |n| n.to_string_lossy().into_owned());
        let dir = target.parent().unwrap_or(Path::new(""));
        loop {
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            let temp = dir.join(format!(".{name}.{}.{n}.partial", std::process::id()));
            match OpenOptions::new().write(true).create_new(true).open(&temp) {
                Ok(file) => {
                    return Ok(PendingFile {
                        file,
                        temp,
                        target: target.to_path_buf(),
                    });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(Error::io("create", &temp)(e)),
            }
        }
    }

    /// Renames the file into place (replacing what was there, a link included).
    pub fn commit(self) -> Result<(), Error> {
        self.file.sync_all().map_err(Error::io("write", &self.temp))?;
        drop(self.file);
        std::fs::rename(&self.temp, &self.target).map_err(|e| {
            let _ = std::fs::remove_file(&self.temp);
            Error::io("rename into place", &self.target)(e)
        })
    }

    /// Drops the temporary file.
    pub fn abandon(self) {
        let _ = std::fs::remove_file(&self.temp);
    }

    pub fn temp_path(&self) -> &Path {
        &self.temp
    }
}

/// Writes `bytes` to `path` through a temporary file and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let mut p = PendingFile::create(path)?;
    if let Err(e) = p.file.write_all(bytes) {
        let err = Error::io("write", p.temp_path())(e);
        p.abandon();
        return Err(err);
    }
    p.commit()
}

/// The files a run folder may hold: what `shipland run` and `shipland plot` write.
fn is_run_file(name: &str) -> bool {
    name == "record"
        || name == "summary.json"
        || name == "log.txt"
        || name.ends_with(".png")
        || name.ends_with(".svg")
        || (name.starts_with('.') && name.ends_with(".partial"))
}

/// Checks that a run of graph `graph_name` may write into `dir` (made if missing): it
/// is new or empty, or holds only a run's files and that run is of the same graph
/// (it is replaced); otherwise refused, unless `force`.
pub fn claim_run_dir(dir: &Path, graph_name: &str, force: bool) -> Result<(), Error> {
    std::fs::create_dir_all(dir).map_err(Error::io("create the folder", dir))?;
    if force {
        return Ok(());
    }
    let mut foreign = Vec::new();
    for e in std::fs::read_dir(dir).map_err(Error::io("list", dir))? {
        let e = e.map_err(Error::io("list", dir))?;
        let name = e.file_name().to_string_lossy().into_owned();
        // A link is never ours, whatever its name (a planted `record -> ../victim`).
        let link = e.file_type().is_ok_and(|t| t.is_symlink());
        if link {
            foreign.push(format!("{name} (a link)"));
        } else if !is_run_file(&name) {
            foreign.push(name);
        }
    }
    if !foreign.is_empty() {
        foreign.sort();
        return Err(Error::invalid(
            None,
            format!(
                "{} holds files shipland did not write ({}); give another --out, or --force to write there anyway",
                dir.display(),
                crate::check::shorten(&foreign.join(", "), 120)
            ),
        ));
    }
    let other = match std::fs::read_to_string(dir.join("summary.json")) {
        Ok(text) => serde_json::from_str::<serde_json::Value>(&text)
            .ok()
            .and_then(|v| v["graph"].as_str().map(str::to_string))
            .or(Some("(unreadable summary.json)".into())),
        Err(_) => crate::record::read_header_only(&dir.join("record")).map(|h| h.graph_name),
    };
    match other {
        Some(g) if g != graph_name => Err(Error::invalid(
            None,
            format!(
                "{} holds a run of another graph (`{}`); give another --out, or --force to replace it",
                dir.display(),
                crate::check::shorten(&g, 80)
            ),
        )),
        _ => Ok(()),
    }
}

/// Refuses an output that is one of the inputs (the same file, however named).
pub fn refuse_same_file(output: &Path, inputs: &[&Path], what: &str) -> Result<(), Error> {
    let canon = |p: &Path| std::fs::canonicalize(p).ok();
    let Some(out) = canon(output) else {
        return Ok(());
    };
    for i in inputs {
        if canon(i).is_some_and(|c| c == out) {
            return Err(Error::invalid(
                None,
                format!(
                    "{}: the {what} would overwrite its own input {}; give another output",
                    output.display(),
                    i.display()
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("shipland-output-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    #[cfg(unix)]
    fn a_planted_link_is_replaced_not_followed() {
        let d = scratch("link");
        let victim = d.join("victim");
        std::fs::write(&victim, "precious").unwrap();
        let out = d.join("out");
        std::fs::create_dir_all(&out).unwrap();
        std::os::unix::fs::symlink(&victim, out.join("record")).unwrap();
        write_atomic(&out.join("record"), b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
        assert_eq!(std::fs::read_to_string(out.join("record")).unwrap(), "new");
        assert!(
            !std::fs::symlink_metadata(out.join("record"))
                .unwrap()
                .file_type()
                .is_symlink()
        );
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_folder_of_other_files_or_another_graph_is_refused() {
        let root = scratch("claim");
        claim_run_dir(&root.join("new"), "g", false).unwrap();
        let d = root.join("used");
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("notes.txt"), "mine").unwrap();
        let e = claim_run_dir(&d, "g", false).unwrap_err().to_string();
        assert!(
            e.ends_with(
                "holds files shipland did not write (notes.txt); give another --out, or --force to write there anyway"
            ),
            "{e}"
        );
        claim_run_dir(&d, "g", true).unwrap();
        std::fs::remove_file(d.join("notes.txt")).unwrap();
        std::fs::write(d.join("summary.json"), r#"{"graph": "other"}"#).unwrap();
        let e = claim_run_dir(&d, "g", false).unwrap_err().to_string();
        assert!(
            e.ends_with("holds a run of another graph (`other`); give another --out, or --force to replace it"),
            "{e}"
        );
        claim_run_dir(&d, "other", false).unwrap();
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn an_output_that_is_an_input_is_refused() {
        let d = scratch("same");
        let f = d.join("record");
        std::fs::write(&f, "x").unwrap();
        let e = refuse_same_file(&d.join(".").join("record"), &[&f], "CSV")
            .unwrap_err()
            .to_string();
        assert!(
            e.ends_with(&format!(
                "the CSV would overwrite its own input {}; give another output",
                f.display()
            )),
            "{e}"
        );
        refuse_same_file(&d.join("other.csv"), &[&f], "CSV").unwrap();
        std::fs::remove_dir_all(&d).unwrap();
    }
}

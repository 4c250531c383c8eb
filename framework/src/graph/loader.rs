//! Where graph, parameter and data files come from.
//!
//! Every file a model reads goes through a [`Loader`]: the graph files and their
//! subgraphs, parameter files (`params_file`), and the files kinds load themselves
//! ([`crate::component::Builder::read_file`]). [`FileLoader`] reads the file system,
//! regular files only and within a size limit, so that `/dev/zero` or a FIFO named
//! as a parameter file is refused instead of read for ever. [`MemoryLoader`] serves
//! files held in memory: a campaign reads its files once and builds every run from
//! memory, and an exported FMU reads its graph from its own archive.
//!
//! Paths are joined lexically (`a/b/../c` is `a/c`), so that the same file named the
//! same way gives the same key in a [`MemoryLoader`] as on disk.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Component, Path, PathBuf};
use std::sync::Arc;

/// Largest graph or parameter file read, in bytes (16 MiB).
pub const MAX_TEXT_BYTES: u64 = 16 << 20;

/// Largest data file a kind reads (an FMU, a table), in bytes (1 GiB).
pub const MAX_DATA_BYTES: u64 = 1 << 30;

/// Why a file could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ReadError {
    #[error("no such file")]
    NotFound,
    #[error("not a regular file (a folder, device, FIFO or socket); name a file")]
    NotRegular,
    #[error("the file is {size} bytes, more than the {limit} bytes allowed")]
    TooLarge { size: u64, limit: u64 },
    #[error("the file is not UTF-8 text (at byte {at})")]
    NotText { at: usize },
    #[error("{0}")]
    Os(String),
}

/// A source of files.
pub trait Loader: Send + Sync {
    /// The whole content of a file.
    fn read(&self, path: &Path, limit: u64) -> Result<Arc<[u8]>, ReadError>;

    /// What identifies a file, to detect a graph that includes itself.
    fn identity(&self, path: &Path) -> PathBuf {
        normalise(path)
    }

    /// A graph or parameter file, as text.
    fn read_text(&self, path: &Path) -> Result<String, ReadError> {
        let bytes = self.read(path, MAX_TEXT_BYTES)?;
        String::from_utf8(bytes.to_vec()).map_err(|e| ReadError::NotText {
            at: e.utf8_error().valid_up_to(),
        })
    }
}

/// `a/./b/../c` → `a/c`, without touching the file system.
pub fn normalise(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => match out.components().next_back() {
                // `..` above the root is the root.
                Some(Component::RootDir | Component::Prefix(_)) => {}
                Some(Component::Normal(_)) => {
                    out.pop();
                }
                Some(Component::ParentDir | Component::CurDir) | None => out.push(".."),
            },
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// The file system: regular files only, within a size limit.
#[derive(Clone, Copy, Debug, Default)]
pub struct FileLoader;

impl Loader for FileLoader {
    fn read(&self, path: &Path, limit: u64) -> Result<Arc<[u8]>, ReadError> {
        use std::io::Read;
        let os = |e: std::io::Error| match e.kind() {
            std::io::ErrorKind::NotFound => ReadError::NotFound,
            _ => ReadError::Os(e.to_string()),
        };
        // The type is checked before opening: opening a FIFO blocks until a writer comes.
        let meta = std::fs::metadata(path).map_err(os)?;
        if !meta.is_file() {
            return Err(ReadError::NotRegular);
        }
        if meta.len() > limit {
            return Err(ReadError::TooLarge {
                size: meta.len(),
                limit,
            });
        }
        let f = std::fs::File::open(path).map_err(os)?;
        let mut buf = Vec::with_capacity(meta.len() as usize);
        // Read at most one byte past the limit: a file that grew since is caught too.
        f.take(limit + 1).read_to_end(&mut buf).map_err(os)?;
        if buf.len() as u64 > limit {
            return Err(ReadError::TooLarge {
                size: buf.len() as u64,
                limit,
            });
        }
        Ok(buf.into())
    }

    fn identity(&self, path: &Path) -> PathBuf {
        std::fs::canonicalize(path).unwrap_or_else(|_| normalise(path))
    }
}

/// Files held in memory, by normalised path.
#[derive(Clone, Default)]
pub struct MemoryLoader {
    files: BTreeMap<PathBuf, Arc<[u8]>>,
}

impl fmt::Debug for MemoryLoader {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.files.keys()).finish()
    }
}

impl MemoryLoader {
    pub fn new() -> MemoryLoader {
        MemoryLoader::default()
    }

    /// Adds (or replaces) a file.
    pub fn insert(&mut self, path: impl AsRef<Path>, bytes: impl Into<Arc<[u8]>>) -> &mut Self {
        self.files.insert(normalise(path.as_ref()), bytes.into());
        self
    }

    pub fn paths(&self) -> impl Iterator<Item = &Path> {
        self.files.keys().map(PathBuf::as_path)
    }

    pub fn len(&self) -> usize {
        self.files.len()
    }

    pub fn is_empty(&self) -> bool {
        self.files.is_empty()
    }
}

impl Loader for MemoryLoader {
    fn read(&self, path: &Path, limit: u64) -> Result<Arc<[u8]>, ReadError> {
        let bytes = self.files.get(&normalise(path)).ok_or(ReadError::NotFound)?;
        if bytes.len() as u64 > limit {
            return Err(ReadError::TooLarge {
                size: bytes.len() as u64,
                limit,
            });
        }
        Ok(bytes.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_normalise_lexically() {
        assert_eq!(
            normalise(Path::new("models/uav/../vehicles/./x.ron")),
            Path::new("models/vehicles/x.ron")
        );
        assert_eq!(normalise(Path::new("../a/b")), Path::new("../a/b"));
        assert_eq!(normalise(Path::new("a/../../b")), Path::new("../b"));
        assert_eq!(normalise(Path::new("/x/../y")), Path::new("/y"));
        assert_eq!(normalise(Path::new("../../b")), Path::new("../../b"));
        assert_eq!(normalise(Path::new("/../b")), Path::new("/b"));
    }

    #[test]
    fn the_file_loader_reads_regular_files_only_within_a_limit() {
        let dir = std::env::temp_dir().join(format!("shipland-loader-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("g.ron");
        std::fs::write(&f, "Graph()").unwrap();
        assert_eq!(FileLoader.read_text(&f).unwrap(), "Graph()");
        assert_eq!(FileLoader.read(&dir, 10).unwrap_err(), ReadError::NotRegular);
        assert_eq!(
            FileLoader.read(&f, 3).unwrap_err(),
            ReadError::TooLarge { size: 7, limit: 3 }
        );
        assert_eq!(
            FileLoader.read(&dir.join("no.ron"), 10).unwrap_err(),
            ReadError::NotFound
        );
        #[cfg(unix)]
        assert_eq!(
            FileLoader.read(Path::new("/dev/zero"), MAX_TEXT_BYTES).unwrap_err(),
            ReadError::NotRegular
        );
        std::fs::write(&f, [0xff, 0xfe]).unwrap();
        assert_eq!(FileLoader.read_text(&f).unwrap_err(), ReadError::NotText { at: 0 });
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_memory_loader_serves_what_it_holds() {
        let mut m = MemoryLoader::new();
        m.insert("models/a.ron", b"(x: 1)".to_vec());
        assert_eq!(m.read_text(Path::new("models/./b/../a.ron")).unwrap(), "(x: 1)");
        assert_eq!(m.read_text(Path::new("models/b.ron")).unwrap_err(), ReadError::NotFound);
    }
}

//! An FMU archive unpacked into a private temporary folder, removed when the last
//! user lets go of it.
//!
//! Every entry is checked before anything is written: absolute paths, `..` and
//! symbolic links are refused (zip-slip), as are archives that would unpack to more
//! than [`MAX_UNPACKED`] bytes or hold more than [`MAX_ENTRIES`] entries (zip bombs).

use std::io::Read;
use std::path::{Component, Path, PathBuf};

/// The most bytes an FMU may unpack to.
pub const MAX_UNPACKED: u64 = 4 << 30;
/// The most entries an FMU may hold.
pub const MAX_ENTRIES: usize = 100_000;

/// A folder removed (with everything in it) when dropped.
#[derive(Debug)]
pub struct Unpacked {
    dir: PathBuf,
}

impl Unpacked {
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Keeps the folder until the process exits (then removes it): for an FMU whose
    /// instances may read their resources at any time.
    pub fn keep_until_exit(self) -> PathBuf {
        static KEPT: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());
        static HOOK: std::sync::Once = std::sync::Once::new();
        extern "C" fn remove_kept() {
            if let Ok(dirs) = KEPT.lock() {
                for d in dirs.iter() {
                    let _ = std::fs::remove_dir_all(d);
                }
            }
        }
        // SAFETY: registering a plain function with atexit.
        HOOK.call_once(|| unsafe {
            libc::atexit(remove_kept);
        });
        let dir = self.dir.clone();
        KEPT.lock().unwrap_or_else(|p| p.into_inner()).push(dir.clone());
        std::mem::forget(self);
        dir
    }
}

impl Drop for Unpacked {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// A new folder of our own under the system's temporary folder (mode 0700).
fn private_dir() -> Result<PathBuf, String> {
    use std::sync::atomic::{AtomicU64, Ordering};
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let base = std::env::temp_dir();
    for _ in 0..1000 {
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let dir = base.join(format!("shipland-fmu-{}-{n}", std::process::id()));
        let mut b = std::fs::DirBuilder::new();
        #[cfg(unix)]
        std::os::unix::fs::DirBuilderExt::mode(&mut b, 0o700);
        match b.create(&dir) {
            Ok(()) => return Ok(dir),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(format!("cannot make a temporary folder under {}: {e}", base.display())),
        }
    }
    Err(format!("cannot make a temporary folder under {}", base.display()))
}

/// Where an entry named `name` goes under the folder, or why it may not.
fn safe_relative(name: &str) -> Result<PathBuf, String> {
    let p = Path::new(name);
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::Normal(s) => out.push(s),
            Component::CurDir => {}
            Component::ParentDir => {
                return Err(format!(
                    "its entry `{name}` climbs out of the archive with `..`; refusing to unpack it"
                ));
            }
            Component::RootDir | Component::Prefix(_) => {
                return Err(format!(
                    "its entry `{name}` has an absolute path; refusing to unpack it"
                ));
            }
        }
    }
    if name.contains('\\') {
        return Err(format!(
            "its entry `{name}` has a `\\` in its path; refusing to unpack it"
        ));
    }
    Ok(out)
}

/// The text of `modelDescription.xml` in the archive `bytes`, without unpacking.
pub fn model_description(bytes: &[u8]) -> Result<String, String> {
    let mut zip = open(bytes)?;
    let mut f = match zip.by_name("modelDescription.xml") {
        Ok(f) => f,
        Err(zip::result::ZipError::FileNotFound) => {
            return Err("it holds no modelDescription.xml at its top level; an FMU is a zip archive with modelDescription.xml, binaries/ and resources/".into());
        }
        Err(e) => return Err(format!("its modelDescription.xml cannot be read: {e}")),
    };
    if f.size() > 256 << 20 {
        return Err(format!(
            "its modelDescription.xml is {} bytes; the limit is 256 MiB",
            f.size()
        ));
    }
    let mut text = String::new();
    f.read_to_string(&mut text)
        .map_err(|e| format!("its modelDescription.xml cannot be read as UTF-8 text: {e}"))?;
    Ok(text)
}

fn open(bytes: &[u8]) -> Result<zip::ZipArchive<std::io::Cursor<&[u8]>>, String> {
    zip::ZipArchive::new(std::io::Cursor::new(bytes)).map_err(|e| format!("it is not a readable zip archive ({e})"))
}

/// Unpacks the archive `bytes` into a fresh private folder.
pub fn unpack(bytes: &[u8]) -> Result<Unpacked, String> {
    let mut zip = open(bytes)?;
    if zip.len() > MAX_ENTRIES {
        return Err(format!("it holds {} entries; the limit is {MAX_ENTRIES}", zip.len()));
    }
    // Check every entry first: nothing is written for an archive refused.
    let mut total: u64 = 0;
    let mut plan = Vec::with_capacity(zip.len());
    for i in 0..zip.len() {
        let f = zip
            .by_index_raw(i)
            .map_err(|e| format!("its entry number {i} cannot be read: {e}"))?;
        let name = f
            .name()
            .map_err(|e| format!("its entry number {i} has an unreadable name: {e}"))?
            .to_string();
        if f.is_symlink() {
            return Err(format!("its entry `{name}` is a symbolic link; refusing to unpack it"));
        }
        let rel = safe_relative(&name)?;
        total = total.saturating_add(f.size());
        if total > MAX_UNPACKED {
            return Err(format!(
                "it unpacks to more than {} GiB; refusing to unpack it",
                MAX_UNPACKED >> 30
            ));
        }
        plan.push((rel, f.is_dir()));
    }
    let out = Unpacked { dir: private_dir()? };
    for (i, (rel, is_dir)) in plan.into_iter().enumerate() {
        let dest = out.dir.join(&rel);
        if is_dir {
            std::fs::create_dir_all(&dest).map_err(|e| format!("cannot unpack {}: {e}", rel.display()))?;
            continue;
        }
        if let Some(parent) = dest.parent() {
            std::fs::create_dir_all(parent).map_err(|e| format!("cannot unpack {}: {e}", rel.display()))?;
        }
        let mut f = zip
            .by_index(i)
            .map_err(|e| format!("its entry {} cannot be read: {e}", rel.display()))?;
        let mut w = std::fs::File::create(&dest).map_err(|e| format!("cannot unpack {}: {e}", rel.display()))?;
        // The declared size was checked; the copy is bounded by it too.
        let limit = f.size().saturating_add(1);
        let copied = std::io::copy(&mut (&mut f).take(limit), &mut w)
            .map_err(|e| format!("its entry {} is corrupt: {e}", rel.display()))?;
        if copied >= limit {
            return Err(format!("its entry {} holds more than its declared size", rel.display()));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn archive(entries: &[(&str, &[u8])]) -> Vec<u8> {
        let mut out = std::io::Cursor::new(Vec::new());
        let mut w = zip::ZipWriter::new(&mut out);
        for (name, data) in entries {
            w.start_file(*name, zip::write::SimpleFileOptions::default()).unwrap();
            w.write_all(data).unwrap();
        }
        w.finish().unwrap();
        out.into_inner()
    }

    #[test]
    fn unpacks_into_a_private_folder_removed_afterwards() {
        let a = archive(&[("modelDescription.xml", b"<x/>"), ("binaries/linux64/m.so", b"elf")]);
        assert_eq!(model_description(&a).unwrap(), "<x/>");
        let u = unpack(&a).unwrap();
        let dir = u.dir().to_path_buf();
        assert_eq!(std::fs::read(dir.join("binaries/linux64/m.so")).unwrap(), b"elf");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            assert_eq!(std::fs::metadata(&dir).unwrap().permissions().mode() & 0o777, 0o700);
        }
        drop(u);
        assert!(!dir.exists());
    }

    #[test]
    fn refuses_entries_that_leave_the_folder() {
        for (name, why) in [
            ("../evil.txt", "climbs out of the archive with `..`"),
            ("a/../../evil.txt", "climbs out of the archive with `..`"),
            ("/tmp/evil.txt", "has an absolute path"),
        ] {
            let a = archive(&[("modelDescription.xml", b"<x/>"), (name, b"x")]);
            let e = unpack(&a).unwrap_err();
            assert_eq!(e, format!("its entry `{name}` {why}; refusing to unpack it"));
        }
        assert_eq!(
            model_description(b"not a zip").unwrap_err(),
            "it is not a readable zip archive (invalid Zip archive: Could not find EOCD)"
        );
        assert!(
            model_description(&archive(&[("x", b"")]))
                .unwrap_err()
                .starts_with("it holds no modelDescription.xml")
        );
    }

    #[test]
    fn refuses_symbolic_links() {
        let mut out = std::io::Cursor::new(Vec::new());
        let mut w = zip::ZipWriter::new(&mut out);
        w.start_file("modelDescription.xml", zip::write::SimpleFileOptions::default())
            .unwrap();
        w.write_all(b"<x/>").unwrap();
        w.add_symlink(
            "resources/passwd",
            "/etc/passwd",
            zip::write::SimpleFileOptions::default(),
        )
        .unwrap();
        w.finish().unwrap();
        let e = unpack(&out.into_inner()).unwrap_err();
        assert_eq!(
            e,
            "its entry `resources/passwd` is a symbolic link; refusing to unpack it"
        );
    }
}

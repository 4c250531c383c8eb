//! FMI 2.0 and FMI 3.0 co-simulation for shipland.
//!
//! Import: an entry `(name: "g", kind: "fmu", path: "gain.fmu")` makes the FMU a
//! component ([`kind`]): [`FmuLoader`] is the file kind the `shipland` program
//! registers under `fmu`. The archive is unpacked safely ([`archive`]), its
//! `modelDescription.xml` read ([`md`]), its binary loaded with `libloading`
//! ([`ffi`], [`fmu`]).

pub mod archive;
pub mod export;
pub mod ffi;
pub mod fmu;
pub mod kind;
pub mod md;

use shipland_framework::registry::{FileKindLoader, KindFactory};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// The `type` (FMI 3.0 `<Annotation>`) or `name` (FMI 2.0 `<Tool>`) under which
/// shipland writes what an exported variable was (a `Vec3` port, say).
pub const ANNOTATION: &str = "org.shipland";

/// Makes a kind of each FMU file a graph names; each FMU is read once per process
/// and content.
#[derive(Default)]
pub struct FmuLoader;

type Loaded = BTreeMap<(PathBuf, String), Result<Arc<kind::FmuKind>, String>>;
static LOADED: Mutex<Loaded> = Mutex::new(BTreeMap::new());

impl FileKindLoader for FmuLoader {
    fn summary(&self) -> String {
        "an FMI 2.0 or 3.0 co-simulation FMU: `(kind: \"fmu\", path: \"….fmu\")`, its variables as ports and parameters"
            .into()
    }

    fn load(&self, path: &Path) -> Result<Arc<dyn KindFactory>, String> {
        Ok(load(path)?)
    }
}

/// The kind of the FMU at `path`.
pub fn load(path: &Path) -> Result<Arc<kind::FmuKind>, String> {
    use sha2::{Digest, Sha256};
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot read it: {e}"))?;
    if !meta.is_file() {
        return Err("it is not a file".into());
    }
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read it: {e}"))?;
    let sha256 = shipland_framework::state::hex(&Sha256::digest(&bytes));
    let canon = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
    let key = (canon, sha256.clone());
    let mut loaded = LOADED.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(k) = loaded.get(&key) {
        return k.clone();
    }
    let k = fmu::Fmu::load(path, &bytes, sha256).map(|f| Arc::new(kind::FmuKind::new(Arc::new(f))));
    loaded.insert(key, k.clone());
    k
}

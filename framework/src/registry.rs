//! The registry of component kinds, by name.
//!
//! A kind is a Rust type implementing [`Kind`] (built-in components register this
//! way) or any [`KindFactory`] (plugins and FMU importers register through it).
//! Parameters reach a kind as RON text, already merged from the graph, parameter
//! files and overrides, on top of the kind's own defaults ([`Kind::defaults`]); a
//! typed kind deserialises them into its `Params` struct, which should be
//! `#[serde(deny_unknown_fields)]` (the defaults layer fills every field; generic
//! kinds with a `Default` impl may add `default` so that they also read bare text).

use crate::component::{Builder, Component};
use crate::graph::source::Loc;
use crate::schema::ParamSchema;
use serde::{Serialize, de::DeserializeOwned};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

/// Parameter text that did not deserialise: where in that text (1-based line and
/// column), what, and for an unknown field its name and the fields there are.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ParamsError {
    pub line: usize,
    pub col: usize,
    pub message: String,
    /// `(found, expected)` when the text names a field the kind lacks.
    pub unknown: Option<(String, Vec<String>)>,
    /// The text nests deeper than the parser allows.
    pub too_deep: bool,
}

impl From<ron::error::SpannedError> for ParamsError {
    fn from(e: ron::error::SpannedError) -> ParamsError {
        let unknown = match &e.code {
            ron::error::Error::NoSuchStructField { expected, found, .. } => {
                Some((found.clone(), expected.iter().map(|s| s.to_string()).collect()))
            }
            _ => None,
        };
        ParamsError {
            line: e.span.start.line,
            col: e.span.start.col,
            message: e.code.to_string(),
            unknown,
            too_deep: matches!(e.code, ron::error::Error::ExceededRecursionLimit),
        }
    }
}

impl std::fmt::Display for ParamsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}: {}", self.line, self.col, self.message)
    }
}

/// Why a kind could not build an instance.
#[derive(Debug)]
pub enum KindError {
    /// The parameter text did not deserialise; positions are in that text.
    Params(ParamsError),
    /// One parameter's value is refused (outside its range, say): the top-level
    /// parameter, so that the message can point at its value in the file.
    Param { parameter: String, message: String },
    /// The parameters deserialised but make no sense (the message says which and why).
    Invalid(String),
}

/// A component kind known by name.
pub trait KindFactory: Send + Sync {
    fn name(&self) -> &str;
    /// One line: what the kind is.
    fn summary(&self) -> &str;
    /// The default parameters as RON text (documents every parameter).
    fn default_params(&self) -> String;
    /// The names of its parameters, for "did you mean" hints.
    fn param_names(&self) -> Vec<String>;
    /// Every parameter: type, unit, default, range, description.
    fn schema(&self) -> Result<ParamSchema, String>;
    /// The rate used when the graph gives none, in hertz, for these (merged)
    /// parameters (an FMU's default step, say); `None` means the graph's base rate.
    fn default_rate_hz(&self, params: &str) -> Option<f64>;
    /// Where the kind comes from, for listings (`built in`, a plugin's library path…).
    fn origin(&self) -> String {
        "built in".into()
    }
    fn build(&self, params: &str, b: &mut Builder) -> Result<Box<dyn Component>, KindError>;
}

/// A component kind written in Rust.
pub trait Kind: 'static {
    const NAME: &'static str;
    const SUMMARY: &'static str;
    /// Used when the graph gives no `rate_hz`; `None` means the graph's base rate.
    const DEFAULT_RATE_HZ: Option<f64> = None;
    /// Its parameters: a plain struct whose `JsonSchema` derive is its schema (doc
    /// comments for descriptions, `#[schemars(extend("unit" = …, "range" = …))]`).
    type Params: Serialize + DeserializeOwned + schemars::JsonSchema;
    /// The default rate for these parameters; by default [`Kind::DEFAULT_RATE_HZ`].
    fn default_rate_hz(_params: &Self::Params) -> Option<f64> {
        Self::DEFAULT_RATE_HZ
    }
    /// The complete default parameters as RON text: the first layer under every
    /// instance's parameters. Generic kinds write `defaults_of::<Params>()`; model
    /// kinds return their shipped parameter file under `models/`, so that their
    /// numbers live in one place, with their sources.
    fn defaults() -> String;
    fn build(params: Self::Params, b: &mut Builder) -> Result<Box<dyn Component>, String>;
}

/// The RON text of a `Default` parameter struct, for [`Kind::defaults`].
pub fn defaults_of<P: Default + Serialize>() -> String {
    ron::ser::to_string_pretty(&P::default(), ron::ser::PrettyConfig::default())
        .unwrap_or_else(|e| format!("/* defaults not printable: {e} */"))
}

struct TypedKind<K> {
    schema: OnceLock<Result<ParamSchema, String>>,
    _k: std::marker::PhantomData<fn() -> K>,
}

impl<K: Kind> TypedKind<K> {
    fn parse(params: &str) -> Result<K::Params, KindError> {
        crate::graph::file::ron_options()
            .from_str(params)
            .map_err(|e| KindError::Params(e.into()))
    }

    fn cached_schema(&self) -> &Result<ParamSchema, String> {
        self.schema.get_or_init(|| ParamSchema::of::<K::Params>(&K::defaults()))
    }
}

impl<K: Kind> KindFactory for TypedKind<K> {
    fn name(&self) -> &str {
        K::NAME
    }
    fn summary(&self) -> &str {
        K::SUMMARY
    }
    fn default_params(&self) -> String {
        K::defaults()
    }
    fn param_names(&self) -> Vec<String> {
        crate::graph::params::top_level_names(&self.default_params())
    }
    fn schema(&self) -> Result<ParamSchema, String> {
        self.cached_schema().clone()
    }
    fn default_rate_hz(&self, params: &str) -> Option<f64> {
        match Self::parse(params) {
            Ok(p) => K::default_rate_hz(&p),
            // Bad parameters are reported by `build`, with their place.
            Err(_) => K::DEFAULT_RATE_HZ,
        }
    }
    fn build(&self, params: &str, b: &mut Builder) -> Result<Box<dyn Component>, KindError> {
        let p = Self::parse(params)?;
        let schema = self
            .cached_schema()
            .as_ref()
            .map_err(|e| KindError::Invalid(format!("the kind's parameter schema is broken: {e}")))?;
        schema.check(&p).map_err(|r| KindError::Param {
            parameter: r.parameter,
            message: r.message,
        })?;
        K::build(p, b).map_err(KindError::Invalid)
    }
}

/// Loads plugin libraries (the `shipland-plugin` crate provides one): the framework
/// itself loads no code.
pub trait PluginLoader: Send + Sync {
    /// Where the library a graph names as `name` is: a path (with a `/` or the
    /// platform's suffix) relative to `base_dir`, or a bare name searched for.
    fn resolve(&self, name: &str, base_dir: &Path) -> Result<PathBuf, String>;
    /// The kinds of the library at `path` (loaded once per process, kept loaded).
    fn load(&self, path: &Path) -> Result<Vec<Arc<dyn KindFactory>>, String>;
}

/// Makes kinds out of files a graph names (`kind: "fmu", path: "gain.fmu"`): one
/// kind per file, with its own ports, parameters and defaults (the `shipland-fmi`
/// crate provides the FMU one).
pub trait FileKindLoader: Send + Sync {
    /// One line for listings: what files of this kind are.
    fn summary(&self) -> String;
    /// The kind of the file at `path` (read once per process and content, kept).
    /// Its name must be unique for the file's content, e.g. `fmu:gain.fmu@1a2b3c4d`.
    fn load(&self, path: &Path) -> Result<Arc<dyn KindFactory>, String>;
}

/// Kinds by name, iterated in name order.
#[derive(Clone, Default)]
pub struct Registry {
    kinds: BTreeMap<String, Arc<dyn KindFactory>>,
    plugins: Option<Arc<dyn PluginLoader>>,
    file_kinds: BTreeMap<String, Arc<dyn FileKindLoader>>,
    /// Plugins linked into the program, by the name graphs give them.
    linked: BTreeMap<String, Vec<Arc<dyn KindFactory>>>,
}

/// The path a linked plugin resolves to (no file: its kinds are in the program).
const LINKED: &str = "(linked into the program) ";

impl Registry {
    pub fn new() -> Registry {
        Registry::default()
    }

    /// Registers a Rust kind; a later registration of the same name replaces it.
    pub fn register<K: Kind>(&mut self) -> &mut Self {
        self.register_factory(Arc::new(TypedKind::<K> {
            schema: OnceLock::new(),
            _k: std::marker::PhantomData,
        }))
    }

    pub fn register_factory(&mut self, f: Arc<dyn KindFactory>) -> &mut Self {
        self.kinds.insert(f.name().to_string(), f);
        self
    }

    /// Lets graphs name plugin libraries (`plugins: [...]`), loaded by `loader`.
    pub fn set_plugin_loader(&mut self, loader: Arc<dyn PluginLoader>) -> &mut Self {
        self.plugins = Some(loader);
        self
    }

    /// Links plugin `name` into the program: a graph naming it in `plugins` gets the
    /// kinds `register` adds, without loading a library (for the plugin's own tests,
    /// or a program built with it).
    pub fn link_plugin(&mut self, name: &str, register: impl FnOnce(&mut Registry)) -> &mut Self {
        let mut r = Registry::new();
        register(&mut r);
        self.linked.insert(name.to_string(), r.kinds.into_values().collect());
        self
    }

    /// Where a graph's plugin `name` is (see [`PluginLoader::resolve`]).
    pub fn resolve_plugin(&self, name: &str, base_dir: &Path, loc: &Loc) -> Result<PathBuf, crate::Error> {
        if self.linked.contains_key(name) {
            return Ok(PathBuf::from(format!("{LINKED}{name}")));
        }
        let loader = self.plugins.as_ref().ok_or_else(|| {
            crate::Error::invalid(
                Some(loc.clone()),
                format!("plugin `{name}`: this program loads no plugins"),
            )
        })?;
        loader
            .resolve(name, base_dir)
            .map_err(|m| crate::Error::invalid(Some(loc.clone()), format!("plugin `{name}`: {m}")))
    }

    /// This registry with the kinds of the plugin libraries `libs` added. A kind name
    /// that is already taken (built in, or by another library) is refused, naming both.
    pub fn with_plugins(&self, libs: &[(PathBuf, Loc)]) -> Result<Registry, crate::Error> {
        if libs.is_empty() {
            return Ok(self.clone());
        }
        let mut out = self.clone();
        for (path, loc) in libs {
            let linked = path
                .to_str()
                .and_then(|p| p.strip_prefix(LINKED))
                .and_then(|n| self.linked.get(n));
            let kinds = match linked {
                Some(kinds) => kinds.clone(),
                None => {
                    let loader = self
                        .plugins
                        .clone()
                        .ok_or_else(|| crate::Error::invalid(Some(loc.clone()), "this program loads no plugins"))?;
                    loader.load(path).map_err(|m| {
                        crate::Error::invalid(Some(loc.clone()), format!("plugin {}: {m}", path.display()))
                    })?
                }
            };
            for k in kinds {
                if let Some(old) = out.kinds.get(k.name()) {
                    if old.origin() == k.origin() {
                        continue;
                    }
                    return Err(crate::Error::invalid(
                        Some(loc.clone()),
                        format!(
                            "plugin {}: its kind `{}` is already defined ({}); rename one of them",
                            path.display(),
                            k.name(),
                            old.origin()
                        ),
                    ));
                }
                out.kinds.insert(k.name().to_string(), k);
            }
        }
        Ok(out)
    }

    /// Lets graph entries of kind `kind` name a file (`path: "…"`) that `loader`
    /// makes a kind of.
    pub fn set_file_kind(&mut self, kind: &str, loader: Arc<dyn FileKindLoader>) -> &mut Self {
        self.file_kinds.insert(kind.to_string(), loader);
        self
    }

    /// The kinds made from files, by the name entries use (`fmu`), with their loaders.
    pub fn file_kinds(&self) -> impl Iterator<Item = (&str, &Arc<dyn FileKindLoader>)> {
        self.file_kinds.iter().map(|(k, l)| (k.as_str(), l))
    }

    pub fn is_file_kind(&self, kind: &str) -> bool {
        self.file_kinds.contains_key(kind)
    }

    /// The kind made from file `path` by the loader of `kind`, named where `loc` is.
    pub fn load_file_kind(&self, kind: &str, path: &Path, loc: &Loc) -> Result<Arc<dyn KindFactory>, crate::Error> {
        let loader = self.file_kinds.get(kind).ok_or_else(|| {
            crate::Error::invalid(
                Some(loc.clone()),
                format!("kind `{kind}` takes no `path`; only {} do", {
                    let names: Vec<String> = self.file_kinds.keys().map(|k| format!("`{k}`")).collect();
                    if names.is_empty() {
                        "file kinds (none here)".to_string()
                    } else {
                        names.join(", ")
                    }
                }),
            )
        })?;
        loader
            .load(path)
            .map_err(|m| crate::Error::invalid(Some(loc.clone()), format!("{kind} {}: {m}", path.display())))
    }

    /// This registry with the kinds made from files `files` (kind, file, where named).
    pub fn with_file_kinds(&self, files: &[(String, PathBuf, Loc)]) -> Result<Registry, crate::Error> {
        if files.is_empty() {
            return Ok(self.clone());
        }
        let mut out = self.clone();
        for (kind, path, loc) in files {
            let k = self.load_file_kind(kind, path, loc)?;
            out.kinds.insert(k.name().to_string(), k);
        }
        Ok(out)
    }

    pub fn get(&self, name: &str) -> Option<&Arc<dyn KindFactory>> {
        self.kinds.get(name)
    }

    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.kinds.keys().map(String::as_str)
    }

    /// The known names closest to `name`, best first (at most three).
    pub fn closest(&self, name: &str) -> Vec<String> {
        closest(name, self.names())
    }
}

/// The candidates closest to `name` by edit distance, best first (at most three,
/// and only those close enough to be a plausible typo).
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Vec<String> {
    let mut scored: Vec<(usize, &str)> = candidates
        .into_iter()
        .map(|c| {
            let d = strsim::damerau_levenshtein(&name.to_lowercase(), &c.to_lowercase());
            let contains = c.contains(name) || name.contains(c);
            (if contains { d.min(1) } else { d }, c)
        })
        .filter(|(d, c)| *d <= (c.len().max(name.len()) / 2).max(2))
        .collect();
    scored.sort();
    scored.into_iter().take(3).map(|(_, c)| c.to_string()).collect()
}

/// "; did you mean `a`, `b`?" or "" when nothing is close.
pub fn did_you_mean(options: &[String]) -> String {
    if options.is_empty() {
        String::new()
    } else {
        let list: Vec<String> = options.iter().map(|o| format!("`{o}`")).collect();
        format!("; did you mean {}?", list.join(" or "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_names_are_offered_best_first() {
        let names = ["sine", "step", "gain", "sum", "integrator", "first_order_lag"];
        assert_eq!(closest("sin", names), vec!["sine", "gain", "sum"]);
        assert_eq!(closest("integrater", names), vec!["integrator"]);
        assert!(closest("zzzzzzzzzz", names).is_empty());
        assert_eq!(did_you_mean(&["a".into(), "b".into()]), "; did you mean `a` or `b`?");
    }
}

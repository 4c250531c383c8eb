//! Source files of a graph and locations in them (`file:line:col`).
//!
//! Graph files are parsed by `ron`, which reports positions for syntax errors.
//! Semantic errors (an unknown port in a connection, say) are located afterwards by
//! finding the offending text in the source: the *n*-th occurrence of a quoted name
//! or connection string. Parameter text keeps its byte offset in its file, so an
//! error inside a parameter value points at the value itself.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// One graph or parameter file, as read.
#[derive(Clone, Debug)]
pub struct SourceFile {
    /// The path as the user named it (relative paths resolved against the including file).
    pub path: PathBuf,
    pub text: String,
    line_starts: Vec<usize>,
    /// Where each `"…"` starts, by its contents: built once, so that locating the
    /// names of a graph of 10⁵ components stays n log n.
    quoted: OnceLock<BTreeMap<String, Vec<usize>>>,
}

/// A place in a source file, or on the command line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Loc {
    pub file: String,
    pub line: usize,
    pub col: usize,
}

impl fmt::Display for Loc {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line == 0 {
            write!(f, "{}", self.file)
        } else {
            write!(f, "{}:{}:{}", self.file, self.line, self.col)
        }
    }
}

impl Loc {
    /// A place without a line, e.g. `--set uav1.mass_kg=x`.
    pub fn whole(what: impl Into<String>) -> Loc {
        Loc {
            file: what.into(),
            line: 0,
            col: 0,
        }
    }
}

impl SourceFile {
    pub fn new(path: &Path, text: String) -> SourceFile {
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        SourceFile {
            path: path.to_path_buf(),
            text,
            line_starts,
            quoted: OnceLock::new(),
        }
    }

    pub fn display_path(&self) -> String {
        self.path.display().to_string()
    }

    /// 1-based line and column (in characters) of a byte offset.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let line = match self.line_starts.binary_search(&offset) {
            Ok(i) => i,
            Err(i) => i - 1,
        };
        let start = self.line_starts[line];
        let col = self.text.get(start..offset).map_or(1, |s| s.chars().count() + 1);
        (line + 1, col)
    }

    /// Byte offset of a 1-based line and column (in characters).
    pub fn offset_of(&self, line: usize, col: usize) -> usize {
        let Some(&start) = self.line_starts.get(line.saturating_sub(1)) else {
            return self.text.len();
        };
        let rest = &self.text[start..];
        rest.char_indices()
            .nth(col.saturating_sub(1))
            .map_or(self.text.len(), |(i, _)| start + i)
    }

    pub fn loc(&self, offset: usize) -> Loc {
        let (line, col) = self.line_col(offset);
        Loc {
            file: self.display_path(),
            line,
            col,
        }
    }

    /// The location of the `nth` (0-based) occurrence of `"needle"` (quoted), or of the file.
    pub fn find_quoted(&self, needle: &str, nth: usize) -> Loc {
        let index = self.quoted.get_or_init(|| {
            // Every `"` with the text up to the next `"`: each substring `"x"` where x
            // holds no quote starts at one of them.
            let quotes: Vec<usize> = self.text.match_indices('"').map(|(i, _)| i).collect();
            let mut m: BTreeMap<String, Vec<usize>> = BTreeMap::new();
            for w in quotes.windows(2) {
                m.entry(self.text[w[0] + 1..w[1]].to_string()).or_default().push(w[0]);
            }
            m
        });
        match index.get(needle).and_then(|v| v.get(nth)) {
            Some(&i) if !needle.contains('"') => self.loc(i),
            _ => Loc::whole(self.display_path()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_and_columns_are_one_based() {
        let f = SourceFile::new(Path::new("g.ron"), "ab\ncdé f\n".into());
        assert_eq!(f.line_col(0), (1, 1));
        assert_eq!(f.line_col(3), (2, 1));
        // 'é' is two bytes but one column.
        assert_eq!(f.line_col(7), (2, 4));
        assert_eq!(f.offset_of(2, 4), 7);
        assert_eq!(f.loc(4).to_string(), "g.ron:2:2");
    }
}

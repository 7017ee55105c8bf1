//! Reading and writing documents: TOML and JSON, with positions in errors.

use std::path::Path;

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::ScenarioError;

/// The document formats this crate reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// TOML (`.toml`).
    Toml,
    /// JSON (`.json`).
    Json,
}

impl Format {
    /// The format a path's extension names, if any.
    pub fn from_path(path: &Path) -> Option<Format> {
        match path.extension()?.to_str()? {
            "toml" => Some(Format::Toml),
            "json" => Some(Format::Json),
            _ => None,
        }
    }
}

/// Parses a TOML document; errors carry the 1-based line and column.
pub(crate) fn from_toml<T: DeserializeOwned>(text: &str) -> Result<T, ScenarioError> {
    toml::from_str(text).map_err(|e| {
        let (line, column) = e
            .span()
            .map_or((1, 1), |span| line_column(text, span.start));
        ScenarioError::Parse {
            format: "TOML",
            line,
            column,
            message: e.message().trim().to_string(),
        }
    })
}

/// Parses a JSON document; errors carry the 1-based line and column.
pub(crate) fn from_json<T: DeserializeOwned>(text: &str) -> Result<T, ScenarioError> {
    serde_json::from_str(text).map_err(|e| ScenarioError::Parse {
        format: "JSON",
        line: e.line().max(1),
        column: e.column().max(1),
        message: e.to_string(),
    })
}

/// Parses `text` in `format`.
pub(crate) fn from_str<T: DeserializeOwned>(
    text: &str,
    format: Format,
) -> Result<T, ScenarioError> {
    match format {
        Format::Toml => from_toml(text),
        Format::Json => from_json(text),
    }
}

/// Reads a file and parses it by its extension (`.toml` or `.json`).
pub(crate) fn load<T: DeserializeOwned>(path: &Path) -> Result<T, ScenarioError> {
    let format = Format::from_path(path).ok_or_else(|| ScenarioError::UnknownFormat {
        path: path.to_path_buf(),
    })?;
    from_str(&read(path)?, format)
}

/// Reads a whole file as text.
pub(crate) fn read(path: &Path) -> Result<String, ScenarioError> {
    std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Serialises to pretty TOML. Every type of this crate serialises; the error
/// branch only guards types a caller plugs in.
pub(crate) fn to_toml<T: Serialize>(value: &T) -> Result<String, ScenarioError> {
    toml::to_string_pretty(value).map_err(|e| ScenarioError::Parse {
        format: "TOML",
        line: 1,
        column: 1,
        message: format!("cannot serialise: {e}"),
    })
}

/// 1-based line and column (in characters) of byte offset `at` in `text`.
pub(crate) fn line_column(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let before = text.get(..at).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_counts_from_one() {
        let text = "ab\ncde\nf";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 1), (1, 2));
        assert_eq!(line_column(text, 3), (2, 1));
        assert_eq!(line_column(text, 5), (2, 3));
        assert_eq!(line_column(text, 7), (3, 1));
        assert_eq!(line_column(text, 100), (3, 2));
    }
}

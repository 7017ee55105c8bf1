//! Small file helpers with errors that name the path.

use std::path::Path;

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::ExperimentError;

/// Creates `dir` and its parents.
pub fn create_dir(dir: &Path) -> Result<(), ExperimentError> {
    std::fs::create_dir_all(dir).map_err(|source| ExperimentError::Io {
        action: "create",
        path: dir.to_path_buf(),
        source,
    })
}

/// Writes `text` to `path`.
pub fn write_text(path: &Path, text: &str) -> Result<(), ExperimentError> {
    std::fs::write(path, text).map_err(|source| ExperimentError::Io {
        action: "write",
        path: path.to_path_buf(),
        source,
    })
}

/// Writes `text` to a temporary file beside `path` (`.<name>.tmp`) and
/// renames it over `path`: a reader sees the old file or the new one, never
/// part of one.
pub fn write_text_atomic(path: &Path, text: &str) -> Result<(), ExperimentError> {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{}.tmp", name.unwrap_or_default()));
    write_text(&tmp, text)?;
    std::fs::rename(&tmp, path).map_err(|source| ExperimentError::Io {
        action: "rename",
        path: path.to_path_buf(),
        source,
    })
}

/// Writes `value` as pretty JSON (with a final newline) to `path`.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), ExperimentError> {
    write_text(path, &pretty_json(path, value)?)
}

/// [`write_json`], atomically as [`write_text_atomic`].
pub fn write_json_atomic<T: Serialize>(path: &Path, value: &T) -> Result<(), ExperimentError> {
    write_text_atomic(path, &pretty_json(path, value)?)
}

/// `value` as pretty JSON with a final newline; errors name `path`.
fn pretty_json<T: Serialize>(path: &Path, value: &T) -> Result<String, ExperimentError> {
    let mut text = serde_json::to_string_pretty(value).map_err(|e| ExperimentError::BadFile {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    text.push('\n');
    Ok(text)
}

/// Reads the text file `path`.
pub fn read_text(path: &Path) -> Result<String, ExperimentError> {
    std::fs::read_to_string(path).map_err(|source| ExperimentError::Io {
        action: "read",
        path: path.to_path_buf(),
        source,
    })
}

/// Reads JSON of type `T` from `path`.
pub fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T, ExperimentError> {
    let text = read_text(path)?;
    serde_json::from_str(&text).map_err(|e| ExperimentError::BadFile {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })
}

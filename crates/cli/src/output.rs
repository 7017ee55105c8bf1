//! Printing rows as an aligned table, CSV or JSON.

use std::io::Write;

use serde::Serialize;
use serde_json::Value;

use crate::args::{Error, Format};

/// Writes `text` to standard output. A closed pipe (`ris-uav ... | head`) ends
/// the output quietly instead of failing.
pub fn emit(text: &str) -> Result<(), Error> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

/// Pretty JSON of `value`, with a final newline, to standard output.
pub fn emit_json<T: Serialize>(value: &T) -> Result<(), Error> {
    emit(&(serde_json::to_string_pretty(value)? + "\n"))
}

/// Prints `rows` (serialisable structs with the same fields) in `format`. Table
/// and CSV columns are the struct's fields, in order.
pub fn print_rows<T: Serialize>(rows: &[T], format: Format) -> Result<(), Error> {
    if format == Format::Json {
        return emit_json(&rows);
    }
    print_maps(&to_maps(rows)?, format)
}

/// Prints per-seed `rows` in `format` with their summary (mean, sd and 95 %
/// confidence interval of every numeric column, see [`crate::summary`]):
/// always after a table; with `summary`, as four more rows of CSV (`seed` =
/// `mean`, `sd`, `ci95_low`, `ci95_high`), and in JSON as
/// `{"rows": [..], "summary": {column: {"n", "mean", "sd", "ci95"}}}` instead of
/// the bare array.
pub fn print_rows_and_summary<T: Serialize>(
    rows: &[T],
    format: Format,
    summary: bool,
) -> Result<(), Error> {
    if !summary && format != Format::Table {
        return print_rows(rows, format);
    }
    let maps = to_maps(rows)?;
    if format == Format::Json {
        let columns: serde_json::Map<String, Value> = crate::summary::summarise(&maps)
            .into_iter()
            .map(|(k, s)| Ok((k, serde_json::to_value(s)?)))
            .collect::<Result<_, Error>>()?;
        return emit_json(&serde_json::json!({ "rows": maps, "summary": columns }));
    }
    let summary = crate::summary::summary_rows(&maps);
    let mut all = maps;
    all.extend(summary);
    print_maps(&all, format)
}

/// Rows as JSON objects.
fn to_maps<T: Serialize>(rows: &[T]) -> Result<Vec<serde_json::Map<String, Value>>, Error> {
    rows.iter()
        .map(|r| match serde_json::to_value(r) {
            Ok(Value::Object(map)) => Ok(map),
            Ok(_) => Err("internal: a table row is not a struct".into()),
            Err(e) => Err(Error::from(e)),
        })
        .collect()
}

/// Prints rows of the same columns as an aligned table or CSV.
fn print_maps(values: &[serde_json::Map<String, Value>], format: Format) -> Result<(), Error> {
    let Some(first) = values.first() else {
        return Ok(());
    };
    let header: Vec<&String> = first.keys().collect();
    let cell = |v: &Value| match v {
        Value::Number(n) => match n.as_f64() {
            Some(f) if n.is_f64() && format == Format::Table => format!("{f:.4}"),
            _ => n.to_string(),
        },
        Value::String(s) => s.clone(),
        Value::Null => String::new(),
        other => other.to_string(),
    };
    let table: Vec<Vec<String>> = values
        .iter()
        .map(|row| {
            header
                .iter()
                .map(|k| row.get(*k).map_or_else(String::new, cell))
                .collect()
        })
        .collect();
    let mut text = String::new();
    match format {
        Format::Csv => {
            text += &(header
                .iter()
                .map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join(",")
                + "\n");
            for row in table {
                text += &(row.join(",") + "\n");
            }
        }
        Format::Table => {
            let widths: Vec<usize> = (0..header.len())
                .map(|c| {
                    table
                        .iter()
                        .map(|r| r[c].len())
                        .chain([header[c].len()])
                        .max()
                        .unwrap_or(0)
                })
                .collect();
            let line = |cells: Vec<&str>| {
                cells
                    .iter()
                    .zip(&widths)
                    .map(|(c, w)| format!("{c:>w$}"))
                    .collect::<Vec<_>>()
                    .join("  ")
            };
            text += &(line(header.iter().map(|s| s.as_str()).collect()) + "\n");
            for row in &table {
                text += &(line(row.iter().map(String::as_str).collect()) + "\n");
            }
        }
        Format::Json => {}
    }
    emit(&text)
}

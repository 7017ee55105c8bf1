//! [`TrainLog`]: the training curve as CSV, and an indicatif progress bar.

use std::fs::File;
use std::io::{BufWriter, IsTerminal, Write};
use std::path::Path;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::{IterationStats, PpoError};

/// Header of the CSV training curve, one row per iteration.
pub const CSV_HEADER: &str = "iteration,env_steps,episodes,mean_return,mean_length,rolling_return,policy_loss,value_loss,entropy,approx_kl,clip_fraction,explained_variance,imitation_loss,learning_rate,epochs,wall_seconds";

/// One CSV row (empty fields where no episode ended), without newline.
pub fn csv_row(s: &IterationStats) -> String {
    let opt = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
    format!(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.3}",
        s.iteration,
        s.env_steps,
        s.episodes,
        opt(s.mean_return),
        opt(s.mean_length),
        opt(s.rolling_return),
        s.policy_loss,
        s.value_loss,
        s.entropy,
        s.approx_kl,
        s.clip_fraction,
        s.explained_variance,
        s.imitation_loss,
        s.learning_rate,
        s.epochs,
        s.wall_seconds
    )
}

/// A bar over `total_steps` environment steps, hidden when `quiet` or when
/// stderr is not a terminal.
fn progress_bar(quiet: bool, total_steps: u64) -> ProgressBar {
    let target = if quiet || !std::io::stderr().is_terminal() {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr()
    };
    let bar = ProgressBar::with_draw_target(Some(total_steps), target);
    let style =
        ProgressStyle::with_template("{bar:30} {pos}/{len} steps ({per_sec}, eta {eta}) {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar
}

/// Writes the curve to a CSV file (if given) and drives a progress bar over the
/// run's environment steps, showing steps/s and the rolling mean return. The bar
/// is hidden when `quiet` or when stderr is not a terminal.
#[derive(Debug)]
pub struct TrainLog {
    csv: Option<(BufWriter<File>, String)>,
    bar: ProgressBar,
}

/// Replaces the curve at `csv` with `text` atomically (written beside it,
/// synced, renamed over it) and opens it to append, with its name.
fn start_curve(csv: &Path, text: &str) -> Result<(BufWriter<File>, String), PpoError> {
    let name = csv.display().to_string();
    let tmp = csv.with_extension("csv.tmp");
    let write = || -> std::io::Result<File> {
        let mut f = File::create(&tmp)?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
        std::fs::rename(&tmp, csv)?;
        std::fs::OpenOptions::new().append(true).open(csv)
    };
    match write() {
        Ok(file) => Ok((BufWriter::new(file), name)),
        Err(e) => Err(PpoError::Log {
            path: name,
            reason: e.to_string(),
        }),
    }
}

impl TrainLog {
    /// Creates (replaces) the CSV file with its header, atomically (a run
    /// killed meanwhile leaves the old file or the new one, never a part of
    /// the header); `total_steps` is the bar's length.
    pub fn new(csv: Option<&Path>, quiet: bool, total_steps: u64) -> Result<Self, PpoError> {
        let csv = match csv {
            Some(path) => Some(start_curve(path, &format!("{CSV_HEADER}\n"))?),
            None => None,
        };
        Ok(TrainLog {
            csv,
            bar: progress_bar(quiet, total_steps),
        })
    }

    /// Goes on with the curve of a run resumed at `iteration`: keeps the
    /// header and the rows of iterations `1..=iteration` of the CSV at `csv`
    /// (a run killed after its last checkpoint may have written later rows,
    /// or half of one), rewrites the file atomically and appends from there,
    /// so the finished file is the one an uninterrupted run writes (wall
    /// times aside). A missing file is started afresh, and so is one that
    /// holds no more than a beginning of the header (as earlier versions
    /// left when killed between creating the file and writing its header);
    /// one with another header is an error naming it.
    pub fn resume(
        csv: &Path,
        iteration: u64,
        quiet: bool,
        total_steps: u64,
    ) -> Result<Self, PpoError> {
        let name = csv.display().to_string();
        let err = |reason: String| PpoError::Log {
            path: name.clone(),
            reason,
        };
        let text = match std::fs::read_to_string(csv) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Self::new(Some(csv), quiet, total_steps);
            }
            Err(e) => return Err(err(e.to_string())),
        };
        if format!("{CSV_HEADER}\n").starts_with(&text) {
            return Self::new(Some(csv), quiet, total_steps);
        }
        let mut lines = text.split_inclusive('\n');
        match lines.next() {
            Some(header) if header.trim_end() == CSV_HEADER => {}
            _ => {
                return Err(err(
                    "not a training curve of this version (its header differs)".into(),
                ));
            }
        }
        let mut kept = format!("{CSV_HEADER}\n");
        for line in lines.take_while(|line| {
            line.ends_with('\n')
                && line
                    .split(',')
                    .next()
                    .and_then(|i| i.parse::<u64>().ok())
                    .is_some_and(|i| i <= iteration)
        }) {
            kept.push_str(line);
        }
        Ok(TrainLog {
            csv: Some(start_curve(csv, &kept)?),
            bar: progress_bar(quiet, total_steps),
        })
    }

    /// Appends one iteration (flushing the CSV so a crash loses nothing written).
    pub fn record(&mut self, stats: &IterationStats) -> Result<(), PpoError> {
        self.bar.set_position(stats.env_steps);
        if let Some(r) = stats.rolling_return {
            self.bar.set_message(format!("return {r:.1}"));
        }
        if let Some((w, name)) = &mut self.csv {
            writeln!(w, "{}", csv_row(stats))
                .and_then(|_| w.flush())
                .map_err(|e| PpoError::Log {
                    path: name.clone(),
                    reason: e.to_string(),
                })?;
        }
        Ok(())
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("ris-uav-log-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    /// A run killed between creating its curve and writing the header
    /// leaves an empty file or a beginning of the header: resuming starts
    /// the curve afresh, as with no file.
    #[test]
    fn a_curve_killed_before_its_header_is_started_afresh() {
        for (name, text) in [("empty.csv", ""), ("half.csv", &CSV_HEADER[..12])] {
            let path = scratch(name, text);
            let log = TrainLog::resume(&path, 0, true, 10).unwrap();
            drop(log);
            assert_eq!(
                std::fs::read_to_string(&path).unwrap(),
                format!("{CSV_HEADER}\n")
            );
        }
    }

    /// Rows up to the checkpoint's iteration are kept, later and half rows
    /// dropped; another header is refused.
    #[test]
    fn resuming_keeps_the_rows_up_to_the_checkpoint() {
        let text = format!("{CSV_HEADER}\n1,a\n2,b\n3,c\n4,");
        let path = scratch("rows.csv", &text);
        drop(TrainLog::resume(&path, 2, true, 10).unwrap());
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            format!("{CSV_HEADER}\n1,a\n2,b\n")
        );
        let other = scratch("other.csv", "iteration,something_else\n1,a\n");
        let e = TrainLog::resume(&other, 1, true, 10).unwrap_err();
        assert!(e.to_string().contains("header differs"), "{e}");
    }
}

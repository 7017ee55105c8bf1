//! The progress of a sweep on disk, so that a run that dies (pre-emption, a
//! time limit, a kill) can be resumed without redoing its finished work.
//!
//! A progress directory holds `run.json` (the experiment and shard it
//! belongs to), one file per finished work unit (`units/<index>.json`, the
//! unit's episode records) and one per trained agent's training curve
//! (`curves/<index>.json`). Every file is written to a temporary name and
//! renamed, so it is either absent or complete. Agents themselves are not
//! kept: training is deterministic, so a resumed run retrains the agents its
//! unfinished units need and gets the same ones.

use std::path::{Path, PathBuf};

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::record::{EpisodeRecord, TrainingRow};
use crate::{ExperimentError, io};

/// Name of the file that says which run a progress directory belongs to.
const RUN_JSON: &str = "run.json";

/// A sweep's progress directory (see the module docs).
#[derive(Debug)]
pub struct Progress {
    dir: PathBuf,
}

impl Progress {
    /// Opens the progress of the run described by `run` in `dir`. With
    /// `resume`, progress recorded there for the same run is kept (none is
    /// fine); without it, whatever is there is removed and the run starts
    /// afresh.
    ///
    /// # Errors
    /// [`ExperimentError::Resume`] when `resume` finds the progress of a
    /// different run; I/O errors naming the path.
    pub fn open<R: Serialize>(dir: &Path, run: &R, resume: bool) -> Result<Self, ExperimentError> {
        let text = serde_json::to_string_pretty(run)
            .map_err(|e| ExperimentError::Runtime(e.to_string()))?;
        let run_json = dir.join(RUN_JSON);
        if resume && run_json.exists() {
            let recorded =
                std::fs::read_to_string(&run_json).map_err(|source| ExperimentError::Io {
                    action: "read",
                    path: run_json.clone(),
                    source,
                })?;
            if recorded != text {
                return Err(ExperimentError::Resume {
                    path: dir.to_path_buf(),
                    reason: "it records a different experiment or shard (other flags?)".into(),
                });
            }
            return Ok(Self {
                dir: dir.to_path_buf(),
            });
        }
        if dir.exists() {
            std::fs::remove_dir_all(dir).map_err(|source| ExperimentError::Io {
                action: "remove",
                path: dir.to_path_buf(),
                source,
            })?;
        }
        for sub in ["units", "curves"] {
            io::create_dir(&dir.join(sub))?;
        }
        let progress = Self {
            dir: dir.to_path_buf(),
        };
        io::write_text_atomic(&run_json, &text)?;
        Ok(progress)
    }

    /// The records of finished work unit `index`, if it finished.
    pub(crate) fn unit(&self, index: usize) -> Result<Option<Vec<EpisodeRecord>>, ExperimentError> {
        self.read(&self.unit_path(index))
    }

    /// Records work unit `index` as finished with `records`.
    pub(crate) fn finish_unit(
        &self,
        index: usize,
        records: &[EpisodeRecord],
    ) -> Result<(), ExperimentError> {
        self.write(&self.unit_path(index), records)
    }

    /// The training curve of agent `index`, if it was trained.
    pub(crate) fn curve(&self, index: usize) -> Result<Option<Vec<TrainingRow>>, ExperimentError> {
        self.read(&self.curve_path(index))
    }

    /// Records the training curve of agent `index`.
    pub(crate) fn finish_curve(
        &self,
        index: usize,
        rows: &[TrainingRow],
    ) -> Result<(), ExperimentError> {
        self.write(&self.curve_path(index), rows)
    }

    /// Removes the directory (the run's results are written).
    pub fn remove(self) -> Result<(), ExperimentError> {
        std::fs::remove_dir_all(&self.dir).map_err(|source| ExperimentError::Io {
            action: "remove",
            path: self.dir.clone(),
            source,
        })
    }

    fn unit_path(&self, index: usize) -> PathBuf {
        self.dir.join("units").join(format!("{index}.json"))
    }

    fn curve_path(&self, index: usize) -> PathBuf {
        self.dir.join("curves").join(format!("{index}.json"))
    }

    fn read<T: DeserializeOwned>(&self, path: &Path) -> Result<Option<T>, ExperimentError> {
        if path.exists() {
            io::read_json(path).map(Some)
        } else {
            Ok(None)
        }
    }

    fn write<T: Serialize + ?Sized>(&self, path: &Path, value: &T) -> Result<(), ExperimentError> {
        let text = serde_json::to_string(value).map_err(|e| ExperimentError::BadFile {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        io::write_text_atomic(path, &text)
    }
}

//! [`Runner`]: the thread pool and progress bar every experiment runs on.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::ExperimentError;

/// Where and how loudly experiments run. Results never depend on `threads`:
/// each episode is a pure function of (method, point, seed) and each agent of
/// its world and seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Runner {
    /// Worker threads (>= 1).
    pub threads: usize,
    /// No progress bar.
    pub quiet: bool,
}

impl Default for Runner {
    /// All available cores (at most [`Runner::MAX_THREADS`]), with a progress bar.
    fn default() -> Self {
        Runner {
            threads: std::thread::available_parallelism()
                .map_or(1, |n| n.get().min(Runner::MAX_THREADS)),
            quiet: false,
        }
    }
}

impl Runner {
    /// Largest accepted `threads`: 1024 workers, PPO's own limit
    /// ([`ris_uav_ppo::MAX_THREADS`]), well past any machine's cores (each
    /// worker costs a stack and a share of the grid's scratch); more is surely
    /// a typo.
    pub const MAX_THREADS: usize = ris_uav_ppo::MAX_THREADS;

    /// A rayon pool of `threads` workers (1 ..= [`Runner::MAX_THREADS`]).
    pub fn pool(&self) -> Result<rayon::ThreadPool, ExperimentError> {
        if self.threads == 0 {
            return Err(ExperimentError::Invalid {
                field: "threads",
                value: "0".into(),
                expected: "at least 1",
            });
        }
        if self.threads > Self::MAX_THREADS {
            return Err(ExperimentError::Invalid {
                field: "threads",
                value: self.threads.to_string(),
                expected: "at most Runner::MAX_THREADS = 1024",
            });
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(self.threads)
            .build()
            .map_err(|e| ExperimentError::Runtime(format!("thread pool: {e}")))
    }

    /// A progress bar over `total` work items (hidden when quiet or when stderr
    /// is not a terminal).
    pub fn progress(&self, total: u64, what: &str) -> ProgressBar {
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
        if self.quiet {
            bar.set_draw_target(ProgressDrawTarget::hidden());
        }
        if let Ok(style) = ProgressStyle::with_template(
            "{prefix:>12} [{elapsed_precise}] {bar:30} {pos}/{len} {msg} (eta {eta})",
        ) {
            bar.set_style(style);
        }
        bar.set_prefix(what.to_string());
        bar
    }
}

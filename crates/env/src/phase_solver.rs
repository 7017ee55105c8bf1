//! [`PhaseSolver`]: any [`ris_uav_phase::Solver`] as the world's phase seam.

use std::fmt::Debug;

use ris_uav_phase::Solver;

/// A phase solver the world can own: any [`Solver`] that is also `Clone`,
/// `Debug`, `Send` and `Sync` is one, through the blanket implementation, so a
/// solver from your own crate goes straight to
/// [`RisUavEnv::with_solver`](crate::RisUavEnv::with_solver).
///
/// ```
/// use ris_uav_env::{EnvConfig, RisUavEnv, run_episode};
/// use ris_uav_plan::GreedyDeadline;
/// use ris_uav_rl::Environment;
/// use ris_uav_phase::{Bcd, BcdConfig};
/// use ris_uav_scenario::ScenarioConfig;
///
/// let mut config = ScenarioConfig::preset("paper")?;
/// config.devices.count = 10;
/// let one_sweep = Bcd::new(BcdConfig { max_sweeps: 1, ..BcdConfig::default() })?;
/// let mut env = RisUavEnv::new(config, EnvConfig::default())?.with_solver(Box::new(one_sweep))?;
/// let metrics = run_episode(&mut env, &mut GreedyDeadline::new(), 3)?;
/// assert_eq!(metrics.slots, 100);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub trait PhaseSolver: Solver + Debug + Send + Sync {
    /// A boxed copy (the world is `Clone`).
    fn clone_box(&self) -> Box<dyn PhaseSolver>;
}

impl<T: Solver + Clone + Debug + Send + Sync + 'static> PhaseSolver for T {
    fn clone_box(&self) -> Box<dyn PhaseSolver> {
        Box::new(self.clone())
    }
}

impl Clone for Box<dyn PhaseSolver> {
    fn clone(&self) -> Self {
        self.as_ref().clone_box()
    }
}

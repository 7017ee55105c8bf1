//! The decision seam of the world: the [`Policy`] trait a decision rule
//! implements (the baselines, the planner and the learned agents all do),
//! [`per_uav`], which flies a fleet with a one-UAV rule, and [`run_episode`].

use ris_uav_rl::Environment;

use crate::{EnvError, EpisodeMetrics, RisUavEnv, UavAction, UavView, WorldView};

/// A decision rule for the RIS-UAV MDP over worlds of type `W` (by default
/// the paper's [`RisUavEnv`]). It sees the world's full state (heuristics need
/// positions and windows); a learned agent reads the observation and action
/// mask from the same world. The baselines implement it for every
/// [`WorldView`], so they also play a user's wrapper or world.
pub trait Policy<W: ?Sized = RisUavEnv> {
    /// A short name for reports.
    fn name(&self) -> &str;

    /// Prepares for a new episode; `seed` drives any randomness of the policy.
    fn reset(&mut self, seed: u64);

    /// The action for the next slot of `env`.
    fn act(&mut self, env: &W) -> Result<UavAction, EnvError>;

    /// The actions of every UAV of `env` for the next slot, in UAV order,
    /// into `actions` (cleared first). The default is one action, from
    /// [`act`](Self::act): a policy that flies one UAV. The baselines fly any
    /// fleet.
    fn act_all(&mut self, env: &W, actions: &mut Vec<UavAction>) -> Result<(), EnvError> {
        actions.clear();
        actions.push(self.act(env)?);
        Ok(())
    }
}

/// The actions of each UAV of `env` by `one`, a single-UAV rule applied to
/// each UAV's [`UavView`] in UAV order, into `actions` (cleared first); the
/// devices a UAV schedules are taken for the UAVs after it, so a rule written
/// for one UAV flies a fleet without two UAVs sending for one device. The
/// way a policy of one's own implements [`Policy::act_all`] for a fleet, as
/// the baselines do:
///
/// ```
/// use ris_uav_env::{EnvConfig, EnvError, Move, Policy, RisUavEnv, UavAction, WorldView, per_uav, run_episode};
/// use ris_uav_scenario::ScenarioConfig;
///
/// /// Hovers, sending for the lowest-numbered device that can send.
/// struct FirstAwake;
/// impl<W: WorldView + ?Sized> Policy<W> for FirstAwake {
///     fn name(&self) -> &str { "first-awake" }
///     fn reset(&mut self, _seed: u64) {}
///     fn act(&mut self, env: &W) -> Result<UavAction, EnvError> {
///         let next = env.slot() + 1;
///         let first = (0..env.scenario().devices.len()).find(|&i| env.can_send(i, next));
///         Ok(UavAction::new(Move::Hover, first.into_iter().collect()))
///     }
///     fn act_all(&mut self, env: &W, actions: &mut Vec<UavAction>) -> Result<(), EnvError> {
///         per_uav(env, actions, |_, view| self.act(view))
///     }
/// }
///
/// let mut env = RisUavEnv::new(ScenarioConfig::preset("multi-uav")?, EnvConfig::default())?;
/// let metrics = run_episode(&mut env, &mut FirstAwake, 7)?;
/// assert_eq!(metrics.slots, 100);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn per_uav<W: WorldView + ?Sized>(
    env: &W,
    actions: &mut Vec<UavAction>,
    mut one: impl FnMut(usize, &UavView<'_, W>) -> Result<UavAction, EnvError>,
) -> Result<(), EnvError> {
    actions.clear();
    let mut taken = vec![false; env.scenario().devices.len()];
    for u in 0..env.uav_count() {
        let action = one(u, &UavView::new(env, u, &taken)?)?;
        for &i in &action.schedule {
            if let Some(t) = taken.get_mut(i) {
                *t = true;
            }
        }
        actions.push(action);
    }
    Ok(())
}

/// Plays one whole episode of `policy` on `env`, reset with `seed` (the policy is
/// reset with the same seed), and returns its metrics. `env` is any world
/// that shows its state ([`WorldView`]) and steps with [`UavAction`]s; each
/// slot the policy acts for every UAV ([`Policy::act_all`]) and the world
/// steps them together ([`Environment::step_joint`]).
pub fn run_episode<W>(
    env: &mut W,
    policy: &mut dyn Policy<W>,
    seed: u64,
) -> Result<EpisodeMetrics, EnvError>
where
    W: WorldView + Environment<Action = UavAction, Error = EnvError>,
{
    let mut obs = vec![0.0; env.observation_len()];
    env.reset(seed, &mut obs)?;
    policy.reset(seed);
    let mut actions = Vec::with_capacity(env.uav_count());
    while env.is_running() {
        policy.act_all(env, &mut actions)?;
        env.step_joint(&actions, &mut obs)?;
    }
    Ok(env.metrics())
}

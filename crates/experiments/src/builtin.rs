//! How the built-in [`Method`]s play: each is a [`SweepMethod`], the same
//! door a user's method enters a sweep by.

use ris_uav_agents::{AgentPolicy, ControllerPolicy, fly_fleet};
use ris_uav_env::{EpisodeMetrics, FleetEnv, FleetEnvConfig, RisUavEnv, TrajectoryView};
use ris_uav_plan::{GreedyDeadline, Planner, RandomWalk, Stationary, upper_bound};
use ris_uav_ppo::Agent;
use ris_uav_rl::Environment;

use crate::spec::{AgentKind, MethodSpec, Player, SweepAgent, SweepMethod, SweepPoint};
use crate::{ExperimentError, Method};

impl SweepMethod for Method {
    fn spec(&self) -> MethodSpec {
        let agent = match self {
            Method::DrlBcdOurs => Some(AgentKind::Controller),
            Method::MarlBcdOurs => Some(AgentKind::Fleet),
            m if m.is_drl() => Some(AgentKind::Paper),
            _ => None,
        };
        MethodSpec {
            name: (*self).into(),
            label: self.label().into(),
            phases: self.phases(),
            agent,
            every_metric: self.has_every_metric(),
            style: self.line_style(),
            color: self.color(),
        }
    }

    fn player(
        &self,
        point: &SweepPoint<'_>,
        agent: Option<SweepAgent>,
    ) -> Result<Box<dyn Player + '_>, ExperimentError> {
        Ok(match (self, agent) {
            (Method::UpperBound, _) => Box::new(Bound::default()),
            (Method::RandomWalkBcd, _) => Box::new(RandomWalk::new()),
            (Method::StationaryBcd, _) => Box::new(Stationary::new()),
            (Method::GreedyDeadlineBcd, _) => Box::new(GreedyDeadline::new()),
            (Method::PlannerBcd, _) => Box::new(Planner::new(*point.planner)?),
            (_, Some(SweepAgent::Paper(agent))) => Box::new(AgentPolicy::new(agent, true)),
            (_, Some(SweepAgent::Controller(agent))) => Box::new(ControllerPolicy::new(
                agent,
                TrajectoryView::new(point.training.controller.trajectory)?,
                true,
            )?),
            (_, Some(SweepAgent::Fleet(agent))) => Box::new(FleetPlayer {
                agent,
                view: point.training.fleet_training().controller.view(),
                fleet: None,
                obs: Vec::new(),
            }),
            (_, None) => {
                return Err(ExperimentError::Runtime(format!(
                    "no agent for {}",
                    self.name()
                )));
            }
        })
    }
}

/// [`Method::UpperBound`]'s player: the bound on the served devices of each
/// scenario (no policy flies; the other metrics stay 0).
#[derive(Debug, Default)]
struct Bound {
    obs: Vec<f32>,
}

impl Player for Bound {
    fn play(&mut self, env: &mut RisUavEnv, seed: u64) -> Result<EpisodeMetrics, ExperimentError> {
        self.obs.resize(env.observation_len(), 0.0);
        env.reset(seed, &mut self.obs)?;
        let served = upper_bound(env)?.served;
        let devices = env.scenario().devices.len() as u32;
        let mut metrics = EpisodeMetrics::default();
        metrics.slots = env.scenario().config.time.horizon_slots;
        metrics.devices = devices;
        metrics.served = served;
        metrics.served_share = f64::from(served) / f64::from(devices.max(1));
        metrics.total_reward = f64::from(served);
        Ok(metrics)
    }
}

/// [`Method::MarlBcdOurs`]'s player: the shared policy moves every UAV
/// from its own row of a [`FleetEnv`] over a copy of the sweep's world
/// (`ris_uav_agents::fly_fleet`, greedy); the sweep's world is then put in the
/// episode's final state, so that it reports the fleet's metrics as after
/// any other method.
struct FleetPlayer {
    agent: Agent<usize>,
    view: FleetEnvConfig,
    /// The agents' world, made from the first world played on.
    fleet: Option<FleetEnv>,
    obs: Vec<f32>,
}

impl Player for FleetPlayer {
    fn play(&mut self, env: &mut RisUavEnv, seed: u64) -> Result<EpisodeMetrics, ExperimentError> {
        let fleet = match &mut self.fleet {
            Some(f) => f,
            None => self.fleet.insert(FleetEnv::new(env.clone(), self.view)?),
        };
        let metrics = fly_fleet(&self.agent, fleet, seed)?;
        self.obs.resize(env.observation_len(), 0.0);
        env.reset(seed, &mut self.obs)?;
        env.restore(&fleet.inner().snapshot())?;
        Ok(metrics)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A built-in method's spec says what the method says of itself: its
    /// name, label, looks and phases, an agent exactly for the DRL methods
    /// (the learned controller's own kind for ours).
    #[test]
    fn builtin_specs_describe_their_methods() {
        for m in Method::ALL {
            let spec = m.spec();
            spec.validate().unwrap();
            assert_eq!(spec.name, m);
            assert_eq!(spec.label, m.label());
            assert_eq!((spec.style, spec.color), (m.line_style(), m.color()));
            assert_eq!(spec.phases, m.phases());
            assert_eq!(spec.every_metric, m.has_every_metric());
            assert_eq!(spec.is_trained(), m.is_drl(), "{m:?}");
        }
        assert_eq!(Method::DrlBcdOurs.spec().agent, Some(AgentKind::Controller));
        assert_eq!(Method::DrlNoRis.spec().agent, Some(AgentKind::Paper));
    }
}

//! [`Method`]: the compared solution approaches (the paper's five and ours).

use ris_uav_env::PhaseMethod;
use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::plot::LineStyle;

/// A way of flying the UAV and setting the RIS phases.
///
/// The trajectory part is a trained PPO agent (`Drl*`), a random walk, a
/// stationary UAV or our GreedyDeadline heuristic; the phase part is the
/// environment's [`PhaseMethod`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Method {
    /// The paper's proposal: PPO trajectory and schedule, BCD phases.
    DrlBcd,
    /// Ours: the learned controller (PPO trajectory taught by the planner,
    /// earliest-deadline schedule, BCD phases; `ris_uav_agents::train_controller`).
    DrlBcdOurs,
    /// The paper's "Random Walk UAV": random moves, rate-based schedule, BCD.
    RandomWalkBcd,
    /// The paper's "Stationary UAV" at the centre, rate-based schedule, BCD.
    StationaryBcd,
    /// The paper's "Random Θ": PPO trajectory, uniform random phases.
    DrlRandomPhases,
    /// The paper's "Without RIS": PPO trajectory, direct link only.
    DrlNoRis,
    /// Ours: the GreedyDeadline heuristic with BCD phases.
    GreedyDeadlineBcd,
    /// Ours: PPO trajectory, the exact phase optimum when one device sends (BCD
    /// when several do).
    DrlExactSingleUser,
    /// Ours, a reference level: the full-information planner with BCD phases.
    PlannerBcd,
    /// Ours, a reference level: the upper bound on served devices that no
    /// policy exceeds (only for served-device figures).
    UpperBound,
    /// Ours, for a fleet of UAVs: the multi-UAV controller, one policy
    /// shared by the UAVs, each on its own view (taught by the fleet
    /// planner, then PPO; `ris_uav_agents::train_fleet_controller`), with the
    /// earliest-deadline schedule and BCD phases.
    MarlBcdOurs,
}

impl Method {
    /// The paper's five methods, in its legend order.
    pub const PAPER: [Method; 5] = [
        Method::DrlBcd,
        Method::RandomWalkBcd,
        Method::StationaryBcd,
        Method::DrlRandomPhases,
        Method::DrlNoRis,
    ];

    /// All eleven methods: the paper's five, then ours, then the two
    /// reference levels, then the multi-UAV controller.
    pub const ALL: [Method; 11] = [
        Method::DrlBcd,
        Method::RandomWalkBcd,
        Method::StationaryBcd,
        Method::DrlRandomPhases,
        Method::DrlNoRis,
        Method::DrlBcdOurs,
        Method::GreedyDeadlineBcd,
        Method::DrlExactSingleUser,
        Method::PlannerBcd,
        Method::UpperBound,
        Method::MarlBcdOurs,
    ];

    /// The methods of a reproduction: all but DRL + exact single-user (with
    /// `C = 3` schedules it falls back to BCD in most slots, so it repeats
    /// DRL + BCD with other training noise) and the multi-UAV controller
    /// (the paper has one UAV), in [`Method::ALL`]'s order.
    pub fn reproduction() -> Vec<Method> {
        Method::ALL
            .into_iter()
            .filter(|&m| !matches!(m, Method::DrlExactSingleUser | Method::MarlBcdOurs))
            .collect()
    }

    /// The methods that fly a fleet of any size: the multi-UAV controller,
    /// the random walk, GreedyDeadline, the planner and the bound, in
    /// [`Method::ALL`]'s order (the paper's DRL agents and the single-UAV
    /// controller fly one UAV; the stationary UAV has one centre).
    pub fn fleet() -> Vec<Method> {
        vec![
            Method::RandomWalkBcd,
            Method::GreedyDeadlineBcd,
            Method::PlannerBcd,
            Method::UpperBound,
            Method::MarlBcdOurs,
        ]
    }

    /// The short name used in files and on the command line (`drl-bcd`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Method::DrlBcd => "drl-bcd",
            Method::DrlBcdOurs => "drl-bcd-ours",
            Method::RandomWalkBcd => "random-walk-bcd",
            Method::StationaryBcd => "stationary-bcd",
            Method::DrlRandomPhases => "drl-random-phases",
            Method::DrlNoRis => "drl-no-ris",
            Method::GreedyDeadlineBcd => "greedy-deadline-bcd",
            Method::DrlExactSingleUser => "drl-exact-single-user",
            Method::PlannerBcd => "planner-bcd",
            Method::UpperBound => "upper-bound",
            Method::MarlBcdOurs => "marl-bcd-ours",
        }
    }

    /// The legend label of the plots.
    pub fn label(self) -> &'static str {
        match self {
            Method::DrlBcd => "DRL + BCD (paper's formulation)",
            Method::DrlBcdOurs => "DRL + BCD (ours)",
            Method::RandomWalkBcd => "Random walk UAV + BCD",
            Method::StationaryBcd => "Stationary UAV + BCD",
            Method::DrlRandomPhases => "DRL + random phases",
            Method::DrlNoRis => "DRL without RIS",
            Method::GreedyDeadlineBcd => "GreedyDeadline + BCD (ours)",
            Method::DrlExactSingleUser => "DRL + exact single-user (ours)",
            Method::PlannerBcd => "Planner + BCD (ours, full information)",
            Method::UpperBound => "Upper bound (ours)",
            Method::MarlBcdOurs => "MARL + BCD (ours, shared policy)",
        }
    }

    /// Whether the method is a reference level (planner, bound) rather than a
    /// controller: plots draw it dashed.
    pub fn is_reference(self) -> bool {
        matches!(self, Method::PlannerBcd | Method::UpperBound)
    }

    /// How plots draw the method: the paper's solid, ours dotted, reference
    /// levels dashed.
    pub fn line_style(self) -> LineStyle {
        match self {
            _ if self.is_reference() => LineStyle::Dashed,
            Method::DrlBcdOurs
            | Method::GreedyDeadlineBcd
            | Method::DrlExactSingleUser
            | Method::MarlBcdOurs => LineStyle::Dotted,
            _ => LineStyle::Solid,
        }
    }

    /// The method's colour in every plot, an index into the palette of
    /// [`plot`](crate::plot) (Okabe and Ito's eight and grey). The methods of
    /// [`Method::reproduction`] have a colour each except ours and the bound,
    /// which share black but not the line style; the multi-UAV controller
    /// shares reddish purple with "DRL without RIS", dotted.
    pub fn color(self) -> usize {
        match self {
            Method::DrlBcd => 0,
            Method::RandomWalkBcd => 1,
            Method::StationaryBcd => 2,
            Method::DrlRandomPhases => 3,
            Method::DrlNoRis | Method::MarlBcdOurs => 4,
            Method::GreedyDeadlineBcd => 5,
            Method::DrlExactSingleUser => 6,
            Method::DrlBcdOurs | Method::UpperBound => 7,
            Method::PlannerBcd => 8,
        }
    }

    /// Whether the method has a value for every metric (the bound has only
    /// served devices).
    pub fn has_every_metric(self) -> bool {
        self != Method::UpperBound
    }

    /// The method named `name` (see [`Method::name`]).
    pub fn from_name(name: &str) -> Result<Method, ExperimentError> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| ExperimentError::Invalid {
                field: "method",
                value: name.to_string(),
                expected: "one of drl-bcd, drl-bcd-ours, random-walk-bcd, stationary-bcd, drl-random-phases, drl-no-ris, greedy-deadline-bcd, drl-exact-single-user, planner-bcd, upper-bound, marl-bcd-ours",
            })
    }

    /// How the environment sets the phases for this method.
    pub fn phases(self) -> PhaseMethod {
        match self {
            Method::DrlRandomPhases => PhaseMethod::Random,
            Method::DrlNoRis => PhaseMethod::NoRis,
            Method::DrlExactSingleUser => PhaseMethod::ExactSingleUser,
            _ => PhaseMethod::Bcd,
        }
    }

    /// Whether the trajectory comes from a trained PPO agent.
    pub fn is_drl(self) -> bool {
        matches!(
            self,
            Method::DrlBcd
                | Method::DrlBcdOurs
                | Method::MarlBcdOurs
                | Method::DrlRandomPhases
                | Method::DrlNoRis
                | Method::DrlExactSingleUser
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_match_serde() {
        for m in Method::ALL {
            assert_eq!(Method::from_name(m.name()).unwrap(), m);
            assert_eq!(
                serde_json::to_string(&m).unwrap(),
                format!("\"{}\"", m.name())
            );
        }
        assert!(Method::from_name("drl").is_err());
    }

    /// Every method has a colour and line style of its own; the paper's are
    /// solid, ours dotted, the reference levels dashed.
    #[test]
    fn plots_tell_methods_apart() {
        let looks: std::collections::HashSet<(usize, LineStyle)> = Method::ALL
            .iter()
            .map(|m| (m.color(), m.line_style()))
            .collect();
        assert_eq!(looks.len(), Method::ALL.len());
        assert!(Method::ALL.iter().all(|m| m.color() < 9));
        assert_eq!(Method::DrlBcd.line_style(), LineStyle::Solid);
        assert_eq!(Method::RandomWalkBcd.line_style(), LineStyle::Solid);
        assert_eq!(Method::GreedyDeadlineBcd.line_style(), LineStyle::Dotted);
        assert_eq!(Method::PlannerBcd.line_style(), LineStyle::Dashed);
        assert_eq!(Method::UpperBound.line_style(), LineStyle::Dashed);
    }

    #[test]
    fn phases_follow_the_paper_baselines() {
        assert_eq!(Method::DrlNoRis.phases(), PhaseMethod::NoRis);
        assert_eq!(Method::DrlRandomPhases.phases(), PhaseMethod::Random);
        assert_eq!(Method::StationaryBcd.phases(), PhaseMethod::Bcd);
        assert_eq!(Method::ALL.iter().filter(|m| m.is_drl()).count(), 6);
        assert_eq!(Method::DrlBcdOurs.phases(), PhaseMethod::Bcd);
    }
}

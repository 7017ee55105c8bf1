//! [`WorldView`]: the state a policy reads, as a trait, so that policies run
//! on any world that shows it: [`RisUavEnv`](crate::RisUavEnv), a user's
//! wrapper around it, or a world of one's own.

use ris_uav_channel::{Point3, horizontal_distance};
use ris_uav_scenario::Scenario;

use crate::{EnvError, EpisodeMetrics, Move, RateCase, RateScratch};
use ris_uav_rl::check_len;

/// What a policy may read of the world's state: the scenario, the slot, the
/// UAV's position, each device's progress, and the channel's best-case rates
/// ([`ChannelModel::best_case_bits`](crate::ChannelModel::best_case_bits)
/// through the world, so a policy ranks devices with the model in use).
///
/// The baselines of `ris-uav-plan` (GreedyDeadline, RandomWalk, Stationary)
/// act on any `WorldView`; [`run_episode`](crate::run_episode) plays any world
/// that is also an [`Environment`](ris_uav_rl::Environment) with
/// [`UavAction`](crate::UavAction)s.
///
/// A wrapper implements the required methods by delegation ([docs/extending.md](https://github.com/ris-uav/ris-uav/blob/main/docs/extending.md)
/// and [examples/extend.rs](https://github.com/ris-uav/ris-uav/blob/main/examples/extend.rs) show one).
pub trait WorldView {
    /// The world's scenario (devices, windows, data, the area and the radio).
    fn scenario(&self) -> &Scenario;

    /// The last slot played `n` (0 right after reset).
    fn slot(&self) -> u32;

    /// The UAV position `(x_U^n, y_U^n, z_U)` (the first UAV's, in a world
    /// of several).
    fn position(&self) -> Point3;

    /// Number of UAVs `U` (1, the default, in the paper's world).
    fn uav_count(&self) -> usize {
        1
    }

    /// UAV `uav`'s position; `None` past the last UAV. The default knows one
    /// UAV, at [`position`](Self::position).
    fn uav_position(&self, uav: usize) -> Option<Point3> {
        (uav == 0).then(|| self.position())
    }

    /// Bits received so far from each device (`U_i^n`).
    fn fetched(&self) -> &[f64];

    /// The slot in which each device's upload completed, if it did.
    fn completed_at(&self) -> &[Option<u32>];

    /// Whether the episode is still running.
    fn is_running(&self) -> bool;

    /// Metrics of the episode so far.
    fn metrics(&self) -> EpisodeMetrics;

    /// Whether the world uses the RIS (false when it ignores it,
    /// [`PhaseMethod::NoRis`](crate::PhaseMethod::NoRis)).
    fn uses_ris(&self) -> bool;

    /// Best-case bits per slot of `devices` with the UAV at `at`, from the
    /// world's channel model, into `bits` (same length as `devices`).
    fn best_case_bits(
        &self,
        at: Point3,
        devices: &[usize],
        case: RateCase,
        scratch: &mut RateScratch,
        bits: &mut [f64],
    ) -> Result<(), EnvError>;

    /// Whether device `i` can send in slot `n`: awake (`T_i < n <= F_i`) and
    /// not yet served. `false` for unknown devices.
    fn can_send(&self, i: usize, n: u32) -> bool {
        self.scenario()
            .devices
            .get(i)
            .is_some_and(|d| d.is_active(n) && self.completed_at()[i].is_none())
    }

    /// Distance one move covers, `V = speed · τ`, metres.
    fn move_distance_m(&self) -> f64 {
        self.scenario().config.move_distance_m()
    }

    /// The position `movement` leads to from the current one, or `None` if it
    /// would leave the area (then the UAV stays, Algorithm 1).
    fn target_of(&self, movement: Move) -> Option<Point3> {
        self.target_of_uav(0, movement)
    }

    /// The position `movement` leads UAV `uav` to, or `None` if it would
    /// leave the area (or there is no such UAV).
    fn target_of_uav(&self, uav: usize, movement: Move) -> Option<Point3> {
        let position = self.uav_position(uav)?;
        let (dx, dy) = movement.direction();
        let v = self.move_distance_m();
        let (x, y) = (position.x + dx * v, position.y + dy * v);
        let area = &self.scenario().config.area;
        ((0.0..=area.size_x_m).contains(&x) && (0.0..=area.size_y_m).contains(&y))
            .then_some(Point3::new(x, y, position.z))
    }
}

/// Where `movement` takes the UAV: the move's target, or where it is when the
/// move would leave the area.
pub fn landing<W: WorldView + ?Sized>(world: &W, movement: Move) -> Point3 {
    world.target_of(movement).unwrap_or(world.position())
}

/// The move among the 5 that brings the UAV closest (horizontally) to `goal`;
/// hover when no move gets closer.
pub fn toward<W: WorldView + ?Sized>(world: &W, goal: Point3) -> Move {
    let mut best = (horizontal_distance(world.position(), goal), Move::Hover);
    for m in Move::ALL {
        if let Some(p) = world.target_of(m) {
            let d = horizontal_distance(p, goal);
            if d < best.0 - 1e-9 {
                best = (d, m);
            }
        }
    }
    best.1
}

/// One UAV's view of a world of several, so a single-UAV rule flies each UAV
/// of a fleet: its position is that UAV's, and the devices marked in `taken`
/// (claimed by other UAVs in this slot) cannot send. Everything else is the
/// world's.
#[derive(Debug, Clone, Copy)]
pub struct UavView<'a, W: ?Sized> {
    world: &'a W,
    position: Point3,
    taken: &'a [bool],
}

impl<'a, W: WorldView + ?Sized> UavView<'a, W> {
    /// UAV `uav` of `world`, with `taken` marking (one entry per device) the
    /// devices it must leave to others. An error for a UAV the world does not
    /// have or a `taken` of the wrong length.
    pub fn new(world: &'a W, uav: usize, taken: &'a [bool]) -> Result<Self, EnvError> {
        let position = world.uav_position(uav).ok_or(EnvError::InvalidConfig {
            field: "uav",
            value: uav.to_string(),
            expected: "the index of one of the world's UAVs",
        })?;
        check_len("taken", taken.len(), world.scenario().devices.len())?;
        Ok(UavView {
            world,
            position,
            taken,
        })
    }
}

impl<W: WorldView + ?Sized> WorldView for UavView<'_, W> {
    fn scenario(&self) -> &Scenario {
        self.world.scenario()
    }

    fn slot(&self) -> u32 {
        self.world.slot()
    }

    fn position(&self) -> Point3 {
        self.position
    }

    fn fetched(&self) -> &[f64] {
        self.world.fetched()
    }

    fn completed_at(&self) -> &[Option<u32>] {
        self.world.completed_at()
    }

    fn is_running(&self) -> bool {
        self.world.is_running()
    }

    fn metrics(&self) -> EpisodeMetrics {
        self.world.metrics()
    }

    fn uses_ris(&self) -> bool {
        self.world.uses_ris()
    }

    fn best_case_bits(
        &self,
        at: Point3,
        devices: &[usize],
        case: RateCase,
        scratch: &mut RateScratch,
        bits: &mut [f64],
    ) -> Result<(), EnvError> {
        self.world.best_case_bits(at, devices, case, scratch, bits)
    }

    fn can_send(&self, i: usize, n: u32) -> bool {
        !self.taken.get(i).copied().unwrap_or(true) && self.world.can_send(i, n)
    }

    fn move_distance_m(&self) -> f64 {
        self.world.move_distance_m()
    }
}

/// Refuses a world of several UAVs for `what`, which flies one UAV (the
/// planner's single-UAV search, the trajectory formulation), with
/// [`EnvError::InvalidConfig`] naming `fleet.uavs`.
pub fn one_uav<W: WorldView + ?Sized>(env: &W, what: &'static str) -> Result<(), EnvError> {
    match env.uav_count() {
        1 => Ok(()),
        u => Err(EnvError::InvalidConfig {
            field: "fleet.uavs",
            value: format!("{u} (for {what})"),
            expected: "1: the planner and the trajectory formulation fly one UAV",
        }),
    }
}

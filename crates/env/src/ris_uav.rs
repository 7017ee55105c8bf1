//! [`RisUavEnv`]: the paper's MDP (Sec. IV-A) over a [`Scenario`].

use num_complex::Complex64;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use ris_uav_channel::{Channel, Point3};
use ris_uav_energy::{EnergyMeter, MeterReading, Propulsion, Speed, energy_efficiency_bits_per_kj};
use ris_uav_phase::{
    AlignTo, Bcd, Codebook, ExactSingleUser, ProblemRef, QuantisedAlignment, RandomPhases, Solver,
};
use ris_uav_scenario::{Scenario, ScenarioConfig};
use serde::{Deserialize, Serialize};

use crate::metrics::{DeviceSlot, EpisodeMetrics, FleetMetrics, FleetSlot, SlotInfo, SlotRecord};
use crate::objective::{SlotEvents, aoi_summary, delivered_bits};
use crate::{
    ChannelModel, EnvConfig, EnvError, LinkRequest, Objective, PhaseMethod, PhaseSolver, RateCase,
    RateScratch, SeparationMode, SlotDraws, UavAction, WorldView,
};
use ris_uav_rl::snapshot::{RngState, bad_state, from_bytes, to_bytes};
use ris_uav_rl::{ActionSpace, Environment, ItemLayout, RlError, Transition, check_len};

/// Where each episode's world comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum ScenarioSource {
    /// Every reset draws a new scenario with the reset's seed (training over
    /// random worlds; the paper's 500 test scenarios are 500 seeds).
    Generate(ScenarioConfig),
    /// Every episode plays this one world; the seed drives only the stochastic
    /// parts (sampled LoS states, random phases).
    Fixed(Scenario),
}

/// Seed offsets so the scenario, the LoS states and the random phases of one
/// episode seed draw from unrelated streams.
const LOS_STREAM: u64 = 0x4C6F_5353_7461_7465;
const PHASE_STREAM: u64 = 0x5068_6173_6573_2121;
const FADING_STREAM: u64 = 0x4661_6469_6E67_2121;

/// The RIS-assisted UAV data-collection MDP.
///
/// **Slot `n`** (`1..=N`) of [`step`](Environment::step): the UAV makes its move
/// (staying put if the move would leave the area, Algorithm 1); the scheduled
/// devices that are awake (`T_i < n <= F_i`, P1 eqs. con7-con8) and unfinished
/// send; the others waste their channel. For the senders the
/// [`ChannelModel`] gives the direct and cascaded coefficients at the new
/// position, the phase solver (the configured [`PhaseMethod`], or one of your
/// own, [`with_solver`](Self::with_solver)) picks the RIS phases for
/// `Σ log2(1 + Γ_i)` (eq. 16), each sender gets `l_i^n = B τ log2(1 + Γ_i^n)`
/// bits (eq. 10), and a device is served once `U_i >= Z_i`. The
/// [`Objective`] turns the slot's events into the reward: by default the
/// number of devices served in the slot, the paper's (plus optional
/// [`Shaping`](crate::Shaping)). The episode terminates after slot `N`.
///
/// **Seams.** The channel model, the objective and the phase solver are the
/// built-ins that [`EnvConfig`] names unless replaced with
/// [`with_channel_model`](Self::with_channel_model),
/// [`with_objective`](Self::with_objective) and
/// [`with_solver`](Self::with_solver). What a replaced seam returns is
/// checked each slot (finite coefficients, a finite reward, finite rates and
/// indices inside the codebook); a bad answer is [`EnvError::Seam`], naming
/// the seam and the slot, and ends the episode.
///
/// **Observation** (eq. 14, length `6 I + 3` for one UAV, `6 I + 1 + 2 U`
/// for a fleet), in blocks:
/// `[x_U/X, y_U/Y, x_i/X.., y_i/Y.., (T_i − n)/N.., (F_i − n)/N.., min(U_i, Z_i)/Z_max..,
/// (Z_i − U_i)^+/Z_max.., n/N]`, where `n` is the last slot played (0 after
/// reset) and `Z_max` the largest data size of the scenario (a fleet has
/// every UAV's `[x_u/X, y_u/Y]` first); window times are
/// measured from the current slot so their meaning does not drift with time.
/// Every entry lies in `[-1, 1]`.
///
/// **A fleet** of `U` UAVs (the scenario's [`FleetConfig`](ris_uav_scenario::FleetConfig))
/// plays a slot with [`step_joint`](Environment::step_joint), one action per
/// UAV: the moves, the separation rule ([`SeparationMode`]), each device to
/// the first UAV in UAV order that scheduled it, every UAV's links filled at
/// its position and one RIS configuration for all of them; `step` is one
/// UAV's and refuses a fleet ([`RlError::ActionCount`](ris_uav_rl::RlError::ActionCount)).
///
/// **Action**: [`UavAction`]; schedules longer than `C`, with duplicates or with
/// unknown devices are errors and leave the state unchanged. The
/// [action mask](Environment::action_mask) marks devices that can send in the
/// next slot.
///
/// **Copies for search**: `Clone` copies everything (the scenario, the cached
/// RIS channels, the solvers' workspaces); [`snapshot`](Self::snapshot) and
/// [`restore`](Self::restore) copy only the episode state, so a planner can
/// rewind a copy of the environment many times per slot for the price of a few
/// small vectors.
#[derive(Debug, Clone)]
pub struct RisUavEnv {
    source: ScenarioSource,
    config: EnvConfig,
    scenario: Scenario,
    channel: Channel,
    codebook: Codebook,
    propulsion: Propulsion,
    move_speed: Speed,
    model: Box<dyn ChannelModel>,
    objective: Box<dyn Objective>,
    /// A user's phase solver, used instead of the built-in of `config.phases`.
    solver: Option<Box<dyn PhaseSolver>>,
    /// Which seams hold a user's implementation (their answers are checked).
    custom: Custom,
    bcd: Bcd,
    exact: ExactSingleUser,
    align: QuantisedAlignment,
    random: RandomPhases<ChaCha8Rng>,
    los_rng: ChaCha8Rng,
    fading_rng: ChaCha8Rng,
    // Per-slot scratch, sized C (and C × M) once.
    senders: Vec<usize>,
    bits: Vec<f64>,
    fetched_before: Vec<f64>,
    direct: Vec<Complex64>,
    cascaded: Vec<Complex64>,
    snr_scale: Vec<f64>,
    rates: Vec<f64>,
    indices: Vec<usize>,
    /// Per-slot fleet scratch: the UAVs' targets, whether each moves, its
    /// links' count, and which devices a UAV took this slot.
    targets: Vec<Point3>,
    moving: Vec<bool>,
    links: Vec<usize>,
    taken: Vec<bool>,
    // Episode state.
    slot: u32,
    /// Each UAV's position `(x_u^n, y_u^n, z_U)`.
    positions: Vec<Point3>,
    fetched: Vec<f64>,
    completed_at: Vec<Option<u32>>,
    /// Largest data size of the scenario (observation scale), set with the scenario.
    z_max: f64,
    meters: Vec<EnergyMeter<Propulsion>>,
    total_reward: f64,
    running: bool,
    fleet: FleetCounts,
    trace: Vec<SlotRecord>,
}

/// What a fleet's episode counted so far (all zero for one UAV).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FleetCounts {
    blocked_moves: u32,
    separation_violations: u32,
    contested_channels: u32,
    /// Smallest distance between two UAVs so far, metres (`None` for one
    /// UAV).
    min_separation_m: Option<f64>,
}

/// Which seams of a [`RisUavEnv`] hold a user's implementation.
#[derive(Debug, Clone, Copy, Default)]
struct Custom {
    channel: bool,
    objective: bool,
}

impl RisUavEnv {
    /// An environment drawing a new scenario from `config` at every reset.
    pub fn new(config: ScenarioConfig, env_config: EnvConfig) -> Result<Self, EnvError> {
        config.validate()?;
        let first = Scenario::generate(&config, 0)?;
        Self::build(ScenarioSource::Generate(config), first, env_config)
    }

    /// An environment playing the one world `scenario` in every episode.
    /// The scenario is checked as [`Scenario::from_devices`] checks a layout
    /// (devices in the area, windows inside the horizon, positive data sizes).
    pub fn with_scenario(scenario: Scenario, env_config: EnvConfig) -> Result<Self, EnvError> {
        let checked = Scenario {
            seed: scenario.seed,
            ..Scenario::from_devices(&scenario.config, scenario.devices)?
        };
        Self::build(ScenarioSource::Fixed(checked.clone()), checked, env_config)
    }

    fn build(
        source: ScenarioSource,
        scenario: Scenario,
        config: EnvConfig,
    ) -> Result<Self, EnvError> {
        config.validate()?;
        let sc = &scenario.config;
        let channel = Channel::new(sc.channel.clone())?;
        let codebook = Codebook::new(sc.ris.bits)?;
        let propulsion = sc.uav.propulsion.build()?;
        let move_speed = Speed::new(sc.uav.speed_m_s)?;
        let m = sc.ris.elements as usize;
        let c = sc.radio.channels as usize;
        let mut model = config.channel.build();
        model.prepare(&scenario)?;
        let objective = config
            .objective
            .build(config.aoi_penalty, config.delivered_bits);
        let meter = EnergyMeter::new(propulsion, sc.channel.slot_s)?;
        let devices = scenario.devices.len();
        let z_max = largest_data_size(&scenario);
        let starts = scenario.uav_starts();
        let u = starts.len();
        let links = c * u;
        Ok(RisUavEnv {
            bcd: Bcd::new(config.bcd)?,
            exact: ExactSingleUser::new(),
            align: QuantisedAlignment::new(AlignTo::Strongest),
            random: RandomPhases::new(ChaCha8Rng::seed_from_u64(PHASE_STREAM)),
            los_rng: ChaCha8Rng::seed_from_u64(LOS_STREAM),
            fading_rng: ChaCha8Rng::seed_from_u64(FADING_STREAM),
            model,
            objective,
            solver: None,
            custom: Custom::default(),
            senders: Vec::with_capacity(links),
            bits: vec![0.0; links],
            fetched_before: vec![0.0; links],
            direct: vec![Complex64::default(); links],
            cascaded: vec![Complex64::default(); links * m],
            snr_scale: vec![channel.snr_scale(); links],
            rates: vec![0.0; links],
            indices: vec![0; m],
            targets: starts.clone(),
            moving: vec![false; u],
            links: vec![0; u],
            taken: vec![false; devices],
            slot: 0,
            positions: starts,
            fetched: vec![0.0; devices],
            completed_at: vec![None; devices],
            z_max,
            meters: vec![meter; u],
            total_reward: 0.0,
            running: false,
            fleet: FleetCounts::default(),
            trace: Vec::new(),
            source,
            config,
            scenario,
            channel,
            codebook,
            propulsion,
            move_speed,
        })
    }

    /// This world with `model` as its channel (instead of the built-in
    /// [`EnvConfig::channel`] names), prepared with the current scenario.
    /// Its answers are checked every slot (trait docs of [`ChannelModel`]).
    pub fn with_channel_model(
        mut self,
        mut model: Box<dyn ChannelModel>,
    ) -> Result<Self, EnvError> {
        model.prepare(&self.scenario)?;
        self.model = model;
        self.custom.channel = true;
        Ok(self)
    }

    /// This world with `objective` as its reward (instead of the built-in
    /// [`EnvConfig::objective`] names). A NaN or infinite reward is an error.
    pub fn with_objective(mut self, objective: Box<dyn Objective>) -> Result<Self, EnvError> {
        self.objective = objective;
        self.custom.objective = true;
        Ok(self)
    }

    /// This world with `solver` choosing the RIS phases of every slot with
    /// senders (instead of the built-in [`EnvConfig::phases`] names;
    /// [`PhaseMethod::NoRis`] still ignores the RIS). Its indices and rates are
    /// checked. A solver with random state of its own is not rewound by
    /// [`restore`](Self::restore): draw from a seed it is given, or keep it
    /// deterministic, for episodes that replay.
    pub fn with_solver(mut self, solver: Box<dyn PhaseSolver>) -> Result<Self, EnvError> {
        self.solver = Some(solver);
        Ok(self)
    }

    /// The channel model in use.
    pub fn channel_model(&self) -> &dyn ChannelModel {
        self.model.as_ref()
    }

    /// The objective in use.
    pub fn objective(&self) -> &dyn Objective {
        self.objective.as_ref()
    }

    /// Number of RIS elements `M`.
    pub fn elements(&self) -> usize {
        self.indices.len()
    }

    /// The current episode's world.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The environment settings.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// The channel parameters of the scenario (`P/σ²`, `B τ`, eqs. 1-10).
    pub fn channel(&self) -> &Channel {
        &self.channel
    }

    /// The propulsion model.
    pub fn propulsion(&self) -> &Propulsion {
        &self.propulsion
    }

    /// The last slot played `n` (0 right after reset).
    pub fn slot(&self) -> u32 {
        self.slot
    }

    /// The (first) UAV's position `(x_U^n, y_U^n, z_U)`.
    pub fn position(&self) -> Point3 {
        self.positions[0]
    }

    /// Number of UAVs `U` (1 in the paper).
    pub fn uav_count(&self) -> usize {
        self.positions.len()
    }

    /// Every UAV's position, in UAV order.
    pub fn positions(&self) -> &[Point3] {
        &self.positions
    }

    /// Every UAV's propulsion energy so far, joules, in UAV order.
    pub fn uav_energies_j(&self) -> Vec<f64> {
        self.meters.iter().map(EnergyMeter::energy_j).collect()
    }

    /// What the fleet's episode counted so far: blocked moves, separation
    /// violations, contested channels, the smallest separation, each UAV's
    /// energy.
    pub fn fleet_metrics(&self) -> FleetMetrics {
        FleetMetrics {
            uavs: self.positions.len() as u32,
            min_separation_m: self.fleet.min_separation_m,
            blocked_moves: self.fleet.blocked_moves,
            separation_violations: self.fleet.separation_violations,
            contested_channels: self.fleet.contested_channels,
            energy_j: self.uav_energies_j(),
        }
    }

    /// Propulsion energy of the whole fleet so far, joules.
    fn fleet_energy_j(&self) -> f64 {
        self.meters.iter().fold(0.0, |e, m| e + m.energy_j())
    }

    /// Bits received so far from each device (`U_i^n`).
    pub fn fetched(&self) -> &[f64] {
        &self.fetched
    }

    /// The slot in which each device's upload completed, if it did.
    pub fn completed_at(&self) -> &[Option<u32>] {
        &self.completed_at
    }

    /// Whether device `i` can send in slot `n`: awake (`T_i < n <= F_i`) and
    /// not yet served. `false` for unknown devices.
    pub fn can_send(&self, i: usize, n: u32) -> bool {
        WorldView::can_send(self, i, n)
    }

    /// Whether the episode is still running (reset and not yet at the horizon).
    pub fn is_running(&self) -> bool {
        self.running
    }

    /// The per-slot trace (empty unless [`EnvConfig::record_trace`]).
    pub fn trace(&self) -> &[SlotRecord] {
        &self.trace
    }

    /// Distance one move covers, `V = speed · τ`, metres.
    pub fn move_distance_m(&self) -> f64 {
        WorldView::move_distance_m(self)
    }

    /// The position `move` leads to from the current one, or `None` if it would
    /// leave the area (then the UAV stays, Algorithm 1).
    pub fn target_of(&self, movement: crate::Move) -> Option<Point3> {
        WorldView::target_of(self, movement)
    }

    /// The episode state: slot, UAV position, bits received, completions,
    /// energy meter, accumulated reward and the random streams (LoS states,
    /// fading, random phases), so that [`restore`](Self::restore) replays the episode
    /// from here exactly. The scenario itself is not copied.
    pub fn snapshot(&self) -> EnvSnapshot {
        EnvSnapshot {
            scenario_seed: self.scenario.seed,
            devices: self.scenario.devices.len(),
            slot: self.slot,
            positions: PerUav::of(&self.positions),
            fetched: self.fetched.clone(),
            completed_at: self.completed_at.clone(),
            meters: PerUav::of(&self.meters),
            total_reward: self.total_reward,
            running: self.running,
            fleet: self.fleet,
            los_rng: self.los_rng.clone(),
            fading_rng: self.fading_rng.clone(),
            phase_rng: self.random.rng().clone(),
            trace: self.trace.clone(),
        }
    }

    /// Puts the episode state of `snapshot` back: the next [`step`](Environment::step)
    /// continues exactly as it would have from the moment the snapshot was taken.
    ///
    /// The snapshot must come from this environment or a copy of it playing the
    /// same scenario: a snapshot of another scenario (a different seed or device
    /// count) is [`EnvError::SnapshotMismatch`] and changes nothing. Reuses this
    /// environment's buffers: no allocation. The trace comes back only where
    /// this environment records one ([`EnvConfig::record_trace`]); otherwise
    /// it stays empty.
    pub fn restore(&mut self, snapshot: &EnvSnapshot) -> Result<(), EnvError> {
        if snapshot.scenario_seed != self.scenario.seed
            || snapshot.devices != self.scenario.devices.len()
            || snapshot.positions.len() != self.positions.len()
        {
            return Err(EnvError::SnapshotMismatch {
                snapshot: describe_scenario(snapshot.scenario_seed, snapshot.devices),
                env: describe_scenario(self.scenario.seed, self.scenario.devices.len()),
            });
        }
        self.slot = snapshot.slot;
        snapshot.positions.write_into(&mut self.positions);
        self.fetched.copy_from_slice(&snapshot.fetched);
        self.completed_at.copy_from_slice(&snapshot.completed_at);
        snapshot.meters.write_into(&mut self.meters);
        self.total_reward = snapshot.total_reward;
        self.running = snapshot.running;
        self.fleet = snapshot.fleet;
        self.los_rng.clone_from(&snapshot.los_rng);
        self.fading_rng.clone_from(&snapshot.fading_rng);
        self.random.rng_mut().clone_from(&snapshot.phase_rng);
        // A copy that does not record (a planner's model) keeps its trace
        // empty, as `trace` promises, and its snapshots small.
        if self.config.record_trace {
            self.trace.clone_from(&snapshot.trace);
        } else {
            self.trace.clear();
        }
        Ok(())
    }

    /// Ends the episode after a seam's error mid-slot (its state is half
    /// played) and hands the error back.
    fn end_with(&mut self, error: EnvError) -> EnvError {
        self.running = false;
        error
    }

    /// Turns the per-slot trace off, for a copy of the world that a search
    /// plays on (it does not need the trace).
    pub fn stop_recording(&mut self) {
        self.config.record_trace = false;
        self.trace.clear();
    }

    /// Whether `other` plays the same world: the same scenario and settings,
    /// whether or not either records its trace (a search copy that stopped
    /// recording still models the world it was copied from).
    pub fn same_world_as(&self, other: &RisUavEnv) -> bool {
        let untraced = |config: &EnvConfig| EnvConfig {
            record_trace: false,
            ..*config
        };
        self.scenario == other.scenario && untraced(&self.config) == untraced(&other.config)
    }

    /// Metrics of the episode so far.
    pub fn metrics(&self) -> EpisodeMetrics {
        let devices = &self.scenario.devices;
        let served = self.completed_at.iter().filter(|c| c.is_some()).count() as u32;
        // Folds from +0.0: an empty `f64` sum is -0.0.
        let bits_received = self.fetched.iter().fold(0.0, |a, b| a + b);
        let bits_served = devices
            .iter()
            .zip(&self.completed_at)
            .filter(|(_, c)| c.is_some())
            .fold(0.0, |a, (d, _)| a + d.data_bits);
        let energy_j = self.fleet_energy_j();
        let delivered = delivered_bits(
            self.config.delivered_bits,
            devices,
            &self.fetched,
            &self.completed_at,
        );
        let energy_efficiency_bits_per_kj =
            energy_efficiency_bits_per_kj(delivered, energy_j).unwrap_or(0.0);
        let (mean_aoi_slots, peak_aoi_slots) = aoi_summary(
            &self.scenario,
            &self.completed_at,
            self.slot,
            self.config.aoi_penalty,
        );
        EpisodeMetrics {
            slots: self.slot,
            devices: devices.len() as u32,
            served,
            served_share: f64::from(served) / devices.len().max(1) as f64,
            bits_received,
            bits_served,
            energy_j,
            distance_m: self.meters.iter().fold(0.0, |d, m| d + m.distance_m()),
            energy_efficiency_bits_per_kj,
            mean_aoi_slots,
            peak_aoi_slots,
            total_reward: self.total_reward,
        }
    }

    /// Checks a schedule: at most `C` entries, known devices, no repeats.
    fn check_schedule(&self, schedule: &[usize]) -> Result<(), EnvError> {
        let channels = self.scenario.config.radio.channels as usize;
        if schedule.len() > channels {
            return Err(EnvError::TooManyScheduled {
                scheduled: schedule.len(),
                channels,
            });
        }
        let devices = self.scenario.devices.len();
        for (k, &i) in schedule.iter().enumerate() {
            if i >= devices {
                return Err(EnvError::UnknownDevice { index: i, devices });
            }
            if schedule[..k].contains(&i) {
                return Err(EnvError::DuplicateDevice { index: i });
            }
        }
        Ok(())
    }

    /// `M` of the slot's problem: 0 when the RIS is ignored.
    fn problem_elements(&self) -> usize {
        if self.config.phases == PhaseMethod::NoRis {
            0
        } else {
            self.indices.len()
        }
    }

    /// Asks the channel model for the senders' coefficients (into the scratch
    /// buffers), UAV by UAV: each UAV's links, in UAV order, are the rows of
    /// the slot's one phase problem. A user's model's answer is checked.
    fn fill_links(&mut self, n: u32) -> Result<(), EnvError> {
        let m = self.problem_elements();
        let mut first = 0;
        for u in 0..self.positions.len() {
            let k = self.links[u];
            if k > 0 {
                self.fill_uav_links(n, u, first..first + k, m)?;
            }
            first += k;
        }
        Ok(())
    }

    /// The coefficients of UAV `u`'s links, rows `rows` of the slot's problem.
    fn fill_uav_links(
        &mut self,
        n: u32,
        u: usize,
        rows: std::ops::Range<usize>,
        m: usize,
    ) -> Result<(), EnvError> {
        let senders = &self.senders[rows.clone()];
        let request = LinkRequest {
            uav: self.positions[u],
            devices: senders,
            ris: self.config.phases != PhaseMethod::NoRis,
        };
        let direct = &mut self.direct[rows.clone()];
        let cascaded = &mut self.cascaded[rows.start * m..rows.end * m];
        if self.custom.channel {
            // Unwritten entries stay NaN and are caught below.
            direct.fill(Complex64::new(f64::NAN, f64::NAN));
            cascaded.fill(Complex64::new(f64::NAN, f64::NAN));
        }
        let draws = SlotDraws {
            los: &mut self.los_rng,
            fading: &mut self.fading_rng,
        };
        self.model.fill(&request, draws, direct, cascaded)?;
        if self.custom.channel {
            let bad = |v: &[Complex64]| {
                v.iter()
                    .position(|c| !(c.re.is_finite() && c.im.is_finite()))
            };
            if let Some(j) = bad(direct) {
                return Err(seam_error(
                    "channel model",
                    n,
                    format!(
                        "direct coefficient of device {} is {} (non-finite or not written)",
                        senders[j], direct[j]
                    ),
                ));
            }
            if let Some(j) = bad(cascaded) {
                return Err(seam_error(
                    "channel model",
                    n,
                    format!(
                        "cascaded coefficient a[{}][{}] (device {}) is {} (non-finite or not written)",
                        rows.start + j / m.max(1),
                        j % m.max(1),
                        senders[j / m.max(1)],
                        cascaded[j]
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Applies the separation rule to the slot's moves (`targets`, `moving`):
    /// in shield mode a moving UAV of a pair closer than `d_min` hovers
    /// instead, until no pair is; in penalty mode the pairs closer than
    /// `d_min` are counted. Returns (blocked moves, violations).
    fn keep_apart(&mut self) -> (u32, u32) {
        let d_min = self.scenario.config.fleet.min_separation_m;
        let u = self.positions.len();
        if u < 2 || d_min <= 0.0 {
            return (0, 0);
        }
        let close = |p: &Point3, q: &Point3| (p.x - q.x).hypot(p.y - q.y) < d_min;
        match self.config.separation {
            SeparationMode::Penalty => {
                let mut violations = 0;
                for a in 0..u {
                    for b in a + 1..u {
                        violations += u32::from(close(&self.targets[a], &self.targets[b]));
                    }
                }
                (0, violations)
            }
            _ => {
                let mut blocked = 0;
                loop {
                    let mut changed = false;
                    for a in 0..u {
                        for b in a + 1..u {
                            if !close(&self.targets[a], &self.targets[b]) {
                                continue;
                            }
                            for v in [a, b] {
                                if self.moving[v] {
                                    self.moving[v] = false;
                                    self.targets[v] = self.positions[v];
                                    blocked += 1;
                                    changed = true;
                                }
                            }
                        }
                    }
                    if !changed {
                        return (blocked, 0);
                    }
                }
            }
        }
    }

    /// Appends slot `n` to the trace.
    fn record(&mut self, n: u32, actions: &[UavAction], completed: &[usize], info: SlotInfo) {
        let bits_scale = self.channel.bandwidth_slot_product();
        let sent = self
            .senders
            .iter()
            .zip(&self.rates)
            .map(|(&device, &rate)| DeviceSlot {
                device,
                snr: (rate * std::f64::consts::LN_2).exp_m1(),
                bits: bits_scale * rate,
            })
            .collect();
        let fleet = if actions.len() > 1 {
            actions
                .iter()
                .zip(&self.positions)
                .map(|(a, p)| FleetSlot {
                    position: [p.x, p.y],
                    movement: a.movement,
                    schedule: a.schedule.clone(),
                })
                .collect()
        } else {
            Vec::new()
        };
        let first = &self.positions[0];
        self.trace.push(SlotRecord {
            slot: n,
            position: [first.x, first.y],
            movement: actions[0].movement,
            schedule: actions[0].schedule.clone(),
            sent,
            completed: completed.to_vec(),
            info,
            fleet,
        });
    }

    /// Chooses the phases for the senders' coefficients (already in the scratch
    /// buffers) and writes their rates `log2(1 + Γ_k)`; returns the objective.
    fn solve_phases(&mut self, n: u32) -> Result<f64, EnvError> {
        let k = self.senders.len();
        let m = self.problem_elements();
        let problem = ProblemRef::new(
            &self.direct[..k],
            &self.cascaded[..k * m],
            &self.snr_scale[..k],
        )?;
        let indices = &mut self.indices[..m];
        let rates = &mut self.rates[..k];
        if m == 0 {
            problem.rates_into(&self.codebook, indices, rates)?;
        } else if let Some(solver) = self.solver.as_mut() {
            // A user's solver: its refusal (e.g. an index outside the codebook
            // caught by the phase crate) is the seam's failure in this slot.
            if let Err(e) = solver.solve_with_rates(&problem, &self.codebook, indices, rates) {
                return Err(seam_error("phase solver", n, e.to_string()));
            }
            let q = self.codebook.levels();
            if let Some(e) = indices.iter().position(|&i| i >= q) {
                return Err(seam_error(
                    "phase solver",
                    n,
                    format!("element {e} got codebook index {} of {q}", indices[e]),
                ));
            }
            if let Some(j) = rates.iter().position(|r| !(r.is_finite() && *r >= 0.0)) {
                return Err(seam_error(
                    "phase solver",
                    n,
                    format!("rate of device {} is {}", self.senders[j], rates[j]),
                ));
            }
        } else {
            // Multi-device ExactSingleUser uses BCD.
            let solver: &mut dyn Solver = match (self.config.phases, k) {
                (PhaseMethod::ExactSingleUser, 1) => &mut self.exact,
                (PhaseMethod::QuantisedAlignment, _) => &mut self.align,
                (PhaseMethod::Random, _) => &mut self.random,
                _ => &mut self.bcd,
            };
            // BCD hands over the rates from its final sums (no second pass).
            solver.solve_with_rates(&problem, &self.codebook, indices, rates)?;
        }
        Ok(self.rates[..k].iter().sum())
    }

    /// Writes the current observation (as [`reset`](Environment::reset) and
    /// [`step`](Environment::step) return it) into `observation`, for policies
    /// that act on observations, such as a learned agent.
    pub fn observe(&self, observation: &mut [f32]) -> Result<(), EnvError> {
        check_len("observation", observation.len(), self.observation_len())?;
        self.write_observation(observation);
        Ok(())
    }

    fn write_observation(&self, obs: &mut [f32]) {
        let sc = &self.scenario.config;
        let (x_max, y_max) = (sc.area.size_x_m, sc.area.size_y_m);
        let horizon = f64::from(sc.time.horizon_slots);
        let n = f64::from(self.slot);
        let devices = &self.scenario.devices;
        let count = devices.len();
        let z_max = self.z_max;
        let u = self.positions.len();
        for (o, p) in obs.chunks_exact_mut(2).zip(&self.positions) {
            o[0] = (p.x / x_max) as f32;
            o[1] = (p.y / y_max) as f32;
        }
        let blocks = &mut obs[2 * u..2 * u + 6 * count];
        for (i, (d, &u)) in devices.iter().zip(&self.fetched).enumerate() {
            blocks[i] = (d.position.x / x_max) as f32;
            blocks[count + i] = (d.position.y / y_max) as f32;
            blocks[2 * count + i] = ((f64::from(d.window_start) - n) / horizon) as f32;
            blocks[3 * count + i] = ((f64::from(d.deadline) - n) / horizon) as f32;
            blocks[4 * count + i] = (u.min(d.data_bits) / z_max) as f32;
            blocks[5 * count + i] = ((d.data_bits - u).max(0.0) / z_max) as f32;
        }
        obs[2 * u + 6 * count] = (n / horizon) as f32;
    }
}

/// A seam's bad answer in slot `n`.
fn seam_error(seam: &'static str, slot: u32, problem: String) -> EnvError {
    EnvError::Seam {
        seam,
        slot,
        problem,
    }
}

/// Per-UAV values of a snapshot: the first UAV's inline, the others' in a
/// vector (empty for one UAV, so a one-UAV snapshot allocates no more than
/// before fleets: the planner takes thousands per slot).
#[derive(Debug, Clone, PartialEq)]
struct PerUav<T> {
    first: T,
    rest: Vec<T>,
}

impl<T: Clone> PerUav<T> {
    /// The values of `all` (at least one: a world has a UAV).
    fn of(all: &[T]) -> Self {
        PerUav {
            first: all[0].clone(),
            rest: all[1..].to_vec(),
        }
    }

    fn len(&self) -> usize {
        1 + self.rest.len()
    }

    fn iter(&self) -> impl Iterator<Item = &T> {
        std::iter::once(&self.first).chain(&self.rest)
    }

    /// Writes the values into `out` (of [`len`](Self::len) entries).
    fn write_into(&self, out: &mut [T]) {
        out[0].clone_from(&self.first);
        out[1..].clone_from_slice(&self.rest);
    }
}

/// The episode state of a [`RisUavEnv`] ([`RisUavEnv::snapshot`]), to be put
/// back with [`RisUavEnv::restore`].
#[derive(Debug, Clone)]
pub struct EnvSnapshot {
    scenario_seed: Option<u64>,
    devices: usize,
    slot: u32,
    positions: PerUav<Point3>,
    fetched: Vec<f64>,
    completed_at: Vec<Option<u32>>,
    meters: PerUav<EnergyMeter<Propulsion>>,
    total_reward: f64,
    running: bool,
    fleet: FleetCounts,
    los_rng: ChaCha8Rng,
    fading_rng: ChaCha8Rng,
    phase_rng: ChaCha8Rng,
    trace: Vec<SlotRecord>,
}

impl EnvSnapshot {
    /// The last slot played when the snapshot was taken.
    pub fn slot(&self) -> u32 {
        self.slot
    }

    /// Whether `other` holds the same episode state (the trace aside): the
    /// same scenario, slot, position, bits, completions, energy and random
    /// streams.
    pub fn same_state(&self, other: &EnvSnapshot) -> bool {
        self.scenario_seed == other.scenario_seed
            && self.devices == other.devices
            && self.slot == other.slot
            && self.positions == other.positions
            && self.fetched == other.fetched
            && self.completed_at == other.completed_at
            && self.meters == other.meters
            && self.total_reward == other.total_reward
            && self.running == other.running
            && self.fleet == other.fleet
            && self.los_rng == other.los_rng
            && self.fading_rng == other.fading_rng
            && self.phase_rng == other.phase_rng
    }
}

/// The byte form of an [`EnvSnapshot`]
/// ([`Environment::snapshot_state`]): the snapshot's fields, the energy meter
/// as its counts and the random streams as their positions.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct EpisodeState {
    scenario_seed: Option<u64>,
    devices: usize,
    slot: u32,
    positions: Vec<Point3>,
    fetched: Vec<f64>,
    completed_at: Vec<Option<u32>>,
    meters: Vec<MeterReading>,
    total_reward: f64,
    running: bool,
    fleet: FleetCounts,
    los_rng: RngState,
    fading_rng: RngState,
    phase_rng: RngState,
    trace: Vec<SlotRecord>,
}

/// The tag of a [`RisUavEnv`]'s episode states.
const STATE_KIND: &str = "ris-uav";

impl EpisodeState {
    fn of(s: &EnvSnapshot) -> Self {
        EpisodeState {
            scenario_seed: s.scenario_seed,
            devices: s.devices,
            slot: s.slot,
            positions: s.positions.iter().copied().collect(),
            fetched: s.fetched.clone(),
            completed_at: s.completed_at.clone(),
            meters: s.meters.iter().map(EnergyMeter::reading).collect(),
            total_reward: s.total_reward,
            running: s.running,
            fleet: s.fleet,
            los_rng: RngState::of(&s.los_rng),
            fading_rng: RngState::of(&s.fading_rng),
            phase_rng: RngState::of(&s.phase_rng),
            trace: s.trace.clone(),
        }
    }

    /// The snapshot, checked for consistency (lengths, finite numbers,
    /// completions before the slot); `meter` is the environment's, to be set
    /// to the stored counts.
    fn into_snapshot(
        self,
        meter: &EnergyMeter<Propulsion>,
        horizon: u32,
    ) -> Result<EnvSnapshot, EnvError> {
        if self.slot > horizon || (self.running && self.slot == horizon) {
            return Err(bad_state(format!(
                "slot {} (running: {}) in an episode of {horizon} slots",
                self.slot, self.running
            ))
            .into());
        }
        if let Some(m) = self
            .meters
            .iter()
            .find(|m| m.hover_slots.checked_add(m.moving_slots) != Some(u64::from(self.slot)))
        {
            return Err(bad_state(format!(
                "an energy meter counts {} hover and {} moving slots after slot {}",
                m.hover_slots, m.moving_slots, self.slot
            ))
            .into());
        }
        let per_device = [
            ("fetched", self.fetched.len()),
            ("completed_at", self.completed_at.len()),
        ];
        for (field, len) in per_device {
            if len != self.devices {
                return Err(bad_state(format!(
                    "`{field}` has {len} entries for {} devices",
                    self.devices
                ))
                .into());
            }
        }
        if let Some(u) = self.fetched.iter().find(|u| !(u.is_finite() && **u >= 0.0)) {
            return Err(bad_state(format!("bits received {u}")).into());
        }
        if let Some(c) = self.completed_at.iter().flatten().find(|&&c| c > self.slot) {
            return Err(bad_state(format!(
                "a device completed in slot {c}, after the last slot played {}",
                self.slot
            ))
            .into());
        }
        if self.meters.len() != self.positions.len() || self.positions.is_empty() {
            return Err(bad_state(format!(
                "{} energy meters for {} UAVs",
                self.meters.len(),
                self.positions.len()
            ))
            .into());
        }
        if let Some(p) = self
            .positions
            .iter()
            .find(|p| !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()))
        {
            return Err(bad_state(format!("UAV position {p:?}")).into());
        }
        if !self.total_reward.is_finite() {
            return Err(bad_state(format!("total reward {}", self.total_reward)).into());
        }
        let mut meters = Vec::with_capacity(self.meters.len());
        for reading in &self.meters {
            let mut m = meter.clone();
            m.resume_from(*reading)?;
            meters.push(m);
        }
        let meters = PerUav::of(&meters);
        Ok(EnvSnapshot {
            scenario_seed: self.scenario_seed,
            devices: self.devices,
            slot: self.slot,
            positions: PerUav::of(&self.positions),
            fetched: self.fetched,
            completed_at: self.completed_at,
            meters,
            total_reward: self.total_reward,
            running: self.running,
            fleet: self.fleet,
            los_rng: self.los_rng.rng()?,
            fading_rng: self.fading_rng.rng()?,
            phase_rng: self.phase_rng.rng()?,
            trace: self.trace,
        })
    }
}

/// The smallest horizontal distance between two of `positions`, metres;
/// `None` for fewer than two.
fn closest_pair_m(positions: &[Point3]) -> Option<f64> {
    let mut closest: Option<f64> = None;
    for (a, p) in positions.iter().enumerate() {
        for q in &positions[a + 1..] {
            let d = (p.x - q.x).hypot(p.y - q.y);
            closest = Some(closest.map_or(d, |c| c.min(d)));
        }
    }
    closest
}

fn describe_scenario(seed: Option<u64>, devices: usize) -> String {
    match seed {
        Some(s) => format!("seed {s}, {devices} devices"),
        None => format!("explicit layout, {devices} devices"),
    }
}

/// `Z_max`, the observation's data scale (positive: data sizes are validated > 0).
fn largest_data_size(scenario: &Scenario) -> f64 {
    scenario
        .devices
        .iter()
        .map(|d| d.data_bits)
        .fold(f64::MIN_POSITIVE, f64::max)
}

impl WorldView for RisUavEnv {
    fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    fn slot(&self) -> u32 {
        self.slot
    }

    fn position(&self) -> Point3 {
        self.positions[0]
    }

    fn uav_count(&self) -> usize {
        self.positions.len()
    }

    fn uav_position(&self, uav: usize) -> Option<Point3> {
        self.positions.get(uav).copied()
    }

    fn fetched(&self) -> &[f64] {
        &self.fetched
    }

    fn completed_at(&self) -> &[Option<u32>] {
        &self.completed_at
    }

    fn is_running(&self) -> bool {
        self.running
    }

    fn metrics(&self) -> EpisodeMetrics {
        RisUavEnv::metrics(self)
    }

    fn uses_ris(&self) -> bool {
        self.config.phases != PhaseMethod::NoRis
    }

    fn best_case_bits(
        &self,
        at: Point3,
        devices: &[usize],
        case: RateCase,
        scratch: &mut RateScratch,
        bits: &mut [f64],
    ) -> Result<(), EnvError> {
        let count = self.scenario.devices.len();
        if let Some(&index) = devices.iter().find(|&&i| i >= count) {
            return Err(EnvError::UnknownDevice {
                index,
                devices: count,
            });
        }
        check_len("bits", bits.len(), devices.len())?;
        let request = LinkRequest {
            uav: at,
            devices,
            ris: self.uses_ris(),
        };
        if !self.custom.channel {
            return self.model.best_case_bits(&request, case, scratch, bits);
        }
        // Unwritten entries stay NaN and are caught below.
        bits.fill(f64::NAN);
        self.model.best_case_bits(&request, case, scratch, bits)?;
        match bits.iter().position(|b| !(b.is_finite() && *b >= 0.0)) {
            Some(j) => Err(seam_error(
                "channel model",
                self.slot,
                format!(
                    "best-case rate of device {} is {} bits (non-finite, negative or not written)",
                    devices[j], bits[j]
                ),
            )),
            None => Ok(()),
        }
    }
}

impl Environment for RisUavEnv {
    type Error = EnvError;
    type Action = UavAction;
    type Info = SlotInfo;

    fn observation_len(&self) -> usize {
        6 * self.scenario.devices.len() + 1 + 2 * self.positions.len()
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::ChoiceAndSubset {
            choices: crate::Move::ALL.len(),
            items: self.scenario.devices.len(),
            max_chosen: self.scenario.config.radio.channels as usize,
        }
    }

    fn reset(&mut self, seed: u64, observation: &mut [f32]) -> Result<(), EnvError> {
        check_len("observation", observation.len(), self.observation_len())?;
        // Nothing of the old episode may be stepped if the new one fails to start.
        self.running = false;
        if let ScenarioSource::Generate(config) = &self.source {
            self.scenario = Scenario::generate(config, seed)?;
            self.z_max = largest_data_size(&self.scenario);
            self.model.prepare(&self.scenario)?;
        }
        self.los_rng = ChaCha8Rng::seed_from_u64(seed ^ LOS_STREAM);
        self.fading_rng = ChaCha8Rng::seed_from_u64(seed ^ FADING_STREAM);
        *self.random.rng_mut() = ChaCha8Rng::seed_from_u64(seed ^ PHASE_STREAM);
        self.slot = 0;
        for (p, [x, y]) in self
            .positions
            .iter_mut()
            .zip(self.scenario.config.uav_starts())
        {
            *p = Point3::new(x, y, self.scenario.config.uav.altitude_m);
        }
        self.fetched.fill(0.0);
        self.completed_at.fill(None);
        for meter in &mut self.meters {
            meter.reset();
        }
        self.total_reward = 0.0;
        self.fleet = FleetCounts {
            min_separation_m: closest_pair_m(&self.positions),
            ..FleetCounts::default()
        };
        self.running = true;
        self.trace.clear();
        self.write_observation(observation);
        Ok(())
    }

    /// One UAV's slot; a world of several UAVs is stepped with
    /// [`step_joint`](Environment::step_joint), one action per UAV (this is
    /// [`RlError::ActionCount`](ris_uav_rl::RlError::ActionCount) there).
    fn step(
        &mut self,
        action: &UavAction,
        observation: &mut [f32],
    ) -> Result<Transition<SlotInfo>, EnvError> {
        self.step_joint(std::slice::from_ref(action), observation)
    }

    fn agents(&self) -> usize {
        self.positions.len()
    }

    /// Slot `n` for the whole fleet, `actions[u]` for UAV `u` (the type's
    /// docs, "A fleet").
    fn step_joint(
        &mut self,
        actions: &[UavAction],
        observation: &mut [f32],
    ) -> Result<Transition<SlotInfo>, EnvError> {
        check_len("observation", observation.len(), self.observation_len())?;
        if actions.len() != self.positions.len() {
            return Err(EnvError::Rl(RlError::ActionCount {
                got: actions.len(),
                expected: self.positions.len(),
            }));
        }
        if !self.running {
            return Err(EnvError::Rl(RlError::EpisodeOver));
        }
        for action in actions {
            self.check_schedule(&action.schedule)?;
        }
        let n = self.slot + 1;

        let energy_before_j = self.fleet_energy_j();
        // The moves (Algorithm 1: a move out of the area keeps the UAV in
        // place), then the separation rule on where they lead.
        let mut blocked_move = false;
        for (u, action) in actions.iter().enumerate() {
            let target = self.target_of_uav(u, action.movement);
            blocked_move |= target.is_none() && action.movement != crate::Move::Hover;
            self.moving[u] = target.is_some() && action.movement != crate::Move::Hover;
            self.targets[u] = target.unwrap_or(self.positions[u]);
        }
        let (blocked_moves, separation_violations) = self.keep_apart();
        let mut energy_j = 0.0;
        for u in 0..self.positions.len() {
            energy_j += if self.moving[u] {
                self.positions[u] = self.targets[u];
                self.meters[u].add_speed_at(self.move_speed)
            } else {
                self.meters[u].add_hover()
            };
        }
        let f = &mut self.fleet;
        f.blocked_moves += blocked_moves;
        f.separation_violations += separation_violations;
        if let Some(d) = closest_pair_m(&self.positions) {
            f.min_separation_m = Some(f.min_separation_m.map_or(d, |m| m.min(d)));
        }

        // Who can send: each device to at most one UAV, the first in UAV
        // order that scheduled it.
        self.senders.clear();
        let mut contested = 0;
        for (u, action) in actions.iter().enumerate() {
            let before = self.senders.len();
            for &i in &action.schedule {
                if self.can_send(i, n) {
                    if self.taken[i] {
                        contested += 1;
                    } else {
                        self.taken[i] = true;
                        self.senders.push(i);
                    }
                }
            }
            self.links[u] = self.senders.len() - before;
        }
        for &i in &self.senders {
            self.taken[i] = false;
        }
        self.fleet.contested_channels += contested;
        let k = self.senders.len();
        let scheduled: usize = actions.iter().map(|a| a.schedule.len()).sum();
        let wasted_channels = (scheduled - k) as u32;
        let mut phase_objective = 0.0;
        if k > 0 {
            let phases = self.fill_links(n).and_then(|()| self.solve_phases(n));
            phase_objective = match phases {
                Ok(value) => value,
                Err(e) => return Err(self.end_with(e)),
            };
        }

        // Bits, completions, reward.
        let bits_scale = self.channel.bandwidth_slot_product();
        let mut served_now = 0;
        let mut bits = 0.0;
        let mut progress = 0.0;
        let mut completed = Vec::new();
        for (slot_k, &i) in self.senders.iter().enumerate() {
            let l = bits_scale * self.rates[slot_k];
            self.bits[slot_k] = l;
            self.fetched_before[slot_k] = self.fetched[i];
            let z = self.scenario.devices[i].data_bits;
            progress += l.min(z - self.fetched[i]) / z;
            self.fetched[i] += l;
            bits += l;
            if self.fetched[i] >= z {
                self.completed_at[i] = Some(n);
                served_now += 1;
                if self.config.record_trace {
                    completed.push(i);
                }
            }
        }
        let events = SlotEvents {
            slot: n,
            devices: &self.scenario.devices,
            senders: &self.senders,
            bits: &self.bits[..k],
            fetched_before: &self.fetched_before[..k],
            fetched: &self.fetched,
            completed_at: &self.completed_at,
            served_now,
            energy_j,
            episode_energy_j: self.fleet_energy_j(),
            episode_energy_before_j: energy_before_j,
        };
        let value = self.objective.reward(&events);
        if self.custom.objective && !value.is_finite() {
            let e = seam_error("objective", n, format!("reward {value}"));
            return Err(self.end_with(e));
        }
        let mut reward = value + self.config.shaping.progress_weight * progress;
        if separation_violations > 0 {
            reward -= self.config.separation_penalty * f64::from(separation_violations);
        }
        self.total_reward += reward;
        self.slot = n;
        let terminated = n >= self.scenario.config.time.horizon_slots;
        self.running = !terminated;
        self.write_observation(observation);

        let info = SlotInfo {
            slot: n,
            served_now,
            bits,
            wasted_channels,
            blocked_move,
            phase_objective,
            energy_j,
            blocked_moves,
            separation_violations,
            contested_channels: contested,
        };
        if self.config.record_trace {
            self.record(n, actions, &completed, info);
        }
        Ok(Transition {
            reward,
            terminated,
            truncated: false,
            info,
        })
    }

    /// Six features per device, in the observation's blocks (x, y, window start,
    /// deadline, fetched, remaining); global: every UAV's position and the slot.
    fn item_layout(&self) -> Option<ItemLayout> {
        let count = self.scenario.devices.len();
        let u = 2 * self.positions.len();
        Some(ItemLayout {
            items: count,
            feature_offsets: (0..6).map(|f| u + f * count).collect(),
            item_stride: 1,
            feature_strides: Vec::new(),
            global: (0..u).chain([u + 6 * count]).collect(),
        })
    }

    fn action_mask(&self, mask: &mut [bool]) -> Result<(), EnvError> {
        check_len("mask", mask.len(), self.scenario.devices.len())?;
        let next = self.slot + 1;
        for (i, m) in mask.iter_mut().enumerate() {
            *m = self.running && self.can_send(i, next);
        }
        Ok(())
    }

    /// [`snapshot`](RisUavEnv::snapshot) as JSON. The scenario is named by
    /// its seed: an environment drawing its scenarios regenerates it, one
    /// playing a fixed world must play the same one.
    fn snapshot_state(&self) -> Result<Option<Vec<u8>>, EnvError> {
        Ok(Some(to_bytes(
            STATE_KIND,
            EpisodeState::of(&self.snapshot()),
        )?))
    }

    /// Puts back a state of [`snapshot_state`](Environment::snapshot_state):
    /// an environment drawing its scenarios first regenerates the state's
    /// scenario from its seed (and prepares the channel model for it), then
    /// [`restore`](RisUavEnv::restore)s. A state of another world or an
    /// inconsistent one is an error; when the scenario had to be regenerated
    /// and preparing the channel model for it fails, no episode is left
    /// running.
    fn restore_state(&mut self, state: &[u8]) -> Result<(), EnvError> {
        let state: EpisodeState = from_bytes(STATE_KIND, state)?;
        if state.positions.len() != self.positions.len() {
            return Err(bad_state(format!(
                "a state of {} UAVs, restored into a world of {}",
                state.positions.len(),
                self.positions.len()
            ))
            .into());
        }
        let horizon = match &self.source {
            ScenarioSource::Generate(config) => config.time.horizon_slots,
            ScenarioSource::Fixed(scenario) => scenario.config.time.horizon_slots,
        };
        let snapshot = state.into_snapshot(&self.meters[0], horizon)?;
        if let (ScenarioSource::Generate(config), Some(seed)) =
            (&self.source, snapshot.scenario_seed)
            && self.scenario.seed != Some(seed)
        {
            let scenario = Scenario::generate(config, seed)?;
            if scenario.devices.len() != snapshot.devices {
                return Err(EnvError::SnapshotMismatch {
                    snapshot: describe_scenario(Some(seed), snapshot.devices),
                    env: describe_scenario(Some(seed), scenario.devices.len()),
                });
            }
            self.running = false;
            self.model.prepare(&scenario)?;
            self.z_max = largest_data_size(&scenario);
            self.scenario = scenario;
        }
        self.restore(&snapshot)
    }
}

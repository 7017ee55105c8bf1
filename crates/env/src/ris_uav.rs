//! [`RisUavEnv`]: the paper's MDP (Sec. IV-A) over a [`Scenario`].

use num_complex::Complex64;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use ris_uav_channel::{Channel, ChannelBatch, DeviceRisChannels, Point3};
use ris_uav_energy::{DeviceBits, EnergyMeter, Propulsion, Speed, energy_efficiency_bits_per_kj};
use ris_uav_phase::{
    AlignTo, Bcd, Codebook, ExactSingleUser, ProblemRef, QuantisedAlignment, RandomPhases, Solver,
};
use ris_uav_scenario::{Scenario, ScenarioConfig};

use crate::environment::check_len;
use crate::metrics::{DeviceSlot, EpisodeMetrics, SlotInfo, SlotRecord};
use crate::{
    ActionSpace, EnvConfig, EnvError, Environment, ItemLayout, PhaseMethod, Transition, UavAction,
};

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

/// The RIS-assisted UAV data-collection MDP.
///
/// **Slot `n`** (`1..=N`) of [`step`](Environment::step): the UAV makes its move
/// (staying put if the move would leave the area, Algorithm 1); the scheduled
/// devices that are awake (`T_i < n <= F_i`, P1 eqs. con7-con8) and unfinished
/// send; the others waste their channel. For the senders the channel crate gives
/// direct gains and cascaded coefficients at the new position, the configured
/// [`PhaseMethod`] picks the RIS phases for `Σ log2(1 + Γ_i)`
/// (eq. 16), each sender gets `l_i^n = B τ log2(1 + Γ_i^n)` bits
/// (eq. 10), and a device is served once `U_i >= Z_i`. The reward is the number
/// of devices served in the slot (plus optional [`Shaping`](crate::Shaping)).
/// The episode terminates after slot `N`.
///
/// **Observation** (eq. 14, length `6 I + 3`), in blocks:
/// `[x_U/X, y_U/Y, x_i/X.., y_i/Y.., (T_i − n)/N.., (F_i − n)/N.., min(U_i, Z_i)/Z_max..,
/// (Z_i − U_i)^+/Z_max.., n/N]`, where `n` is the last slot played (0 after
/// reset) and `Z_max` the largest data size of the scenario; window times are
/// measured from the current slot so their meaning does not drift with time.
/// Every entry lies in `[-1, 1]`.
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
    cache: DeviceRisChannels,
    batch: ChannelBatch,
    bcd: Bcd,
    exact: ExactSingleUser,
    align: QuantisedAlignment,
    random: RandomPhases<ChaCha8Rng>,
    los_rng: ChaCha8Rng,
    // Per-slot scratch, sized C (and C × M) once.
    senders: Vec<usize>,
    gains: Vec<f64>,
    direct: Vec<Complex64>,
    cascaded: Vec<Complex64>,
    snr_scale: Vec<f64>,
    rates: Vec<f64>,
    indices: Vec<usize>,
    // Episode state.
    slot: u32,
    position: Point3,
    fetched: Vec<f64>,
    completed_at: Vec<Option<u32>>,
    /// Largest data size of the scenario (observation scale), set with the scenario.
    z_max: f64,
    meter: EnergyMeter<Propulsion>,
    total_reward: f64,
    running: bool,
    trace: Vec<SlotRecord>,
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
        let cache = DeviceRisChannels::new(
            &channel,
            scenario.ris_position(),
            &scenario.device_positions(),
            m,
        )?;
        let meter = EnergyMeter::new(propulsion, sc.channel.slot_s)?;
        let devices = scenario.devices.len();
        let z_max = largest_data_size(&scenario);
        Ok(RisUavEnv {
            bcd: Bcd::new(config.bcd)?,
            exact: ExactSingleUser::new(),
            align: QuantisedAlignment::new(AlignTo::Strongest),
            random: RandomPhases::new(ChaCha8Rng::seed_from_u64(PHASE_STREAM)),
            los_rng: ChaCha8Rng::seed_from_u64(LOS_STREAM),
            batch: ChannelBatch::new(m)?,
            senders: Vec::with_capacity(c),
            gains: vec![0.0; c],
            direct: vec![Complex64::default(); c],
            cascaded: vec![Complex64::default(); c * m],
            snr_scale: vec![channel.snr_scale(); c],
            rates: vec![0.0; c],
            indices: vec![0; m],
            slot: 0,
            position: scenario.uav_start(),
            fetched: vec![0.0; devices],
            completed_at: vec![None; devices],
            z_max,
            meter,
            total_reward: 0.0,
            running: false,
            trace: Vec::new(),
            source,
            config,
            scenario,
            channel,
            codebook,
            propulsion,
            move_speed,
            cache,
        })
    }

    /// The current episode's world.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The environment settings.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// The channel model.
    pub fn channel(&self) -> &Channel {
        &self.channel
    }

    /// The RIS-device channels of the current scenario's devices.
    pub fn ris_channels(&self) -> &DeviceRisChannels {
        &self.cache
    }

    /// The propulsion model.
    pub fn propulsion(&self) -> &Propulsion {
        &self.propulsion
    }

    /// The last slot played `n` (0 right after reset).
    pub fn slot(&self) -> u32 {
        self.slot
    }

    /// The UAV position `(x_U^n, y_U^n, z_U)`.
    pub fn position(&self) -> Point3 {
        self.position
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
        self.scenario
            .devices
            .get(i)
            .is_some_and(|d| d.is_active(n) && self.completed_at[i].is_none())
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
        self.scenario.config.move_distance_m()
    }

    /// The position `move` leads to from the current one, or `None` if it would
    /// leave the area (then the UAV stays, Algorithm 1).
    pub fn target_of(&self, movement: crate::Move) -> Option<Point3> {
        let (dx, dy) = movement.direction();
        let v = self.move_distance_m();
        let (x, y) = (self.position.x + dx * v, self.position.y + dy * v);
        let area = &self.scenario.config.area;
        ((0.0..=area.size_x_m).contains(&x) && (0.0..=area.size_y_m).contains(&y))
            .then_some(Point3::new(x, y, self.position.z))
    }

    /// The episode state: slot, UAV position, bits received, completions,
    /// energy meter, accumulated reward and the random streams (LoS states,
    /// random phases), so that [`restore`](Self::restore) replays the episode
    /// from here exactly. The scenario itself is not copied.
    pub fn snapshot(&self) -> EnvSnapshot {
        EnvSnapshot {
            scenario_seed: self.scenario.seed,
            devices: self.scenario.devices.len(),
            slot: self.slot,
            position: self.position,
            fetched: self.fetched.clone(),
            completed_at: self.completed_at.clone(),
            meter: self.meter.clone(),
            total_reward: self.total_reward,
            running: self.running,
            los_rng: self.los_rng.clone(),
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
    /// environment's buffers: no allocation.
    pub fn restore(&mut self, snapshot: &EnvSnapshot) -> Result<(), EnvError> {
        if snapshot.scenario_seed != self.scenario.seed
            || snapshot.devices != self.scenario.devices.len()
        {
            return Err(EnvError::SnapshotMismatch {
                snapshot: describe_scenario(snapshot.scenario_seed, snapshot.devices),
                env: describe_scenario(self.scenario.seed, self.scenario.devices.len()),
            });
        }
        self.slot = snapshot.slot;
        self.position = snapshot.position;
        self.fetched.copy_from_slice(&snapshot.fetched);
        self.completed_at.copy_from_slice(&snapshot.completed_at);
        self.meter.clone_from(&snapshot.meter);
        self.total_reward = snapshot.total_reward;
        self.running = snapshot.running;
        self.los_rng.clone_from(&snapshot.los_rng);
        self.random.rng_mut().clone_from(&snapshot.phase_rng);
        self.trace.clone_from(&snapshot.trace);
        Ok(())
    }

    /// Turns the per-slot trace off (search copies do not need it).
    pub(crate) fn stop_recording(&mut self) {
        self.config.record_trace = false;
        self.trace.clear();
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
        let tally: Vec<DeviceBits> = devices
            .iter()
            .zip(&self.fetched)
            .zip(&self.completed_at)
            .map(|((d, &u), c)| DeviceBits {
                required_bits: d.data_bits,
                received_bits: u,
                served: c.is_some(),
            })
            .collect();
        let energy_j = self.meter.energy_j();
        let energy_efficiency_bits_per_kj = self
            .config
            .delivered_bits
            .count(&tally)
            .and_then(|bits| energy_efficiency_bits_per_kj(bits, energy_j))
            .unwrap_or(0.0);
        EpisodeMetrics {
            slots: self.slot,
            devices: devices.len() as u32,
            served,
            served_share: f64::from(served) / devices.len().max(1) as f64,
            bits_received,
            bits_served,
            energy_j,
            distance_m: self.meter.distance_m(),
            energy_efficiency_bits_per_kj,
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

    /// Chooses the phases for the senders' coefficients (already in the scratch
    /// buffers) and writes their rates `log2(1 + Γ_k)`; returns the objective.
    fn solve_phases(&mut self) -> Result<f64, EnvError> {
        let k = self.senders.len();
        let m = if self.config.phases == PhaseMethod::NoRis {
            0
        } else {
            self.indices.len()
        };
        for (d, &g) in self.direct[..k].iter_mut().zip(&self.gains[..k]) {
            *d = Complex64::new(g, 0.0);
        }
        let problem = ProblemRef::new(
            &self.direct[..k],
            &self.cascaded[..k * m],
            &self.snr_scale[..k],
        )?;
        let indices = &mut self.indices[..m];
        let rates = &mut self.rates[..k];
        if m > 0 {
            // NoRis never gets here (m = 0); multi-device ExactSingleUser uses BCD.
            let solver: &mut dyn Solver = match (self.config.phases, k) {
                (PhaseMethod::ExactSingleUser, 1) => &mut self.exact,
                (PhaseMethod::QuantisedAlignment, _) => &mut self.align,
                (PhaseMethod::Random, _) => &mut self.random,
                _ => &mut self.bcd,
            };
            // BCD hands over the rates from its final sums (no second pass).
            solver.solve_with_rates(&problem, &self.codebook, indices, rates)?;
        } else {
            problem.rates_into(&self.codebook, indices, rates)?;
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
        obs[0] = (self.position.x / x_max) as f32;
        obs[1] = (self.position.y / y_max) as f32;
        let blocks = &mut obs[2..2 + 6 * count];
        for (i, (d, &u)) in devices.iter().zip(&self.fetched).enumerate() {
            blocks[i] = (d.position.x / x_max) as f32;
            blocks[count + i] = (d.position.y / y_max) as f32;
            blocks[2 * count + i] = ((f64::from(d.window_start) - n) / horizon) as f32;
            blocks[3 * count + i] = ((f64::from(d.deadline) - n) / horizon) as f32;
            blocks[4 * count + i] = (u.min(d.data_bits) / z_max) as f32;
            blocks[5 * count + i] = ((d.data_bits - u).max(0.0) / z_max) as f32;
        }
        obs[2 + 6 * count] = (n / horizon) as f32;
    }
}

/// The episode state of a [`RisUavEnv`] ([`RisUavEnv::snapshot`]), to be put
/// back with [`RisUavEnv::restore`].
#[derive(Debug, Clone)]
pub struct EnvSnapshot {
    scenario_seed: Option<u64>,
    devices: usize,
    slot: u32,
    position: Point3,
    fetched: Vec<f64>,
    completed_at: Vec<Option<u32>>,
    meter: EnergyMeter<Propulsion>,
    total_reward: f64,
    running: bool,
    los_rng: ChaCha8Rng,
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
            && self.position == other.position
            && self.fetched == other.fetched
            && self.completed_at == other.completed_at
            && self.meter == other.meter
            && self.total_reward == other.total_reward
            && self.running == other.running
            && self.los_rng == other.los_rng
            && self.phase_rng == other.phase_rng
    }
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

impl Environment for RisUavEnv {
    type Action = UavAction;
    type Info = SlotInfo;

    fn observation_len(&self) -> usize {
        6 * self.scenario.devices.len() + 3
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
        if let ScenarioSource::Generate(config) = &self.source {
            self.scenario = Scenario::generate(config, seed)?;
            self.z_max = largest_data_size(&self.scenario);
            self.cache = DeviceRisChannels::new(
                &self.channel,
                self.scenario.ris_position(),
                &self.scenario.device_positions(),
                self.indices.len(),
            )?;
        }
        self.los_rng = ChaCha8Rng::seed_from_u64(seed ^ LOS_STREAM);
        *self.random.rng_mut() = ChaCha8Rng::seed_from_u64(seed ^ PHASE_STREAM);
        self.slot = 0;
        self.position = self.scenario.uav_start();
        self.fetched.fill(0.0);
        self.completed_at.fill(None);
        self.meter.reset();
        self.total_reward = 0.0;
        self.running = true;
        self.trace.clear();
        self.write_observation(observation);
        Ok(())
    }

    fn step(
        &mut self,
        action: &UavAction,
        observation: &mut [f32],
    ) -> Result<Transition<SlotInfo>, EnvError> {
        check_len("observation", observation.len(), self.observation_len())?;
        if !self.running {
            return Err(EnvError::EpisodeOver);
        }
        self.check_schedule(&action.schedule)?;
        let n = self.slot + 1;

        // The move (Algorithm 1: a move out of the area keeps the UAV in place).
        let target = self.target_of(action.movement);
        let blocked_move = target.is_none() && action.movement != crate::Move::Hover;
        match target {
            Some(p) if action.movement != crate::Move::Hover => {
                self.position = p;
                self.meter.add_speed_at(self.move_speed);
            }
            _ => {
                self.meter.add_hover();
            }
        }

        // Who can send.
        self.senders.clear();
        for &i in &action.schedule {
            if self.can_send(i, n) {
                self.senders.push(i);
            }
        }
        let k = self.senders.len();
        let wasted_channels = (action.schedule.len() - k) as u32;
        let mut phase_objective = 0.0;
        if k > 0 {
            if self.config.phases == PhaseMethod::NoRis {
                // Only the direct gains: the cascade would be thrown away. Same
                // code and the same draws (one per sender, in order) as the batch.
                for (g, &i) in self.gains[..k].iter_mut().zip(&self.senders) {
                    let device = self.scenario.devices[i].position;
                    *g = self
                        .channel
                        .direct_gain(self.position, device, &mut self.los_rng)?;
                }
            } else {
                let m = self.indices.len();
                self.batch.fill(
                    &self.cache,
                    self.position,
                    &self.senders,
                    &mut self.los_rng,
                    &mut self.gains[..k],
                    &mut self.cascaded[..k * m],
                )?;
            }
            phase_objective = self.solve_phases()?;
        }

        // Bits, completions, reward.
        let bits_scale = self.channel.bandwidth_slot_product();
        let mut served_now = 0;
        let mut bits = 0.0;
        let mut progress = 0.0;
        let mut completed = Vec::new();
        for (slot_k, &i) in self.senders.iter().enumerate() {
            let l = bits_scale * self.rates[slot_k];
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
        let reward = f64::from(served_now) + self.config.shaping.progress_weight * progress;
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
        };
        if self.config.record_trace {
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
            self.trace.push(SlotRecord {
                slot: n,
                position: [self.position.x, self.position.y],
                movement: action.movement,
                schedule: action.schedule.clone(),
                sent,
                completed,
                info,
            });
        }
        Ok(Transition {
            reward,
            terminated,
            truncated: false,
            info,
        })
    }

    /// Six features per device, in the observation's blocks (x, y, window start,
    /// deadline, fetched, remaining); global: the UAV position and the slot.
    fn item_layout(&self) -> Option<ItemLayout> {
        let count = self.scenario.devices.len();
        Some(ItemLayout {
            items: count,
            feature_offsets: (0..6).map(|f| 2 + f * count).collect(),
            item_stride: 1,
            global: vec![0, 1, 2 + 6 * count],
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
}

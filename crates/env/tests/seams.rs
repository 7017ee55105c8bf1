//! The world's seams: channel model, objective, phase solver and the state
//! policies read, with the built-ins checked by hand and against each other,
//! and a user's bad answers caught where they enter.

use num_complex::Complex64;
use ris_uav_channel::Point3;
use ris_uav_env::{
    AoiPenalty, ChannelKind, ChannelModel, EnvConfig, EnvError, EpisodeMetrics, LinkRequest, Move,
    Objective, ObjectiveKind, PaperChannel, RateCase, RateScratch, RisUavEnv, SlotDraws,
    SlotEvents, SlotInfo, UavAction, WorldView, run_episode,
};
use ris_uav_phase::{Bcd, Codebook, PhaseError, ProblemRef, SolveStats, Solver};
use ris_uav_plan::{GreedyDeadline, Stationary, upper_bound};
use ris_uav_rl::{Environment, RlError, Transition};
use ris_uav_scenario::{Device, Scenario, ScenarioConfig};

/// The two-device world of the MDP's hand-worked test: devices right below
/// the UAV, no RIS, about 9.3 bits per slot each; device 0 awake in (0, 10]
/// with 50 bits completes in slot 6, device 1 awake in (20, 30] with 20 bits
/// in slot 23 when scheduled.
fn two_devices(env_config: EnvConfig) -> RisUavEnv {
    let mut config = ScenarioConfig::paper();
    config.devices.count = 2;
    config.ris.elements = 0;
    config.time.horizon_slots = 30;
    let below = Point3::new(150.0, 150.0, 1.0);
    let devices = vec![
        Device {
            position: below,
            window_start: 0,
            deadline: 10,
            data_bits: 50.0,
        },
        Device {
            position: below,
            window_start: 20,
            deadline: 30,
            data_bits: 20.0,
        },
    ];
    let scenario = Scenario::from_devices(&config, devices).unwrap();
    RisUavEnv::with_scenario(scenario, env_config).unwrap()
}

fn hover_episode(env: &mut RisUavEnv, schedule: &[usize]) -> Vec<f64> {
    let mut obs = vec![0.0; env.observation_len()];
    env.reset(7, &mut obs).unwrap();
    let action = UavAction::new(Move::Hover, schedule.to_vec());
    let mut rewards = Vec::new();
    while env.is_running() {
        rewards.push(env.step(&action, &mut obs).unwrap().reward);
    }
    rewards
}

/// By hand: device 0 completes in slot 6 of its window (0, 10], so
/// `A_0 = 6 − 0 = 6`; device 1 completes in slot 23 of (20, 30], `A_1 = 3`.
/// Mean 4.5, peak 6; each slot costs `1/2` per waiting device.
#[test]
fn aoi_of_a_hand_worked_two_device_episode() {
    let aoi = EnvConfig {
        objective: ObjectiveKind::Aoi,
        ..EnvConfig::default()
    };
    let mut env = two_devices(aoi);
    let rewards = hover_episode(&mut env, &[0, 1]);
    assert_eq!(env.completed_at(), [Some(6), Some(23)]);
    for (slot, &r) in (1..).zip(&rewards) {
        let waiting = u32::from(slot <= 6) + u32::from((21..=23).contains(&slot));
        assert_eq!(r, -f64::from(waiting) / 2.0, "slot {slot}");
    }
    let m = env.metrics();
    assert_eq!((m.mean_aoi_slots, m.peak_aoi_slots), (4.5, 6));
    assert_eq!(m.total_reward, -4.5);
    assert_eq!(env.objective().summary(&m), 4.5);

    // Device 1 never scheduled: it waits all of (20, 30] and expires with the
    // miss penalty, by default its window length: A_1 = 10 + 10 = 20.
    let rewards = hover_episode(&mut env, &[0]);
    let m = env.metrics();
    assert_eq!((m.mean_aoi_slots, m.peak_aoi_slots), (13.0, 20));
    assert_eq!(rewards[29], -(1.0 + 10.0) / 2.0, "slot 30: waiting plus P");
    assert_eq!(rewards.iter().sum::<f64>(), -13.0);

    // A fixed penalty of 5 slots: A_1 = 15.
    let mut env = two_devices(EnvConfig {
        aoi_penalty: AoiPenalty::Slots(5),
        ..aoi
    });
    hover_episode(&mut env, &[0]);
    let m = env.metrics();
    assert_eq!((m.mean_aoi_slots, m.peak_aoi_slots), (10.5, 15));
    assert_eq!(m.total_reward, -10.5);
}

/// The served objective is the paper's reward: the same episode under the
/// default config reports the same AoI (it is a metric for every objective).
#[test]
fn aoi_is_reported_whatever_the_objective() {
    let mut env = two_devices(EnvConfig::default());
    let rewards = hover_episode(&mut env, &[0, 1]);
    assert_eq!(rewards.iter().sum::<f64>(), 2.0);
    let m = env.metrics();
    assert_eq!((m.served, m.mean_aoi_slots, m.peak_aoi_slots), (2, 4.5, 6));
}

fn paper(devices: u32, elements: u32) -> ScenarioConfig {
    let mut config = ScenarioConfig::preset("paper").unwrap();
    config.devices.count = devices;
    config.ris.elements = elements;
    config
}

/// On the paper's world, an episode's AoI rewards sum to minus its mean AoI,
/// and the energy-efficiency rewards to its final bits per kJ.
#[test]
fn summed_rewards_equal_the_episode_objective() {
    for (kind, value) in [
        (
            ObjectiveKind::Aoi,
            (|m: &EpisodeMetrics| -m.mean_aoi_slots) as fn(&EpisodeMetrics) -> f64,
        ),
        (ObjectiveKind::EnergyEfficiency, |m| {
            m.energy_efficiency_bits_per_kj
        }),
    ] {
        let config = EnvConfig {
            objective: kind,
            ..EnvConfig::default()
        };
        let mut env = RisUavEnv::new(paper(30, 16), config).unwrap();
        for seed in 0..5 {
            let m = run_episode(&mut env, &mut GreedyDeadline::new(), seed).unwrap();
            let want = value(&m);
            assert!(
                (m.total_reward - want).abs() <= 1e-9 * want.abs().max(1.0),
                "{kind:?} seed {seed}: {} vs {want}",
                m.total_reward
            );
        }
    }
}

/// GreedyDeadline flies to the devices about to expire, so their data is
/// fresher than a UAV waiting at the centre gets it.
#[test]
fn greedy_deadline_gives_fresher_data_than_stationary() {
    let config = EnvConfig {
        objective: ObjectiveKind::Aoi,
        ..EnvConfig::default()
    };
    let mut env = RisUavEnv::new(ScenarioConfig::preset("paper").unwrap(), config).unwrap();
    let (mut greedy, mut stationary) = (0.0, 0.0);
    for seed in 0..10 {
        greedy += run_episode(&mut env, &mut GreedyDeadline::new(), seed)
            .unwrap()
            .mean_aoi_slots;
        stationary += run_episode(&mut env, &mut Stationary::new(), seed)
            .unwrap()
            .mean_aoi_slots;
    }
    assert!(greedy < stationary, "{greedy} vs {stationary}");
}

fn served_mean(channel: ChannelKind, k_db: f64, seeds: u64) -> f64 {
    let mut config = ScenarioConfig::preset("paper").unwrap();
    config.channel.rician_k_db = k_db;
    let env_config = EnvConfig {
        channel,
        ..EnvConfig::default()
    };
    let mut env = RisUavEnv::new(config, env_config).unwrap();
    let mut greedy = GreedyDeadline::new();
    let total: u32 = (0..seeds)
        .map(|s| run_episode(&mut env, &mut greedy, s).unwrap().served)
        .sum();
    f64::from(total) / seeds as f64
}

/// With a strong LoS part (K = 40 dB) the scattered part is 1 % of the
/// amplitude, and Rician fading serves what the paper's model serves.
#[test]
fn rician_at_high_k_serves_like_the_paper_model() {
    let paper = served_mean(ChannelKind::Paper, 40.0, 100);
    let rician = served_mean(ChannelKind::Rician, 40.0, 100);
    assert!(
        (rician / paper - 1.0).abs() <= 0.01,
        "{rician} vs {paper} devices"
    );
}

/// At K = 0 dB the scattered part carries half the power: the coefficients
/// change from slot to slot and differ from the paper's LoS-only ones.
#[test]
fn rician_at_low_k_draws_new_coefficients_each_slot() {
    let mut config = paper(10, 8);
    config.channel.rician_k_db = 0.0;
    let scenario = Scenario::generate(&config, 3).unwrap();
    let mut rician = ris_uav_env::RicianChannel::new();
    let mut los = PaperChannel::new();
    rician.prepare(&scenario).unwrap();
    los.prepare(&scenario).unwrap();
    let request = LinkRequest {
        uav: Point3::new(100.0, 100.0, 50.0),
        devices: &[0, 4],
        ris: true,
    };
    let mut rng = [0u64, 1].map(rand::SeedableRng::seed_from_u64);
    let fill = |model: &mut dyn ChannelModel, rng: &mut [rand_chacha::ChaCha8Rng; 2]| {
        let (mut direct, mut cascaded) = ([Complex64::default(); 2], [Complex64::default(); 16]);
        let [los_rng, fading] = rng;
        model
            .fill(
                &request,
                SlotDraws {
                    los: los_rng,
                    fading,
                },
                &mut direct,
                &mut cascaded,
            )
            .unwrap();
        (direct, cascaded)
    };
    let (d1, a1) = fill(&mut rician, &mut rng);
    let (d2, a2) = fill(&mut rician, &mut rng);
    let (d0, a0) = fill(&mut los, &mut rng);
    assert_eq!(d1, d0, "the direct link is the paper's");
    assert_eq!(d2, d0);
    assert_ne!(a1, a2);
    assert_ne!(a1, a0);
}

/// The Rician world replays from its seed and from a snapshot: the fading
/// stream is part of the episode state.
#[test]
fn rician_episodes_replay_from_seed_and_snapshot() {
    let mut config = paper(20, 16);
    config.channel.rician_k_db = 3.0;
    let env_config = EnvConfig {
        channel: ChannelKind::Rician,
        ..EnvConfig::default()
    };
    let mut env = RisUavEnv::new(config, env_config).unwrap();
    let mut obs = vec![0.0; env.observation_len()];
    let action = UavAction::new(Move::Right, vec![0, 1, 2, 3, 4, 5]);
    let play = |env: &mut RisUavEnv, obs: &mut Vec<f32>, slots: usize| -> Vec<SlotInfo> {
        (0..slots)
            .map(|_| {
                let schedule: Vec<usize> = (0..20)
                    .filter(|&i| env.can_send(i, env.slot() + 1))
                    .take(3)
                    .collect();
                env.step(&UavAction::new(action.movement, schedule), obs)
                    .unwrap()
                    .info
            })
            .collect()
    };
    env.reset(11, &mut obs).unwrap();
    let first = play(&mut env, &mut obs, 40);
    env.reset(11, &mut obs).unwrap();
    let again = play(&mut env, &mut obs, 20);
    let snapshot = env.snapshot();
    let rest = play(&mut env, &mut obs, 20);
    assert_eq!(first[..20], again[..]);
    assert_eq!(first[20..], rest[..]);
    env.restore(&snapshot).unwrap();
    assert_eq!(play(&mut env, &mut obs, 20), rest);
}

/// A model of one's own that hands out the paper's coefficients plays the
/// paper's episode bit for bit, and the baselines rank with it.
#[derive(Debug, Clone, Default)]
struct Delegating(PaperChannel);

impl ChannelModel for Delegating {
    fn name(&self) -> &str {
        "delegating"
    }
    fn prepare(&mut self, scenario: &Scenario) -> Result<(), EnvError> {
        self.0.prepare(scenario)
    }
    fn fill(
        &mut self,
        request: &LinkRequest<'_>,
        draws: SlotDraws<'_>,
        direct: &mut [Complex64],
        cascaded: &mut [Complex64],
    ) -> Result<(), EnvError> {
        self.0.fill(request, draws, direct, cascaded)
    }
    fn best_case_bits(
        &self,
        request: &LinkRequest<'_>,
        case: RateCase,
        scratch: &mut RateScratch,
        bits: &mut [f64],
    ) -> Result<(), EnvError> {
        self.0.best_case_bits(request, case, scratch, bits)
    }
}

#[test]
fn a_users_seams_that_delegate_play_the_paper_bit_for_bit() {
    let config = paper(30, 32);
    let reference = || RisUavEnv::new(config.clone(), EnvConfig::default()).unwrap();
    let mut env = reference()
        .with_channel_model(Box::new(Delegating::default()))
        .unwrap()
        .with_solver(Box::new(Bcd::default()))
        .unwrap()
        .with_objective(Box::new(ris_uav_env::Served))
        .unwrap();
    let mut plain = reference();
    for seed in 0..5 {
        let mut greedy = GreedyDeadline::new();
        let a = run_episode(&mut env, &mut greedy, seed).unwrap();
        let b = run_episode(&mut plain, &mut greedy, seed).unwrap();
        assert_eq!(a, b, "seed {seed}");
        assert_eq!(upper_bound(&env).unwrap(), upper_bound(&plain).unwrap());
    }
    assert_eq!(env.channel_model().name(), "delegating");
}

/// A model that writes a NaN, or forgets to write, is a typed error naming
/// the seam and the slot, and the episode ends there.
#[derive(Debug, Clone)]
struct Broken {
    inner: PaperChannel,
    /// Slot from which it misbehaves, and how.
    from_call: u32,
    calls: u32,
    skip_writing: bool,
}

impl ChannelModel for Broken {
    fn name(&self) -> &str {
        "broken"
    }
    fn prepare(&mut self, scenario: &Scenario) -> Result<(), EnvError> {
        self.calls = 0;
        self.inner.prepare(scenario)
    }
    fn fill(
        &mut self,
        request: &LinkRequest<'_>,
        draws: SlotDraws<'_>,
        direct: &mut [Complex64],
        cascaded: &mut [Complex64],
    ) -> Result<(), EnvError> {
        self.calls += 1;
        if self.calls < self.from_call {
            return self.inner.fill(request, draws, direct, cascaded);
        }
        if !self.skip_writing {
            self.inner.fill(request, draws, direct, cascaded)?;
            cascaded[3] = Complex64::new(f64::NAN, 0.0);
        } else {
            direct.fill(Complex64::new(1e-7, 0.0));
        }
        Ok(())
    }
    fn best_case_bits(
        &self,
        request: &LinkRequest<'_>,
        case: RateCase,
        scratch: &mut RateScratch,
        bits: &mut [f64],
    ) -> Result<(), EnvError> {
        self.inner.best_case_bits(request, case, scratch, bits)
    }
}

fn first_error(env: &mut RisUavEnv) -> (u32, EnvError) {
    let mut obs = vec![0.0; env.observation_len()];
    env.reset(1, &mut obs).unwrap();
    loop {
        let schedule: Vec<usize> = (0..env.scenario().devices.len())
            .filter(|&i| env.can_send(i, env.slot() + 1))
            .take(3)
            .collect();
        let n = env.slot() + 1;
        match env.step(&UavAction::new(Move::Hover, schedule), &mut obs) {
            Ok(Transition { .. }) => assert!(env.is_running(), "no error in the episode"),
            Err(e) => return (n, e),
        }
    }
}

#[test]
fn a_users_bad_channel_answers_are_seam_errors() {
    for skip_writing in [false, true] {
        let broken = Broken {
            inner: PaperChannel::new(),
            from_call: 3,
            calls: 0,
            skip_writing,
        };
        let mut env = RisUavEnv::new(paper(20, 8), EnvConfig::default())
            .unwrap()
            .with_channel_model(Box::new(broken))
            .unwrap();
        let (n, e) = first_error(&mut env);
        match &e {
            EnvError::Seam {
                seam,
                slot,
                problem,
            } => {
                assert_eq!((*seam, *slot), ("channel model", n));
                assert!(problem.contains("cascaded coefficient"), "{problem}");
            }
            other => panic!("expected a seam error, got {other}"),
        }
        assert!(!env.is_running(), "the episode ends at a seam error");
        let mut obs = vec![0.0; env.observation_len()];
        let again = env.step(&UavAction::new(Move::Hover, vec![]), &mut obs);
        assert!(matches!(again, Err(EnvError::Rl(RlError::EpisodeOver))));
    }
}

#[derive(Debug, Clone)]
struct NanAfter(u32);

impl Objective for NanAfter {
    fn name(&self) -> &str {
        "nan-after"
    }
    fn reward(&self, events: &SlotEvents<'_>) -> f64 {
        if events.slot() >= self.0 {
            f64::NAN
        } else {
            events.uploads().map(|(_, bits)| bits).sum()
        }
    }
    fn summary(&self, metrics: &EpisodeMetrics) -> f64 {
        metrics.bits_received
    }
}

#[test]
fn a_users_nan_reward_is_a_seam_error() {
    let mut env = RisUavEnv::new(paper(20, 8), EnvConfig::default())
        .unwrap()
        .with_objective(Box::new(NanAfter(5)))
        .unwrap();
    let (n, e) = first_error(&mut env);
    assert_eq!(n, 5);
    assert!(
        matches!(
            e,
            EnvError::Seam {
                seam: "objective",
                slot: 5,
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(e.to_string(), "the objective failed in slot 5: reward NaN");
}

/// A solver that claims infinite rates.
#[derive(Debug, Clone)]
struct Boastful;

impl Solver for Boastful {
    fn name(&self) -> &'static str {
        "boastful"
    }
    fn solve_into(
        &mut self,
        problem: &ProblemRef<'_>,
        _codebook: &Codebook,
        indices: &mut [usize],
    ) -> Result<SolveStats, PhaseError> {
        indices.fill(0);
        let _ = problem;
        Ok(SolveStats {
            objective: f64::INFINITY,
            sweeps: 0,
            evaluations: 1,
            converged: true,
        })
    }
    fn solve_with_rates(
        &mut self,
        problem: &ProblemRef<'_>,
        codebook: &Codebook,
        indices: &mut [usize],
        rates: &mut [f64],
    ) -> Result<SolveStats, PhaseError> {
        rates.fill(f64::INFINITY);
        self.solve_into(problem, codebook, indices)
    }
}

#[test]
fn a_users_solver_with_impossible_rates_is_a_seam_error() {
    let mut env = RisUavEnv::new(paper(20, 8), EnvConfig::default())
        .unwrap()
        .with_solver(Box::new(Boastful))
        .unwrap();
    let (n, e) = first_error(&mut env);
    assert!(
        matches!(e, EnvError::Seam { seam: "phase solver", slot, .. } if slot == n),
        "{e}"
    );
}

/// A user's wrapper world: the paper's world seen through [`WorldView`],
/// with the UAV's position reported as the wrapper wants (here, unchanged).
/// The baselines and `run_episode` play it like the world itself.
struct Wrapper {
    inner: RisUavEnv,
    steps: u32,
}

impl WorldView for Wrapper {
    fn scenario(&self) -> &Scenario {
        self.inner.scenario()
    }
    fn slot(&self) -> u32 {
        self.inner.slot()
    }
    fn position(&self) -> Point3 {
        self.inner.position()
    }
    fn fetched(&self) -> &[f64] {
        self.inner.fetched()
    }
    fn completed_at(&self) -> &[Option<u32>] {
        self.inner.completed_at()
    }
    fn is_running(&self) -> bool {
        self.inner.is_running()
    }
    fn metrics(&self) -> EpisodeMetrics {
        self.inner.metrics()
    }
    fn uses_ris(&self) -> bool {
        self.inner.uses_ris()
    }
    fn best_case_bits(
        &self,
        at: Point3,
        devices: &[usize],
        case: RateCase,
        scratch: &mut RateScratch,
        bits: &mut [f64],
    ) -> Result<(), EnvError> {
        self.inner.best_case_bits(at, devices, case, scratch, bits)
    }
}

impl Environment for Wrapper {
    type Error = EnvError;
    type Action = UavAction;
    type Info = SlotInfo;
    fn observation_len(&self) -> usize {
        self.inner.observation_len()
    }
    fn action_space(&self) -> ris_uav_rl::ActionSpace {
        self.inner.action_space()
    }
    fn reset(&mut self, seed: u64, observation: &mut [f32]) -> Result<(), EnvError> {
        self.steps = 0;
        self.inner.reset(seed, observation)
    }
    fn step(
        &mut self,
        action: &UavAction,
        observation: &mut [f32],
    ) -> Result<Transition<SlotInfo>, EnvError> {
        self.steps += 1;
        self.inner.step(action, observation)
    }
}

#[test]
fn baselines_play_a_users_wrapper_like_the_world_itself() {
    let config = paper(30, 16);
    let mut plain = RisUavEnv::new(config.clone(), EnvConfig::default()).unwrap();
    let mut wrapped = Wrapper {
        inner: RisUavEnv::new(config, EnvConfig::default()).unwrap(),
        steps: 0,
    };
    let mut greedy = GreedyDeadline::new();
    for seed in 0..3 {
        let a = run_episode(&mut wrapped, &mut greedy, seed).unwrap();
        let b = run_episode(&mut plain, &mut greedy, seed).unwrap();
        assert_eq!(a, b);
        assert_eq!(wrapped.steps, 100);
        assert_eq!(upper_bound(&wrapped).unwrap(), upper_bound(&plain).unwrap());
    }
}

#[test]
fn built_in_names_round_trip_and_unknown_names_are_errors() {
    for k in ChannelKind::ALL {
        assert_eq!(ChannelKind::from_name(k.name()).unwrap(), k);
    }
    for k in ObjectiveKind::ALL {
        assert_eq!(ObjectiveKind::from_name(k.name()).unwrap(), k);
    }
    let e = ObjectiveKind::from_name("fame").unwrap_err();
    assert_eq!(
        e.to_string(),
        "`objective` = fame: expected served, aoi or energy-efficiency"
    );
    assert!(ChannelKind::from_name("rayleigh").is_err());
}

/// A model whose best-case rates are NaN: the policy asking for them gets a
/// seam error, not a silently wrong ranking.
#[derive(Debug, Clone, Default)]
struct NanRates(PaperChannel);

impl ChannelModel for NanRates {
    fn name(&self) -> &str {
        "nan-rates"
    }
    fn prepare(&mut self, scenario: &Scenario) -> Result<(), EnvError> {
        self.0.prepare(scenario)
    }
    fn fill(
        &mut self,
        request: &LinkRequest<'_>,
        draws: SlotDraws<'_>,
        direct: &mut [Complex64],
        cascaded: &mut [Complex64],
    ) -> Result<(), EnvError> {
        self.0.fill(request, draws, direct, cascaded)
    }
    fn best_case_bits(
        &self,
        _request: &LinkRequest<'_>,
        _case: RateCase,
        _scratch: &mut RateScratch,
        bits: &mut [f64],
    ) -> Result<(), EnvError> {
        bits.fill(f64::NAN);
        Ok(())
    }
}

#[test]
fn a_users_nan_best_case_rates_are_a_seam_error() {
    let mut env = RisUavEnv::new(paper(10, 8), EnvConfig::default())
        .unwrap()
        .with_channel_model(Box::new(NanRates::default()))
        .unwrap();
    let e = run_episode(&mut env, &mut GreedyDeadline::new(), 0).unwrap_err();
    assert!(
        matches!(&e, EnvError::Seam { seam: "channel model", problem, .. } if problem.contains("best-case rate")),
        "{e}"
    );
    assert!(upper_bound(&env).is_err());
}

/// A solver that picks a level outside the codebook and leaves the rates to
/// the phase crate: its refusal is the seam's error, naming the slot.
#[derive(Debug, Clone)]
struct OffTheCodebook;

impl Solver for OffTheCodebook {
    fn name(&self) -> &'static str {
        "off-the-codebook"
    }
    fn solve_into(
        &mut self,
        _problem: &ProblemRef<'_>,
        codebook: &Codebook,
        indices: &mut [usize],
    ) -> Result<SolveStats, PhaseError> {
        indices.fill(codebook.levels());
        Ok(SolveStats {
            objective: 0.0,
            sweeps: 0,
            evaluations: 0,
            converged: true,
        })
    }
}

#[test]
fn a_users_solver_off_the_codebook_is_a_seam_error() {
    let mut env = RisUavEnv::new(paper(20, 8), EnvConfig::default())
        .unwrap()
        .with_solver(Box::new(OffTheCodebook))
        .unwrap();
    let (n, e) = first_error(&mut env);
    assert!(
        matches!(&e, EnvError::Seam { seam: "phase solver", slot, .. } if *slot == n),
        "{e}"
    );
}

/// A model that cannot prepare the next scenario: the reset fails and the
/// old episode cannot be stepped on the new world.
#[derive(Debug, Clone, Default)]
struct PreparesOnce(PaperChannel, u32);

impl ChannelModel for PreparesOnce {
    fn name(&self) -> &str {
        "prepares-once"
    }
    fn prepare(&mut self, scenario: &Scenario) -> Result<(), EnvError> {
        self.1 += 1;
        if self.1 > 1 {
            return Err(EnvError::user(std::io::Error::other(
                "no table for this world",
            )));
        }
        self.0.prepare(scenario)
    }
    fn fill(
        &mut self,
        request: &LinkRequest<'_>,
        draws: SlotDraws<'_>,
        direct: &mut [Complex64],
        cascaded: &mut [Complex64],
    ) -> Result<(), EnvError> {
        self.0.fill(request, draws, direct, cascaded)
    }
    fn best_case_bits(
        &self,
        request: &LinkRequest<'_>,
        case: RateCase,
        scratch: &mut RateScratch,
        bits: &mut [f64],
    ) -> Result<(), EnvError> {
        self.0.best_case_bits(request, case, scratch, bits)
    }
}

#[test]
fn a_failed_reset_leaves_no_episode_to_step() {
    let mut env = RisUavEnv::new(paper(10, 8), EnvConfig::default())
        .unwrap()
        .with_channel_model(Box::new(PreparesOnce::default()))
        .unwrap();
    let mut obs = vec![0.0; env.observation_len()];
    let e = env.reset(3, &mut obs).unwrap_err();
    assert_eq!(e.to_string(), "no table for this world");
    assert!(std::error::Error::source(&e).is_some());
    assert!(!env.is_running());
    let step = env.step(&UavAction::new(Move::Hover, vec![]), &mut obs);
    assert!(matches!(step, Err(EnvError::Rl(RlError::EpisodeOver))));
}

#[test]
fn the_built_in_models_refuse_bad_requests() {
    let scenario = Scenario::generate(&paper(4, 8), 0).unwrap();
    let mut model = PaperChannel::new();
    model.prepare(&scenario).unwrap();
    let mut rng = [0u64, 1].map(rand::SeedableRng::seed_from_u64);
    let [los, fading] = &mut rng;
    let mut fill = |devices: &[usize], direct: usize, cascaded: usize| {
        let request = LinkRequest {
            uav: Point3::new(10.0, 10.0, 50.0),
            devices,
            ris: true,
        };
        model.fill(
            &request,
            SlotDraws { los, fading },
            &mut vec![Complex64::default(); direct],
            &mut vec![Complex64::default(); cascaded],
        )
    };
    assert!(fill(&[1, 2], 2, 16).is_ok());
    assert!(matches!(
        fill(&[9], 1, 8),
        Err(EnvError::UnknownDevice {
            index: 9,
            devices: 4
        })
    ));
    assert!(matches!(
        fill(&[0], 2, 8),
        Err(EnvError::Rl(RlError::BufferLength {
            name: "direct",
            expected: 1,
            got: 2
        }))
    ));
    assert!(matches!(
        fill(&[0], 1, 7),
        Err(EnvError::Rl(RlError::BufferLength {
            name: "cascaded",
            expected: 8,
            got: 7
        }))
    ));
    let mut scratch = RateScratch::default();
    let request = LinkRequest {
        uav: Point3::new(10.0, 10.0, 50.0),
        devices: &[0, 1],
        ris: true,
    };
    let short = model.best_case_bits(&request, RateCase::Planning, &mut scratch, &mut [0.0]);
    assert!(matches!(
        short,
        Err(EnvError::Rl(RlError::BufferLength {
            name: "bits",
            expected: 2,
            got: 1
        }))
    ));
}

#[test]
fn an_aoi_penalty_past_the_longest_horizon_is_refused() {
    let config = EnvConfig {
        aoi_penalty: AoiPenalty::Slots(ris_uav_env::MAX_AOI_PENALTY_SLOTS + 1),
        ..EnvConfig::default()
    };
    let e = RisUavEnv::new(paper(4, 8), config).unwrap_err();
    assert!(
        matches!(
            &e,
            EnvError::InvalidConfig {
                field: "aoi_penalty.slots",
                ..
            }
        ),
        "{e}"
    );
    let at_limit = EnvConfig {
        aoi_penalty: AoiPenalty::Slots(ris_uav_env::MAX_AOI_PENALTY_SLOTS),
        ..EnvConfig::default()
    };
    assert!(RisUavEnv::new(paper(4, 8), at_limit).is_ok());
}

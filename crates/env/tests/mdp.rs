//! The MDP's behaviour: a hand-worked scenario, invariants, determinism, phases.

use proptest::prelude::*;
use ris_uav_channel::Point3;
use ris_uav_energy::{PropulsionModel, trajectory_energy};
use ris_uav_env::{EnvConfig, EnvError, Move, PhaseMethod, RisUavEnv, UavAction};
use ris_uav_rl::{EnvStep, Environment, RlError, VecEnv};
use ris_uav_scenario::{Device, Scenario, ScenarioConfig};

fn obs_for(env: &RisUavEnv) -> Vec<f32> {
    vec![0.0; env.observation_len()]
}

/// Two devices right below the UAV's start, no RIS, hovering all episode.
///
/// By hand (eqs. 1-3, 8, 10 with the paper preset's channel): the elevation is
/// 90°, so `P_LoS = 1 / (1 + η1 exp(−η2 (90 − η1)))`; the distance is
/// `z_U = 50 m` (the literal `z_U` of eqs. 1-2), the expected gain is
/// `h = P_LoS D^-β1 + (1 − P_LoS) β2 D^-β1`, `Γ = P h² / σ²` and
/// `l = log2(1 + Γ)` bits per slot (`B τ = 1`), about 9.3. Device 0, awake in
/// (0, 10] with 50 bits, completes in slot `⌈50 / l⌉ = 6`; device 1, awake in
/// (20, 30] with 20 bits, completes in slot `20 + ⌈20 / l⌉ = 23`. Scheduling a
/// device outside its window or after completion gives it nothing.
#[test]
fn hand_worked_two_devices() {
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
    let mut env = RisUavEnv::with_scenario(scenario, EnvConfig::default()).unwrap();

    let ch = &config.channel;
    let p_los = 1.0 / (1.0 + ch.eta_1 * (-ch.eta_2 * (90.0 - ch.eta_1)).exp());
    let d_pow = 50f64.powf(-ch.beta_1);
    let h = p_los * d_pow + (1.0 - p_los) * ch.beta_2 * d_pow;
    let snr = 10f64.powf((ch.tx_power_dbm - ch.noise_dbm) / 10.0) * h * h;
    let l = (1.0 + snr).log2();
    assert!((9.0..9.6).contains(&l), "{l}");
    let done0 = (50.0 / l).ceil() as u32;
    let done1 = 20 + (20.0 / l).ceil() as u32;
    assert_eq!((done0, done1), (6, 23));

    let mut obs = obs_for(&env);
    env.reset(7, &mut obs).unwrap();
    let action = UavAction::new(Move::Hover, vec![0, 1]);
    let mut rewards = Vec::new();
    while env.is_running() {
        let t = env.step(&action, &mut obs).unwrap();
        rewards.push(t.reward);
        let n = t.info.slot;
        // Device 0 sends in slots 1..=6, device 1 in 21..=23; the rest is waste.
        let senders = u32::from(n <= done0) + u32::from((21..=done1).contains(&n));
        assert_eq!(t.info.wasted_channels, 2 - senders, "slot {n}");
        assert!(
            (t.info.bits - f64::from(senders) * l).abs() < 1e-9 * l,
            "slot {n}"
        );
    }
    assert_eq!(env.completed_at(), [Some(done0), Some(done1)]);
    assert_eq!(rewards[done0 as usize - 1], 1.0);
    assert_eq!(rewards[done1 as usize - 1], 1.0);
    assert_eq!(rewards.iter().sum::<f64>(), 2.0);
    let m = env.metrics();
    assert_eq!((m.served, m.slots, m.bits_served), (2, 30, 70.0));
    assert!((env.fetched()[0] - f64::from(done0) * l).abs() < 1e-9);
    // Hovering all episode costs 30 P(0) τ.
    let hover = env.propulsion().hover_power() * 30.0;
    assert!((m.energy_j - hover).abs() < 1e-9 * hover);
    assert!((m.energy_efficiency_bits_per_kj - 70.0 / (hover / 1000.0)).abs() < 1e-9);
}

#[test]
fn observe_repeats_the_last_observation() {
    let mut env = RisUavEnv::new(small_config(), EnvConfig::default()).unwrap();
    let (mut obs, mut again) = (obs_for(&env), obs_for(&env));
    env.reset(2, &mut obs).unwrap();
    env.observe(&mut again).unwrap();
    assert_eq!(obs, again);
    env.step(&UavAction::new(Move::Right, vec![0]), &mut obs)
        .unwrap();
    env.observe(&mut again).unwrap();
    assert_eq!(obs, again);
    // Layout: UAV position first, the slot fraction last.
    assert_eq!(obs[0], (160.0 / 300.0) as f32);
    assert_eq!(*obs.last().unwrap(), 1.0 / 40.0);
    assert!(env.observe(&mut [0.0; 2]).is_err());
    // The item layout finds device 3's features in the flat observation.
    let layout = env.item_layout().unwrap();
    let d = env.scenario().devices[3];
    let feature = |f: usize| obs[layout.feature_offsets[f] + 3 * layout.item_stride];
    assert_eq!(feature(0), (d.position.x / 300.0) as f32);
    assert_eq!(feature(3), ((f64::from(d.deadline) - 1.0) / 40.0) as f32);
    assert_eq!(layout.global, [0, 1, 6 * 12 + 2]);
}

#[test]
fn bad_actions_are_errors_and_change_nothing() {
    let mut env = RisUavEnv::new(ScenarioConfig::paper(), EnvConfig::default()).unwrap();
    let mut obs = obs_for(&env);
    assert!(matches!(
        env.step(&UavAction::new(Move::Hover, vec![]), &mut obs),
        Err(EnvError::Rl(RlError::EpisodeOver))
    ));
    env.reset(1, &mut obs).unwrap();
    let before = obs.clone();
    for (schedule, want) in [
        (
            vec![0, 1, 2, 3],
            "4 devices scheduled but only C = 3 channels exist",
        ),
        (
            vec![0, 50],
            "scheduled device 50 does not exist (the scenario has 50 devices)",
        ),
        (vec![4, 4], "device 4 is scheduled twice in one slot"),
    ] {
        let err = env
            .step(&UavAction::new(Move::Left, schedule), &mut obs)
            .unwrap_err();
        assert_eq!(err.to_string(), want);
    }
    assert_eq!(env.slot(), 0);
    assert_eq!(obs, before);
    let mut short = vec![0.0; 3];
    assert!(matches!(
        env.reset(1, &mut short),
        Err(EnvError::Rl(RlError::BufferLength { .. }))
    ));
}

#[test]
fn moves_out_of_the_area_keep_the_uav_in_place() {
    let mut config = ScenarioConfig::paper();
    config.uav.start_x_m = 0.0;
    config.uav.start_y_m = 300.0;
    let mut env = RisUavEnv::new(config, EnvConfig::default()).unwrap();
    let mut obs = obs_for(&env);
    env.reset(0, &mut obs).unwrap();
    let t = env
        .step(&UavAction::new(Move::Left, vec![]), &mut obs)
        .unwrap();
    assert!(t.info.blocked_move);
    let t = env
        .step(&UavAction::new(Move::Forward, vec![]), &mut obs)
        .unwrap();
    assert!(t.info.blocked_move);
    assert_eq!((env.position().x, env.position().y), (0.0, 300.0));
    let t = env
        .step(&UavAction::new(Move::Right, vec![]), &mut obs)
        .unwrap();
    assert!(!t.info.blocked_move);
    assert_eq!((env.position().x, env.position().y), (10.0, 300.0));
    // Two blocked moves cost hover power, the real one flight power.
    let m = env.metrics();
    let p = env.propulsion();
    let want = 2.0 * p.hover_power() + p.power(10.0).unwrap();
    assert!((m.energy_j - want).abs() < 1e-9 * want);
}

/// An arbitrary action: move index and up to C distinct device indices.
fn random_action(moves: u8, picks: [u8; 3], count: u8, devices: usize) -> UavAction {
    let mut schedule = Vec::new();
    for &p in picks.iter().take(usize::from(count % 4)) {
        let i = usize::from(p) % devices;
        if !schedule.contains(&i) {
            schedule.push(i);
        }
    }
    UavAction::new(Move::ALL[usize::from(moves) % 5], schedule)
}

fn small_config() -> ScenarioConfig {
    let mut c = ScenarioConfig::paper();
    c.devices.count = 12;
    c.ris.elements = 16;
    c.time.horizon_slots = 40;
    c
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn invariants_hold_for_random_play(
        seed in any::<u64>(),
        actions in proptest::collection::vec((any::<u8>(), any::<[u8; 3]>(), any::<u8>()), 40),
    ) {
        let config = small_config();
        let mut env = RisUavEnv::new(config.clone(), EnvConfig { record_trace: true, ..Default::default() }).unwrap();
        let mut obs = obs_for(&env);
        env.reset(seed, &mut obs).unwrap();
        let v = config.move_distance_m();
        let mut positions = vec![[env.position().x, env.position().y]];
        let mut total_reward = 0.0;
        let mut last_fetched = env.fetched().to_vec();
        for (mv, picks, count) in actions {
            let action = random_action(mv, picks, count, 12);
            let before = env.position();
            let t = env.step(&action, &mut obs).unwrap();
            let n = t.info.slot;
            total_reward += t.reward;
            let p = env.position();
            prop_assert!((0.0..=300.0).contains(&p.x) && (0.0..=300.0).contains(&p.y));
            prop_assert!(ris_uav_channel::horizontal_distance(before, p) <= v + 1e-9);
            positions.push([p.x, p.y]);
            let record = env.trace().last().unwrap();
            prop_assert!(record.sent.len() <= 3);
            for s in &record.sent {
                prop_assert!(env.scenario().devices[s.device].is_active(n));
                prop_assert!(s.bits >= 0.0);
            }
            for (i, (&now, &was)) in env.fetched().iter().zip(&last_fetched).enumerate() {
                prop_assert!(now >= was);
                if now > was {
                    prop_assert!(env.scenario().devices[i].is_active(n));
                    prop_assert!(record.sent.iter().any(|s| s.device == i));
                }
            }
            last_fetched = env.fetched().to_vec();
            prop_assert!(obs.iter().all(|o| (-1.0..=1.0).contains(o)));
            if t.terminated {
                break;
            }
        }
        let m = env.metrics();
        prop_assert_eq!(total_reward, f64::from(m.served));
        let energy = trajectory_energy(env.propulsion(), &positions, config.channel.slot_s).unwrap();
        prop_assert!((m.energy_j - energy).abs() <= 1e-9 * energy);
    }
}

fn play(env: &mut RisUavEnv, seed: u64) -> (Vec<f64>, Vec<[f64; 2]>, ris_uav_env::EpisodeMetrics) {
    let mut obs = obs_for(env);
    env.reset(seed, &mut obs).unwrap();
    let (mut rewards, mut path) = (Vec::new(), Vec::new());
    let mut mask = vec![false; env.scenario().devices.len()];
    let mut k = 0usize;
    while env.is_running() {
        env.action_mask(&mut mask).unwrap();
        let schedule: Vec<usize> = (0..mask.len()).filter(|&i| mask[i]).take(3).collect();
        let t = env
            .step(&UavAction::new(Move::ALL[k % 5], schedule), &mut obs)
            .unwrap();
        k += 1;
        rewards.push(t.reward);
        path.push([env.position().x, env.position().y]);
    }
    (rewards, path, env.metrics())
}

#[test]
fn same_seed_same_episode() {
    for phases in [PhaseMethod::Bcd, PhaseMethod::Random] {
        let config = EnvConfig {
            phases,
            ..Default::default()
        };
        let mut a = RisUavEnv::new(small_config(), config).unwrap();
        let mut b = RisUavEnv::new(small_config(), config).unwrap();
        assert_eq!(play(&mut a, 3), play(&mut b, 3));
        // Reusing an environment gives the same as a fresh one.
        let first = play(&mut a, 4);
        play(&mut a, 5);
        assert_eq!(play(&mut a, 4), first);
    }
}

/// Each step's observations and (reward, finished episode) of every
/// environment.
type StepLog = Vec<(Vec<f32>, Vec<(f64, Option<ris_uav_rl::EpisodeSummary>)>)>;

/// 100 steps of a 4-environment `VecEnv` seeded `seed` on `threads`
/// threads. `start` gets the new vector and resets it into the observations.
fn vec_log(
    seed: u64,
    threads: usize,
    start: impl FnOnce(&mut VecEnv<RisUavEnv>, &mut [f32]),
) -> StepLog {
    let envs = (0..4)
        .map(|_| RisUavEnv::new(small_config(), EnvConfig::default()).unwrap())
        .collect();
    let mut venv = VecEnv::new(envs, seed, threads).unwrap();
    let n = venv.len();
    let mut obs = vec![0.0; n * venv.observation_len()];
    let mut masks = vec![false; n * 12];
    let mut out = vec![EnvStep::default(); n];
    start(&mut venv, &mut obs);
    let mut log = Vec::new();
    for step in 0..100 {
        venv.action_masks(&mut masks).unwrap();
        let actions: Vec<UavAction> = masks
            .chunks(12)
            .map(|m| {
                let s = (0..12).filter(|&i| m[i]).take(3).collect();
                UavAction::new(Move::ALL[step % 5], s)
            })
            .collect();
        venv.step(&actions, &mut obs, &mut out).unwrap();
        log.push((
            obs.clone(),
            out.iter()
                .map(|o| (o.reward, o.finished))
                .collect::<Vec<_>>(),
        ));
    }
    log
}

#[test]
fn vec_env_is_independent_of_threads() {
    let run = |threads| vec_log(11, threads, |venv, obs| venv.reset(obs).unwrap());
    let one = run(1);
    assert_eq!(one, run(2));
    // Shares of unequal sizes, and more threads than environments.
    assert_eq!(one, run(3));
    assert_eq!(one, run(9));
    // 100 steps over 40-slot episodes: every environment finished twice.
    let finished: usize = one
        .iter()
        .map(|(_, o)| o.iter().filter(|x| x.1.is_some()).count())
        .sum();
    assert_eq!(finished, 8);
}

/// A vector re-seeded after playing another seed's episodes, halfway
/// through some, plays exactly what a vector built with that seed plays, on
/// one thread and on workers; a bad buffer leaves the seed as it was.
#[test]
fn a_reseeded_vec_env_plays_like_a_fresh_one() {
    for threads in [1, 2, 3] {
        let fresh = vec_log(29, threads, |venv, obs| venv.reset(obs).unwrap());
        let reseeded = vec_log(11, threads, |venv, obs| {
            venv.reset(obs).unwrap();
            let n = venv.len();
            let mut out = vec![EnvStep::default(); n];
            let actions = vec![UavAction::new(Move::Right, vec![]); n];
            for _ in 0..57 {
                venv.step(&actions, obs, &mut out).unwrap();
            }
            assert!(venv.reseed(29, &mut [0.0; 3]).is_err());
            assert_eq!(venv.seed(), 11);
            venv.reseed(29, obs).unwrap();
            assert_eq!(venv.seed(), 29);
        });
        assert_eq!(fresh, reseeded, "{threads} threads");
        // And another seed plays something else.
        assert_ne!(
            fresh,
            vec_log(11, threads, |venv, obs| venv.reset(obs).unwrap())
        );
    }
}

#[test]
fn without_ris_every_phase_method_agrees() {
    let mut config = small_config();
    config.ris.elements = 0;
    let reference = play(
        &mut RisUavEnv::new(config.clone(), EnvConfig::default()).unwrap(),
        9,
    );
    for phases in [
        PhaseMethod::ExactSingleUser,
        PhaseMethod::QuantisedAlignment,
        PhaseMethod::Random,
        PhaseMethod::NoRis,
    ] {
        let env_config = EnvConfig {
            phases,
            ..Default::default()
        };
        assert_eq!(
            play(&mut RisUavEnv::new(config.clone(), env_config).unwrap(), 9),
            reference,
            "{phases:?}"
        );
    }
    // And with the RIS on, ignoring it matches M = 0.
    let no_ris = EnvConfig {
        phases: PhaseMethod::NoRis,
        ..Default::default()
    };
    assert_eq!(
        play(&mut RisUavEnv::new(small_config(), no_ris).unwrap(), 9),
        reference
    );
}

#[test]
fn bcd_beats_random_phases_slot_by_slot() {
    // Same scenario, same trajectory and schedules: BCD's phase objective is at
    // least random phases' in every slot, and it delivers more bits overall.
    let mut config = ScenarioConfig::paper();
    config.devices.count = 12;
    let trace = |phases| {
        let env_config = EnvConfig {
            phases,
            record_trace: true,
            ..Default::default()
        };
        let mut env = RisUavEnv::new(config.clone(), env_config).unwrap();
        play(&mut env, 21);
        env.trace().to_vec()
    };
    let (bcd, random) = (trace(PhaseMethod::Bcd), trace(PhaseMethod::Random));
    let mut compared = 0;
    for (b, r) in bcd.iter().zip(&random) {
        if b.schedule == r.schedule && b.position == r.position {
            let senders: Vec<_> = b.sent.iter().map(|s| s.device).collect();
            if senders == r.sent.iter().map(|s| s.device).collect::<Vec<_>>() && !senders.is_empty()
            {
                assert!(
                    b.info.phase_objective >= r.info.phase_objective - 1e-12,
                    "slot {}",
                    b.slot
                );
                compared += 1;
            }
        }
    }
    assert!(compared > 10, "only {compared} comparable slots");
    let bits = |t: &[ris_uav_env::SlotRecord]| t.iter().map(|r| r.info.bits).sum::<f64>();
    assert!(bits(&bcd) > bits(&random));
}

#[test]
fn ignoring_the_ris_matches_no_ris_with_sampled_los_states() {
    // NoRis computes only direct gains; it must draw the LoS states exactly as
    // the full batch does, so it replays the M = 0 world slot for slot.
    let mut config = small_config();
    config.channel.direct_gain = ris_uav_channel::DirectGainModel::Sampled;
    let no_ris = EnvConfig {
        phases: PhaseMethod::NoRis,
        ..Default::default()
    };
    let ignored = play(&mut RisUavEnv::new(config.clone(), no_ris).unwrap(), 13);
    config.ris.elements = 0;
    let absent = play(
        &mut RisUavEnv::new(config, EnvConfig::default()).unwrap(),
        13,
    );
    assert_eq!(ignored, absent);
}

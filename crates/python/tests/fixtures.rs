//! The fixtures the Python tests compare against (`tests/fixtures/*.json`):
//! trajectories of the Rust environments and solutions of the Rust phase
//! solvers, computed here with the library crates alone (not through the
//! bindings).
//!
//! The files are committed. This test recomputes them and fails when they
//! are stale, i.e. when the Rust environment or a solver now gives other
//! results; if that change was intended, rewrite them with
//! `RIS_UAV_BLESS=1 cargo test -p ris-uav-python --test fixtures`.

use std::path::PathBuf;

use num_complex::Complex64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ris_uav_env::{
    EnvConfig, Move, PhaseMethod, Policy, RisUavEnv, SlotInfo, TrajectoryConfig, TrajectoryEnv,
    UavAction, run_episode,
};
use ris_uav_phase::{
    AlignTo, Bcd, BcdConfig, BcdInit, Codebook, ExactSingleUser, Exhaustive, ExhaustiveConfig,
    ProblemRef, QuantisedAlignment, RandomPhases, Solver,
};
use ris_uav_plan::{GreedyDeadline, Planner, PlannerConfig, RandomWalk, Stationary, upper_bound};
use ris_uav_rl::{Environment, Transition};
use ris_uav_scenario::ScenarioConfig;
use serde_json::{Value, json};

type Failure = Box<dyn std::error::Error>;

/// One environment of a trajectory case, as the Python side builds it.
struct Case {
    name: &'static str,
    /// The keyword arguments of `ris_uav.RisUavEnv`.
    kwargs: Value,
    config: ScenarioConfig,
    phases: PhaseMethod,
    /// `Some(K)`: the trajectory formulation with `K` observed devices.
    trajectory: Option<usize>,
}

/// A small world on `preset` where things happen within 20 slots: 8 devices
/// of 20 bits with 6-slot windows in 120 m x 120 m, the UAV and the RIS in
/// the middle (the Python side lays `small_overlay` over the preset).
fn small(preset: &str) -> Result<ScenarioConfig, Failure> {
    let mut c = ScenarioConfig::preset(preset)?;
    c.devices.count = 8;
    c.devices.window_slots = 6;
    c.devices.data_bits = ris_uav_scenario::DataSize::Fixed(20.0);
    c.time.horizon_slots = 20;
    c.area.size_x_m = 120.0;
    c.area.size_y_m = 120.0;
    c.uav.start_x_m = 60.0;
    c.uav.start_y_m = 60.0;
    c.ris.x_m = 60.0;
    Ok(c)
}

fn small_overlay() -> Value {
    json!({
        "devices": {"count": 8, "window_slots": 6, "data_bits": {"fixed": 20.0}},
        "time": {"horizon_slots": 20},
        "area": {"size_x_m": 120.0, "size_y_m": 120.0},
        "uav": {"start_x_m": 60.0, "start_y_m": 60.0},
        "ris": {"x_m": 60.0},
    })
}

fn cases() -> Result<Vec<Case>, Failure> {
    let mut sampled = small("ris-regime")?;
    sampled.channel.direct_gain = ris_uav_channel::DirectGainModel::Sampled;
    let mut overlay = small_overlay();
    overlay["channel"] = json!({"direct_gain": "sampled"});
    Ok(vec![
        Case {
            name: "paper-bcd",
            kwargs: json!({"preset": "paper", "config": small_overlay(), "phase": "bcd"}),
            config: small("paper")?,
            phases: PhaseMethod::Bcd,
            trajectory: None,
        },
        Case {
            name: "ris-regime-sampled-random",
            kwargs: json!({"preset": "ris-regime", "config": overlay, "phase": "random"}),
            config: sampled,
            phases: PhaseMethod::Random,
            trajectory: None,
        },
        Case {
            name: "trajectory-exact",
            kwargs: json!({"preset": "paper", "config": small_overlay(),
                "phase": "exact_single_user", "action_space": "trajectory",
                "observed_devices": 4}),
            config: small("paper")?,
            phases: PhaseMethod::ExactSingleUser,
            trajectory: Some(4),
        },
    ])
}

fn info_json(i: &SlotInfo) -> Value {
    json!({
        "slot": i.slot,
        "served_now": i.served_now,
        "bits": i.bits,
        "wasted_channels": i.wasted_channels,
        "blocked_move": i.blocked_move,
        "phase_objective": i.phase_objective,
    })
}

/// A flat Python action for the paper's MDP and the action it stands for
/// (repeats and `I` dropped, as the bindings document): GreedyDeadline's
/// action most of the time (so that devices get served), with one channel's
/// entry replaced by a random one in `0..=I` (`I` = none; repeats and asleep
/// devices possible); otherwise a random move and random entries.
fn paper_action(
    env: &RisUavEnv,
    greedy: &mut GreedyDeadline,
    rng: &mut ChaCha8Rng,
) -> Result<(Vec<i64>, UavAction), Failure> {
    let devices = env.scenario().devices.len();
    let channels = env.scenario().config.radio.channels as usize;
    let mut flat: Vec<i64> = if rng.random_bool(0.7) {
        let a = greedy.act(env)?;
        let mut flat = vec![a.movement.index() as i64];
        flat.extend(a.schedule.iter().map(|&d| d as i64));
        flat.resize(1 + channels, devices as i64);
        flat
    } else {
        let mut flat = vec![rng.random_range(0..5i64)];
        flat.extend((0..channels).map(|_| rng.random_range(0..=devices) as i64));
        flat
    };
    if rng.random_bool(0.3) {
        let k = rng.random_range(1..=channels);
        flat[k] = rng.random_range(0..=devices) as i64;
    }
    let mut schedule = Vec::new();
    for &d in &flat[1..] {
        let d = d as usize;
        if d < devices && !schedule.contains(&d) {
            schedule.push(d);
        }
    }
    let movement = Move::ALL[flat[0] as usize];
    Ok((flat, UavAction::new(movement, schedule)))
}

fn step_json(flat: &[i64], obs: &[f32], t: &Transition<SlotInfo>, mask: &[bool]) -> Value {
    json!({
        "action": flat,
        "obs": obs,
        "reward": t.reward,
        "terminated": t.terminated,
        "truncated": t.truncated,
        "info": info_json(&t.info),
        "mask": mask,
    })
}

/// Episode seed 7 played to its end, then 5 slots of episode seed 8.
fn trajectory_case(case: &Case) -> Result<Value, Failure> {
    let env_config = EnvConfig {
        phases: case.phases,
        ..EnvConfig::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut episodes = Vec::new();
    for (seed, slots) in [(7u64, usize::MAX), (8, 5)] {
        let mut steps = Vec::new();
        let (reset_obs, reset_mask, metrics) = match case.trajectory {
            None => {
                let mut env = RisUavEnv::new(case.config.clone(), env_config)?;
                let mut greedy = GreedyDeadline::new();
                greedy.reset(seed);
                let mut obs = vec![0.0; env.observation_len()];
                let mut mask = vec![false; case.config.devices.count as usize];
                env.reset(seed, &mut obs)?;
                env.action_mask(&mut mask)?;
                let first = (obs.clone(), mask.clone());
                while env.is_running() && steps.len() < slots {
                    let (flat, action) = paper_action(&env, &mut greedy, &mut rng)?;
                    let t = env.step(&action, &mut obs)?;
                    env.action_mask(&mut mask)?;
                    steps.push(step_json(&flat, &obs, &t, &mask));
                }
                (first.0, first.1, env.metrics())
            }
            Some(k) => {
                let mut env = TrajectoryEnv::generate(
                    case.config.clone(),
                    env_config,
                    TrajectoryConfig {
                        observed_devices: k,
                    },
                )?;
                let mut teacher = GreedyDeadline::new();
                let mut obs = vec![0.0; env.observation_len()];
                let mut mask = vec![false; Move::ALL.len()];
                env.reset(seed, &mut obs)?;
                teacher.reset(seed);
                env.action_mask(&mut mask)?;
                let first = (obs.clone(), mask.clone());
                while env.inner().is_running() && steps.len() < slots {
                    // The teacher's move most of the time, else a random one.
                    let movement = if rng.random_bool(0.7) {
                        env.teacher_choice(&mut teacher)?
                    } else {
                        rng.random_range(0..5usize)
                    };
                    let t = env.step(&movement, &mut obs)?;
                    env.action_mask(&mut mask)?;
                    steps.push(step_json(&[movement as i64], &obs, &t, &mask));
                }
                (first.0, first.1, env.inner().metrics())
            }
        };
        episodes.push(json!({
            "seed": seed,
            "reset_obs": reset_obs,
            "reset_mask": reset_mask,
            "steps": steps,
            "metrics": serde_json::to_value(metrics)?,
        }));
    }
    Ok(json!({
        "name": case.name,
        "kwargs": case.kwargs,
        "scenario_config": serde_json::to_value(&case.config)?,
        "episodes": episodes,
    }))
}

fn complex(c: &Complex64) -> Value {
    json!([c.re, c.im])
}

/// Random problems and every solver's answer to them.
fn solver_cases() -> Result<Value, Failure> {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut problems = Vec::new();
    for (k, m, bits) in [
        (1, 8, 2),
        (2, 8, 1),
        (3, 8, 2),
        (1, 100, 2),
        (3, 100, 2),
        (2, 30, 3),
        (3, 64, 1),
    ] {
        let mut c = |scale: f64| {
            Complex64::new(
                scale * (rng.random::<f64>() - 0.5),
                scale * (rng.random::<f64>() - 0.5),
            )
        };
        let direct: Vec<Complex64> = (0..k).map(|_| c(2e-6)).collect();
        let cascaded: Vec<Complex64> = (0..k * m).map(|_| c(4e-7)).collect();
        let snr: Vec<f64> = (0..k).map(|i| 1e13 * (1.0 + i as f64)).collect();
        let problem = ProblemRef::new(&direct, &cascaded, &snr)?;
        let codebook = Codebook::new(bits)?;
        let mut solvers: Vec<(&str, Value, Box<dyn Solver>)> = vec![
            ("bcd", json!({}), Box::new(Bcd::default())),
            (
                "bcd",
                json!({"init": "zeros", "max_sweeps": 2}),
                Box::new(Bcd::new(BcdConfig {
                    init: BcdInit::Zeros,
                    max_sweeps: 2,
                    ..BcdConfig::default()
                })?),
            ),
            (
                "quantised_alignment",
                json!({}),
                Box::new(QuantisedAlignment::new(AlignTo::Strongest)),
            ),
            (
                "random",
                json!({"seed": 5}),
                Box::new(RandomPhases::new(ChaCha8Rng::seed_from_u64(5))),
            ),
        ];
        if k == 1 {
            solvers.push((
                "exact_single_user",
                json!({}),
                Box::new(ExactSingleUser::new()),
            ));
        }
        if m <= 8 {
            solvers.push((
                "exhaustive",
                json!({}),
                Box::new(Exhaustive::new(ExhaustiveConfig::default())?),
            ));
        }
        let mut solutions = Vec::new();
        for (method, options, mut solver) in solvers {
            let mut indices = vec![0; m];
            let mut rates = vec![0.0; k];
            let stats = solver.solve_with_rates(&problem, &codebook, &mut indices, &mut rates)?;
            solutions.push(json!({
                "method": method,
                "options": options,
                "indices": indices,
                "rates": rates,
                "objective": stats.objective,
                "sweeps": stats.sweeps,
                "evaluations": stats.evaluations,
                "converged": stats.converged,
            }));
        }
        problems.push(json!({
            "direct": direct.iter().map(complex).collect::<Vec<_>>(),
            "cascaded": cascaded.iter().map(complex).collect::<Vec<_>>(),
            "devices": k,
            "elements": m,
            "snr_scale": snr,
            "bits": bits,
            "solutions": solutions,
        }));
    }
    Ok(json!({ "problems": problems }))
}

/// Whole episodes of the baselines and the planner (`run_episode`), and of
/// GreedyDeadline's moves in the trajectory formulation.
fn policy_cases() -> Result<Value, Failure> {
    let mut rows = Vec::new();
    let policy = |name: &str| -> Result<Box<dyn Policy>, Failure> {
        Ok(match name {
            "greedy_deadline" => Box::new(GreedyDeadline::new()),
            "stationary" => Box::new(Stationary::new()),
            "random_walk" => Box::new(RandomWalk::new()),
            _ => Box::new(Planner::new(PlannerConfig::fast())?),
        })
    };
    let worlds = [
        (
            json!({"preset": "paper", "config": small_overlay()}),
            small("paper")?,
        ),
        (json!({"preset": "paper"}), ScenarioConfig::preset("paper")?),
    ];
    for (world, (kwargs, config)) in worlds.iter().enumerate() {
        let names: &[&str] = if world == 0 {
            &["greedy_deadline", "stationary", "random_walk", "planner"]
        } else {
            &["greedy_deadline", "random_walk"]
        };
        for &name in names {
            for seed in [3u64, 4] {
                let mut env = RisUavEnv::new(config.clone(), EnvConfig::default())?;
                let metrics = run_episode(&mut env, policy(name)?.as_mut(), seed)?;
                let bound = upper_bound(&env)?;
                rows.push(json!({"policy": name, "kwargs": kwargs, "seed": seed,
                    "metrics": serde_json::to_value(metrics)?,
                    "bound": serde_json::to_value(bound)?}));
            }
        }
    }
    // GreedyDeadline's moves in the trajectory formulation.
    let config = small("paper")?;
    for seed in [3u64, 4] {
        let mut env = TrajectoryEnv::generate(
            config.clone(),
            EnvConfig::default(),
            TrajectoryConfig::default(),
        )?;
        let mut teacher = GreedyDeadline::new();
        let mut obs = vec![0.0; env.observation_len()];
        env.reset(seed, &mut obs)?;
        teacher.reset(seed);
        while env.inner().is_running() {
            let choice = env.teacher_choice(&mut teacher)?;
            env.step(&choice, &mut obs)?;
        }
        let mut kwargs = json!({"preset": "paper", "config": small_overlay()});
        kwargs["action_space"] = json!("trajectory");
        rows.push(
            json!({"policy": "greedy_deadline", "kwargs": kwargs, "seed": seed,
            "metrics": serde_json::to_value(env.inner().metrics())?}),
        );
    }
    Ok(json!({ "episodes": rows }))
}

fn fixture_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("fixtures")
        .join(name)
}

/// Compares `value` with the committed fixture `name`, or rewrites it under
/// `RIS_UAV_BLESS=1`.
fn check(name: &str, value: &Value) -> Result<(), Failure> {
    let path = fixture_path(name);
    if std::env::var_os("RIS_UAV_BLESS").is_some_and(|v| v == "1") {
        std::fs::write(&path, serde_json::to_string(value)? + "\n")?;
        return Ok(());
    }
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let committed: Value = serde_json::from_str(&text)?;
    assert!(
        committed == *value,
        "{} is stale: the Rust crates now give other results. If that change is \
         intended, rewrite it with `RIS_UAV_BLESS=1 cargo test -p ris-uav-python --test \
         fixtures` and commit it",
        path.display()
    );
    Ok(())
}

#[test]
fn trajectory_fixture_is_current() -> Result<(), Failure> {
    let cases = cases()?
        .iter()
        .map(trajectory_case)
        .collect::<Result<Vec<_>, _>>()?;
    check("trajectories.json", &json!({ "cases": cases }))
}

#[test]
fn solver_fixture_is_current() -> Result<(), Failure> {
    check("solvers.json", &solver_cases()?)
}

#[test]
fn policy_fixture_is_current() -> Result<(), Failure> {
    check("policies.json", &policy_cases()?)
}

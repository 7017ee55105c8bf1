//! Runs the `ris-uav` binary: happy paths checked against the library's own
//! answers, and bad inputs giving exit code 1 or 2 with a message naming the
//! problem.

use std::path::PathBuf;
use std::process::{Command, Output};

use ris_uav::prelude::*;
use serde_json::Value;

fn ris_uav(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ris-uav"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn ok_json(args: &[&str]) -> Value {
    let out = ris_uav(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{args:?}: not JSON: {e}"))
}

/// A scratch file under the target directory, unique per test.
fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-tests");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn presets_and_preset_show() {
    let list = ok_json(&["presets", "--format", "json"]);
    let names: Vec<&str> = list
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "paper",
            "fig4",
            "ris-regime",
            "multi-uav",
            "fig5",
            "fig6",
            "fig7",
            "fig8"
        ]
    );
    let out = ris_uav(&["preset", "show", "fig4"]);
    assert!(out.status.success());
    let shown = ScenarioConfig::from_toml_str(std::str::from_utf8(&out.stdout).unwrap()).unwrap();
    assert_eq!(shown, ScenarioConfig::fig4());
}

#[test]
fn link_budget_matches_the_library() {
    let rows = ok_json(&["link-budget", "--step-m", "100", "--format", "json"]);
    let config = ScenarioConfig::paper();
    let channel = Channel::new(config.channel.clone()).unwrap();
    let mut setup = ris_uav::channel::LinkBudgetSetup::paper_uav_above_ris();
    setup.distances_m = vec![0.0, 100.0, 200.0, 300.0];
    let want = ris_uav::channel::link_budget(&channel, &setup).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 4);
    for (row, w) in rows.iter().zip(&want) {
        assert_eq!(row["direct_bits"].as_f64().unwrap(), w.direct_bits);
        assert_eq!(row["ris_bits"].as_f64().unwrap(), w.ris_bits);
        assert_eq!(row["total_bits"].as_f64().unwrap(), w.total_bits);
    }
    // Table and CSV forms print the same rows.
    let csv = ris_uav(&["link-budget", "--step-m", "100", "--format", "csv"]);
    assert_eq!(String::from_utf8(csv.stdout).unwrap().lines().count(), 5);
}

#[test]
fn channel_matches_the_library() {
    let out = ok_json(&[
        "channel",
        "--preset",
        "fig4",
        "--seed",
        "3",
        "--uav",
        "100,40",
        "--devices",
        "2,5",
    ]);
    let config = ScenarioConfig::fig4();
    let scenario = Scenario::generate(&config, 3).unwrap();
    let channel = Channel::new(config.channel.clone()).unwrap();
    let cache = DeviceRisChannels::new(
        &channel,
        scenario.ris_position(),
        &scenario.device_positions(),
        50,
    )
    .unwrap();
    let mut batch = ChannelBatch::new(50).unwrap();
    let (mut g, mut a) = ([Complex64::default(); 2], vec![Complex64::default(); 100]);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    batch
        .fill(
            &cache,
            Point3::new(100.0, 40.0, 50.0),
            &[2, 5],
            &mut rng,
            &mut g,
            &mut a,
        )
        .unwrap();
    let devices = out["devices"].as_array().unwrap();
    assert_eq!(devices[1]["index"], 5);
    assert_eq!(devices[1]["direct_gain"].as_f64().unwrap(), g[1].re);
    let c = &devices[1]["cascaded"][7];
    assert_eq!(
        (c[0].as_f64().unwrap(), c[1].as_f64().unwrap()),
        (a[57].re, a[57].im)
    );
    assert_eq!(out["elements"], 50);
}

#[test]
fn optimise_matches_the_library() {
    let problem = ris_uav::phase::Problem::new(
        vec![Complex64::new(1.0, 0.0), Complex64::new(0.0, 0.5)],
        vec![
            Complex64::new(0.3, 0.1),
            Complex64::new(-0.2, 0.4),
            Complex64::new(0.0, -0.3),
            Complex64::new(0.5, 0.5),
            Complex64::new(-0.1, 0.2),
            Complex64::new(0.3, -0.3),
        ],
        vec![10.0, 20.0],
    )
    .unwrap();
    let codebook = Codebook::new(2).unwrap();
    for (method, want) in [
        (
            "bcd",
            Bcd::default()
                .solve(&problem.view().unwrap(), &codebook)
                .unwrap(),
        ),
        (
            "exhaustive",
            ris_uav::phase::Exhaustive::default()
                .solve(&problem.view().unwrap(), &codebook)
                .unwrap(),
        ),
    ] {
        let input = serde_json::json!({"problem": problem, "bits": 2, "method": method});
        let path = scratch(&format!("optimise-{method}.json"), &input.to_string());
        let out = ok_json(&["optimise", "--input", path.to_str().unwrap()]);
        assert_eq!(
            out["objective"].as_f64().unwrap(),
            want.stats.objective,
            "{method}"
        );
        let indices: Vec<usize> = serde_json::from_value(out["indices"].clone()).unwrap();
        assert_eq!(indices, want.indices, "{method}");
    }
}

#[test]
fn simulate_matches_the_library() {
    let out = ok_json(&[
        "simulate", "--preset", "fig4", "--policy", "greedy", "--seeds", "0..3", "--format", "json",
    ]);
    let mut env = RisUavEnv::new(ScenarioConfig::fig4(), EnvConfig::default()).unwrap();
    let mut greedy = GreedyDeadline::new();
    for (seed, row) in out.as_array().unwrap().iter().enumerate() {
        let m = run_episode(&mut env, &mut greedy, seed as u64).unwrap();
        assert_eq!(row["seed"], seed);
        assert_eq!(row["served"], m.served);
        assert_eq!(row["energy_j"].as_f64().unwrap(), m.energy_j);
        assert_eq!(row["bits_received"].as_f64().unwrap(), m.bits_received);
    }
    let traced = ok_json(&[
        "simulate", "--preset", "fig4", "--seeds", "1", "--trace", "--format", "json",
    ]);
    assert_eq!(traced[0]["trace"].as_array().unwrap().len(), 100);
}

#[test]
fn simulate_reports_the_planner_and_the_bound() {
    let out = ok_json(&[
        "simulate",
        "--preset",
        "fig4",
        "--seeds",
        "0..2",
        "--reference",
        "--planner-budget",
        "fast",
        "--format",
        "json",
    ]);
    let mut env = RisUavEnv::new(ScenarioConfig::fig4(), EnvConfig::default()).unwrap();
    let mut planner = Planner::new(PlannerConfig::fast()).unwrap();
    for (seed, row) in out.as_array().unwrap().iter().enumerate() {
        let planned = run_episode(&mut env, &mut planner, seed as u64)
            .unwrap()
            .served;
        let bound = upper_bound(&env).unwrap().served;
        assert_eq!(row["policy"], "greedy-deadline");
        assert_eq!(row["planner_served"], planned);
        assert_eq!(row["bound_served"], bound);
        let served = row["served"].as_f64().unwrap();
        assert_eq!(row["of_bound"].as_f64().unwrap(), served / f64::from(bound));
        assert!(planned <= bound);
    }
    let planned = ok_json(&[
        "simulate",
        "--preset",
        "fig4",
        "--seeds",
        "0",
        "--policy",
        "planner",
        "--planner-budget",
        "fast",
        "--format",
        "json",
    ]);
    assert_eq!(planned[0]["policy"], "planner");
    assert_eq!(planned[0]["served"], out[0]["planner_served"]);
}

#[test]
fn train_then_evaluate_matches_the_library() {
    // A refused run writes nothing.
    let refused = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-train-refused");
    let _ = std::fs::remove_dir_all(&refused);
    let out = ris_uav(&[
        "train",
        "--formulation",
        "paper",
        "--steps",
        "0",
        "--out",
        refused.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!refused.join("run.json").exists());

    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-train");
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.to_str().unwrap();
    let trained = ris_uav(&[
        "train",
        "--formulation",
        "paper",
        "--preset",
        "fig4",
        "--steps",
        "1024",
        "--seed",
        "3",
        "--out",
        out,
        "--quiet",
    ]);
    assert!(
        trained.status.success(),
        "{}",
        String::from_utf8_lossy(&trained.stderr)
    );
    assert!(dir.join("run.json").exists() && dir.join("train.csv").exists());
    let rows = ok_json(&[
        "evaluate",
        "--checkpoint",
        out,
        "--seeds",
        "0..2",
        "--format",
        "json",
    ]);

    let mut env = RisUavEnv::new(ScenarioConfig::fig4(), EnvConfig::default()).unwrap();
    let agent = ris_uav::ppo::Agent::load(&dir, env.observation_len(), env.action_space()).unwrap();
    let mut policy = ris_uav::agents::AgentPolicy::new(agent, true);
    for (seed, row) in rows.as_array().unwrap().iter().enumerate() {
        let m = run_episode(&mut env, &mut policy, seed as u64).unwrap();
        assert_eq!(row["served"], m.served);
        assert_eq!(row["bits_received"].as_f64().unwrap(), m.bits_received);
    }

    // A second run into the same directory is refused; another world does not fit.
    let again = ris_uav(&[
        "train",
        "--formulation",
        "paper",
        "--preset",
        "fig4",
        "--steps",
        "1024",
        "--out",
        out,
        "--quiet",
    ]);
    assert_eq!(again.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--resume"));
    let other = ris_uav(&[
        "evaluate",
        "--checkpoint",
        out,
        "--preset",
        "paper",
        "--seeds",
        "0",
    ]);
    assert_eq!(other.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&other.stderr).contains("observation_len"));
    // The command the run was started with, plus --resume (and a longer
    // --steps), goes on; a setting that differs from the run's is named.
    let resumed = ris_uav(&[
        "train",
        "--formulation",
        "paper",
        "--preset",
        "fig4",
        "--steps",
        "2048",
        "--seed",
        "3",
        "--out",
        out,
        "--quiet",
        "--resume",
    ]);
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    assert!(String::from_utf8_lossy(&resumed.stderr).contains("exactly"));
    let run: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["resumes"][0]["from_iteration"], 2);
    assert_eq!(run["resumes"][0]["episodes"], "exact");
    let differing = ris_uav(&[
        "train",
        "--formulation",
        "ours",
        "--preset",
        "paper",
        "--seed",
        "4",
        "--phases",
        "random",
        "--out",
        out,
        "--resume",
    ]);
    assert_eq!(differing.status.code(), Some(1));
    let message = String::from_utf8_lossy(&differing.stderr);
    for named in [
        "--formulation: the run has paper, this command ours",
        "--seed: the run has 3, this command 4",
        "--phases: the run has bcd, this command random",
        "--preset paper: `devices.count`",
    ] {
        assert!(message.contains(named), "`{named}` not in: {message}");
    }
}

/// The default formulation (ours) with a small controller config: the run file
/// records it, `evaluate` plays the controller as the library does, and a
/// resume continues its PPO phase.
#[test]
fn train_ours_then_evaluate_matches_the_library() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-train-ours");
    let _ = std::fs::remove_dir_all(&dir);
    let mut config = ris_uav::agents::ControllerConfig::ours();
    config.teacher_episodes = 6;
    config.imitation_epochs = 3;
    config.imitation_minibatch = 100;
    let file = scratch("controller.json", &serde_json::to_string(&config).unwrap());
    let out = dir.to_str().unwrap();
    let file = file.to_str().unwrap();
    let trained = ris_uav(&[
        "train",
        "--preset",
        "fig4",
        "--controller-config",
        file,
        "--steps",
        "800",
        "--seed",
        "2",
        "--out",
        out,
        "--quiet",
    ]);
    assert!(
        trained.status.success(),
        "{}",
        String::from_utf8_lossy(&trained.stderr)
    );
    assert!(
        String::from_utf8_lossy(&trained.stderr).contains("imitated the planner on 6 scenarios")
    );
    let run: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["formulation"], "ours");
    assert_eq!(run["controller"]["teacher_episodes"], 6);
    let rows = ok_json(&[
        "evaluate",
        "--checkpoint",
        out,
        "--seeds",
        "0..2",
        "--format",
        "json",
    ]);
    let view = ris_uav::env::TrajectoryView::new(config.trajectory).unwrap();
    let space = ris_uav::rl::ActionSpace::Discrete { n: 5 };
    let agent = ris_uav::ppo::Agent::load(&dir, view.observation_len(), space).unwrap();
    let mut policy = ris_uav::agents::ControllerPolicy::new(agent, view, true).unwrap();
    let mut env = RisUavEnv::new(ScenarioConfig::fig4(), EnvConfig::default()).unwrap();
    for (seed, row) in rows.as_array().unwrap().iter().enumerate() {
        let m = run_episode(&mut env, &mut policy, seed as u64).unwrap();
        assert_eq!(row["policy"], "drl-ours");
        assert_eq!(row["served"], m.served);
        assert_eq!(row["bits_received"].as_f64().unwrap(), m.bits_received);
    }
    // A single-UAV agent is not flown as a fleet.
    let fleet = ris_uav(&["evaluate", "--checkpoint", out, "--uavs", "3"]);
    assert_eq!(fleet.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&fleet.stderr).contains("trained to fly one UAV"));
    let ahead = ris_uav(&["evaluate", "--checkpoint", out, "--lookahead", "10"]);
    assert_eq!(ahead.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&ahead.stderr).contains("only a fleet's agents"));
    let resumed = ris_uav(&[
        "train", "--preset", "fig4", "--steps", "1600", "--out", out, "--resume", "--quiet",
    ]);
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    // The paper's formulation takes no controller config.
    let refused = ris_uav(&[
        "train",
        "--formulation",
        "paper",
        "--controller-config",
        file,
        "--out",
        dir.join("x").to_str().unwrap(),
    ]);
    assert_eq!(refused.status.code(), Some(1));
}

/// A fleet: `train --uavs` trains one policy shared by the UAVs (IPPO by
/// default), `evaluate --uavs N` flies it with any fleet size with the
/// fleet's columns, and a resume naming another critic or agent reward is
/// refused.
#[test]
fn train_a_fleet_then_fly_it_with_other_sizes() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-train-fleet");
    let _ = std::fs::remove_dir_all(&dir);
    let mut config = ris_uav::agents::FleetControllerConfig::ours().controller;
    config.teacher_episodes = 2;
    config.imitation_epochs = 2;
    config.imitation_minibatch = 100;
    config.ppo.num_envs = 2;
    config.ppo.minibatch_size = 200;
    let file = scratch(
        "fleet-controller.json",
        &serde_json::to_string(&config).unwrap(),
    );
    let world = scratch(
        "small-fleet.toml",
        "[devices]\ncount = 20\n[time]\nhorizon_slots = 50\n[fleet]\nmin_separation_m = 20.0\n",
    );
    let (out, file, world) = (
        dir.to_str().unwrap(),
        file.to_str().unwrap(),
        world.to_str().unwrap(),
    );
    let trained = ris_uav(&[
        "train",
        "--config",
        world,
        "--uavs",
        "2",
        "--controller-config",
        file,
        "--steps",
        "200",
        "--out",
        out,
        "--quiet",
    ]);
    assert!(
        trained.status.success(),
        "{}",
        String::from_utf8_lossy(&trained.stderr)
    );
    assert!(String::from_utf8_lossy(&trained.stderr).contains("imitated the fleet planner on 2"));
    let run: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["scenario"]["fleet"]["uavs"], 2);
    assert_eq!(run["fleet"]["critic"], "local");
    for uavs in ["1", "2", "3"] {
        let rows = ok_json(&[
            "evaluate",
            "--checkpoint",
            out,
            "--uavs",
            uavs,
            "--seeds",
            "0..2",
            "--format",
            "json",
        ]);
        for row in rows.as_array().unwrap() {
            assert_eq!(row["policy"], "marl-ours");
            assert!(row["served"].as_u64().unwrap() <= 20);
            if uavs != "1" {
                assert!(row["min_separation_m"].as_f64().unwrap() >= 20.0);
                assert!(row["energy_j_uav_1"].as_f64().unwrap() > 0.0);
            }
        }
    }
    let sampled = ris_uav(&["evaluate", "--checkpoint", out, "--sample"]);
    assert_eq!(sampled.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&sampled.stderr).contains("act greedily"));
    // A lookahead to the episode's end serves at least what the agents
    // alone serve, scenario by scenario; a horizon of 0 is refused.
    let fly = |extra: &[&str]| {
        let mut args = vec!["evaluate", "--checkpoint", out, "--seeds", "0..2"];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["--format", "json"]);
        ok_json(&args)
    };
    let (alone, ahead) = (fly(&[]), fly(&["--lookahead", "50"]));
    for (a, b) in alone
        .as_array()
        .unwrap()
        .iter()
        .zip(ahead.as_array().unwrap())
    {
        assert_eq!(b["policy"], "marl-ours-lookahead");
        assert!(b["served"].as_u64().unwrap() >= a["served"].as_u64().unwrap());
    }
    let zero = ris_uav(&["evaluate", "--checkpoint", out, "--lookahead", "0"]);
    assert_eq!(zero.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&zero.stderr).contains("horizon_slots"));
    let other = ris_uav(&[
        "train",
        "--critic",
        "centralised",
        "--steps",
        "400",
        "--out",
        out,
        "--resume",
        "--quiet",
    ]);
    assert_eq!(other.status.code(), Some(1));
    let message = String::from_utf8_lossy(&other.stderr);
    assert!(
        message.contains("--critic: the run has local, this command centralised"),
        "{message}"
    );
    let selfish = ris_uav(&[
        "train",
        "--agent-reward",
        "own",
        "--out",
        out,
        "--resume",
        "--quiet",
    ]);
    assert_eq!(selfish.status.code(), Some(1));
    let message = String::from_utf8_lossy(&selfish.stderr);
    assert!(
        message.contains("--agent-reward: the run has team, this command own"),
        "{message}"
    );
    // The same source without `--uavs`: a world flag left out keeps the run's.
    let resumed = ris_uav(&[
        "train", "--config", world, "--steps", "400", "--out", out, "--resume", "--quiet",
    ]);
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    // The paper's formulation flies one UAV; --critic needs a fleet.
    for (args, named) in [
        (
            vec!["--preset", "multi-uav", "--formulation", "paper"],
            "the paper's formulation flies one UAV",
        ),
        (
            vec!["--preset", "paper", "--critic", "local"],
            "--critic is for a fleet",
        ),
        (
            vec!["--preset", "paper", "--agent-reward", "own"],
            "--agent-reward is for a fleet",
        ),
        (
            vec![
                "--preset",
                "multi-uav",
                "--agent-reward",
                "own",
                "--objective",
                "energy-efficiency",
            ],
            "an objective that credits completions",
        ),
    ] {
        let fresh = dir.join("refused");
        let mut line = vec!["train", "--out", fresh.to_str().unwrap()];
        line.extend(args);
        let refused = ris_uav(&line);
        assert_eq!(refused.status.code(), Some(1));
        assert!(String::from_utf8_lossy(&refused.stderr).contains(named));
        assert!(!fresh.exists());
    }
}

/// (arguments, expected exit code, text the message must contain).
#[test]
fn bad_inputs_fail_with_a_readable_message() {
    let bad_toml = scratch("bad.toml", "[ris\nbits = 2\n");
    let unknown_field = scratch("unknown.toml", "[ris]\nbitz = 2\n");
    let zero_bits = scratch("zero-bits.toml", "[ris]\nbits = 0\n");
    let mismatched = scratch(
        "mismatched.json",
        r#"{"problem": {"direct": [[1, 0], [0, 1]], "cascaded": [[1, 0], [0, 1], [1, 1]], "snr_scale": [1, 1]}, "bits": 2, "method": "bcd"}"#,
    );
    let bits0 = scratch(
        "bits0.json",
        r#"{"problem": {"direct": [[1, 0]], "cascaded": [[1, 0]], "snr_scale": [1]}, "bits": 0, "method": "bcd"}"#,
    );
    let bad_method = scratch(
        "method.json",
        r#"{"problem": {"direct": [[1, 0]], "cascaded": [[1, 0]], "snr_scale": [1]}, "bits": 2, "method": "annealing"}"#,
    );
    let path = |p: &PathBuf| p.to_str().unwrap().to_string();
    let cases: Vec<(Vec<String>, i32, &str)> = vec![
        (
            vec![
                "simulate".into(),
                "--config".into(),
                "/nonexistent/x.toml".into(),
            ],
            1,
            "/nonexistent/x.toml",
        ),
        (
            vec!["simulate".into(), "--config".into(), path(&bad_toml)],
            1,
            "TOML parse error at line 1",
        ),
        (
            vec![
                "link-budget".into(),
                "--config".into(),
                path(&unknown_field),
            ],
            1,
            "bitz",
        ),
        (
            vec!["simulate".into(), "--config".into(), path(&zero_bits)],
            1,
            "`ris.bits` = 0",
        ),
        (
            vec!["optimise".into(), "--input".into(), path(&mismatched)],
            1,
            "cascaded",
        ),
        (
            vec!["optimise".into(), "--input".into(), path(&bits0)],
            1,
            "0",
        ),
        (
            vec!["optimise".into(), "--input".into(), path(&bad_method)],
            1,
            "annealing",
        ),
        (
            vec![
                "optimise".into(),
                "--input".into(),
                "/nonexistent/p.json".into(),
            ],
            1,
            "/nonexistent/p.json",
        ),
        (
            vec!["simulate".into(), "--preset".into(), "fig9".into()],
            1,
            "unknown preset `fig9`",
        ),
        (
            vec!["simulate".into(), "--seeds".into(), "9..3".into()],
            2,
            "seed range",
        ),
        (
            vec!["simulate".into(), "--policy".into(), "teleport".into()],
            2,
            "teleport",
        ),
        (
            vec!["simulate".into(), "--trace".into()],
            1,
            "--trace needs --format json",
        ),
        (
            vec![
                "channel".into(),
                "--uav".into(),
                "10,10".into(),
                "--devices".into(),
                "0,99".into(),
            ],
            1,
            "99",
        ),
        (
            vec![
                "channel".into(),
                "--uav".into(),
                "10".into(),
                "--devices".into(),
                "0".into(),
            ],
            2,
            "X,Y",
        ),
        (
            vec![
                "link-budget".into(),
                "--config".into(),
                "a.toml".into(),
                "--preset".into(),
                "paper".into(),
            ],
            2,
            "cannot be used with",
        ),
        (vec!["frobnicate".into()], 2, "frobnicate"),
        (
            vec![
                "evaluate".into(),
                "--checkpoint".into(),
                "/nonexistent/run".into(),
            ],
            1,
            "/nonexistent/run",
        ),
        // No run to resume: the run starts, and the directory it needs
        // cannot be made below a file.
        (
            vec![
                "train".into(),
                "--out".into(),
                format!("{}/run", path(&bad_toml)),
                "--resume".into(),
            ],
            1,
            "bad.toml/run",
        ),
    ];
    assert!(cases.len() >= 10);
    for (args, code, needle) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = ris_uav(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{args:?}: {stderr}");
        assert!(
            stderr.contains(needle),
            "{args:?}: {stderr:?} lacks {needle:?}"
        );
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        if code == 1 {
            assert_eq!(
                stderr.trim_end().lines().count(),
                1,
                "{args:?}: not one line: {stderr}"
            );
        }
    }
}

/// Training re-executes the binary with the malloc tuning when none of its
/// variables is set (the re-executed process has them in its environment), and
/// that is harmless: the run's curve is the one of a run started with the
/// variables already set, which is not re-executed.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
#[test]
fn training_restarts_with_the_malloc_tuning_harmlessly() {
    use std::process::Stdio;
    let (pad, pad_value) = ris_uav::ppo::MALLOC_TUNING[2];
    let tuned = format!("{pad}={pad_value}");
    let run = |name: &str, set_by_caller: bool| -> (bool, Vec<String>) {
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
        let _ = std::fs::remove_dir_all(&dir);
        let mut command = Command::new(env!("CARGO_BIN_EXE_ris-uav"));
        command.args([
            "train",
            "--formulation",
            "paper",
            "--preset",
            "fig4",
            "--steps",
            "2048",
            "--seed",
            "5",
            "--out",
            dir.to_str().unwrap(),
            "--quiet",
        ]);
        for (key, value) in ris_uav::ppo::MALLOC_TUNING {
            if set_by_caller {
                command.env(key, value);
            } else {
                command.env_remove(key);
            }
        }
        let mut child = command
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // The environment of the running process, as the kernel shows it,
        // until it exits.
        let environ = format!("/proc/{}/environ", child.id());
        let mut seen = false;
        let status = loop {
            if let Ok(vars) = std::fs::read(&environ) {
                seen |= vars.split(|&b| b == 0).any(|kv| kv == tuned.as_bytes());
            }
            if let Some(status) = child.try_wait().unwrap() {
                break status;
            }
            std::thread::sleep(std::time::Duration::from_millis(2));
        };
        assert!(status.success(), "{name}: {status}");
        // The curve without the wall-clock column.
        let csv = std::fs::read_to_string(dir.join("train.csv")).unwrap();
        let rows = csv
            .lines()
            .map(|row| row.rsplit_once(',').unwrap().0.to_string())
            .collect();
        (seen, rows)
    };
    let (restarted, curve) = run("cli-malloc-restarted", false);
    assert!(restarted, "the training process never had `{tuned}`");
    let (_, reference) = run("cli-malloc-set", true);
    assert!(curve.len() > 2);
    assert_eq!(curve, reference);
}

/// `simulate` flies a fleet: the `multi-uav` preset keeps its UAVs 20 m
/// apart in every episode (shield), rows carry the fleet's columns, and the
/// fleet flags are checked.
#[test]
fn simulate_flies_a_fleet_that_keeps_apart() {
    let rows = ok_json(&[
        "simulate",
        "--preset",
        "multi-uav",
        "--policy",
        "greedy",
        "--seeds",
        "0..100",
        "--format",
        "json",
    ]);
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 100);
    for row in rows {
        let d = row["min_separation_m"].as_f64().unwrap();
        assert!(d >= 20.0, "seed {}: {d} m", row["seed"]);
        assert_eq!(row["separation_violations"], 0);
        let energies: f64 = (0..3)
            .map(|u| row[format!("energy_j_uav_{u}")].as_f64().unwrap())
            .sum();
        let total = row["energy_j"].as_f64().unwrap();
        assert!((energies - total).abs() <= 1e-9 * total);
    }
    // One UAV: no fleet columns; penalty mode: the moves happen.
    let one = ok_json(&[
        "simulate",
        "--preset",
        "multi-uav",
        "--uavs",
        "1",
        "--seeds",
        "0",
        "--format",
        "json",
    ]);
    assert!(one[0].get("min_separation_m").is_none());
    let penalty = ok_json(&[
        "simulate",
        "--preset",
        "multi-uav",
        "--policy",
        "random-walk",
        "--min-separation",
        "145",
        "--uavs",
        "2",
        "--separation",
        "penalty",
        "--seeds",
        "0",
        "--format",
        "json",
    ]);
    assert!(penalty[0]["separation_violations"].as_u64().unwrap() > 0);
    // `--reference` on a fleet: the fleet planner and the fleet's bound.
    let reference = ok_json(&[
        "simulate",
        "--preset",
        "multi-uav",
        "--reference",
        "--seeds",
        "0",
        "--format",
        "json",
    ]);
    let served = |k: &str| reference[0][k].as_u64().unwrap();
    assert!(served("bound_served") >= served("planner_served"));
    assert!(served("bound_served") >= served("served"));
    for (args, needle) in [
        (vec!["--uavs", "0"], "fleet.uavs"),
        (vec!["--uavs", "17"], "fleet.uavs"),
        (vec!["--min-separation", "-1"], "fleet.min_separation_m"),
        (vec!["--min-separation", "500"], "fleet.starts"),
        (vec!["--separation-penalty", "-2"], "separation_penalty"),
    ] {
        let mut all = vec!["simulate", "--preset", "multi-uav", "--seeds", "0"];
        all.extend(args.iter().copied());
        let out = ris_uav(&all);
        assert_eq!(out.status.code(), Some(1), "{all:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(needle), "{all:?}: {stderr}");
    }
}

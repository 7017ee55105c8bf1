//! Checkpoints: save -> load gives identical outputs, a resumed run equals the
//! uninterrupted one bit for bit (reproducibly, where the environments cannot
//! snapshot), and missing, truncated or mismatched checkpoints are errors
//! naming what is wrong.

use std::fs;
use std::path::{Path, PathBuf};

use ris_uav_ppo::{Agent, Checkpoint, Ppo, PpoConfig, PpoError, Resumed, SIDECAR};
use ris_uav_rl::{ActionSpace, CartPole, Environment, RlError, Transition};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ris-uav-ppo-test-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    dir
}

fn config() -> PpoConfig {
    PpoConfig {
        num_envs: 2,
        n_steps: 16,
        minibatch_size: 16,
        update_epochs: 2,
        ..PpoConfig::cartpole_zoo()
    }
}

fn envs(n: usize) -> Vec<CartPole> {
    (0..n).map(|_| CartPole::new()).collect()
}

fn trained(dir: &Path) -> Ppo<CartPole> {
    let mut ppo = Ppo::new(config(), envs(2)).unwrap();
    for _ in 0..3 {
        ppo.train_iteration().unwrap();
    }
    ppo.save(dir).unwrap();
    ppo
}

#[test]
fn save_load_gives_identical_outputs() {
    let dir = scratch("roundtrip");
    let ppo = trained(&dir);
    let loaded: Agent<usize> = Agent::load(&dir, 4, ActionSpace::Discrete { n: 2 }).unwrap();
    for obs in [[0.0f32, 0.1, -0.05, 0.2], [1.0, -0.5, 0.1, 0.0]] {
        assert_eq!(
            ppo.agent().evaluate_one(&obs).unwrap(),
            loaded.evaluate_one(&obs).unwrap()
        );
    }
    // Saving again replaces the old weights file.
    let mut ppo = ppo;
    ppo.train_iteration().unwrap();
    ppo.save(&dir).unwrap();
    let weights: Vec<_> = fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().ends_with(".safetensors"))
        .collect();
    assert_eq!(weights.len(), 1);
    fs::remove_dir_all(&dir).unwrap();
}

/// Every network variable's values, by name.
fn weights<A: ris_uav_rl::PolicyAction>(agent: &Agent<A>) -> Vec<(String, Vec<f32>)> {
    let mut vars: Vec<_> = agent
        .var_store()
        .variables()
        .into_iter()
        .map(|(name, t)| (name, Vec::<f32>::try_from(&t.flatten(0, -1)).unwrap()))
        .collect();
    vars.sort_by(|a, b| a.0.cmp(&b.0));
    vars
}

/// The iterations' statistics, wall time aside.
fn curve<E>(ppo: &mut Ppo<E>, iterations: usize) -> Vec<ris_uav_ppo::IterationStats>
where
    E: ris_uav_rl::Environment + Send + 'static,
    E::Action: ris_uav_rl::PolicyAction,
{
    (0..iterations)
        .map(|_| {
            let mut s = ppo.train_iteration().unwrap();
            s.wall_seconds = 0.0;
            s
        })
        .collect()
}

#[test]
fn a_resumed_run_equals_the_uninterrupted_one() {
    let dir = scratch("resume");
    let mut ppo = trained(&dir);
    let mut resumed = Ppo::resume(&dir, envs(2)).unwrap();
    assert_eq!(resumed.resumed(), Some(Resumed::Exactly));
    assert_eq!(ppo.resumed(), None);
    assert_eq!(
        (resumed.iteration(), resumed.env_steps(), resumed.episodes()),
        (3, 96, ppo.episodes())
    );
    assert_eq!(resumed.rolling_return(), ppo.rolling_return());
    // The episodes in flight go on (CartPole's run past 16 steps, so most of
    // them span the checkpoint): the same iterations, bit for bit.
    let (a, b) = (curve(&mut ppo, 3), curve(&mut resumed, 3));
    assert_eq!(a, b);
    assert_eq!((a[0].iteration, a[0].env_steps), (4, 128));
    assert_eq!(weights(ppo.agent()), weights(resumed.agent()));
    // Annealing continues from the stored iteration, not from scratch.
    let frac = 1.0 - 3.0 / config().num_iterations() as f64;
    assert!((a[0].learning_rate - 1e-3 * frac).abs() < 1e-15);
    fs::remove_dir_all(&dir).unwrap();
}

/// Environments that cannot snapshot resume as before: the episodes restart
/// (the same way on every resume) and the run says so.
#[test]
fn environments_without_snapshots_restart_their_episodes() {
    /// CartPole behind a wrapper that keeps the trait's defaults.
    struct Opaque(CartPole);
    impl Environment for Opaque {
        type Error = RlError;
        type Action = usize;
        type Info = ();
        fn observation_len(&self) -> usize {
            4
        }
        fn action_space(&self) -> ActionSpace {
            ActionSpace::Discrete { n: 2 }
        }
        fn reset(&mut self, seed: u64, obs: &mut [f32]) -> Result<(), RlError> {
            self.0.reset(seed, obs)
        }
        fn step(&mut self, a: &usize, obs: &mut [f32]) -> Result<Transition<()>, RlError> {
            self.0.step(a, obs)
        }
    }
    let opaque = || (0..2).map(|_| Opaque(CartPole::new())).collect::<Vec<_>>();
    let dir = scratch("opaque");
    let mut ppo = Ppo::new(config(), opaque()).unwrap();
    curve(&mut ppo, 2);
    ppo.save(&dir).unwrap();
    assert_eq!(Checkpoint::read(&dir).unwrap().meta.in_flight, None);
    let mut a = Ppo::resume(&dir, opaque()).unwrap();
    let mut b = Ppo::resume(&dir, opaque()).unwrap();
    assert_eq!(a.resumed(), Some(Resumed::EpisodesRestarted));
    assert_eq!(curve(&mut a, 2), curve(&mut b, 2));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn missing_and_truncated_checkpoints_are_errors() {
    let dir = scratch("broken");
    let err = Ppo::resume(&dir, envs(2)).err().unwrap();
    assert!(
        matches!(&err, PpoError::Checkpoint { path, .. } if path.ends_with(SIDECAR)),
        "{err}"
    );
    trained(&dir);
    let weights = fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| p.extension().is_some_and(|e| e == "safetensors"))
        .unwrap();
    let bytes = fs::read(&weights).unwrap();
    fs::write(&weights, &bytes[..bytes.len() / 2]).unwrap();
    let err = Ppo::resume(&dir, envs(2)).err().unwrap();
    assert!(err.to_string().contains("truncated"), "{err}");
    // Same length, one byte flipped: the hash catches it.
    let mut flipped = bytes.clone();
    let last = flipped.len() - 1;
    flipped[last] ^= 1;
    fs::write(&weights, &flipped).unwrap();
    let err = Ppo::resume(&dir, envs(2)).err().unwrap();
    assert!(err.to_string().contains("hash"), "{err}");
    fs::write(&weights, &bytes).unwrap();
    Ppo::resume(&dir, envs(2)).unwrap();
    // A truncated sidecar.
    let sidecar = dir.join(SIDECAR);
    let text = fs::read_to_string(&sidecar).unwrap();
    fs::write(&sidecar, &text[..text.len() / 2]).unwrap();
    let err = Ppo::resume(&dir, envs(2)).err().unwrap();
    assert!(err.to_string().contains("unreadable sidecar"), "{err}");
    fs::remove_dir_all(&dir).unwrap();
}

/// A sidecar names its weights by a plain file name in its own directory: a
/// name reaching elsewhere (`/dev/zero` would be read forever) is an error
/// naming the sidecar and the field, and so is a weights entry that is not a
/// regular file; nothing is read from either.
#[test]
fn weights_outside_the_checkpoint_are_errors() {
    use ris_uav_ppo::Checkpoint;
    let dir = scratch("weights-file");
    trained(&dir);
    let sidecar = dir.join(SIDECAR);
    let text = fs::read_to_string(&sidecar).unwrap();
    let meta: serde_json::Value = serde_json::from_str(&text).unwrap();
    let name = meta["weights_file"].as_str().unwrap().to_string();
    let with = |file: &str, bytes: u64| {
        let mut m = meta.clone();
        m["weights_file"] = file.into();
        m["weights_bytes"] = bytes.into();
        fs::write(&sidecar, serde_json::to_string(&m).unwrap()).unwrap();
        Checkpoint::read(&dir)
    };
    for file in [
        "/dev/zero",
        "../weights.safetensors",
        "sub/w",
        "",
        ".",
        "..",
        "w/",
    ] {
        let err = with(file, 0).unwrap_err();
        assert!(
            matches!(&err, PpoError::Checkpoint { path, reason }
                if path.ends_with(SIDECAR) && reason.contains("`weights_file`")),
            "{file:?}: {err}"
        );
    }
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("/dev/zero", dir.join("zeros")).unwrap();
        let err = with("zeros", 0).unwrap_err();
        assert!(err.to_string().contains("not a regular file"), "{err}");
    }
    // The written name still reads.
    let bytes = meta["weights_bytes"].as_u64().unwrap();
    assert_eq!(with(&name, bytes).unwrap().meta.weights_file, name);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn mismatched_checkpoints_are_errors() {
    let dir = scratch("mismatch");
    trained(&dir);
    let err = Agent::<usize>::load(&dir, 5, ActionSpace::Discrete { n: 2 }).unwrap_err();
    assert_eq!(
        err.to_string(),
        "checkpoint mismatch in `observation_len`: checkpoint has 4, current run has 5"
    );
    let err = Agent::<usize>::load(&dir, 4, ActionSpace::Discrete { n: 3 }).unwrap_err();
    assert!(
        matches!(&err, PpoError::CheckpointMismatch { what, .. } if what == "action_space"),
        "{err}"
    );
    let other = PpoConfig {
        hidden: 32,
        ..config()
    };
    let err = Ppo::resume_with_config(&dir, envs(2), other).err().unwrap();
    assert!(
        matches!(&err, PpoError::CheckpointMismatch { what, .. } if what.starts_with("shape of `")),
        "{err}"
    );
    let err = Ppo::resume(&dir, envs(3)).err().unwrap();
    assert!(
        matches!(err, PpoError::LengthMismatch { field: "envs", .. }),
        "{err}"
    );
    fs::remove_dir_all(&dir).unwrap();
}

/// A full disk (writes to `/dev/full` fail with ENOSPC) while the weights or
/// the sidecar are written: `save` is an error naming the file, the previous
/// checkpoint still loads, and once there is room again the next save works.
#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_keeps_the_previous_checkpoint() {
    use ris_uav_ppo::Checkpoint;
    let dir = scratch("full-disk");
    let mut ppo = trained(&dir);
    // The weights' temporary file, then the sidecar's, on a full disk.
    for temporary in [
        |next: u64| format!(".weights-{next:08}.safetensors.tmp"),
        |_: u64| format!(".{SIDECAR}.tmp"),
    ] {
        let saved = ppo.iteration();
        ppo.train_iteration().unwrap();
        let name = temporary(ppo.iteration());
        let full = dir.join(&name);
        std::os::unix::fs::symlink("/dev/full", &full).unwrap();
        let err = ppo.save(&dir).unwrap_err().to_string();
        assert!(err.contains(&name), "{name}: {err}");
        assert_eq!(
            Checkpoint::read(&dir).unwrap().meta.iteration,
            saved,
            "{name}"
        );
        Agent::<usize>::load(&dir, 4, ActionSpace::Discrete { n: 2 }).unwrap();
        // Room again: the next save is the checkpoint.
        fs::remove_file(&full).unwrap();
        ppo.save(&dir).unwrap();
        assert_eq!(
            Checkpoint::read(&dir).unwrap().meta.iteration,
            ppo.iteration()
        );
    }
}

/// The parameter count computed from an agent's widths equals the number of
/// values its variable store holds, for MLPs of several depths and widths.
#[test]
fn parameter_counts_match_the_built_agents() {
    use ris_uav_ppo::{AgentShape, PolicyArch};
    let numel =
        |vs: &tch::nn::VarStore| -> u64 { vs.variables().values().map(|t| t.numel() as u64).sum() };
    for (hidden, hidden_layers, space) in [
        (64, 2, ActionSpace::Discrete { n: 2 }),
        (7, 1, ActionSpace::Discrete { n: 5 }),
        (3, 4, ActionSpace::Discrete { n: 1 }),
    ] {
        let shape = AgentShape {
            observation_len: 9,
            action_space: space,
            hidden,
            hidden_layers,
            arch: PolicyArch::Mlp,
            item_hidden: 64,
            item_layout: None,
            policy_inputs: None,
        };
        let agent: Agent<usize> = Agent::new(shape.clone(), 0).unwrap();
        assert_eq!(
            shape.parameter_count().unwrap(),
            numel(agent.var_store()),
            "{shape:?}"
        );
    }
}

/// A sidecar altered to describe a far larger agent (widest and deepest
/// networks the configuration allows, or a huge observation) is refused
/// before that agent is built, naming the weights file and both counts.
#[test]
fn a_sidecar_describing_more_parameters_than_stored_is_an_error() {
    use ris_uav_ppo::{Checkpoint, MAX_HIDDEN, MAX_HIDDEN_LAYERS};
    let dir = scratch("oversized");
    trained(&dir);
    let sidecar = dir.join(SIDECAR);
    let original = fs::read_to_string(&sidecar).unwrap();
    let altered = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut meta: serde_json::Value = serde_json::from_str(&original).unwrap();
        edit(&mut meta);
        fs::write(&sidecar, serde_json::to_string(&meta).unwrap()).unwrap();
        Checkpoint::read(&dir).unwrap().agent::<usize>()
    };
    let edits: [&dyn Fn(&mut serde_json::Value); 3] = [
        &|m| {
            m["config"]["hidden"] = MAX_HIDDEN.into();
            m["config"]["hidden_layers"] = MAX_HIDDEN_LAYERS.into();
        },
        &|m| m["observation_len"] = 1_000_000_000u64.into(),
        &|m| m["observation_len"] = u64::MAX.into(),
    ];
    for edit in edits {
        let err = altered(edit).unwrap_err();
        let text = err.to_string();
        assert!(
            matches!(err, PpoError::Checkpoint { .. })
                && text.contains("network parameters, the weights file holds")
                && text.contains(".safetensors"),
            "{text}"
        );
    }
    // The unaltered sidecar still loads.
    fs::write(&sidecar, &original).unwrap();
    Checkpoint::read(&dir).unwrap().agent::<usize>().unwrap();
    fs::remove_dir_all(&dir).unwrap();
}

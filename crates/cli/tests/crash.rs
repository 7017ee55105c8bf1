//! Crash safety of training: `ris-uav train` killed (SIGKILL) at seeded random
//! moments, then run again with the same command and `--resume`, ends exactly
//! where the uninterrupted run ends: the same curve (wall times aside), the
//! same final weights and the same evaluations. For both formulations; for
//! ours (the learned controller) the kills land in the imitation phase too.
//! Every checkpoint a kill leaves is complete.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ris_uav::ppo::Checkpoint;

/// Rounds of kills per formulation: one kill each, a second one in every
/// other round (a resume killed too).
const ROUNDS: usize = 20;

/// The command of a run into `dir`: `flags`, then `--resume` (which starts
/// the run when `dir` holds none yet, so it is the one command to repeat).
fn train(dir: &Path, flags: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_ris-uav"));
    command.args(["train", "--out", dir.to_str().unwrap(), "--quiet"]);
    command.args(flags).arg("--resume");
    command.stdout(Stdio::null()).stderr(Stdio::piped());
    command
}

fn succeeds(mut command: Command, what: &str) -> Output {
    let out = command.output().unwrap();
    assert!(
        out.status.success(),
        "{what}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// What a finished run leaves: its iteration, its final weights and its
/// curve without the wall-time column.
fn outcome(dir: &Path) -> (u64, Vec<u8>, String) {
    let checkpoint = Checkpoint::read(dir).unwrap();
    let weights = std::fs::read(dir.join(&checkpoint.meta.weights_file)).unwrap();
    let csv = std::fs::read_to_string(dir.join("train.csv")).unwrap();
    let curve = csv
        .lines()
        .map(|line| line.rsplit_once(',').map_or(line, |(head, _wall)| head))
        .collect::<Vec<_>>()
        .join("\n");
    (checkpoint.meta.iteration, weights, curve)
}

/// Where a kill found a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Killed {
    /// Starting up: no directory yet.
    StartingUp,
    /// Past start-up (the directory is created just before the imitation of
    /// ours, or the first PPO iteration of the paper's), before the first
    /// checkpoint.
    BeforeFirstCheckpoint,
    /// With a complete checkpoint at this iteration.
    At(u64),
}

/// Spawns `command` and kills it (SIGKILL) after `seconds`.
fn kill_after(mut command: Command, dir: &Path, seconds: f64) -> Killed {
    let mut child = command.spawn().unwrap();
    std::thread::sleep(Duration::from_secs_f64(seconds));
    let _ = child.kill();
    let _ = child.wait();
    if dir.join("run.json").exists() {
        let checkpoint = Checkpoint::read(dir)
            .unwrap_or_else(|e| panic!("a kill left an incomplete checkpoint: {e}"));
        Killed::At(checkpoint.meta.iteration)
    } else if dir.exists() {
        Killed::BeforeFirstCheckpoint
    } else {
        Killed::StartingUp
    }
}

/// The uninterrupted run of `flags` in `root/reference`, its wall time and
/// when its first checkpoint appeared; then `ROUNDS` runs killed at seeded
/// moments, each finished by the same command, equal to it. Returns the
/// kills that landed past start-up before the first checkpoint, and those
/// that left a run in the middle.
fn killed_runs_end_as_the_uninterrupted_one(root: &Path, flags: &[&str], seed: u64) -> (u32, u32) {
    let _ = std::fs::remove_dir_all(root);
    let reference = root.join("reference");
    let started = Instant::now();
    let mut child = train(&reference, flags).spawn().unwrap();
    let mut first = None;
    while child.try_wait().unwrap().is_none() {
        if first.is_none() && reference.join("run.json").exists() {
            first = Some(started.elapsed());
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let wall = started.elapsed().as_secs_f64();
    let first = first.map_or(wall / 2.0, |t| t.as_secs_f64());
    let expected = outcome(&reference);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut before_first, mut mid_run) = (0, 0);
    for round in 0..ROUNDS {
        let dir = root.join(format!("killed-{round}"));
        let _ = std::fs::remove_dir_all(&dir);
        let kills = 1 + round % 2;
        for _ in 0..kills {
            // A quarter of the kills before the first checkpoint of a fresh
            // run, the others while it trains (or just after it ended).
            let seconds = if round % 4 == 0 {
                rng.random_range(0.0..first)
            } else {
                rng.random_range(0.0..wall * 1.05)
            };
            match kill_after(train(&dir, flags), &dir, seconds) {
                Killed::BeforeFirstCheckpoint => before_first += 1,
                Killed::At(at) if at < expected.0 => mid_run += 1,
                Killed::StartingUp | Killed::At(_) => {}
            }
        }
        succeeds(train(&dir, flags), "the same command after the kills");
        let got = outcome(&dir);
        assert_eq!(got.0, expected.0, "round {round}: final iteration");
        assert_eq!(got.2, expected.2, "round {round}: the curve");
        assert!(
            got.1 == expected.1,
            "round {round}: the final weights differ"
        );
    }
    eprintln!(
        "{}: {before_first} kills past start-up before the first checkpoint, {mid_run} mid-run",
        root.display()
    );
    // The evaluations of a killed run are the uninterrupted one's.
    let evaluate = |dir: &Path| {
        let mut command = Command::new(env!("CARGO_BIN_EXE_ris-uav"));
        command.args([
            "evaluate",
            "--checkpoint",
            dir.to_str().unwrap(),
            "--seeds",
            "100..103",
            "--format",
            "csv",
        ]);
        succeeds(command, "evaluate").stdout
    };
    assert_eq!(evaluate(&root.join("killed-1")), evaluate(&reference));
    (before_first, mid_run)
}

#[cfg(unix)]
#[test]
fn the_paper_formulation_killed_anywhere_ends_as_the_uninterrupted_run() {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-crash-paper");
    // 16 iterations of 512 steps (4 environments x 128).
    let flags = [
        "--formulation",
        "paper",
        "--preset",
        "fig4",
        "--steps",
        "8192",
        "--seed",
        "5",
        "--checkpoint-every",
        "1",
    ];
    let (_, mid_run) = killed_runs_end_as_the_uninterrupted_one(&root, &flags, 2026);
    assert!(mid_run >= 3, "{mid_run} mid-run kills");
}

/// The learned controller: past start-up, the time before the first
/// checkpoint is the planner's demonstrations and the imitation, so the kills
/// counted there land in the imitation phase.
#[cfg(unix)]
#[test]
fn the_controller_killed_anywhere_even_while_imitating_ends_as_the_uninterrupted_run() {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-crash-ours");
    std::fs::create_dir_all(&root).unwrap();
    let config = root.with_extension("toml");
    std::fs::write(
        &config,
        "teacher_episodes = 24\nimitation_epochs = 4\nimitation_minibatch = 100\n",
    )
    .unwrap();
    // 30 PPO iterations of 800 steps (8 environments x 100) after imitation.
    let flags = [
        "--preset",
        "fig4",
        "--controller-config",
        config.to_str().unwrap(),
        "--steps",
        "24000",
        "--seed",
        "2",
        "--checkpoint-every",
        "1",
    ];
    let (before_first, mid_run) = killed_runs_end_as_the_uninterrupted_one(&root, &flags, 2027);
    assert!(
        before_first >= 2,
        "{before_first} kills during the imitation"
    );
    assert!(mid_run >= 3, "{mid_run} mid-run kills");
}

//! Crash safety of training: `ris-uav train` killed (SIGKILL) at seeded random
//! moments always leaves a directory that either resumes or starts again, its
//! checkpoint is always complete, and a resume continues exactly as an
//! uninterrupted run from that checkpoint does.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use ris_uav::ppo::Checkpoint;

/// Iterations of the run: 16 of 512 steps (4 environments x 128).
const STEPS: &str = "8192";

fn train(dir: &Path, resume: bool) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_ris-uav"));
    command.args(["train", "--out", dir.to_str().unwrap(), "--quiet"]);
    if resume {
        command.arg("--resume");
    } else {
        command.args([
            "--formulation",
            "paper",
            "--preset",
            "fig4",
            "--steps",
            STEPS,
            "--seed",
            "5",
            "--checkpoint-every",
            "1",
        ]);
    }
    command.stdout(Stdio::null()).stderr(Stdio::piped());
    command
}

fn succeeds(mut command: Command, what: &str) {
    let out = command.output().unwrap();
    assert!(
        out.status.success(),
        "{what}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn copy_dir(from: &Path, to: &Path) {
    let _ = std::fs::remove_dir_all(to);
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), to.join(entry.file_name())).unwrap();
    }
}

/// The final weights of the run in `dir` and its iteration.
fn final_state(dir: &Path) -> (u64, Vec<u8>) {
    let checkpoint = Checkpoint::read(dir).unwrap();
    let weights = std::fs::read(dir.join(&checkpoint.meta.weights_file)).unwrap();
    (checkpoint.meta.iteration, weights)
}

#[cfg(unix)]
#[test]
fn training_killed_anywhere_resumes_or_restarts() {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-crash");
    let _ = std::fs::remove_dir_all(&root);
    // An uninterrupted run, for its length, its wall time and when its first
    // checkpoint appears (start-up, with libtorch loaded twice, is most of a
    // short run).
    let reference = root.join("reference");
    let started = Instant::now();
    let mut child = train(&reference, false).spawn().unwrap();
    let mut first = None;
    while child.try_wait().unwrap().is_none() {
        if first.is_none() && reference.join("run.json").exists() {
            first = Some(started.elapsed());
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let wall = started.elapsed();
    let first = first.unwrap_or(wall / 2).as_secs_f64();
    let (iterations, _) = final_state(&reference);
    assert_eq!(iterations, 16);
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let mut resumed_mid_run = 0;
    for round in 0..20 {
        let dir = root.join(format!("killed-{round}"));
        let _ = std::fs::remove_dir_all(&dir);
        let mut child = train(&dir, false).spawn().unwrap();
        // A quarter of the kills before the first checkpoint, the others
        // while it trains (or just after it ended).
        let seconds = if round % 4 == 0 {
            rng.random_range(0.0..first)
        } else {
            rng.random_range(first..wall.as_secs_f64() * 1.05)
        };
        std::thread::sleep(std::time::Duration::from_secs_f64(seconds));
        let _ = child.kill();
        let _ = child.wait();
        if !dir.join("run.json").exists() {
            // Killed before its first checkpoint: the same command starts it
            // again, whatever the killed process left behind.
            succeeds(train(&dir, false), "start again");
            assert_eq!(final_state(&dir).0, iterations);
            continue;
        }
        // A run: its checkpoint is complete (weights match the sidecar's
        // length and hash), at some iteration of the run.
        let checkpoint = Checkpoint::read(&dir).unwrap_or_else(|e| panic!("round {round}: {e}"));
        let at = checkpoint.meta.iteration;
        assert!(at <= iterations, "round {round}: iteration {at}");
        if at > 0 && at < iterations {
            resumed_mid_run += 1;
        }
        // Resumed after the kill, and resumed from a copy of the same
        // checkpoint (an uninterrupted run from it): the same final weights.
        let copy = root.join(format!("copy-{round}"));
        copy_dir(&dir, &copy);
        succeeds(train(&dir, true), "resume after the kill");
        succeeds(train(&copy, true), "resume of the copy");
        let (after, weights) = final_state(&dir);
        assert_eq!(after, iterations, "round {round}");
        assert_eq!(final_state(&copy), (after, weights), "round {round}");
    }
    // Enough kills landed in the middle of the training.
    assert!(resumed_mid_run >= 3, "{resumed_mid_run} mid-run kills");
}

//! `ris-uav reproduce` and `ris-uav merge` on a tiny budget: shards merged by
//! the CLI equal the unsharded run byte for byte, for both regimes, and bad
//! flags are usage errors.

use std::path::PathBuf;
use std::process::{Command, Output};

fn ris_uav(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ris-uav"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("cli-reproduce")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn ok(args: &[&str]) {
    let out = ris_uav(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

const TINY: [&str; 14] = [
    "--quick",
    "--seeds",
    "2",
    "--steps",
    "400",
    "--teacher-episodes",
    "3",
    "--controller-steps",
    "800",
    "--training-seeds",
    "2",
    "--threads",
    "2",
    "--quiet",
];

#[test]
fn sharded_reproduce_then_merge_equals_the_unsharded_run() {
    let whole = scratch("whole");
    let mut args = vec![
        "reproduce",
        "fig5",
        "fig3",
        "--out",
        whole.to_str().unwrap(),
    ];
    args.extend(TINY);
    ok(&args);
    let shards: Vec<PathBuf> = (0..2).map(|k| scratch(&format!("shard-{k}"))).collect();
    for (k, dir) in shards.iter().enumerate() {
        let shard = format!("{k}/2");
        let mut args = vec![
            "reproduce",
            "fig5",
            "fig3",
            "--shard",
            &shard,
            "--out",
            dir.to_str().unwrap(),
        ];
        args.extend(TINY);
        ok(&args);
    }
    let merged = scratch("merged");
    ok(&[
        "merge",
        "--out",
        merged.to_str().unwrap(),
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
    ]);
    for preset in ["paper", "ris-regime"] {
        for f in [
            "elements/episodes.csv",
            "elements/episodes.json",
            "elements/fig5.csv",
            "elements/fig8.svg",
            "elements/fig5-seeds.csv",
            "elements/training.csv",
            "elements/fig3.svg",
        ] {
            let f = format!("{preset}/{f}");
            let a = std::fs::read(whole.join(&f)).unwrap_or_else(|e| panic!("{f}: {e}"));
            let b = std::fs::read(merged.join(&f)).unwrap_or_else(|e| panic!("{f}: {e}"));
            assert!(a == b, "{f} differs after merge");
        }
        let rows = std::fs::read_to_string(whole.join(preset).join("elements/fig5.csv")).unwrap();
        // Nine methods (the planner and the bound included) at five points.
        assert_eq!(rows.lines().count(), 1 + 9 * 5);
    }
    // claims.md of both regimes, the same from the shards.
    let claims = std::fs::read_to_string(whole.join("claims.md")).unwrap();
    assert!(claims.contains("| paper |") && claims.contains("| ris-regime |"));
    assert_eq!(
        claims,
        std::fs::read_to_string(merged.join("claims.md")).unwrap()
    );
    // The regimes are different worlds: the same seeds give other episodes.
    let episodes =
        |preset: &str| std::fs::read(whole.join(preset).join("elements/episodes.csv")).unwrap();
    assert_ne!(episodes("paper"), episodes("ris-regime"));
    // One regime alone writes only its own directory.
    let paper = scratch("paper-only");
    let mut args = vec![
        "reproduce",
        "fig5",
        "--preset",
        "paper",
        "--out",
        paper.to_str().unwrap(),
    ];
    args.extend(TINY);
    ok(&args);
    assert!(paper.join("paper/elements/fig5.csv").exists());
    assert!(!paper.join("ris-regime").exists());
    assert_eq!(
        std::fs::read(paper.join("paper/elements/episodes.csv")).unwrap(),
        episodes("paper")
    );
}

#[test]
fn bad_shards_and_missing_inputs_are_rejected() {
    let out = ris_uav(&[
        "reproduce",
        "fig5",
        "--shard",
        "2/2",
        "--out",
        "/nonexistent",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("shard"));
    let out = ris_uav(&["reproduce", "fig9", "--out", "/nonexistent"]);
    assert_eq!(out.status.code(), Some(2));
    let empty = scratch("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let merge_empty = || {
        ris_uav(&[
            "merge",
            "--out",
            scratch("nothing").to_str().unwrap(),
            empty.to_str().unwrap(),
        ])
    };
    let out = merge_empty();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no preset directory"));
    // A preset directory without data is refused too.
    std::fs::create_dir_all(empty.join("paper")).unwrap();
    let out = merge_empty();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no experiment data"));
    let out = ris_uav(&["reproduce", "--preset", "fig4", "--out", "/nonexistent"]);
    assert_eq!(out.status.code(), Some(2));
}

/// Every file under `dir`, relative to it, sorted.
fn files(dir: &std::path::Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                out.push(path.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

/// A reproduction killed (SIGKILL) at seeded moments and continued with
/// `--resume` ends with exactly the files of an uninterrupted run, byte for
/// byte, and no progress directory left behind.
#[test]
fn a_killed_reproduction_resumes_to_the_same_files() {
    let args = |out: &PathBuf, resume: bool| {
        let mut a: Vec<String> = ["reproduce", "fig5", "--preset", "paper", "--out"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        a.push(out.to_str().unwrap().to_string());
        a.extend(TINY.iter().map(|s| s.to_string()));
        if resume {
            a.push("--resume".into());
        }
        a
    };
    let whole = scratch("resume-whole");
    let started = std::time::Instant::now();
    let out = ris_uav(
        &args(&whole, false)
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let full = started.elapsed();
    let expected = files(&whole);
    assert!(expected.iter().any(|f| f.ends_with("episodes.csv")));
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    for k in 0..4 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let moment = full.mul_f64(0.1 + 0.8 * (state % 1000) as f64 / 1000.0);
        let dir = scratch(&format!("resume-{k}"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_ris-uav"))
            .args(args(&dir, false))
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(moment);
        let _ = child.kill();
        child.wait().unwrap();
        let resumed = ris_uav(
            &args(&dir, true)
                .iter()
                .map(String::as_str)
                .collect::<Vec<_>>(),
        );
        assert!(
            resumed.status.success(),
            "kill {k} at {moment:?}: {}",
            String::from_utf8_lossy(&resumed.stderr)
        );
        assert_eq!(files(&dir), expected, "kill {k} at {moment:?}");
        for f in &expected {
            assert!(
                std::fs::read(dir.join(f)).unwrap() == std::fs::read(whole.join(f)).unwrap(),
                "kill {k} at {moment:?}: {} differs",
                f.display()
            );
        }
    }
}

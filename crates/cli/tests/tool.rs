//! The CLI as a tool for other programs: start-up without libtorch, JSON-lines
//! streams, and the summaries over seeds.

use std::io::Write;
use std::process::{Command, Output, Stdio};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ris-uav"))
}

/// Runs `ris-uav args` with `stdin` as its standard input.
fn piped(args: &[&str], stdin: &str) -> Output {
    let mut child = bin()
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut input = child.stdin.take().unwrap();
    let text = stdin.to_string();
    let writer = std::thread::spawn(move || input.write_all(text.as_bytes()));
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap().unwrap();
    out
}

/// The dynamic loader's account of the libraries a run of `command` loads.
fn loaded_libraries(mut command: Command) -> String {
    let out = command.env("LD_DEBUG", "libs").output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The non-training subcommands never load libtorch; the training half does
/// (the check can see it).
#[cfg(all(target_os = "linux", target_env = "gnu"))]
#[test]
fn light_subcommands_start_without_libtorch() {
    for args in [
        vec!["presets"],
        vec!["preset", "show", "paper"],
        vec!["link-budget", "--max-distance-m", "50", "--step-m", "25"],
        vec!["simulate", "--preset", "fig4", "--seeds", "0"],
    ] {
        let mut command = bin();
        command.args(&args);
        let libs = loaded_libraries(command);
        assert!(libs.contains("libc.so"), "{args:?}: LD_DEBUG saw nothing");
        assert!(
            !libs.contains("find library=libtorch"),
            "{args:?} loaded libtorch"
        );
    }
    let mut torch = Command::new(env!("CARGO_BIN_EXE_ris-uav-torch"));
    torch.arg("--version");
    assert!(loaded_libraries(torch).contains("find library=libtorch_cpu"));
}

/// A random phase problem as `optimise` takes it.
fn problem(rng: &mut ChaCha8Rng, method: &str) -> Value {
    let (k, m) = (rng.random_range(1..4), rng.random_range(2..9));
    let c =
        |rng: &mut ChaCha8Rng| json!([rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)]);
    json!({
        "problem": {
            "direct": (0..k).map(|_| c(rng)).collect::<Vec<_>>(),
            "cascaded": (0..k * m).map(|_| c(rng)).collect::<Vec<_>>(),
            "snr_scale": (0..k).map(|_| rng.random_range(1.0..100.0)).collect::<Vec<_>>(),
        },
        "bits": rng.random_range(1..3),
        "method": method,
        "seed": rng.random_range(0..1000),
    })
}

/// A caller that sends one request and waits for its answer before the
/// next is answered every time: the stream flushes while it waits for input.
#[test]
fn jsonl_answers_a_caller_that_waits_for_each_answer() {
    use std::io::BufRead;
    let mut child = bin()
        .args(["optimise", "--jsonl"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut input = child.stdin.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    let output = child.stdout.take().unwrap();
    std::thread::spawn(move || {
        for line in std::io::BufReader::new(output).lines() {
            if tx.send(line.unwrap()).is_err() {
                return;
            }
        }
    });
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for round in 0..20 {
        let request = problem(&mut rng, "bcd");
        writeln!(input, "{request}").unwrap();
        input.flush().unwrap();
        let answer = rx
            .recv_timeout(std::time::Duration::from_secs(20))
            .unwrap_or_else(|e| panic!("no answer to request {round}: {e}"));
        let answer: Value = serde_json::from_str(&answer).unwrap();
        assert_eq!(answer["method"], "bcd", "{answer}");
    }
    drop(input);
    assert!(child.wait().unwrap().success());
}

/// 1 000 problems through one `--jsonl` process get the answers of 1 000
/// single `optimise` calls, in order.
#[test]
fn jsonl_stream_equals_single_calls() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let methods = ["bcd", "exhaustive", "exact", "random", "quantised"];
    let problems: Vec<Value> = (0..1000)
        .map(|i| problem(&mut rng, methods[i % methods.len()]))
        .map(|mut p| {
            // The exact optimum is for one device.
            if p["method"] == "exact" {
                let m = p["problem"]["cascaded"].as_array().unwrap().len()
                    / p["problem"]["direct"].as_array().unwrap().len();
                p["problem"]["direct"] = json!([[0.5, -0.1]]);
                p["problem"]["cascaded"] = json!(vec![[0.2, 0.3]; m]);
                p["problem"]["snr_scale"] = json!([10.0]);
            }
            p
        })
        .collect();
    let stream: String = problems.iter().map(|p| p.to_string() + "\n").collect();
    let out = piped(&["optimise", "--jsonl"], &stream);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let answers: Vec<Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(answers.len(), problems.len());
    for (i, (p, streamed)) in problems.iter().zip(&answers).enumerate() {
        let single = piped(&["optimise", "--input", "-"], &p.to_string());
        assert!(single.status.success(), "problem {i}");
        let single: Value = serde_json::from_slice(&single.stdout).unwrap();
        assert_eq!(&single, streamed, "problem {i}");
    }
}

/// Bad lines in a stream are answered with their line number and the field;
/// every good line is still answered; the exit status reports the failures.
#[test]
fn jsonl_reports_bad_lines_and_goes_on() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let good = |rng: &mut ChaCha8Rng| problem(rng, "bcd").to_string();
    let mut missing = problem(&mut rng, "bcd");
    missing.as_object_mut().unwrap().remove("bits");
    let lines = [
        good(&mut rng),
        "not json".to_string(),
        good(&mut rng),
        missing.to_string(),
        json!({"problem": problem(&mut rng, "bcd")["problem"], "bits": 0, "method": "bcd"})
            .to_string(),
        good(&mut rng),
    ];
    let out = piped(&["optimise", "--jsonl"], &(lines.join("\n") + "\n"));
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("3 line(s) failed"));
    let answers: Vec<Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(answers.len(), 6);
    for i in [0, 2, 5] {
        assert!(
            answers[i]["indices"].is_array(),
            "line {}: {}",
            i + 1,
            answers[i]
        );
    }
    assert_eq!(answers[1]["line"], 2);
    assert_eq!(answers[3]["line"], 4);
    assert!(answers[3]["error"].as_str().unwrap().contains("bits"));
    assert_eq!(answers[4]["line"], 5);
    assert!(
        answers[4]["error"].as_str().unwrap().contains("bits"),
        "{}",
        answers[4]
    );
}

/// `channel --jsonl` answers as single calls do, across scenario seeds.
#[test]
fn channel_stream_equals_single_calls() {
    let requests = [
        (0u64, [10.0, 20.0], vec![0usize, 3]),
        (0, [-5.0, 40.5], vec![7]),
        (2, [0.0, 0.0], vec![1, 2, 4]),
    ];
    let stream: String = requests
        .iter()
        .map(|(seed, uav, devices)| {
            json!({"uav": uav, "devices": devices, "seed": seed}).to_string() + "\n"
        })
        .collect::<String>()
        + "{\"uav\": [1, 2], \"devices\": [9999]}\n";
    let out = piped(&["channel", "--preset", "fig4", "--jsonl"], &stream);
    assert_eq!(out.status.code(), Some(1));
    let answers: Vec<Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(answers.len(), 4);
    for ((seed, uav, devices), streamed) in requests.iter().zip(&answers) {
        let devices: Vec<String> = devices.iter().map(|d| d.to_string()).collect();
        let single = bin()
            .args([
                "channel",
                "--preset",
                "fig4",
                "--seed",
                &seed.to_string(),
                "--uav",
                &format!("{},{}", uav[0], uav[1]),
                "--devices",
                &devices.join(","),
            ])
            .output()
            .unwrap();
        assert!(single.status.success());
        let single: Value = serde_json::from_slice(&single.stdout).unwrap();
        assert_eq!(&single, streamed);
    }
    assert_eq!(answers[3]["line"], 4);
}

/// The summary's mean, sd and 95 % interval equal those computed by hand
/// from the rows, in JSON and as CSV rows; a table ends with them.
#[test]
fn summaries_equal_the_rows_by_hand() {
    let args = ["simulate", "--preset", "fig4", "--seeds", "0..5"];
    let out = bin()
        .args(args)
        .args(["--format", "json", "--summary"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 5);
    // Student's t, 97.5 %, 4 degrees of freedom.
    let t4 = 2.776_445_105_197_799;
    for metric in ["served", "energy_j", "bits_received"] {
        let x: Vec<f64> = rows.iter().map(|r| r[metric].as_f64().unwrap()).collect();
        let mean = x.iter().sum::<f64>() / 5.0;
        let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 4.0).sqrt();
        let s = &v["summary"][metric];
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
        assert_eq!(s["n"], 5);
        assert!(close(s["mean"].as_f64().unwrap(), mean), "{metric}");
        assert!(close(s["sd"].as_f64().unwrap(), sd), "{metric}");
        let half = t4 * sd / 5f64.sqrt();
        assert!(
            close(s["ci95"][0].as_f64().unwrap(), mean - half),
            "{metric}"
        );
        assert!(
            close(s["ci95"][1].as_f64().unwrap(), mean + half),
            "{metric}"
        );
    }
    assert!(v["summary"].get("seed").is_none());
    // Without --summary the JSON stays the bare array of rows.
    let plain: Value = serde_json::from_slice(
        &bin()
            .args(args)
            .args(["--format", "json"])
            .output()
            .unwrap()
            .stdout,
    )
    .unwrap();
    assert_eq!(plain.as_array().unwrap(), rows);
    // CSV: the rows, then mean, sd, ci95_low, ci95_high.
    let csv = bin()
        .args(args)
        .args(["--format", "csv", "--summary"])
        .output()
        .unwrap();
    let text = String::from_utf8(csv.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + 5 + 4);
    let header: Vec<&str> = lines[0].split(',').collect();
    let served = header.iter().position(|&h| h == "served").unwrap();
    let mean_row: Vec<&str> = lines[6].split(',').collect();
    assert_eq!(mean_row[0], "mean");
    let served_mean: f64 = mean_row[served].parse().unwrap();
    assert_eq!(
        served_mean,
        v["summary"]["served"]["mean"].as_f64().unwrap()
    );
    assert!(lines[9].starts_with("ci95_high,"));
    // A table ends with the four summary rows.
    let table = String::from_utf8(bin().args(args).output().unwrap().stdout).unwrap();
    let last: Vec<&str> = table.lines().rev().take(4).collect();
    assert!(last[0].trim_start().starts_with("ci95_high"));
    assert!(last[3].trim_start().starts_with("mean"));
}

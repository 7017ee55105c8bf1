//! The census of bad command lines: each case runs the `ris-uav` binary and
//! checks the exit code (2 for a usage error, 1 for a bad value or file) and
//! that stderr names the field or flag and the value, without a panic. The
//! sizes a command line controls (seed ranges, link-budget rows, and through
//! a config the scenario sizes) are tested at their limit and just past it.

use std::path::PathBuf;
use std::process::{Command, Output};

fn ris_uav(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ris-uav"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// A scratch file under the target directory, unique per test.
fn scratch(name: &str, text: &str) -> String {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-bad-inputs");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

/// Runs `args`, asserting exit code `code` and a stderr containing every
/// needle; a failure (code 1) must be one line.
fn fails(args: &[&str], code: i32, needles: &[&str]) {
    let out = ris_uav(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{args:?}: {stderr}");
    for needle in needles {
        assert!(
            stderr.contains(needle),
            "{args:?}: {stderr:?} lacks {needle:?}"
        );
    }
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    if code == 1 {
        assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
    }
}

/// Runs `args`, asserting success.
fn succeeds(args: &[&str]) {
    let out = ris_uav(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Runs `simulate` on a config whose TOML is `toml`.
fn simulate_config(name: &str, toml: &str, needles: &[&str]) {
    let path = scratch(name, toml);
    fails(
        &[
            "simulate",
            "--config",
            &path,
            "--seeds",
            "0",
            "--policy",
            "stationary",
        ],
        1,
        needles,
    );
}

/// Runs `optimise` on the JSON request `json`.
fn optimise_input(name: &str, json: &str, needles: &[&str]) {
    let path = scratch(name, json);
    fails(&["optimise", "--input", &path], 1, needles);
}

// simulate: usage errors (exit 2).

#[test]
fn simulate_empty_seed_range() {
    fails(
        &["simulate", "--seeds", "5..5"],
        2,
        &["seed range `5..5` is empty"],
    );
}

#[test]
fn simulate_seed_range_past_the_maximum() {
    fails(
        &["simulate", "--seeds", "0..10000001"],
        2,
        &["`0..10000001`", "more than 10,000,000 seeds"],
    );
}

#[test]
fn simulate_seed_range_at_the_maximum_parses() {
    let seeds = ris_uav_cli::args::parse_seeds("0..10000000").unwrap();
    assert_eq!(seeds.0.len() as u64, ris_uav_cli::args::MAX_SEEDS);
}

#[test]
fn simulate_seed_list_with_a_word() {
    fails(
        &["simulate", "--seeds", "1,two"],
        2,
        &["`1,two` is not a seed list"],
    );
}

#[test]
fn simulate_negative_seed() {
    fails(&["simulate", "--seeds=-1"], 2, &["`-1` is not a seed list"]);
}

#[test]
fn simulate_unknown_phase_method() {
    fails(&["simulate", "--phases", "warp"], 2, &["warp"]);
}

#[test]
fn simulate_unknown_channel_model() {
    fails(&["simulate", "--channel", "rayleigh"], 2, &["rayleigh"]);
}

#[test]
fn simulate_unknown_objective() {
    fails(&["simulate", "--objective", "fame"], 2, &["fame"]);
}

#[test]
fn simulate_nan_rician_factor() {
    fails(
        &["simulate", "--rician-k-db", "nan", "--seeds", "0"],
        1,
        &["`channel.rician_k_db` = NaN"],
    );
}

#[test]
fn simulate_negative_aoi_miss_penalty() {
    fails(&["simulate", "--aoi-miss-penalty=-3"], 2, &["-3"]);
}

#[test]
fn simulate_unknown_planner_budget() {
    fails(&["simulate", "--planner-budget", "medium"], 2, &["medium"]);
}

#[test]
fn simulate_unknown_format() {
    fails(&["simulate", "--format", "yaml"], 2, &["yaml"]);
}

#[test]
fn simulate_config_and_preset_together() {
    fails(
        &["simulate", "--config", "a.toml", "--preset", "paper"],
        2,
        &["cannot be used with"],
    );
}

// simulate: bad configs (exit 1), each naming the field and the value.

#[test]
fn simulate_zero_devices() {
    simulate_config(
        "zero-devices.toml",
        "[devices]\ncount = 0\n",
        &["`devices.count` = 0"],
    );
}

#[test]
fn simulate_devices_past_the_maximum() {
    simulate_config(
        "many-devices.toml",
        "[devices]\ncount = 10001\n",
        &["`devices.count` = 10001", "1..=10000"],
    );
}

#[test]
fn simulate_horizon_past_the_maximum() {
    simulate_config(
        "long-horizon.toml",
        "[time]\nhorizon_slots = 1000001\n",
        &["`time.horizon_slots` = 1000001", "1..=1000000"],
    );
}

#[test]
fn simulate_channels_past_the_maximum() {
    simulate_config(
        "many-channels.toml",
        "[radio]\nchannels = 65\n",
        &["`radio.channels` = 65", "1..=64"],
    );
}

#[test]
fn simulate_elements_past_the_maximum() {
    simulate_config(
        "many-elements.toml",
        "[ris]\nelements = 4097\n",
        &["`ris.elements` = 4097", "0..=4096"],
    );
}

#[test]
fn simulate_bits_past_the_maximum() {
    simulate_config(
        "nine-bits.toml",
        "[ris]\nbits = 9\n",
        &["`ris.bits` = 9", "1..=8"],
    );
}

#[test]
fn simulate_nan_speed() {
    simulate_config(
        "nan-speed.toml",
        "[uav]\nspeed_m_s = nan\n",
        &["`uav.speed_m_s` = NaN"],
    );
}

#[test]
fn simulate_negative_bandwidth() {
    simulate_config(
        "bandwidth.toml",
        "[channel]\nbandwidth_hz = -1.0\n",
        &["`channel.bandwidth_hz` = -1"],
    );
}

#[test]
fn simulate_config_of_unknown_type() {
    let path = scratch("scenario.yaml", "devices: 3\n");
    fails(
        &["simulate", "--config", &path],
        1,
        &["unknown file type", "scenario.yaml"],
    );
}

#[test]
fn simulate_config_with_a_wrong_type() {
    simulate_config(
        "wrong-type.toml",
        "[devices]\ncount = \"many\"\n",
        &["TOML parse error at line 2"],
    );
}

#[test]
fn simulate_json_config_with_an_unknown_field() {
    let path = scratch("unknown.json", r#"{"radio": {"chanels": 3}}"#);
    fails(
        &["simulate", "--config", &path],
        1,
        &["JSON parse error", "chanels"],
    );
}

// link-budget.

#[test]
fn link_budget_zero_step() {
    fails(
        &["link-budget", "--step-m", "0"],
        1,
        &["--step-m must be a positive number of metres, got 0"],
    );
}

#[test]
fn link_budget_nan_step() {
    fails(
        &["link-budget", "--step-m", "nan"],
        1,
        &["--step-m", "got NaN"],
    );
}

#[test]
fn link_budget_negative_step() {
    fails(&["link-budget", "--step-m=-1"], 1, &["--step-m", "got -1"]);
}

#[test]
fn link_budget_negative_distance() {
    fails(
        &["link-budget", "--max-distance-m=-5"],
        1,
        &["--max-distance-m must be >= 0 metres, got -5"],
    );
}

#[test]
fn link_budget_rows_at_the_maximum() {
    assert_eq!(ris_uav_cli::link_budget::MAX_ROWS, 100_000);
    succeeds(&[
        "link-budget",
        "--max-distance-m",
        "99999",
        "--step-m",
        "1",
        "--format",
        "csv",
        "--elements",
        "1",
    ]);
}

#[test]
fn link_budget_rows_past_the_maximum() {
    fails(
        &["link-budget", "--max-distance-m", "100000", "--step-m", "1"],
        1,
        &["100001 rows asked for, more than 100000"],
    );
}

#[test]
fn link_budget_tiny_step_does_not_overflow() {
    fails(
        &["link-budget", "--step-m", "1e-300"],
        1,
        &["rows asked for"],
    );
}

#[test]
fn link_budget_elements_past_the_maximum() {
    fails(
        &["link-budget", "--elements", "4097"],
        1,
        &["M = 4097", "4096"],
    );
}

#[test]
fn link_budget_non_numeric_step() {
    fails(&["link-budget", "--step-m", "ten"], 2, &["ten"]);
}

#[test]
fn link_budget_unknown_preset() {
    fails(
        &["link-budget", "--preset", "fig9"],
        1,
        &["unknown preset `fig9`"],
    );
}

// channel.

#[test]
fn channel_nan_position() {
    fails(
        &["channel", "--uav", "nan,1", "--devices", "0"],
        2,
        &["`nan,1` is not a position"],
    );
}

#[test]
fn channel_infinite_position() {
    fails(
        &["channel", "--uav", "1,inf", "--devices", "0"],
        2,
        &["`1,inf` is not a position"],
    );
}

#[test]
fn channel_word_as_device_index() {
    fails(
        &["channel", "--uav", "1,2", "--devices", "0,x"],
        2,
        &["`x` is not a device index"],
    );
}

#[test]
fn channel_negative_device_index() {
    fails(
        &["channel", "--uav", "1,2", "--devices=-1"],
        2,
        &["`-1` is not a device index"],
    );
}

// optimise: bad requests (exit 1).

#[test]
fn optimise_without_devices() {
    optimise_input(
        "no-devices.json",
        r#"{"problem": {"direct": [], "cascaded": [], "snr_scale": []}, "bits": 2, "method": "bcd"}"#,
        &["direct has length 0"],
    );
}

#[test]
fn optimise_bits_past_the_maximum() {
    optimise_input(
        "bits9.json",
        r#"{"problem": {"direct": [[1, 0]], "cascaded": [[1, 0]], "snr_scale": [1]}, "bits": 9, "method": "bcd"}"#,
        &["bits = 9"],
    );
}

#[test]
fn optimise_negative_snr_scale() {
    optimise_input(
        "negative-snr.json",
        r#"{"problem": {"direct": [[1, 0]], "cascaded": [[1, 0]], "snr_scale": [-1]}, "bits": 2, "method": "bcd"}"#,
        &["snr_scale[0] = -1"],
    );
}

#[test]
fn optimise_short_snr_scale() {
    optimise_input(
        "short-snr.json",
        r#"{"problem": {"direct": [[1, 0], [1, 0]], "cascaded": [[1, 0], [1, 0]], "snr_scale": [1]}, "bits": 2, "method": "bcd"}"#,
        &["snr_scale has length 1", "(2)"],
    );
}

#[test]
fn optimise_unknown_field() {
    optimise_input(
        "unknown-field.json",
        r#"{"problem": {"direct": [[1, 0]], "cascaded": [[1, 0]], "snr_scale": [1]}, "bits": 2, "method": "bcd", "colour": 1}"#,
        &["colour"],
    );
}

#[test]
fn optimise_not_json() {
    optimise_input("not-json.json", "bits = 2\n", &["line 1"]);
}

#[test]
fn optimise_without_input() {
    fails(&["optimise"], 2, &["--input"]);
}

// presets and preset.

#[test]
fn presets_unknown_format() {
    fails(&["presets", "--format", "yaml"], 2, &["yaml"]);
}

#[test]
fn preset_show_unknown_name() {
    fails(&["preset", "show", "fig9"], 1, &["unknown preset `fig9`"]);
}

// reproduce (handed to ris-uav-torch).

#[test]
fn reproduce_shard_past_its_count() {
    fails(
        &["reproduce", "--shard", "3/2", "--out", "/nonexistent/out"],
        2,
        &["`shard` = 3/2", "k/n with n >= 1 and 0 <= k < n"],
    );
}

#[test]
fn reproduce_shard_of_zero_slices() {
    fails(
        &["reproduce", "--shard", "0/0", "--out", "/nonexistent/out"],
        2,
        &["`shard` = 0/0"],
    );
}

#[test]
fn reproduce_shard_without_a_slash() {
    fails(
        &["reproduce", "--shard", "1", "--out", "/nonexistent/out"],
        2,
        &["`shard` = 1"],
    );
}

#[test]
fn reproduce_unknown_figure() {
    fails(
        &["reproduce", "fig9", "--out", "/nonexistent/out"],
        2,
        &["fig9"],
    );
}

#[test]
fn reproduce_future_with_a_paper_figure() {
    fails(
        &["reproduce", "future", "fig5", "--out", "/nonexistent/out"],
        1,
        &["`future` goes alone"],
    );
}

#[test]
fn reproduce_future_with_a_preset() {
    fails(
        &[
            "reproduce",
            "future",
            "--preset",
            "paper",
            "--out",
            "/nonexistent/out",
        ],
        1,
        &["--preset", "both channel regimes"],
    );
}

#[test]
fn reproduce_future_with_paper_agent_steps() {
    fails(
        &[
            "reproduce",
            "future",
            "--steps",
            "800",
            "--out",
            "/nonexistent/out",
        ],
        1,
        &["--steps", "no paper-formulation agent"],
    );
}

#[test]
fn merge_without_inputs() {
    fails(&["merge", "--out", "/nonexistent/out"], 2, &["DIR"]);
}

#[test]
fn merge_of_directories_that_are_not_shards() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli-bad-inputs-empty");
    std::fs::create_dir_all(&dir).unwrap();
    fails(
        &["merge", dir.to_str().unwrap(), "--out", "/nonexistent/out"],
        1,
        &["no preset directory"],
    );
}

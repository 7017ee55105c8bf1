//! The census of bad inputs of the environments and the planner: every bad
//! value below is refused with a typed [`EnvError`] naming the field and the
//! value, and none panics. The planner budgets and the observed-device count
//! are tested at their maximum and just past it.

use ris_uav_env::{
    DeadlineRule, EnvConfig, EnvError, MAX_OBSERVED_DEVICES, Move, RisUavEnv, TrajectoryConfig,
    UavAction,
};
use ris_uav_plan::{Planner, PlannerConfig, upper_bound};
use ris_uav_rl::{Environment, RlError};
use ris_uav_scenario::ScenarioConfig;

/// Asserts `result` is `InvalidConfig` for `field` with `value` (as text).
fn assert_invalid<T>(result: Result<T, EnvError>, field: &str, value: &str) {
    match result {
        Err(EnvError::InvalidConfig {
            field: got,
            value: v,
            ..
        }) => assert_eq!((got, v.as_str()), (field, value)),
        Err(other) => panic!("expected InvalidConfig for {field}, got {other}"),
        Ok(_) => panic!("expected InvalidConfig for {field}, got Ok"),
    }
}

fn small_env() -> RisUavEnv {
    let mut c = ScenarioConfig::fig4();
    c.devices.count = 4;
    c.ris.elements = 8;
    RisUavEnv::new(c, EnvConfig::default()).unwrap()
}

fn started_env() -> (RisUavEnv, Vec<f32>) {
    let mut env = small_env();
    let mut obs = vec![0.0; env.observation_len()];
    env.reset(1, &mut obs).unwrap();
    (env, obs)
}

#[test]
fn a_beam_width_at_the_maximum_is_accepted() {
    let config = PlannerConfig {
        beam_width: PlannerConfig::MAX_BEAM_WIDTH,
        ..PlannerConfig::fast()
    };
    config.validate().unwrap();
    Planner::new(config).unwrap();
}

#[test]
fn a_beam_width_past_the_maximum_is_refused() {
    let config = PlannerConfig {
        beam_width: PlannerConfig::MAX_BEAM_WIDTH + 1,
        ..PlannerConfig::fast()
    };
    assert_invalid(config.validate(), "beam_width", "100001");
    assert_invalid(Planner::new(config), "beam_width", "100001");
}

#[test]
fn a_beam_width_of_u32_max_is_refused() {
    let config = PlannerConfig {
        beam_width: u32::MAX,
        ..PlannerConfig::fast()
    };
    assert_invalid(config.validate(), "beam_width", "4294967295");
}

#[test]
fn dual_iterations_at_the_maximum_are_accepted() {
    let config = PlannerConfig {
        dual_iterations: PlannerConfig::MAX_DUAL_ITERATIONS,
        ..PlannerConfig::fast()
    };
    config.validate().unwrap();
}

#[test]
fn dual_iterations_past_the_maximum_are_refused() {
    let config = PlannerConfig {
        dual_iterations: PlannerConfig::MAX_DUAL_ITERATIONS + 1,
        ..PlannerConfig::fast()
    };
    assert_invalid(config.validate(), "dual_iterations", "100001");
    let err = Planner::new(config).unwrap_err().to_string();
    assert!(
        err.contains("dual_iterations") && err.contains("100000"),
        "{err}"
    );
}

#[test]
fn any_replanning_period_is_accepted() {
    let config = PlannerConfig {
        replan_every_slots: u32::MAX,
        ..PlannerConfig::fast()
    };
    config.validate().unwrap();
}

#[test]
fn an_unknown_planner_preset_is_refused() {
    assert_invalid(PlannerConfig::preset("medium"), "planner budget", "medium");
}

#[test]
fn observed_devices_at_the_maximum_are_accepted() {
    TrajectoryConfig {
        observed_devices: MAX_OBSERVED_DEVICES,
    }
    .validate()
    .unwrap();
}

#[test]
fn observed_devices_past_the_maximum_are_refused() {
    let config = TrajectoryConfig {
        observed_devices: MAX_OBSERVED_DEVICES + 1,
    };
    assert_invalid(config.validate(), "observed_devices", "4097");
}

#[test]
fn zero_observed_devices_are_refused() {
    let config = TrajectoryConfig {
        observed_devices: 0,
    };
    assert_invalid(config.validate(), "observed_devices", "0");
}

#[test]
fn a_nan_progress_weight_is_refused() {
    let mut config = EnvConfig::default();
    config.shaping.progress_weight = f64::NAN;
    assert_invalid(config.validate(), "shaping.progress_weight", "NaN");
}

#[test]
fn a_negative_progress_weight_is_refused_at_construction() {
    let mut config = EnvConfig::default();
    config.shaping.progress_weight = -1.0;
    assert_invalid(
        RisUavEnv::new(ScenarioConfig::fig4(), config),
        "shaping.progress_weight",
        "-1",
    );
}

#[test]
fn zero_bcd_sweeps_in_the_env_config_are_refused() {
    let mut config = EnvConfig::default();
    config.bcd.max_sweeps = 0;
    let err = RisUavEnv::new(ScenarioConfig::fig4(), config).unwrap_err();
    assert!(matches!(err, EnvError::Phase(_)), "{err}");
    assert!(err.to_string().contains("max_sweeps"), "{err}");
}

#[test]
fn an_invalid_scenario_is_refused_at_construction() {
    let mut c = ScenarioConfig::fig4();
    c.radio.channels = 0;
    let err = RisUavEnv::new(c, EnvConfig::default()).unwrap_err();
    assert!(matches!(err, EnvError::Scenario(_)), "{err}");
    assert!(err.to_string().contains("radio.channels"), "{err}");
}

#[test]
fn scheduling_more_devices_than_channels_is_refused() {
    let (mut env, mut obs) = started_env();
    let action = UavAction::new(Move::Hover, vec![0, 1, 2, 3]);
    assert!(matches!(
        env.step(&action, &mut obs),
        Err(EnvError::TooManyScheduled {
            scheduled: 4,
            channels: 3
        })
    ));
}

#[test]
fn scheduling_an_unknown_device_is_refused() {
    let (mut env, mut obs) = started_env();
    let action = UavAction::new(Move::Hover, vec![9]);
    assert!(matches!(
        env.step(&action, &mut obs),
        Err(EnvError::UnknownDevice {
            index: 9,
            devices: 4
        })
    ));
}

#[test]
fn scheduling_a_device_twice_is_refused() {
    let (mut env, mut obs) = started_env();
    let action = UavAction::new(Move::Hover, vec![1, 1]);
    assert!(matches!(
        env.step(&action, &mut obs),
        Err(EnvError::DuplicateDevice { index: 1 })
    ));
}

#[test]
fn stepping_before_reset_is_refused() {
    let mut env = small_env();
    let mut obs = vec![0.0; env.observation_len()];
    let action = UavAction::new(Move::Hover, vec![]);
    assert!(matches!(
        env.step(&action, &mut obs),
        Err(EnvError::Rl(RlError::EpisodeOver))
    ));
}

#[test]
fn an_observation_buffer_of_the_wrong_length_is_refused() {
    let mut env = small_env();
    let len = env.observation_len();
    let mut obs = vec![0.0; len + 1];
    match env.reset(1, &mut obs) {
        Err(EnvError::Rl(RlError::BufferLength { expected, got, .. })) => {
            assert_eq!((expected, got), (len, len + 1));
        }
        other => panic!("expected BufferLength, got {other:?}"),
    }
}

#[test]
fn restoring_a_snapshot_of_another_scenario_is_refused() {
    let (env, _) = started_env();
    let snapshot = env.snapshot();
    let mut other = RisUavEnv::new(ScenarioConfig::fig4(), EnvConfig::default()).unwrap();
    let mut obs = vec![0.0; other.observation_len()];
    other.reset(2, &mut obs).unwrap();
    assert!(matches!(
        other.restore(&snapshot),
        Err(EnvError::SnapshotMismatch { .. })
    ));
}

#[test]
fn a_move_lattice_too_fine_for_the_upper_bound_is_refused() {
    let mut c = ScenarioConfig::fig4();
    c.uav.speed_m_s = 0.01;
    let env = RisUavEnv::new(c, EnvConfig::default()).unwrap();
    assert_invalid(upper_bound(&env), "uav.speed_m_s", "0.01");
}

#[test]
fn too_many_devices_for_the_upper_bound_table_are_refused() {
    let mut c = ScenarioConfig::fig4();
    c.area.size_x_m = 3000.0;
    c.area.size_y_m = 3000.0;
    c.devices.count = 1000;
    c.ris.elements = 4;
    let env = RisUavEnv::new(c, EnvConfig::default()).unwrap();
    assert_invalid(upper_bound(&env), "devices.count", "1000");
}

#[test]
fn the_deadline_rule_refuses_a_device_the_world_does_not_have() {
    let (env, _) = started_env();
    let mut rule = DeadlineRule::new();
    // Before its rates are computed no device can finish, and none past the
    // four the world has, computed or not.
    assert!(!rule.can_still_finish(&env, 0));
    rule.refresh_rates(&env).unwrap();
    assert!(!rule.can_still_finish(&env, 4));
    assert!(matches!(
        rule.act_toward(&env, Some(4)),
        Err(EnvError::UnknownDevice {
            index: 4,
            devices: 4
        })
    ));
    assert!(rule.act_toward(&env, Some(3)).is_ok());
}

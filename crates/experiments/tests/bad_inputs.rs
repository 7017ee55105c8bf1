//! The census of bad experiment inputs: every bad value below is refused with
//! a typed [`ExperimentError`] naming the field and the value, and none
//! panics. The grid size, the training seeds and the worker threads are
//! tested at their maximum and just past it.

use ris_uav_experiments::{
    ExperimentError, Figure, FleetTraining, FutureProfile, MAX_CELLS, MAX_TRAINING_SEEDS, Method,
    Profile, Runner, Shard, SweepExperiment, SweepResult,
};

/// Asserts `result` is `Invalid` for `field` with `value` (as text).
fn assert_invalid<T: std::fmt::Debug>(
    result: Result<T, ExperimentError>,
    field: &str,
    value: &str,
) {
    match result {
        Err(ExperimentError::Invalid {
            field: got,
            value: v,
            ..
        }) => assert_eq!((got, v.as_str()), (field, value)),
        other => panic!("expected Invalid for {field}, got {other:?}"),
    }
}

/// Fig. 5's sweep cut to one cheap method and one point.
fn one_point() -> SweepExperiment {
    let mut e = Profile::quick().sweep(Figure::Fig5).unwrap();
    e.methods = vec![Method::GreedyDeadlineBcd];
    e.sweep.values.truncate(1);
    e
}

#[test]
fn a_grid_at_the_cell_maximum_is_accepted() {
    let mut e = one_point();
    e.test_seeds.count = MAX_CELLS;
    e.validate().unwrap();
    assert_eq!(e.grid_len() as u64, MAX_CELLS);
}

#[test]
fn a_grid_past_the_cell_maximum_is_refused() {
    let mut e = one_point();
    e.test_seeds.count = MAX_CELLS + 1;
    assert_invalid(e.validate(), "test_seeds.count", "100000001");
}

#[test]
fn a_grid_whose_size_overflows_u64_is_refused() {
    let mut e = one_point();
    e.methods = vec![Method::GreedyDeadlineBcd, Method::StationaryBcd];
    e.test_seeds.first = 0;
    e.test_seeds.count = u64::MAX;
    assert_invalid(e.validate(), "test_seeds.count", &u64::MAX.to_string());
}

#[test]
fn zero_test_seeds_are_refused() {
    let mut e = one_point();
    e.test_seeds.count = 0;
    assert_invalid(e.validate(), "test_seeds.count", "0");
}

#[test]
fn test_seeds_that_overflow_u64_are_refused() {
    let mut e = one_point();
    e.test_seeds.first = u64::MAX - 1;
    e.test_seeds.count = 2;
    assert_invalid(e.validate(), "test_seeds.count", "2");
}

#[test]
fn a_sweep_without_methods_is_refused() {
    let mut e = one_point();
    e.methods.clear();
    assert_invalid(e.validate(), "methods", "[]");
}

#[test]
fn a_repeated_method_is_refused() {
    let mut e = one_point();
    e.methods = vec![Method::StationaryBcd, Method::StationaryBcd];
    assert_invalid(e.validate(), "methods", "stationary-bcd");
}

#[test]
fn training_seeds_at_the_maximum_are_accepted() {
    let mut e = one_point();
    e.training.seeds = (0..MAX_TRAINING_SEEDS as u64).collect();
    e.training.validate().unwrap();
}

#[test]
fn training_seeds_past_the_maximum_are_refused() {
    let mut e = one_point();
    e.training.seeds = (0..=MAX_TRAINING_SEEDS as u64).collect();
    assert_invalid(e.validate(), "training.seeds", "1001 seeds");
}

#[test]
fn no_training_seeds_are_refused() {
    let mut e = one_point();
    e.training.seeds.clear();
    assert_invalid(e.training.validate(), "training.seeds", "0 seeds");
}

#[test]
fn a_repeated_training_seed_is_refused() {
    let mut e = one_point();
    e.training.seeds = vec![4, 5, 4];
    assert_invalid(e.training.validate(), "training.seeds", "4");
}

#[test]
fn a_nan_training_shaping_is_refused() {
    let mut e = one_point();
    e.training.shaping = f64::NAN;
    assert_invalid(e.training.validate(), "training.shaping", "NaN");
}

#[test]
fn a_bad_ppo_config_inside_training_is_refused_by_name() {
    let mut e = one_point();
    e.training.ppo.gamma = 2.0;
    let err = e.validate().unwrap_err();
    assert!(matches!(err, ExperimentError::Ppo(_)), "{err}");
    assert!(err.to_string().contains("gamma"), "{err}");
}

#[test]
fn a_bad_sweep_value_is_refused_by_its_field() {
    let mut e = one_point();
    e.sweep.values = vec![5000.0];
    let err = e.validate().unwrap_err();
    assert!(matches!(err, ExperimentError::Scenario(_)), "{err}");
    assert!(err.to_string().contains("ris.elements"), "{err}");
}

#[test]
fn an_unknown_base_preset_is_refused() {
    let profile = Profile {
        preset: "moon".into(),
        ..Profile::quick()
    };
    let err = profile.sweep(Figure::Fig5).unwrap_err();
    assert!(err.to_string().contains("moon"), "{err}");
}

#[test]
fn figure_4_is_not_a_sweep() {
    assert_invalid(Profile::quick().sweep(Figure::Fig4), "figure", "fig4");
}

#[test]
fn an_unknown_method_name_is_refused() {
    assert_invalid(
        Method::from_name("gradient-ascent"),
        "method",
        "gradient-ascent",
    );
}

#[test]
fn an_unknown_future_experiment_is_refused() {
    assert_invalid(FutureProfile::quick().sweep("moon"), "experiment", "moon");
}

/// The paper's agents and the single-UAV controller train on served devices:
/// a sweep of the AoI objective refuses them rather than train them on
/// another reward than it plays.
#[test]
fn a_single_uav_agent_under_the_aoi_objective_is_refused() {
    let mut e = FutureProfile::quick().sweep("aoi-elements").unwrap();
    e.methods.push(Method::DrlBcdOurs);
    assert_invalid(e.validate(), "methods", "drl-bcd-ours");
}

#[test]
fn a_fleet_training_world_without_uavs_is_refused() {
    let mut e = one_point();
    e.training.fleet = Some(FleetTraining {
        uavs: 0,
        ..FleetTraining::default()
    });
    assert_invalid(e.validate(), "training.fleet.uavs", "0");
}

#[test]
fn threads_at_the_maximum_are_accepted() {
    let runner = Runner {
        threads: Runner::MAX_THREADS,
        quiet: true,
    };
    assert_eq!(runner.pool().unwrap().current_num_threads(), 1024);
}

#[test]
fn threads_past_the_maximum_are_refused() {
    let runner = Runner {
        threads: Runner::MAX_THREADS + 1,
        quiet: true,
    };
    assert_invalid(runner.pool(), "threads", "1025");
}

#[test]
fn zero_threads_are_refused() {
    let runner = Runner {
        threads: 0,
        quiet: true,
    };
    assert_invalid(runner.pool(), "threads", "0");
}

#[test]
fn a_shard_index_past_its_count_is_refused() {
    assert_invalid("3/2".parse::<Shard>(), "shard", "3/2");
}

#[test]
fn a_shard_of_zero_slices_is_refused() {
    assert_invalid("0/0".parse::<Shard>(), "shard", "0/0");
}

#[test]
fn a_shard_without_a_slash_is_refused() {
    assert_invalid("2".parse::<Shard>(), "shard", "2");
}

#[test]
fn a_negative_shard_index_is_refused() {
    assert_invalid("-1/2".parse::<Shard>(), "shard", "-1/2");
}

#[test]
fn a_shard_index_equal_to_its_count_is_refused() {
    assert_invalid(Shard::new(4, 4), "shard", "4/4");
}

#[test]
fn merging_nothing_is_refused() {
    let err = SweepResult::merge(Vec::new()).unwrap_err();
    assert!(matches!(err, ExperimentError::Merge { .. }), "{err}");
}

#[test]
fn reading_a_missing_results_directory_is_an_io_error() {
    let err = SweepResult::read(std::path::Path::new("/nonexistent/sweep")).unwrap_err();
    assert!(err.to_string().contains("/nonexistent/sweep"), "{err}");
}

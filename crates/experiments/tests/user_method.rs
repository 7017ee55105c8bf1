//! A user's own method in a sweep: a small [`Policy`] defined here, needing
//! no training, played next to a built-in method and reported like one
//! (records, intervals, figure files, shards), the same on every run.

use ris_uav_env::{EnvError, Move, Policy, RisUavEnv, UavAction};
use ris_uav_experiments::{
    ExperimentError, Method, MethodSpec, Player, Runner, SeedRange, Shard, SweepAgent,
    SweepExperiment, SweepFigure, SweepMethod, SweepPoint, SweepResult, TrainingConfig, summarise,
    write_sweep_figure,
};
use ris_uav_plan::PlannerConfig;
use ris_uav_scenario::SweepSpec;

/// Hovers where it starts and lets the first device that can send do so.
struct HoverFirst;

impl Policy for HoverFirst {
    fn name(&self) -> &str {
        "hover-first"
    }

    fn reset(&mut self, _seed: u64) {}

    fn act(&mut self, env: &RisUavEnv) -> Result<UavAction, EnvError> {
        let next = env.slot() + 1;
        let first = (0..env.scenario().devices.len()).find(|&i| env.can_send(i, next));
        Ok(UavAction::new(Move::Hover, first.into_iter().collect()))
    }
}

/// [`HoverFirst`] as a sweep method, under a name of the test's choosing.
struct HoverFirstBcd {
    name: &'static str,
}

impl SweepMethod for HoverFirstBcd {
    fn spec(&self) -> MethodSpec {
        MethodSpec::new(self.name, "Hover, first sender + BCD")
    }

    fn player(
        &self,
        _point: &SweepPoint<'_>,
        _agent: Option<SweepAgent>,
    ) -> Result<Box<dyn Player + '_>, ExperimentError> {
        Ok(Box::new(HoverFirst))
    }
}

const MINE: HoverFirstBcd = HoverFirstBcd {
    name: "hover-first-bcd",
};

/// Fig. 5's sweep at two points with one built-in method on three scenarios.
fn experiment() -> SweepExperiment {
    let mut sweep = SweepSpec::preset("fig5").unwrap();
    sweep.values = vec![0.0, 50.0];
    SweepExperiment {
        sweep,
        methods: vec![Method::GreedyDeadlineBcd],
        test_seeds: SeedRange {
            first: 1_000_000,
            count: 3,
        },
        training: TrainingConfig::quick(),
        planner: PlannerConfig::fast(),
        objective: ris_uav_env::ObjectiveKind::Served,
    }
}

fn runner(threads: usize) -> Runner {
    Runner {
        threads,
        quiet: true,
    }
}

#[test]
fn a_users_policy_is_swept_and_summarised_like_a_builtin_method() {
    let experiment = experiment();
    let sweep = experiment.with_methods(&[&MINE]);
    assert_eq!(sweep.grid_len(), 2 * 2 * 3);
    let result = sweep.run(None, &runner(2)).unwrap();
    // Its rows follow the built-in method's, in grid order, without a
    // training seed.
    assert_eq!(result.records.len(), 12);
    let (builtin, mine) = result.records.split_at(6);
    assert!(
        builtin
            .iter()
            .all(|r| r.method == Method::GreedyDeadlineBcd)
    );
    assert!(
        mine.iter()
            .all(|r| r.method == "hover-first-bcd" && r.training_seed.is_none())
    );
    assert!(mine.iter().all(|r| r.metrics.slots == 100));
    // The built-in rows are those of a sweep without the user's method.
    assert_eq!(builtin, experiment.run(None, &runner(2)).unwrap().records);
    // Summarised with intervals like the built-in one: one row per point.
    let rows = summarise(&result, SweepFigure::Fig5);
    assert_eq!(rows.len(), 4);
    for r in rows.iter().filter(|r| r.method == "hover-first-bcd") {
        assert_eq!((r.training_seeds, r.interval.n), (1, 3));
        let i = &r.interval;
        assert!(i.low.is_finite() && i.high.is_finite(), "{r:?}");
        assert!(i.low <= i.mean && i.mean <= i.high, "{r:?}");
    }
    // The figure's files hold its rows with the same columns.
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("experiments-tests")
        .join("user-method");
    let _ = std::fs::remove_dir_all(&dir);
    write_sweep_figure(&result, SweepFigure::Fig5, &dir).unwrap();
    let csv = std::fs::read_to_string(dir.join("fig5.csv")).unwrap();
    let mine: Vec<Vec<&str>> = csv
        .lines()
        .filter(|l| l.starts_with("hover-first-bcd,"))
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(mine.len(), 2, "{csv}");
    for r in &mine {
        assert_eq!(r.len(), 8);
        assert_eq!((r[2], r[3]), ("1", "3"));
        assert!(
            r[6].parse::<f64>().is_ok() && r[7].parse::<f64>().is_ok(),
            "{r:?}"
        );
    }
    assert!(
        std::fs::read_to_string(dir.join("fig5.svg"))
            .unwrap()
            .contains("Hover, first sender + BCD")
    );
    // Two runs, on another thread count too: identical results.
    let again = sweep.run(None, &runner(1)).unwrap();
    assert_eq!(again, result);
    assert_eq!(again.to_csv(), result.to_csv());
}

/// A sweep with a user's method shards, and the shards read back from JSON
/// merge into exactly the unsharded result.
#[test]
fn a_sweep_with_a_users_method_shards_and_merges() {
    let experiment = experiment();
    let sweep = experiment.with_methods(&[&MINE]);
    let whole = sweep.run(None, &runner(2)).unwrap();
    let parts: Vec<SweepResult> = (0..3)
        .map(|k| {
            let part = sweep
                .run(Some(Shard::new(k, 3).unwrap()), &runner(1))
                .unwrap();
            serde_json::from_str(&serde_json::to_string(&part).unwrap()).unwrap()
        })
        .collect();
    assert_eq!(SweepResult::merge(parts).unwrap(), whole);
}

/// A user's method is refused, naming the field and the value, when its
/// name would break a CSV cell or is a built-in method's.
#[test]
fn a_users_method_with_a_bad_or_taken_name_is_refused() {
    let experiment = experiment();
    for (name, field) in [
        ("hover,first", "method.name"),
        ("", "method.name"),
        ("greedy-deadline-bcd", "method.name"),
    ] {
        let bad = HoverFirstBcd { name };
        match experiment.with_methods(&[&bad]).validate() {
            Err(ExperimentError::Invalid {
                field: got, value, ..
            }) => {
                assert_eq!(got, field);
                assert!(value.contains(name), "{value}");
            }
            other => panic!("{name:?}: expected Invalid, got {other:?}"),
        }
    }
    match experiment.with_methods(&[&MINE, &MINE]).validate() {
        Err(ExperimentError::Invalid { field, value, .. }) => {
            assert_eq!((field, value.as_str()), ("methods", "hover-first-bcd"));
        }
        other => panic!("expected Invalid, got {other:?}"),
    }
}

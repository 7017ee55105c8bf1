//! The future-work experiments on a reduced scale: a sweep over the number
//! of UAVs with the multi-UAV controller (tiny training, two test scenarios)
//! gives the same bytes on any thread count and when sharded and merged,
//! records the fleet's columns, and the trajectory of a fleet keeps the
//! separation it is shielded to.

use ris_uav_experiments::{
    AgentCache, EPISODES_CSV_HEADER, FLEET_CSV_COLUMNS, FleetTrajectoryExperiment, FutureProfile,
    Method, Runner, Shard, SweepExperiment, SweepResult,
};

/// The profile's multi-UAV controller cut to seconds: 2 planner episodes,
/// one imitation epoch, 2 PPO iterations.
fn tiny_profile() -> FutureProfile {
    let mut p = FutureProfile::quick();
    p.test_seeds.count = 2;
    p.training.seeds = vec![1, 2];
    let fleet = p.training.fleet.as_mut().unwrap();
    let c = &mut fleet.controller.controller;
    c.teacher_episodes = 2;
    c.imitation_epochs = 1;
    c.ppo.total_timesteps = 800;
    p
}

/// `U = 1` and `U = 3` with the RIS: GreedyDeadline, the controller, the
/// bound.
fn tiny_sweep() -> SweepExperiment {
    let mut e = tiny_profile().sweep("uavs").unwrap();
    e.sweep.values = vec![1.0, 3.0];
    e.methods = vec![
        Method::GreedyDeadlineBcd,
        Method::MarlBcdOurs,
        Method::UpperBound,
    ];
    e
}

fn runner(threads: usize) -> Runner {
    Runner {
        threads,
        quiet: true,
    }
}

#[test]
fn a_fleet_sweep_is_the_same_on_any_thread_count_and_in_shards() {
    let e = tiny_sweep();
    let two = e.run(None, &runner(2)).unwrap();
    // The other runs share their agents through a cache (training is
    // deterministic and tested so elsewhere): here the play is on trial.
    let cache = AgentCache::default();
    let one = e.run_with(None, &runner(1), &cache).unwrap();
    assert_eq!(two.to_csv(), one.to_csv());
    assert_eq!(
        serde_json::to_string(&two).unwrap(),
        serde_json::to_string(&one).unwrap()
    );
    let parts: Vec<SweepResult> = (0..2)
        .map(|index| {
            let shard = Shard { index, count: 2 };
            e.run_with(Some(shard), &runner(1), &cache).unwrap()
        })
        .collect();
    let merged = SweepResult::merge(parts).unwrap();
    assert_eq!(merged.to_csv(), two.to_csv());

    // 3 arms (the controller twice) x 2 points x 2 scenarios, with the
    // fleet's columns.
    let csv = two.to_csv();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        format!("{EPISODES_CSV_HEADER},{FLEET_CSV_COLUMNS}")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 4 * 2 * 2);
    let width = rows[0].len();
    for r in &rows {
        assert_eq!(r.len(), width);
        let uavs: u32 = r[width - 4].parse().unwrap();
        assert_eq!(f64::from(uavs), r[2].parse::<f64>().unwrap(), "{r:?}");
        // One UAV has no separation to report; three keep d_min = 20 m
        // (shielded), the start included.
        let separation = r[width - 3];
        if uavs == 1 {
            assert!(separation.is_empty(), "{r:?}");
        } else if r[0] != "upper-bound" {
            assert!(separation.parse::<f64>().unwrap() >= 20.0 - 1e-9, "{r:?}");
        }
    }
    // A further UAV never lowers the bound of a scenario.
    let bound = |u: &str, seed: &str| -> u32 {
        rows.iter()
            .find(|r| r[0] == "upper-bound" && r[2] == u && r[3] == seed)
            .unwrap()[6]
            .parse()
            .unwrap()
    };
    for seed in ["1000000", "1000001"] {
        assert!(bound("3", seed) >= bound("1", seed));
    }
}

#[test]
fn a_fleet_trajectory_keeps_apart_and_names_who_served_whom() {
    let p = tiny_profile();
    let experiment: FleetTrajectoryExperiment = p.trajectory().unwrap();
    let r = experiment.run(&runner(2), &AgentCache::default()).unwrap();
    let slots = r.metrics.slots as usize;
    assert_eq!(r.paths.len(), 3);
    assert!(r.paths.iter().all(|p| p.len() == slots + 1));
    assert_eq!(
        r.paths.iter().map(|p| p[0]).collect::<Vec<_>>(),
        experiment.scenario.uav_starts()
    );
    let served = r.devices.iter().filter(|d| d.served_by.is_some()).count();
    assert_eq!(served, r.metrics.served as usize);
    assert!(
        r.devices
            .iter()
            .all(|d| d.served_by.is_some() == d.completed_at.is_some())
    );
    let closest = r.closest.as_ref().unwrap();
    let d_min = experiment.scenario.fleet.min_separation_m;
    assert!(closest.distance_m >= d_min - 1e-9, "{closest:?}");
    assert_eq!(Some(closest.distance_m), r.fleet.min_separation_m);
    // Its files, read back, draw the same result.
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fleet-trajectory");
    let _ = std::fs::remove_dir_all(&dir);
    let written = r.write(&dir).unwrap();
    assert!(written.iter().any(|f| f.ends_with("fleet-trajectory.png")));
    assert_eq!(
        ris_uav_experiments::FleetTrajectoryResult::read(&dir).unwrap(),
        r
    );
}

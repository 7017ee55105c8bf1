//! A reduced end-to-end reproduction (tiny training, two test scenarios) of
//! every figure: shapes and schemas of the outputs, shard + merge equal to the
//! unsharded run, byte-identical reruns on another thread count, and the
//! physics a sweep over `M` must respect.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use ris_uav_env::{EnvConfig, Move, PhaseMethod, RisUavEnv, UavAction};
use ris_uav_experiments::{
    CLAIMS_MD, EPISODES_CSV_HEADER, Figure, Method, Profile, Runner, Shard, SweepFigure,
    SweepResult, merge_dirs, redraw_convergence_figure, redraw_sweep_figure, reproduce,
    write_claims,
};
use ris_uav_rl::Environment;
use ris_uav_scenario::{DataSize, ScenarioConfig};
use ris_uav_stats::Interval;

fn tiny() -> Profile {
    let mut p = Profile::quick();
    p.test_seeds.count = 2;
    // One PPO iteration of 8 x 100 steps per agent; the controller imitates
    // three planner episodes (one minibatch of 256 states) for one epoch first.
    p.training.ppo.total_timesteps = 800;
    p.training.seeds = vec![1, 2];
    p.training.controller.teacher_episodes = 3;
    p.training.controller.imitation_epochs = 1;
    p.training.controller.ppo.total_timesteps = 800;
    p
}

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("experiments-tests")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The unsharded tiny run of every figure on 2 threads, made once, as the
/// `paper` regime of a reproduction (`unsharded/paper/`).
fn unsharded() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = scratch("unsharded").join("paper");
        reproduce(
            &Figure::ALL,
            &tiny(),
            None,
            &Runner {
                threads: 2,
                quiet: true,
            },
            &dir,
            false,
        )
        .unwrap();
        dir
    })
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Every data and figure file, relative to the output directory.
const FILES: [&str; 30] = [
    "trajectory/trajectory.json",
    "trajectory/fig4-devices.csv",
    "trajectory/fig4-path.csv",
    "trajectory/fig4-ours-devices.csv",
    "trajectory/fig4-ours-path.csv",
    "trajectory/fig4.svg",
    "trajectory/fig4.png",
    "elements/episodes.json",
    "elements/episodes.csv",
    "elements/training.csv",
    "elements/fig3.csv",
    "elements/fig3.svg",
    "elements/fig3.png",
    "elements/fig5.csv",
    "elements/fig5-seeds.csv",
    "elements/fig5.svg",
    "elements/fig5.png",
    "elements/fig8.csv",
    "elements/fig8-seeds.csv",
    "elements/fig8.svg",
    "elements/fig8.png",
    "devices/episodes.csv",
    "devices/fig6.csv",
    "devices/fig6-seeds.csv",
    "devices/fig6.svg",
    "devices/fig6.png",
    "data-size/episodes.csv",
    "data-size/fig7-seeds.csv",
    "data-size/fig7.svg",
    "data-size/fig7.png",
];

fn bytes(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn every_figure_has_its_data_and_plot() {
    let dir = unsharded();
    for f in FILES {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    // Episodes: 9 methods (with the planner and the bound), the 4 DRL ones
    // once per training seed: 13 arms x 5 points x 2 test scenarios, the
    // documented header, numbers that hold together.
    for sweep in ["elements", "devices", "data-size"] {
        let csv = read(&dir.join(sweep).join("episodes.csv"));
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some(EPISODES_CSV_HEADER));
        let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        assert_eq!(rows.len(), 130, "{sweep}");
        // No method serves more than the bound on the same scenario.
        for r in &rows {
            let bound = rows
                .iter()
                .find(|b| b[0] == "upper-bound" && b[2] == r[2] && b[3] == r[3])
                .unwrap();
            let (served, most): (u32, u32) = (r[6].parse().unwrap(), bound[6].parse().unwrap());
            assert!(
                served <= most,
                "{sweep}: {} serves {served} > bound {most}",
                r[0]
            );
        }
        for r in &rows {
            assert_eq!(r.len(), 14);
            let method = Method::from_name(r[0]).unwrap();
            assert_eq!(
                r[1].is_empty(),
                !method.is_drl(),
                "training seed of {}",
                r[0]
            );
            let served: u32 = r[6].parse().unwrap();
            let devices: u32 = r[5].parse().unwrap();
            assert!(served <= devices);
            assert_eq!(r[4], "100", "every episode runs the horizon N = 100");
        }
        let json: SweepResult =
            serde_json::from_str(&read(&dir.join(sweep).join("episodes.json"))).unwrap();
        assert_eq!(json.shard, None);
        assert_eq!(json.experiment.test_seeds.count, 2);
        assert_eq!(json.records.len(), 130);
        // Curves of both DRL + BCD methods, both seeds, every point.
        assert_eq!(json.curves.len(), 2 * 2 * 5);
    }
    // Summaries: one row per (method, point); DRL points pool 2 seeds.
    for (path, x) in [
        ("elements/fig5.csv", ["0", "25", "50", "75", "100"]),
        ("elements/fig8.csv", ["0", "25", "50", "75", "100"]),
        ("devices/fig6.csv", ["10", "20", "30", "40", "50"]),
        ("data-size/fig7.csv", ["10", "30", "50", "70", "90"]),
    ] {
        let csv = read(&dir.join(path));
        let mut lines = csv.lines();
        assert_eq!(
            lines.next(),
            Some("method,value,training_seeds,episodes,mean,sd,ci95_low,ci95_high")
        );
        let rows: Vec<Vec<String>> = lines
            .map(|l| l.split(',').map(String::from).collect())
            .collect();
        // The bound has no energy efficiency: it is left out of Fig. 8.
        let methods = if path.contains("fig8") { 8 } else { 9 };
        assert_eq!(rows.len(), 5 * methods, "{path}");
        for (k, r) in rows.iter().enumerate() {
            assert_eq!(r[1], x[k % 5], "{path}");
            let drl = Method::from_name(&r[0]).unwrap().is_drl();
            assert_eq!(r[2], if drl { "2" } else { "1" });
            assert_eq!(r[3], if drl { "4" } else { "2" });
            let mean: f64 = r[4].parse().unwrap();
            assert!(mean >= 0.0 && mean.is_finite());
            let (lo, hi): (f64, f64) = (r[6].parse().unwrap(), r[7].parse().unwrap());
            assert!(lo <= mean && mean <= hi, "{path}: {r:?}");
            if path.contains("fig6") || path.contains("fig7") {
                assert!(mean <= 100.0, "a share in percent");
            }
        }
    }
    // Fig. 3: both methods, both seeds, one iteration each.
    let fig3 = read(&dir.join("elements/fig3.csv"));
    let mut fig3 = fig3.lines();
    assert_eq!(
        fig3.next(),
        Some("method,iteration,env_steps,runs,mean_return,ci95_low,ci95_high")
    );
    assert!(fig3.next().unwrap().starts_with("drl-bcd,1,800,2,"));
    assert!(fig3.next().unwrap().starts_with("drl-bcd-ours,1,800,2,"));
    // Fig. 4: the same 10 devices in both panels, a path of N slots each.
    let traj: serde_json::Value =
        serde_json::from_str(&read(&dir.join("trajectory/trajectory.json"))).unwrap();
    let panels = traj["panels"].as_array().unwrap();
    let ours = traj["ours"].as_array().unwrap();
    assert_eq!((panels.len(), ours.len()), (2, 2));
    assert_eq!(panels[0]["elements"], 0);
    assert_eq!(panels[1]["elements"], 50);
    // The learned controller flies the same scenario in the same two worlds.
    for (p, o) in panels.iter().zip(ours) {
        assert_eq!(p["elements"], o["elements"]);
        assert_eq!(p["start"], o["start"]);
        let place = |d: &serde_json::Value| (d["x"].clone(), d["y"].clone(), d["deadline"].clone());
        let places = |q: &serde_json::Value| {
            q["devices"]
                .as_array()
                .unwrap()
                .iter()
                .map(place)
                .collect::<Vec<_>>()
        };
        assert_eq!(places(p), places(o));
    }
    for p in panels.iter().chain(ours) {
        assert_eq!(p["devices"].as_array().unwrap().len(), 10);
        assert_eq!(p["path"].as_array().unwrap().len(), 100);
    }
    assert_eq!(panels[0]["devices"], {
        let mut d = panels[1]["devices"].clone();
        for (a, b) in d
            .as_array_mut()
            .unwrap()
            .iter_mut()
            .zip(panels[0]["devices"].as_array().unwrap())
        {
            a["completed_at"] = b["completed_at"].clone();
        }
        d
    });
    // Plots: axis titles with units and a legend.
    let svg = read(&dir.join("elements/fig8.svg"));
    assert!(svg.contains("energy efficiency (bits/kJ)") && svg.contains("RIS elements M"));
    assert!(svg.contains("DRL + BCD (ours)") && svg.contains("Stationary UAV + BCD"));
    // A figure drawn again from its CSV alone is the figure.
    let again = scratch("redrawn");
    for (sub, figure) in [
        ("elements", SweepFigure::Fig5),
        ("elements", SweepFigure::Fig8),
        ("devices", SweepFigure::Fig6),
        ("data-size", SweepFigure::Fig7),
    ] {
        let name = figure.name();
        let csv = dir.join(sub).join(format!("{name}.csv"));
        redraw_sweep_figure(&csv, figure, &again.join(name)).unwrap();
        assert_eq!(
            read(&again.join(format!("{name}.svg"))),
            read(&dir.join(sub).join(format!("{name}.svg"))),
            "{name}"
        );
    }
    redraw_convergence_figure(&dir.join("elements/fig3.csv"), 0.5, &again.join("fig3")).unwrap();
    assert_eq!(
        read(&again.join("fig3.svg")),
        read(&dir.join("elements/fig3.svg"))
    );
    let fig4 = read(&dir.join("trajectory/fig4.svg"));
    assert!(fig4.contains("x (m)") && fig4.contains("ours (learned controller)"));
    // PNGs: the signature, and far more than a blank canvas compresses to (the
    // lines and the text drawn with the embedded font).
    for f in FILES.iter().filter(|f| f.ends_with(".png")) {
        let png = bytes(&dir.join(f));
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{f}");
        assert!(png.len() > 10_000, "{f}: only {} bytes", png.len());
    }
}

#[test]
fn shards_merge_into_exactly_the_unsharded_run() {
    let inputs: Vec<PathBuf> = (0..3)
        .map(|k| {
            let dir = scratch(&format!("shard-{k}")).join("paper");
            let shard = Shard::new(k, 3).unwrap();
            reproduce(
                &Figure::ALL,
                &tiny(),
                Some(shard),
                &Runner {
                    threads: 1,
                    quiet: true,
                },
                &dir,
                false,
            )
            .unwrap();
            dir
        })
        .collect();
    // A shard alone holds part of the grid and no figures.
    let part: SweepResult =
        serde_json::from_str(&read(&inputs[1].join("elements/episodes.json"))).unwrap();
    assert!(!part.records.is_empty() && part.records.len() < 130);
    assert!(!inputs[1].join("elements/fig5.svg").exists());
    let merged = scratch("merged");
    merge_dirs(&inputs, &merged).unwrap();
    for f in FILES {
        assert!(
            bytes(&merged.join(f)) == bytes(&unsharded().join(f)),
            "{f} differs"
        );
    }
    // A missing shard is an error, not a smaller result.
    let err = merge_dirs(&inputs[..2], &scratch("merged-partial")).unwrap_err();
    assert!(err.to_string().contains("missing"), "{err}");
}

#[test]
fn same_seeds_give_byte_identical_files_on_any_thread_count() {
    let again = scratch("again");
    let figures = [Figure::Fig5, Figure::Fig3];
    reproduce(
        &figures,
        &tiny(),
        None,
        &Runner {
            threads: 1,
            quiet: true,
        },
        &again,
        false,
    )
    .unwrap();
    for f in [
        "elements/episodes.csv",
        "elements/episodes.json",
        "elements/fig5.svg",
        "elements/fig5.png",
        "elements/training.csv",
        "elements/fig3.csv",
    ] {
        assert!(
            bytes(&again.join(f)) == bytes(&unsharded().join(f)),
            "{f} differs"
        );
    }
}

/// Plays one fixed action sequence with one sender per slot (devices never
/// finish: 10^9 bits each) and returns the bits each slot delivered.
fn bits_per_slot(elements: u32, phases: PhaseMethod) -> Vec<f64> {
    let mut config = ScenarioConfig::preset("paper").unwrap();
    config.ris.elements = elements;
    config.devices.data_bits = DataSize::Fixed(1e9);
    let env_config = EnvConfig {
        phases,
        record_trace: true,
        ..EnvConfig::default()
    };
    let mut env = RisUavEnv::new(config, env_config).unwrap();
    let mut obs = vec![0.0; env.observation_len()];
    let mut mask = vec![false; 50];
    env.reset(7, &mut obs).unwrap();
    let moves = [
        Move::Backward,
        Move::Backward,
        Move::Left,
        Move::Hover,
        Move::Right,
        Move::Forward,
    ];
    for n in 0..100 {
        env.action_mask(&mut mask).unwrap();
        let schedule: Vec<usize> = (0..50).filter(|&i| mask[i]).take(1).collect();
        env.step(&UavAction::new(moves[n % moves.len()], schedule), &mut obs)
            .unwrap();
    }
    env.trace().iter().map(|r| r.info.bits).collect()
}

/// With one sender the exact discrete optimum can only gain from more elements:
/// the `M`-element array is the first `M` elements of a larger one (eqs. 5, 7
/// index phases from element 1), and an added element always has one of its
/// `Q = 4` levels within 45° of the current sum, which never shortens it. BCD, a
/// local method, is bounded by that optimum; with several senders neither
/// monotonicity holds in general, so the test uses one.
#[test]
fn more_ris_elements_never_reduce_the_bits_on_one_trajectory() {
    let exact: Vec<Vec<f64>> = [0, 25, 50]
        .into_iter()
        .map(|m| bits_per_slot(m, PhaseMethod::ExactSingleUser))
        .collect();
    let sent = exact[0].iter().filter(|&&b| b > 0.0).count();
    assert!(
        sent > 50,
        "the sequence must send in most slots, sent in {sent}"
    );
    for pair in exact.windows(2) {
        for (n, (a, b)) in pair[0].iter().zip(&pair[1]).enumerate() {
            assert!(
                b + 1e-9 >= *a,
                "slot {}: {b} bits with more elements < {a}",
                n + 1
            );
        }
    }
    assert!(exact[2].iter().sum::<f64>() > exact[0].iter().sum::<f64>());
    let bcd = bits_per_slot(50, PhaseMethod::Bcd);
    for (n, (b, e)) in bcd.iter().zip(&exact[2]).enumerate() {
        assert!(
            *b <= e + 1e-9,
            "slot {}: BCD {b} above the exact optimum {e}",
            n + 1
        );
    }
    // M = 0 with BCD is the no-RIS world.
    assert_eq!(
        bits_per_slot(0, PhaseMethod::Bcd),
        bits_per_slot(50, PhaseMethod::NoRis)
    );
}

/// The plotted mean and interval of a DRL point are those of the episodes by
/// hand (grouped by training seed, [`Interval::crossed`]), and the per-seed
/// file holds each seed's mean.
#[test]
fn summaries_pool_training_seeds_as_documented() {
    let dir = unsharded();
    let episodes = read(&dir.join("elements/episodes.csv"));
    let served = |seed: &str| -> Vec<f64> {
        episodes
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|r| r[0] == "drl-bcd-ours" && r[1] == seed && r[2] == "50")
            .map(|r| r[6].parse().unwrap())
            .collect()
    };
    let groups = vec![served("1"), served("2")];
    assert_eq!(groups[0].len(), 2);
    let expected = Interval::crossed(&groups).unwrap();
    let fig5 = read(&dir.join("elements/fig5.csv"));
    let row: Vec<f64> = fig5
        .lines()
        .find(|l| l.starts_with("drl-bcd-ours,50,"))
        .unwrap()
        .split(',')
        .skip(4)
        .map(|v| v.parse().unwrap_or(f64::NAN))
        .collect();
    assert_eq!(row[0], expected.mean);
    assert_eq!((row[2], row[3]), (expected.low, expected.high));
    let seeds = read(&dir.join("elements/fig5-seeds.csv"));
    for (seed, g) in ["1", "2"].iter().zip(&groups) {
        let line = format!("drl-bcd-ours,50,{seed},2,{}", (g[0] + g[1]) / 2.0);
        assert!(seeds.lines().any(|l| l == line), "{line} missing");
    }
}

/// claims.md names every claim and the regime's numbers.
#[test]
fn claims_are_written_for_the_regimes_present() {
    let out = unsharded().parent().unwrap();
    let path = write_claims(out).unwrap().unwrap();
    assert_eq!(path, out.join(CLAIMS_MD));
    let md = read(&path);
    for k in 1..=6 {
        assert!(md.contains(&format!("\n## {k}. ")), "claim {k} missing");
    }
    // Rows for the paper regime under every claim, none for the absent one.
    assert!(
        md.matches("| paper | DRL + BCD (ours)").count() >= 4,
        "{md}"
    );
    assert!(!md.contains("| ris-regime |"));
    assert!(md.contains("x the paper's 500") || md.contains("never"));
    // Nothing to state claims from: no file.
    assert_eq!(write_claims(&scratch("empty")).unwrap(), None);
}

/// A resumed sweep takes the work units and training curves an earlier run
/// recorded instead of redoing them (a recorded unit altered on disk shows
/// up altered in the result), redoes exactly the units that are missing,
/// and without them ends as an uninterrupted run ends; a progress directory
/// of another run is refused.
#[test]
fn a_resumed_sweep_takes_what_was_finished_and_redoes_the_rest() {
    use ris_uav_experiments::{AgentCache, EpisodeRecord, Progress};
    let experiment = tiny().sweep(Figure::Fig5).unwrap();
    let runner = Runner {
        threads: 2,
        quiet: true,
    };
    let dir = scratch("resume-progress");
    let run = (&experiment, None::<Shard>);
    let progress = Progress::open(&dir, &run, false).unwrap();
    let whole = experiment
        .run_resumable(None, &runner, &AgentCache::default(), &progress)
        .unwrap();
    assert_eq!(
        whole,
        experiment.run(None, &runner).unwrap(),
        "recording progress changes nothing"
    );
    let units: Vec<PathBuf> = std::fs::read_dir(dir.join("units"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert!(units.len() > 4, "{} units", units.len());
    // Alter one recorded unit and remove another.
    let altered = dir.join("units/1.json");
    let mut records: Vec<EpisodeRecord> =
        serde_json::from_str(&std::fs::read_to_string(&altered).unwrap()).unwrap();
    for r in &mut records {
        r.metrics.served = 999;
    }
    std::fs::write(&altered, serde_json::to_string(&records).unwrap()).unwrap();
    std::fs::remove_file(dir.join("units/3.json")).unwrap();
    let resume = || {
        experiment
            .run_resumable(
                None,
                &runner,
                &AgentCache::default(),
                &Progress::open(&dir, &run, true).unwrap(),
            )
            .unwrap()
    };
    let resumed = resume();
    let served = |r: &SweepResult| r.records.iter().filter(|r| r.metrics.served == 999).count();
    assert_eq!(
        served(&resumed),
        records.len(),
        "unit 1 was taken as recorded"
    );
    assert!(
        dir.join("units/3.json").exists(),
        "unit 3 was redone and recorded"
    );
    let restored: Vec<EpisodeRecord> =
        serde_json::from_str(&std::fs::read_to_string(dir.join("units/3.json")).unwrap()).unwrap();
    let original: Vec<EpisodeRecord> = whole
        .records
        .iter()
        .filter(|r| {
            restored.iter().any(|x| {
                x.method == r.method
                    && x.seed == r.seed
                    && x.value == r.value
                    && x.training_seed == r.training_seed
            })
        })
        .cloned()
        .collect();
    assert_eq!(restored, original, "the redone unit equals the first run's");
    assert_eq!(resumed.curves, whole.curves);
    // Without the alteration, the resumed result is the uninterrupted one.
    std::fs::remove_file(&altered).unwrap();
    let clean = resume();
    assert_eq!(clean, whole);
    // Another run's progress is refused, not mixed in.
    let other = (&experiment, Some(Shard { index: 0, count: 2 }));
    let err = Progress::open(&dir, &other, true).unwrap_err().to_string();
    assert!(err.contains("different experiment"), "{err}");
}

//! [`FleetTrajectoryExperiment`]: the multi-UAV controller flying 3 UAVs on
//! one scenario: each UAV's path, the separation circles at the fleet's
//! closest approach, and each device coloured by the UAV that served it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::prelude::*;
use ris_uav_agents::fly_fleet;
use ris_uav_env::{
    EnvConfig, EpisodeMetrics, FleetEnv, FleetMetrics, ObjectiveKind, PhaseMethod, RisUavEnv,
};
use ris_uav_scenario::ScenarioConfig;
use serde::{Deserialize, Serialize};

use crate::agents::AgentJob;
use crate::plot::{Glyph, LineStyle};
use crate::spec::{AgentKind, SweepAgent};
use crate::{AgentCache, ExperimentError, Runner, TrainingConfig, io, plot};

/// One scenario of a fleet, flown by the multi-UAV controller of the first
/// training seed (the agent a sweep over `U` of the same world trains, so a
/// run shares it through its [`AgentCache`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FleetTrajectoryExperiment {
    /// The world (`multi-uav`: 3 UAVs, 100 devices, `d_min = 20` m).
    pub scenario: ScenarioConfig,
    /// Seed of the shown scenario.
    pub scenario_seed: u64,
    /// How the controller is trained ([`TrainingConfig::fleet`], the first
    /// of [`TrainingConfig::seeds`]).
    pub training: TrainingConfig,
}

/// A device as drawn.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FleetDevice {
    /// Position, metres.
    pub x: f64,
    /// Position, metres.
    pub y: f64,
    /// Deadline `F_i`, slot.
    pub deadline: u32,
    /// The slot its upload completed, if it did.
    pub completed_at: Option<u32>,
    /// The UAV that scheduled it in that slot (the first, if several did).
    pub served_by: Option<usize>,
}

/// The fleet's closest approach: the first slot boundary where two UAVs
/// were nearest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClosestApproach {
    /// The slot (0: the start).
    pub slot: u32,
    /// The two UAVs.
    pub pair: [usize; 2],
    /// Their horizontal distance, metres.
    pub distance_m: f64,
    /// Every UAV's position at that slot, metres.
    pub positions: Vec<[f64; 2]>,
}

/// The episode as drawn.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FleetTrajectoryResult {
    /// The experiment.
    pub experiment: FleetTrajectoryExperiment,
    /// RIS position, metres.
    pub ris: [f64; 2],
    /// Each UAV's positions from its start, one per slot boundary, metres.
    pub paths: Vec<Vec<[f64; 2]>>,
    /// The devices.
    pub devices: Vec<FleetDevice>,
    /// Where the UAVs came nearest (`None` for one UAV).
    pub closest: Option<ClosestApproach>,
    /// The episode's metrics.
    pub metrics: EpisodeMetrics,
    /// What the fleet did.
    pub fleet: FleetMetrics,
}

/// File of the result as JSON.
pub const FLEET_TRAJECTORY_JSON: &str = "fleet-trajectory.json";

impl FleetTrajectoryExperiment {
    /// Trains the controller (or takes it from `cache`) and flies the
    /// scenario greedily, recording the trace.
    pub fn run(
        &self,
        runner: &Runner,
        cache: &AgentCache,
    ) -> Result<FleetTrajectoryResult, ExperimentError> {
        self.training.validate()?;
        self.scenario.validate()?;
        let seed = self.training.seeds[0];
        let job = AgentJob::new(
            AgentKind::Fleet,
            &self.scenario,
            PhaseMethod::Bcd,
            ObjectiveKind::Served,
            &self.training,
            seed,
        );
        let key = job.key(&self.training)?;
        if !cache.contains(&key) {
            let bar = runner.progress(1, "fleet trajectory");
            cache.insert(key.clone(), job.train(&self.training)?);
            bar.finish_and_clear();
        }
        let SweepAgent::Fleet(agent) = cache.get(&key)?.0 else {
            return Err(ExperimentError::Runtime(
                "the fleet trajectory's agent is not a fleet agent".into(),
            ));
        };
        let env_config = EnvConfig {
            record_trace: true,
            ..EnvConfig::default()
        };
        let view = self.training.fleet_training().controller.view();
        let mut env = FleetEnv::new(RisUavEnv::new(self.scenario.clone(), env_config)?, view)?;
        let metrics = fly_fleet(&agent, &mut env, self.scenario_seed)?;
        Ok(self.result(env.inner(), metrics))
    }

    fn result(&self, env: &RisUavEnv, metrics: EpisodeMetrics) -> FleetTrajectoryResult {
        let sc = env.scenario();
        let starts = env.scenario().config.uav_starts();
        let mut paths: Vec<Vec<[f64; 2]>> = starts.iter().map(|&s| vec![s]).collect();
        let mut served_by = vec![None; sc.devices.len()];
        for r in env.trace() {
            for (u, f) in r.fleet.iter().enumerate() {
                if let Some(p) = paths.get_mut(u) {
                    p.push(f.position);
                }
            }
            if r.fleet.is_empty()
                && let Some(p) = paths.first_mut()
            {
                p.push(r.position);
            }
            for &i in &r.completed {
                let by = if r.fleet.is_empty() {
                    Some(0)
                } else {
                    r.fleet.iter().position(|f| f.schedule.contains(&i))
                };
                if let Some(s) = served_by.get_mut(i) {
                    *s = by;
                }
            }
        }
        let ris = sc.ris_position();
        FleetTrajectoryResult {
            experiment: self.clone(),
            ris: [ris.x, ris.y],
            closest: closest_approach(&paths),
            devices: sc
                .devices
                .iter()
                .zip(env.completed_at())
                .zip(served_by)
                .map(|((d, &c), by)| FleetDevice {
                    x: d.position.x,
                    y: d.position.y,
                    deadline: d.deadline,
                    completed_at: c,
                    served_by: by,
                })
                .collect(),
            paths,
            metrics,
            fleet: env.fleet_metrics(),
        }
    }
}

/// UAV `u`'s colour: blue, vermillion, reddish purple, orange, then the
/// rest of the palette (the RIS keeps bluish green).
fn uav_color(u: usize) -> RGBColor {
    plot::palette([0, 1, 4, 3, 5, 6, 8][u % 7])
}

/// The first slot boundary where two UAVs of `paths` come nearest.
fn closest_approach(paths: &[Vec<[f64; 2]>]) -> Option<ClosestApproach> {
    let slots = paths.iter().map(Vec::len).min()?;
    let mut best: Option<ClosestApproach> = None;
    for n in 0..slots {
        for a in 0..paths.len() {
            for b in a + 1..paths.len() {
                let (p, q) = (paths[a][n], paths[b][n]);
                let d = (p[0] - q[0]).hypot(p[1] - q[1]);
                if best.as_ref().is_none_or(|c| d < c.distance_m) {
                    best = Some(ClosestApproach {
                        slot: n as u32,
                        pair: [a, b],
                        distance_m: d,
                        positions: paths.iter().map(|p| p[n]).collect(),
                    });
                }
            }
        }
    }
    best
}

impl FleetTrajectoryResult {
    /// Writes `fleet-trajectory.json`, `fleet-devices.csv`
    /// (`device,x_m,y_m,deadline,completed_at,served_by`), `fleet-paths.csv`
    /// (`uav,slot,x_m,y_m`), `fleet-trajectory.svg` and `.png` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, ExperimentError> {
        io::create_dir(dir)?;
        let json = dir.join(FLEET_TRAJECTORY_JSON);
        io::write_json(&json, self)?;
        let opt = |v: Option<u32>| v.map(|c| c.to_string()).unwrap_or_default();
        let mut devices = String::from("device,x_m,y_m,deadline,completed_at,served_by\n");
        for (i, d) in self.devices.iter().enumerate() {
            let _ = writeln!(
                devices,
                "{i},{},{},{},{},{}",
                d.x,
                d.y,
                d.deadline,
                opt(d.completed_at),
                opt(d.served_by.map(|u| u as u32))
            );
        }
        let mut paths = String::from("uav,slot,x_m,y_m\n");
        for (u, p) in self.paths.iter().enumerate() {
            for (n, q) in p.iter().enumerate() {
                let _ = writeln!(paths, "{u},{n},{},{}", q[0], q[1]);
            }
        }
        let devices_path = dir.join("fleet-devices.csv");
        let paths_path = dir.join("fleet-paths.csv");
        io::write_text(&devices_path, &devices)?;
        io::write_text(&paths_path, &paths)?;
        let plots = self.draw(&dir.join("fleet-trajectory"))?;
        Ok([vec![json, devices_path, paths_path], plots].concat())
    }

    /// Reads the `fleet-trajectory.json` of `dir`.
    pub fn read(dir: &Path) -> Result<FleetTrajectoryResult, ExperimentError> {
        io::read_json(&dir.join(FLEET_TRAJECTORY_JSON))
    }

    /// The map into `<stem>.svg` and `<stem>.png`.
    fn draw(&self, stem: &Path) -> Result<Vec<PathBuf>, ExperimentError> {
        let area = &self.experiment.scenario.area;
        let size = (area.size_x_m, area.size_y_m);
        plot::both_formats!(stem, (760 + plot::LEGEND_WIDTH, 760), |root| self
            .draw_map(root, size))
    }

    fn draw_map<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, plotters::coord::Shift>,
        (x_max, y_max): (f64, f64),
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let d_min = self.experiment.scenario.fleet.min_separation_m;
        let title = format!(
            "{} UAVs, MARL + BCD (ours): {} of {} served",
            self.paths.len(),
            self.metrics.served,
            self.devices.len()
        );
        let (map, legend) = plot::split_legend(area);
        let mut chart = ChartBuilder::on(&map)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(56)
            .build_cartesian_2d(-10.0..x_max + 10.0, -10.0..y_max + 10.0)?;
        let metres = |v: &f64| format!("{v:.0}");
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .x_label_formatter(&metres)
            .y_label_formatter(&metres)
            .draw()?;
        let grey = RGBColor(153, 153, 153);
        chart.draw_series(
            self.devices
                .iter()
                .filter(|d| d.served_by.is_none())
                .map(|d| Circle::new((d.x, d.y), 5, grey.stroke_width(1))),
        )?;
        let mut entries = vec![("unserved device".to_string(), Glyph::Ring(grey))];
        for (u, path) in self.paths.iter().enumerate() {
            let color = uav_color(u);
            let line: Vec<(f64, f64)> = path.iter().map(|p| (p[0], p[1])).collect();
            chart.draw_series(LineSeries::new(line, color.stroke_width(2)))?;
            entries.push((
                format!(
                    "UAV {}: path from the triangle, {} served",
                    u + 1,
                    self.devices
                        .iter()
                        .filter(|d| d.served_by == Some(u))
                        .count()
                ),
                Glyph::Line(LineStyle::Solid, color),
            ));
            chart.draw_series(
                self.devices
                    .iter()
                    .filter(|d| d.served_by == Some(u))
                    .map(|d| Circle::new((d.x, d.y), 5, color.filled())),
            )?;
            if let Some(s) = path.first() {
                chart.draw_series(std::iter::once(TriangleMarker::new(
                    (s[0], s[1]),
                    8,
                    color.filled(),
                )))?;
            }
        }
        if let Some(c) = &self.closest
            && d_min > 0.0
        {
            // Circles of radius d_min / 2: two UAVs' circles overlap exactly
            // when they are closer than d_min.
            let r = d_min / 2.0;
            let ring = |p: [f64; 2]| -> Vec<(f64, f64)> {
                (0..=64)
                    .map(|k| {
                        let a = f64::from(k) * std::f64::consts::TAU / 64.0;
                        (p[0] + r * a.cos(), p[1] + r * a.sin())
                    })
                    .collect()
            };
            for &p in &c.positions {
                chart.draw_series(std::iter::once(PathElement::new(
                    ring(p),
                    BLACK.stroke_width(1),
                )))?;
            }
            entries.push((
                format!("d_min / 2 rings, slot {} ({:.1} m)", c.slot, c.distance_m),
                Glyph::Ring(BLACK),
            ));
        }
        let green = RGBColor(0, 158, 115);
        if self.experiment.scenario.ris.elements > 0 {
            chart.draw_series(std::iter::once(Rectangle::new(
                [
                    (self.ris[0] - 8.0, self.ris[1]),
                    (self.ris[0] + 8.0, self.ris[1] + 6.0),
                ],
                green.filled(),
            )))?;
            entries.push(("RIS".into(), Glyph::Box(green)));
        }
        plot::draw_legend(&legend, &entries)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closest approach is the first slot of the smallest pair distance.
    #[test]
    fn the_closest_approach_is_the_nearest_pair() {
        let paths = vec![
            vec![[0.0, 0.0], [10.0, 0.0], [20.0, 0.0]],
            vec![[0.0, 50.0], [10.0, 30.0], [20.0, 30.0]],
            vec![[100.0, 0.0], [100.0, 0.0], [100.0, 0.0]],
        ];
        let c = closest_approach(&paths).unwrap();
        assert_eq!((c.slot, c.pair), (1, [0, 1]));
        assert_eq!(c.distance_m, 30.0);
        assert_eq!(c.positions, vec![[10.0, 0.0], [10.0, 30.0], [100.0, 0.0]]);
        assert!(closest_approach(&paths[..1]).is_none());
    }
}

//! [`TrajectoryExperiment`] (Fig. 4): the DRL+BCD agent's path on one
//! scenario, without RIS and with it, beside the learned controller's
//! (ours) on the same scenario.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::prelude::*;
use rayon::prelude::*;
use ris_uav_agents::{AgentPolicy, ControllerPolicy};
use ris_uav_env::{
    EnvConfig, EpisodeMetrics, PhaseMethod, Policy, RisUavEnv, TrajectoryView, run_episode,
};
use ris_uav_scenario::ScenarioConfig;
use serde::{Deserialize, Serialize};

use crate::plot::{Glyph, LineStyle};
use crate::training::{train_agent, train_controller_agent};
use crate::{ExperimentError, Runner, TrainingConfig, io, plot};

/// One scenario (Fig. 4: 10 devices of 60 bits), played by an agent of the
/// paper's formulation trained without RIS (`M = 0`) and one trained with
/// the config's `M` (50), and by the learned controller (ours) trained in
/// each of the two worlds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryExperiment {
    /// The world with RIS (the `fig4` preset).
    pub scenario: ScenarioConfig,
    /// Seed of the shown scenario (same devices in both panels).
    pub scenario_seed: u64,
    /// How the two agents are trained (each on its own world's scenarios).
    pub training: TrainingConfig,
}

/// A device as drawn.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeviceView {
    /// Position, metres.
    pub x: f64,
    /// Position, metres.
    pub y: f64,
    /// Window start `T_i`, slot.
    pub window_start: u32,
    /// Deadline `F_i`, slot.
    pub deadline: u32,
    /// The slot its upload completed, if it did.
    pub completed_at: Option<u32>,
}

/// One slot of the UAV path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathPoint {
    /// Slot `n`.
    pub slot: u32,
    /// UAV position after the move, metres.
    pub x: f64,
    /// UAV position after the move, metres.
    pub y: f64,
    /// Devices scheduled.
    pub scheduled: Vec<usize>,
    /// Devices completed in the slot.
    pub completed: Vec<usize>,
}

/// One panel of Fig. 4.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Panel {
    /// RIS elements `M` (0: without RIS).
    pub elements: u32,
    /// RIS position, metres.
    pub ris: [f64; 2],
    /// UAV start, metres.
    pub start: [f64; 2],
    /// The devices.
    pub devices: Vec<DeviceView>,
    /// The path, slot by slot.
    pub path: Vec<PathPoint>,
    /// The episode's metrics.
    pub metrics: EpisodeMetrics,
}

/// Both panels and the experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryResult {
    /// The experiment.
    pub experiment: TrajectoryExperiment,
    /// The paper formulation's agents: without RIS, then with RIS.
    pub panels: Vec<Panel>,
    /// The learned controller on the same scenario, in the same order
    /// (empty in results written before it was drawn).
    #[serde(default)]
    pub ours: Vec<Panel>,
}

/// File of the result as JSON.
pub const TRAJECTORY_JSON: &str = "trajectory.json";

impl TrajectoryExperiment {
    /// Trains the two agents (in parallel) and plays the scenario greedily.
    pub fn run(&self, runner: &Runner) -> Result<TrajectoryResult, ExperimentError> {
        self.training.validate()?;
        self.scenario.validate()?;
        let worlds: Vec<ScenarioConfig> = [0, self.scenario.ris.elements]
            .into_iter()
            .map(|m| {
                let mut c = self.scenario.clone();
                c.ris.elements = m;
                c
            })
            .collect();
        let bar = runner.progress(4, "fig4");
        bar.set_message("four agents");
        // The sweeps' first training seed.
        let seed = self.training.seeds[0];
        // Each world's paper-formulation agent (false) and controller (true).
        let jobs: Vec<(&ScenarioConfig, bool)> = worlds
            .iter()
            .flat_map(|w| [(w, false), (w, true)])
            .collect();
        let mut played = runner
            .pool()?
            .install(|| {
                jobs.par_iter()
                    .map(|&(world, ours)| {
                        let env_config = EnvConfig {
                            record_trace: true,
                            ..EnvConfig::default()
                        };
                        let mut env = RisUavEnv::new(world.clone(), env_config)?;
                        let mut policy: Box<dyn Policy> = if ours {
                            let trained = train_controller_agent(world, &self.training, seed)?;
                            Box::new(ControllerPolicy::new(
                                trained.agent,
                                TrajectoryView::new(self.training.controller.trajectory)?,
                                true,
                            )?)
                        } else {
                            let trained =
                                train_agent(world, PhaseMethod::Bcd, &self.training, seed)?;
                            Box::new(AgentPolicy::new(trained.agent, true))
                        };
                        let metrics = run_episode(&mut env, policy.as_mut(), self.scenario_seed)?;
                        bar.inc(1);
                        Ok(panel(&env, world.ris.elements, metrics))
                    })
                    .collect::<Result<Vec<_>, ExperimentError>>()
            })?
            .into_iter();
        bar.finish_and_clear();
        let (mut panels, mut ours) = (Vec::new(), Vec::new());
        while let (Some(paper), Some(learned)) = (played.next(), played.next()) {
            panels.push(paper);
            ours.push(learned);
        }
        Ok(TrajectoryResult {
            experiment: self.clone(),
            panels,
            ours,
        })
    }
}

fn panel(env: &RisUavEnv, elements: u32, metrics: EpisodeMetrics) -> Panel {
    let sc = env.scenario();
    let ris = sc.ris_position();
    let start = sc.uav_start();
    Panel {
        elements,
        ris: [ris.x, ris.y],
        start: [start.x, start.y],
        devices: sc
            .devices
            .iter()
            .zip(env.completed_at())
            .map(|(d, &c)| DeviceView {
                x: d.position.x,
                y: d.position.y,
                window_start: d.window_start,
                deadline: d.deadline,
                completed_at: c,
            })
            .collect(),
        path: env
            .trace()
            .iter()
            .map(|r| PathPoint {
                slot: r.slot,
                x: r.position[0],
                y: r.position[1],
                scheduled: r.schedule.clone(),
                completed: r.completed.clone(),
            })
            .collect(),
        metrics,
    }
}

/// The devices and path CSVs of `panels`.
fn tables(panels: &[Panel]) -> (String, String) {
    let join = |v: &[usize]| {
        v.iter()
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(";")
    };
    let mut devices = String::from("elements,device,x_m,y_m,window_start,deadline,completed_at\n");
    let mut path = String::from("elements,slot,x_m,y_m,scheduled,completed\n");
    for p in panels {
        for (i, d) in p.devices.iter().enumerate() {
            let done = d.completed_at.map(|c| c.to_string()).unwrap_or_default();
            let _ = writeln!(
                devices,
                "{},{i},{},{},{},{},{done}",
                p.elements, d.x, d.y, d.window_start, d.deadline
            );
        }
        for s in &p.path {
            let _ = writeln!(
                path,
                "{},{},{},{},{},{}",
                p.elements,
                s.slot,
                s.x,
                s.y,
                join(&s.scheduled),
                join(&s.completed)
            );
        }
    }
    (devices, path)
}

impl TrajectoryResult {
    /// Writes `trajectory.json`, `fig4-devices.csv`
    /// (`elements,device,x_m,y_m,window_start,deadline,completed_at`),
    /// `fig4-path.csv` (`elements,slot,x_m,y_m,scheduled,completed`, device lists
    /// separated by `;`), the same two for the learned controller
    /// (`fig4-ours-devices.csv`, `fig4-ours-path.csv`, when the result has
    /// it), `fig4.svg` and `fig4.png` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, ExperimentError> {
        io::create_dir(dir)?;
        let json = dir.join(TRAJECTORY_JSON);
        io::write_json(&json, self)?;
        let mut written = vec![json];
        for (panels, stem) in [(&self.panels, "fig4"), (&self.ours, "fig4-ours")] {
            if panels.is_empty() {
                continue;
            }
            let (devices, path) = tables(panels);
            let devices_path = dir.join(format!("{stem}-devices.csv"));
            let path_path = dir.join(format!("{stem}-path.csv"));
            io::write_text(&devices_path, &devices)?;
            io::write_text(&path_path, &path)?;
            written.extend([devices_path, path_path]);
        }
        written.extend(self.draw(&dir.join("fig4"))?);
        Ok(written)
    }

    /// Reads the `trajectory.json` of `dir`.
    pub fn read(dir: &Path) -> Result<TrajectoryResult, ExperimentError> {
        io::read_json(&dir.join(TRAJECTORY_JSON))
    }

    /// Both panels side by side into `<stem>.svg` and `<stem>.png`.
    fn draw(&self, stem: &Path) -> Result<Vec<PathBuf>, ExperimentError> {
        let area = &self.experiment.scenario.area;
        let size = (area.size_x_m, area.size_y_m);
        let width = (700 + plot::LEGEND_WIDTH) * self.panels.len().max(1) as u32;
        plot::both_formats!(stem, (width, 700), |root| {
            let areas = root.split_evenly((1, self.panels.len().max(1)));
            self.panels
                .iter()
                .enumerate()
                .zip(&areas)
                .try_for_each(|((k, p), a)| draw_panel(a, p, self.ours.get(k), size))
        })
    }
}

/// One panel: the paper formulation's path and the devices it served
/// (filled), and, when given, the learned controller's path on the same
/// scenario and a ring around each device it served.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    p: &Panel,
    ours: Option<&Panel>,
    (x_max, y_max): (f64, f64),
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let served = |q: &Panel| format!("{} of {} served", q.metrics.served, q.devices.len());
    let title = match (p.elements, ours) {
        (0, None) => format!("(a) without RIS: {}", served(p)),
        (m, None) => format!("(b) with RIS (M = {m}): {}", served(p)),
        (0, Some(_)) => "(a) without RIS".to_string(),
        (m, Some(_)) => format!("(b) with RIS (M = {m})"),
    };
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
    // Okabe and Ito's vermillion, blue and bluish green (colour-blind safe).
    let uav = RGBColor(213, 94, 0);
    let path: Vec<(f64, f64)> = std::iter::once((p.start[0], p.start[1]))
        .chain(p.path.iter().map(|s| (s.x, s.y)))
        .collect();
    chart.draw_series(LineSeries::new(path, uav.stroke_width(2)))?;
    let mut entries = vec![(
        match ours {
            Some(_) => format!("paper's formulation: {}", served(p)),
            None => "UAV path (slot numbers in its colour)".to_string(),
        },
        Glyph::Line(LineStyle::Solid, uav),
    )];
    if let Some(o) = ours {
        let path: Vec<(f64, f64)> = std::iter::once((o.start[0], o.start[1]))
            .chain(o.path.iter().map(|s| (s.x, s.y)))
            .collect();
        chart.draw_series(DashedLineSeries::new(path, 3, 4, BLACK.stroke_width(3)))?;
        entries.push((
            format!("ours (learned controller): {}", served(o)),
            Glyph::Line(LineStyle::Dotted, BLACK),
        ));
    }
    // Slot numbers where the UAV is at a new place, at most every 5th slot.
    let mut last: Option<(f64, f64)> = None;
    for s in p.path.iter().filter(|s| s.slot % 5 == 0) {
        if last.is_some_and(|(x, y)| (x - s.x).hypot(y - s.y) < 12.0) {
            continue;
        }
        last = Some((s.x, s.y));
        chart.draw_series(std::iter::once(Text::new(
            s.slot.to_string(),
            (s.x + 3.0, s.y + 3.0),
            ("sans-serif", 11).into_font().color(&uav),
        )))?;
    }
    let blue = RGBColor(0, 114, 178);
    chart.draw_series(
        p.devices
            .iter()
            .filter(|d| d.completed_at.is_some())
            .map(|d| Circle::new((d.x, d.y), 12, blue.filled())),
    )?;
    chart.draw_series(
        p.devices
            .iter()
            .filter(|d| d.completed_at.is_none())
            .map(|d| Circle::new((d.x, d.y), 12, blue.stroke_width(2))),
    )?;
    entries.push((
        match ours {
            Some(_) => "served by the paper's (deadline inside)".into(),
            None => "served device (deadline inside)".into(),
        },
        Glyph::Dot(blue),
    ));
    entries.push(("unserved device".into(), Glyph::Ring(blue)));
    if let Some(o) = ours {
        chart.draw_series(
            o.devices
                .iter()
                .filter(|d| d.completed_at.is_some())
                .map(|d| Circle::new((d.x, d.y), 16, BLACK.stroke_width(2))),
        )?;
        entries.push(("served by ours (black ring)".into(), Glyph::Ring(BLACK)));
    }
    for d in &p.devices {
        let color = if d.completed_at.is_some() {
            WHITE
        } else {
            BLACK
        };
        chart.draw_series(std::iter::once(Text::new(
            d.deadline.to_string(),
            (d.x - 5.0, d.y + 4.0),
            ("sans-serif", 11).into_font().color(&color),
        )))?;
    }
    if p.elements > 0 {
        let green = RGBColor(0, 158, 115);
        chart.draw_series(std::iter::once(Rectangle::new(
            [(p.ris[0] - 8.0, p.ris[1]), (p.ris[0] + 8.0, p.ris[1] + 6.0)],
            green.filled(),
        )))?;
        entries.push(("RIS".into(), Glyph::Box(green)));
    }
    plot::draw_legend(&legend, &entries)
}

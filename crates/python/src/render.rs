//! `render()`: the area, the devices and the UAV's path as an RGB image, drawn
//! with plotters into a buffer (no text, so no font is needed).

use plotters::coord::Shift;
use plotters::prelude::*;
use ris_uav_env::RisUavEnv;

use crate::error::Failure;

/// Okabe and Ito's colour-blind-safe palette, as in the reproduction's figures.
const VERMILLION: RGBColor = RGBColor(213, 94, 0);
const BLUE: RGBColor = RGBColor(0, 114, 178);
const ORANGE: RGBColor = RGBColor(230, 159, 0);
const GREEN: RGBColor = RGBColor(0, 158, 115);
const GREY: RGBColor = RGBColor(160, 160, 160);
const PURPLE: RGBColor = RGBColor(204, 121, 167);

/// Smallest and largest image side, pixels.
pub(crate) const SIDES: std::ops::RangeInclusive<u32> = 64..=4096;

/// Draws the state of `env` and the UAV's `path` (positions from the
/// episode's start, metres) into a `height x width x 3` RGB buffer, row-major:
///
/// - the area's border; a bar along the top edge shows the slot `n / N`;
/// - the RIS as a green bar;
/// - the devices: served (blue, filled), awake in the next slot and
///   unfinished (orange, filled), not yet awake (grey ring), expired unserved
///   (reddish-purple ring);
/// - the UAV's path (vermillion line) and the UAV (black-ringed vermillion dot).
pub(crate) fn render_rgb(
    env: &RisUavEnv,
    path: &[[f64; 2]],
    width: u32,
    height: u32,
) -> Result<Vec<u8>, Failure> {
    render_fleet_rgb(env, std::slice::from_ref(&path.to_vec()), width, height)
}

/// As [`render_rgb`] for a fleet: every UAV with its path (`paths[u]`), and,
/// with a minimum separation `d_min`, a thin vermillion circle of radius
/// `d_min` around each UAV (no other UAV may be inside it).
pub(crate) fn render_fleet_rgb(
    env: &RisUavEnv,
    paths: &[Vec<[f64; 2]>],
    width: u32,
    height: u32,
) -> Result<Vec<u8>, Failure> {
    for (name, side) in [("width", width), ("height", height)] {
        if !SIDES.contains(&side) {
            return Err(Failure::Invalid(format!(
                "`{name}` = {side}: expected {} to {} pixels",
                SIDES.start(),
                SIDES.end()
            )));
        }
    }
    let mut buffer = vec![0u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width, height)).into_drawing_area();
        draw(&root, env, paths).map_err(|e| Failure::Invalid(format!("render failed: {e}")))?;
        root.present()
            .map_err(|e| Failure::Invalid(format!("render failed: {e}")))?;
    }
    Ok(buffer)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    env: &RisUavEnv,
    paths: &[Vec<[f64; 2]>],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (w, h) = root.dim_in_pixel();
    let config = &env.scenario().config;
    let (x_max, y_max) = (config.area.size_x_m, config.area.size_y_m);
    let side = w.min(h);
    let margin = (side / 30).max(4);
    let bar = (side / 60).max(3);

    // Progress bar: slot n of N along the top.
    let horizon = f64::from(config.time.horizon_slots.max(1));
    let done = (f64::from(env.slot()) / horizon).clamp(0.0, 1.0);
    let span = w.saturating_sub(2 * margin) as f64;
    let bar_top = (margin / 2) as i32;
    let bar_end = margin as i32 + (done * span).round() as i32;
    root.draw(&Rectangle::new(
        [(margin as i32, bar_top), (bar_end, bar_top + bar as i32)],
        VERMILLION.mix(0.6).filled(),
    ))?;

    let plot = root.margin(margin + bar, margin, margin, margin);
    let mut chart = ChartBuilder::on(&plot).build_cartesian_2d(0.0..x_max, 0.0..y_max)?;
    chart.draw_series(std::iter::once(Rectangle::new(
        [(0.0, 0.0), (x_max, y_max)],
        BLACK.stroke_width(1),
    )))?;

    let radius = ((side / 70).max(3)) as i32;
    let ris = env.scenario().ris_position();
    if config.ris.elements > 0 {
        let half = x_max / 30.0;
        let thick = y_max / 80.0;
        chart.draw_series(std::iter::once(Rectangle::new(
            [(ris.x - half, ris.y), (ris.x + half, ris.y + thick)],
            GREEN.filled(),
        )))?;
    }

    let next = env.slot() + 1;
    for (i, d) in env.scenario().devices.iter().enumerate() {
        let at = (d.position.x, d.position.y);
        let style = if env.completed_at()[i].is_some() {
            BLUE.filled()
        } else if env.can_send(i, next) && env.is_running() {
            ORANGE.filled()
        } else if d.window_start >= next {
            GREY.stroke_width(2)
        } else {
            PURPLE.stroke_width(2)
        };
        chart.draw_series(std::iter::once(Circle::new(at, radius, style)))?;
    }

    for path in paths.iter().filter(|p| p.len() > 1) {
        let points: Vec<(f64, f64)> = path.iter().map(|p| (p[0], p[1])).collect();
        chart.draw_series(std::iter::once(PathElement::new(
            points,
            VERMILLION.stroke_width(2),
        )))?;
    }
    let d_min = config.fleet.min_separation_m;
    let uavs = env.positions();
    if uavs.len() > 1 && d_min > 0.0 {
        // The separation circle's radius in pixels (the x scale).
        let plot_width = f64::from(plot.dim_in_pixel().0.max(1));
        let ring = ((d_min / x_max) * plot_width).round().max(1.0) as i32;
        for uav in uavs {
            chart.draw_series(std::iter::once(Circle::new(
                (uav.x, uav.y),
                ring,
                VERMILLION.mix(0.5).stroke_width(1),
            )))?;
        }
    }
    for uav in uavs {
        chart.draw_series(std::iter::once(Circle::new(
            (uav.x, uav.y),
            radius + 2,
            VERMILLION.filled(),
        )))?;
        chart.draw_series(std::iter::once(Circle::new(
            (uav.x, uav.y),
            radius + 2,
            BLACK.stroke_width(2),
        )))?;
    }
    Ok(())
}

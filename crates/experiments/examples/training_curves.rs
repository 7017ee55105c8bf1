//! Draws columns of `train.csv` files (written by `ris-uav train`) against the
//! environment steps, one line per file, as an SVG and a PNG.
//!
//! ```text
//! cargo run --release -p ris-uav-experiments --example training_curves -- \
//!     --out docs/controller-training --column rolling_return \
//!     --title "..." --y "served devices" "ours, seed 1=runs/s1/train.csv" ...
//! ```
//!
//! Each line is `LABEL=PATH`; every 10th row is drawn (the curves have
//! thousands of iterations). `--hline LABEL=VALUE` adds a dashed horizontal
//! reference line; labels containing "paper's formulation" are drawn solid,
//! the others (ours) dotted.

use std::path::PathBuf;

use ris_uav_experiments::plot::{Axes, LineStyle, Series, line_chart};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut out = None;
    let mut column = "rolling_return".to_string();
    let mut title = "training curves".to_string();
    let mut y = "value".to_string();
    let mut lines = Vec::new();
    let mut hlines = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = Some(PathBuf::from(args.next().ok_or("--out needs a path")?)),
            "--column" => column = args.next().ok_or("--column needs a name")?,
            "--title" => title = args.next().ok_or("--title needs text")?,
            "--y" => y = args.next().ok_or("--y needs text")?,
            "--hline" => hlines.push(args.next().ok_or("--hline needs LABEL=VALUE")?),
            other => lines.push(other.to_string()),
        }
    }
    let out = out.ok_or("--out is required")?;
    let mut series = Vec::new();
    for line in &lines {
        let (label, path) = line.split_once('=').ok_or("each line is LABEL=PATH")?;
        let text = std::fs::read_to_string(path)?;
        let mut rows = text.lines();
        let header: Vec<&str> = rows.next().ok_or("empty csv")?.split(',').collect();
        let find = |name: &str| {
            header
                .iter()
                .position(|h| *h == name)
                .ok_or(format!("{path}: no column {name}"))
        };
        let (xi, yi) = (find("env_steps")?, find(&column)?);
        let points = rows
            .step_by(10)
            .filter_map(|r| {
                let f: Vec<&str> = r.split(',').collect();
                Some((f.get(xi)?.parse().ok()?, f.get(yi)?.parse().ok()?))
            })
            .collect();
        series.push(Series {
            label: label.to_string(),
            points,
            spread: Vec::new(),
            bars: false,
            // The paper's formulation solid, ours dotted, as in the figures.
            style: if label.contains("paper's formulation") {
                LineStyle::Solid
            } else {
                LineStyle::Dotted
            },
            color: series.len(),
        });
    }
    let (lo, hi) = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    for h in &hlines {
        let (label, value) = h.split_once('=').ok_or("--hline is LABEL=VALUE")?;
        let v: f64 = value.parse()?;
        series.push(Series {
            label: label.to_string(),
            points: vec![(lo, v), (hi, v)],
            spread: Vec::new(),
            bars: false,
            style: LineStyle::Dashed,
            color: series.len(),
        });
    }
    let axes = Axes {
        title: &title,
        x: "environment steps (PPO)",
        y: &y,
        y_counts: false,
    };
    for p in line_chart(&out, axes, &series)? {
        println!("{}", p.display());
    }
    Ok(())
}

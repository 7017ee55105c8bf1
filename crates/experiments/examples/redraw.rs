//! Draws a reproduction's Figs. 3 and 5-8 again from their CSVs alone, for
//! results kept without their episodes (docs/results/), with the figures'
//! current looks: every `figN.csv` of each directory given becomes
//! `figN.svg` and `figN.png` beside it.
//!
//! ```text
//! cargo run --release -p ris-uav-experiments --example redraw -- \
//!     [--shaping 0.5] docs/results/quick/paper docs/results/quick/ris-regime
//! ```
//!
//! `--shaping` is the progress weight the paper formulation's agents trained
//! with (Fig. 3's legend names it; both profiles use 0.5).

use std::path::PathBuf;

use ris_uav_experiments::{SweepFigure, redraw_convergence_figure, redraw_sweep_figure};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut shaping = 0.5;
    let mut dirs = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--shaping" => shaping = args.next().ok_or("--shaping needs a number")?.parse()?,
            _ => dirs.push(PathBuf::from(a)),
        }
    }
    if dirs.is_empty() {
        return Err("give one or more directories holding figN.csv files".into());
    }
    for dir in dirs {
        let csv = dir.join("fig3.csv");
        if csv.exists() {
            for p in redraw_convergence_figure(&csv, shaping, &dir.join("fig3"))? {
                println!("{}", p.display());
            }
        }
        for figure in [
            SweepFigure::Fig5,
            SweepFigure::Fig6,
            SweepFigure::Fig7,
            SweepFigure::Fig8,
        ] {
            let csv = dir.join(format!("{}.csv", figure.name()));
            if csv.exists() {
                for p in redraw_sweep_figure(&csv, figure, &dir.join(figure.name()))? {
                    println!("{}", p.display());
                }
            }
        }
    }
    Ok(())
}

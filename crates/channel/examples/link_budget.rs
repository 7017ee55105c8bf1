//! Prints the link-budget tables of `docs/parameters.md` (paper preset) as
//! Markdown: `cargo run -p ris-uav-channel --example link_budget`.

use ris_uav_channel::{Channel, ChannelError, LinkBudgetRow, LinkBudgetSetup, Point3, link_budget};

/// dB to one decimal, without a "-0.0".
fn db(x: f64) -> String {
    let rounded = (x * 10.0).round() / 10.0;
    format!("{:.1}", rounded + 0.0)
}

fn print_table(title: &str, rows: &[LinkBudgetRow]) {
    println!("{title}\n");
    println!(
        "| D̂ (m) | D_Ri (m) | direct SNR (dB) | direct bits | RIS SNR (dB) | RIS bits | both SNR (dB) | both bits | random-phase bits |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in rows {
        println!(
            "| {:.0} | {:.0} | {} | {:.2} | {} | {:.2} | {} | {:.2} | {:.2} |",
            r.horizontal_distance_m,
            r.ris_device_distance_m,
            db(r.direct_snr_db),
            r.direct_bits,
            db(r.ris_snr_db),
            r.ris_bits,
            db(r.total_snr_db),
            r.total_bits,
            r.random_phase_bits
        );
    }
    println!();
}

fn main() -> Result<(), ChannelError> {
    let channel = Channel::paper();
    let mut above = LinkBudgetSetup::paper_uav_above_ris();
    above.distances_m = [
        0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0, 100.0, 125.0, 150.0, 200.0,
        250.0, 300.0,
    ]
    .to_vec();
    print_table(
        "UAV above the RIS: RIS (150, 0, 1), UAV (150, 0, 50), device at height 1 m moving +y, M = 100",
        &link_budget(&channel, &above)?,
    );

    let centre = LinkBudgetSetup {
        uav: Point3::new(150.0, 150.0, 50.0),
        bearing_rad: -std::f64::consts::FRAC_PI_2,
        distances_m: [
            0.0, 25.0, 50.0, 75.0, 100.0, 110.0, 120.0, 130.0, 140.0, 150.0,
        ]
        .to_vec(),
        ..above.clone()
    };
    print_table(
        "UAV at the area centre (150, 150, 50), device moving from below the UAV towards the RIS at (150, 0, 1), M = 100",
        &link_budget(&channel, &centre)?,
    );

    // Bits per slot of both links (aligned phases) against M, UAV above the RIS.
    let ms = [0, 10, 25, 50, 100, 200];
    let tables = ms
        .iter()
        .map(|&m| {
            let setup = LinkBudgetSetup {
                elements: m,
                ..above.clone()
            };
            link_budget(&channel, &setup)
        })
        .collect::<Result<Vec<_>, _>>()?;
    println!(
        "UAV above the RIS as in the first table: bits per slot of both links (aligned phases) against M\n"
    );
    print!("| D̂ (m) |");
    for m in ms {
        print!(" M = {m} |");
    }
    println!("\n|---:|{}", "---:|".repeat(ms.len()));
    for (k, d) in above.distances_m.iter().enumerate() {
        print!("| {d:.0} |");
        for t in &tables {
            print!(" {:.2} |", t[k].total_bits);
        }
        println!();
    }
    Ok(())
}

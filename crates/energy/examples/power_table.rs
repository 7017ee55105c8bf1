//! Prints P(v) of both models for Zeng's Table I and the characteristic speeds
//! (the tables of docs/energy.md): `cargo run -p ris-uav-energy --example power_table`.

use ris_uav_energy::{
    EnergyError, PaperEq13, PropulsionModel, RotaryWing, Speed, SpeedSearch, characteristic_speeds,
};

fn main() -> Result<(), EnergyError> {
    let zeng = RotaryWing::zeng2019();
    let paper = PaperEq13::consistent_with(&zeng);
    println!(
        "P0 = {:.4} W, Pi = {:.4} W, v0 = {:.4} m/s, U_tip = {:.1} m/s",
        zeng.blade_profile_power_w(),
        zeng.induced_power_w(),
        zeng.hover_induced_velocity_m_s(),
        zeng.tip_speed_m_s()
    );
    println!();
    println!(
        "| v (m/s) | profile (W) | parasite (W) | induced Zeng (W) | induced eq. 13 (W) | P Zeng (W) | P eq. 13 (W) | difference (W) |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|");
    for v in [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0] {
        let speed = Speed::new(v)?;
        let (z, p) = (zeng.terms(speed), paper.terms(speed));
        println!(
            "| {v:.0} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
            z.blade_profile_w,
            z.parasite_w,
            z.induced_w,
            p.induced_w,
            z.total_w(),
            p.total_w(),
            z.total_w() - p.total_w()
        );
    }
    println!();
    let search = SpeedSearch::default();
    for (name, model) in [
        ("Zeng eq. (12)", &zeng as &dyn PropulsionModel),
        ("paper eq. 13", &paper),
    ] {
        let c = characteristic_speeds(&model, &search)?;
        println!(
            "{name}: v_min_power = {:.4} m/s (P = {:.3} W), v_max_range = {:.4} m/s (P/v = {:.4} J/m, P = {:.3} W)",
            c.min_power.get(),
            c.min_power_w,
            c.max_range.get(),
            c.max_range_energy_j_per_m,
            c.max_range_energy_j_per_m * c.max_range.get()
        );
    }
    Ok(())
}

//! A tour of the whole stack on the paper preset: link budget, one slot's RIS
//! phases, UAV energy, and full episodes of the baseline policies.
//!
//! `cargo run --release --example quickstart`

use ris_uav_channel::{Channel, ChannelBatch, Complex64, LinkBudgetSetup, link_budget};
use ris_uav_energy::{PropulsionModel, SpeedSearch, characteristic_speeds};
use ris_uav_env::{EnvConfig, EpisodeMetrics, PhaseMethod, Policy, RisUavEnv, run_episode};
use ris_uav_phase::{Bcd, Codebook, ExactSingleUser, ProblemRef, RandomPhases, Solver};
use ris_uav_plan::{GreedyDeadline, RandomWalk, Stationary};
use ris_uav_scenario::{Scenario, ScenarioConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let config = ScenarioConfig::preset("paper")?;
    let channel = Channel::new(config.channel.clone())?;
    let m = config.ris.elements as usize;
    println!(
        "ris-uav quickstart: paper preset, I = {}, M = {m}, b = {}, C = {}, N = {} slots\n",
        config.devices.count, config.ris.bits, config.radio.channels, config.time.horizon_slots
    );

    // 1. The link budget: why the figures look as they do.
    println!("Link budget, UAV above the RIS at 50 m (bits per slot):");
    println!(
        "{:>8} {:>8} {:>10} {:>8}",
        "d (m)", "direct", "RIS (best)", "both"
    );
    let mut setup = LinkBudgetSetup::paper_uav_above_ris();
    setup.distances_m = vec![0.0, 50.0, 100.0, 150.0, 200.0];
    for row in link_budget(&channel, &setup)? {
        println!(
            "{:>8.0} {:>8.2} {:>10.2} {:>8.2}",
            row.horizontal_distance_m, row.direct_bits, row.ris_bits, row.total_bits
        );
    }

    // 2. One slot: the channels of three awake devices and their RIS phases.
    let scenario = Scenario::generate(&config, 0)?;
    let awake: Vec<usize> = (0..scenario.devices.len())
        .filter(|&i| scenario.devices[i].is_active(15))
        .take(3)
        .collect();
    let cache = ris_uav_channel::DeviceRisChannels::new(
        &channel,
        scenario.ris_position(),
        &scenario.device_positions(),
        m,
    )?;
    let mut batch = ChannelBatch::new(m)?;
    let mut direct = vec![Complex64::default(); awake.len()];
    let mut cascaded = vec![Complex64::default(); awake.len() * m];
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(0);
    batch.fill(
        &cache,
        scenario.uav_start(),
        &awake,
        &mut rng,
        &mut direct,
        &mut cascaded,
    )?;
    let scale = vec![channel.snr_scale(); awake.len()];
    let problem = ProblemRef::new(&direct, &cascaded, &scale)?;
    let codebook = Codebook::new(config.ris.bits)?;
    println!("\nSlot 15, devices {awake:?} scheduled, sum of log2(1 + SNR):");
    let bcd = Bcd::default().solve(&problem, &codebook)?;
    println!(
        "  BCD (Algorithm 2)    {:.3} bits, {} sweeps",
        bcd.stats.objective, bcd.stats.sweeps
    );
    let random = RandomPhases::new(rng).solve(&problem, &codebook)?;
    println!("  random phases        {:.3} bits", random.stats.objective);
    let one = ProblemRef::new(&direct[..1], &cascaded[..m], &scale[..1])?;
    let exact = ExactSingleUser::new().solve(&one, &codebook)?;
    let bcd_one = Bcd::default().solve(&one, &codebook)?;
    println!(
        "  device {} alone: exact optimum {:.4} bits, BCD {:.4} bits",
        awake[0], exact.stats.objective, bcd_one.stats.objective
    );

    // 3. The UAV's propulsion (Zeng et al. 2019, the paper's eq. 13 corrected).
    let uav = config.uav.propulsion.build()?;
    let speeds = characteristic_speeds(&uav, &SpeedSearch::default())?;
    println!(
        "\nPropulsion: hover {:.1} W, {:.1} W at {} m/s; min-power speed {:.2} m/s, max-range speed {:.2} m/s",
        uav.hover_power(),
        uav.power(config.uav.speed_m_s)?,
        config.uav.speed_m_s,
        speeds.min_power.get(),
        speeds.max_range.get()
    );

    // 4. Whole episodes: the paper's baselines and our heuristic, 10 scenarios.
    println!("\nEpisodes (mean over seeds 0..10):");
    println!(
        "{:<16} {:<8} {:>7} {:>10} {:>9}",
        "policy", "phases", "served", "energy kJ", "bits/kJ"
    );
    let policies: Vec<Box<dyn Policy>> = vec![
        Box::new(RandomWalk::new()),
        Box::new(Stationary::new()),
        Box::new(GreedyDeadline::new()),
    ];
    for mut policy in policies {
        for phases in [PhaseMethod::Bcd, PhaseMethod::NoRis] {
            let mut env = RisUavEnv::new(
                config.clone(),
                EnvConfig {
                    phases,
                    ..Default::default()
                },
            )?;
            let runs: Vec<EpisodeMetrics> = (0..10)
                .map(|s| run_episode(&mut env, policy.as_mut(), s))
                .collect::<Result<_, _>>()?;
            let mean = |f: fn(&EpisodeMetrics) -> f64| runs.iter().map(f).sum::<f64>() / 10.0;
            println!(
                "{:<16} {:<8} {:>7.1} {:>10.2} {:>9.1}",
                policy.name(),
                format!("{phases:?}"),
                mean(|r| f64::from(r.served)),
                mean(|r| r.energy_j / 1e3),
                mean(|r| r.energy_efficiency_bits_per_kj)
            );
        }
    }
    Ok(())
}

//! [`ChannelModel`]: the seam between the world and its radio channel.
//!
//! Each slot, the world asks its channel model for the coefficients of the
//! links it is about to use: for the UAV position of the slot and the devices
//! that send, the complex direct coefficients `h_d[k]` and the cascaded
//! coefficients `a[k][m] = conj(h_RU[m]) h_Ri[m]` of eq. 8. The phase solver
//! then works on exactly these numbers. Policies, the planner, the upper bound
//! and the trajectory features ask the same model for best-case rates
//! ([`ChannelModel::best_case_bits`]), so nothing in the library can disagree
//! with the model in use.
//!
//! Built-ins ([`ChannelKind`] names them in [`EnvConfig`](crate::EnvConfig)):
//!
//! - [`PaperChannel`]: the paper's model (eqs. 1-8): the direct link with the
//!   expected (eq. 3) or sampled (eq. 2) LoS state, and the LoS part of the
//!   Rician RIS links.
//! - [`RicianChannel`]: the paper's model plus the scattered part of the RIS
//!   links that the paper drops, `sqrt(ρ D^{-α}) sqrt(1/(1+K))` times
//!   `CN(0, 1)` entries per element (eqs. 4 and 6), drawn each slot from the
//!   episode's fading stream.
//!
//! A model of one's own implements [`ChannelModel`] (and `Clone`), and is
//! handed to [`RisUavEnv::with_channel_model`](crate::RisUavEnv::with_channel_model);
//! [docs/extending.md](https://github.com/ris-uav/ris-uav/blob/main/docs/extending.md) walks through one.

use std::fmt::Debug;

use num_complex::Complex64;
use rand_chacha::ChaCha8Rng;
use ris_uav_channel::{
    Channel, ChannelBatch, DeviceRisChannels, DirectGainModel, LinkState, Point3, add_scattered,
    direct_gain_in_state,
};
use ris_uav_scenario::Scenario;
use serde::{Deserialize, Serialize};

use crate::EnvError;
use ris_uav_rl::RlError;

/// The built-in channel models, by name (the config surface of
/// [`ChannelModel`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum ChannelKind {
    /// [`PaperChannel`]: the paper's model (the default).
    #[default]
    Paper,
    /// [`RicianChannel`]: the paper's model with Rician fading on the RIS links.
    Rician,
}

impl ChannelKind {
    /// Every built-in, in the order of their names.
    pub const ALL: [ChannelKind; 2] = [ChannelKind::Paper, ChannelKind::Rician];

    /// The name used on the command line and in reports (`paper`, `rician`).
    pub fn name(self) -> &'static str {
        match self {
            ChannelKind::Paper => "paper",
            ChannelKind::Rician => "rician",
        }
    }

    /// The built-in called `name`.
    pub fn from_name(name: &str) -> Result<Self, EnvError> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| EnvError::InvalidConfig {
                field: "channel",
                value: name.to_string(),
                expected: "paper or rician",
            })
    }

    /// A fresh model of this kind (prepared by the world before use).
    pub fn build(self) -> Box<dyn ChannelModel> {
        match self {
            ChannelKind::Paper => Box::new(PaperChannel::default()),
            ChannelKind::Rician => Box::new(RicianChannel::default()),
        }
    }
}

/// The links a slot uses: the UAV position and the devices, each row of the
/// buffers one device in this order.
#[derive(Debug, Clone, Copy)]
pub struct LinkRequest<'a> {
    /// The UAV position of the slot.
    pub uav: Point3,
    /// The devices, as indices into the scenario's devices (checked by the
    /// world: in range, no repeats).
    pub devices: &'a [usize],
    /// Whether the RIS links are wanted. `false` when the world ignores the
    /// RIS ([`PhaseMethod::NoRis`](crate::PhaseMethod::NoRis)): then the
    /// cascaded buffer is empty and only the direct coefficients are filled.
    pub ris: bool,
}

/// The episode's random streams a channel model draws from, seeded by the
/// world at every reset and carried by its snapshots, so that an episode
/// replays exactly.
#[derive(Debug)]
pub struct SlotDraws<'a> {
    /// The LoS/NLoS states of the direct links (sampled LoS, eq. 1).
    pub los: &'a mut ChaCha8Rng,
    /// Fading of the links (the scattered part of the Rician RIS links).
    pub fading: &'a mut ChaCha8Rng,
}

/// Which best-case rate [`ChannelModel::best_case_bits`] answers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum RateCase {
    /// What a device can expect with ideally aligned continuous phases: the
    /// ranking rate of the heuristics, the planner's schedules and the
    /// trajectory features. Draws no randomness.
    Planning,
    /// A ceiling on the rate in any state of the channel, for the upper bound
    /// (for the paper's sampled LoS: the LoS state).
    Ceiling,
}

/// Reusable buffers for [`ChannelModel::best_case_bits`], owned by the caller
/// (a policy or the bound) so that the model can answer through `&self`.
/// The fields are free for a model's own use.
#[derive(Debug, Clone)]
pub struct RateScratch {
    /// A batch workspace (`h_RU`); models resize it to their `M`.
    pub batch: ChannelBatch,
    /// Direct coefficients, one per link.
    pub direct: Vec<Complex64>,
    /// Cascaded coefficients, `links × M`.
    pub cascaded: Vec<Complex64>,
}

impl Default for RateScratch {
    fn default() -> Self {
        RateScratch {
            batch: ChannelBatch::new(0).expect("M = 0 is a valid element count"),
            direct: Vec::new(),
            cascaded: Vec::new(),
        }
    }
}

/// A radio channel for the world: fills the coefficients of the links a slot
/// uses and answers best-case rates. Implement it (and `Clone`; the
/// [`CloneChannelModel`] supertrait then comes for free) to try another model
/// from your own crate.
///
/// **Contract.** [`prepare`](Self::prepare) is called with every scenario the
/// world plays (at construction and at each reset that draws a new one) before
/// any other call. [`fill`](Self::fill) writes every entry of `direct`
/// (`devices.len()`) and `cascaded` (`devices.len() × M` row-major, empty when
/// `request.ris` is false), draws randomness only from `draws` (so episodes
/// replay from their seed and snapshots), and writes finite numbers: the world
/// checks what a user's model returns and stops the episode with
/// [`EnvError::Seam`] otherwise. Rates are in bits per slot, `B τ log2(1 + Γ)`
/// (eq. 10), with `Γ = P |amplitude|² / σ²` (eq. 8).
pub trait ChannelModel: Debug + Send + Sync + CloneChannelModel {
    /// A short name for reports.
    fn name(&self) -> &str;

    /// Builds whatever the model precomputes for `scenario` (for the built-ins:
    /// the RIS-device channels `h_Ri` of every device, eq. 6).
    fn prepare(&mut self, scenario: &Scenario) -> Result<(), EnvError>;

    /// Writes the direct coefficients `h_d[k]` and the cascaded coefficients
    /// `a[k][m]` of the links in `request` (see the trait's contract).
    fn fill(
        &mut self,
        request: &LinkRequest<'_>,
        draws: SlotDraws<'_>,
        direct: &mut [Complex64],
        cascaded: &mut [Complex64],
    ) -> Result<(), EnvError>;

    /// Writes into `bits[k]` the best-case bits per slot of device
    /// `request.devices[k]` with the UAV at `request.uav` and ideally aligned
    /// continuous phases: the single-device optimum `|h_d| + Σ_m |a_m|` of
    /// eq. 8, in the sense of `case`. Must not draw randomness.
    fn best_case_bits(
        &self,
        request: &LinkRequest<'_>,
        case: RateCase,
        scratch: &mut RateScratch,
        bits: &mut [f64],
    ) -> Result<(), EnvError>;
}

/// Cloning behind a `Box<dyn ChannelModel>` (the world is `Clone`, e.g. for
/// the planner's search copies). Implemented for every `Clone` model.
pub trait CloneChannelModel {
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn ChannelModel>;
}

impl<T: ChannelModel + Clone + 'static> CloneChannelModel for T {
    fn clone_box(&self) -> Box<dyn ChannelModel> {
        Box::new(self.clone())
    }
}

impl Clone for Box<dyn ChannelModel> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// What the built-in models precompute per scenario.
#[derive(Debug, Clone)]
struct Prepared {
    channel: Channel,
    /// `h_Ri` of every device (eq. 6), and the device positions.
    cache: DeviceRisChannels,
}

/// Checks a request against the prepared scenario and the buffers' lengths
/// (`per_link` is `direct` of [`ChannelModel::fill`] or `bits` of
/// [`ChannelModel::best_case_bits`]; `cascaded` only for a fill), so the
/// built-ins never index out of range.
fn check_request(
    p: &Prepared,
    request: &LinkRequest<'_>,
    (name, per_link): (&'static str, usize),
    cascaded: Option<usize>,
) -> Result<(), EnvError> {
    let count = p.cache.len();
    if let Some(&index) = request.devices.iter().find(|&&i| i >= count) {
        return Err(EnvError::UnknownDevice {
            index,
            devices: count,
        });
    }
    let k = request.devices.len();
    let m = if request.ris { p.cache.elements() } else { 0 };
    if per_link != k {
        return Err(EnvError::Rl(RlError::BufferLength {
            name,
            expected: k,
            got: per_link,
        }));
    }
    match cascaded {
        Some(got) if got != k * m => Err(EnvError::Rl(RlError::BufferLength {
            name: "cascaded",
            expected: k * m,
            got,
        })),
        _ => Ok(()),
    }
}

/// A built-in model used before [`ChannelModel::prepare`].
fn unprepared() -> EnvError {
    EnvError::Seam {
        seam: "channel model",
        slot: 0,
        problem: "used before `prepare` was called with a scenario".into(),
    }
}

/// The paper's channel (eqs. 1-8): the direct link with the expected (eq. 3)
/// or sampled (eq. 2) LoS state as the scenario's
/// [`DirectGainModel`] says, and the LoS part `sqrt(K/(1+K))` of the RIS links
/// (eqs. 4-7). Direct coefficients are real.
#[derive(Debug, Clone)]
pub struct PaperChannel {
    prepared: Option<Prepared>,
    batch: ChannelBatch,
}

impl Default for PaperChannel {
    fn default() -> Self {
        PaperChannel {
            prepared: None,
            batch: ChannelBatch::new(0).expect("M = 0 is a valid element count"),
        }
    }
}

impl PaperChannel {
    /// A model to be prepared with a scenario.
    pub fn new() -> Self {
        Self::default()
    }

    fn prepared(&self) -> Result<&Prepared, EnvError> {
        self.prepared.as_ref().ok_or_else(unprepared)
    }

    /// The direct coefficients (eq. 2 or 3) of `request` into `direct` and,
    /// with the RIS, the cascaded rows with the LoS part only into `cascaded`.
    fn fill_los(
        &mut self,
        request: &LinkRequest<'_>,
        los: &mut ChaCha8Rng,
        direct: &mut [Complex64],
        cascaded: &mut [Complex64],
    ) -> Result<(), EnvError> {
        let p = self.prepared.as_ref().ok_or_else(unprepared)?;
        check_request(p, request, ("direct", direct.len()), Some(cascaded.len()))?;
        if request.ris {
            self.batch.fill(
                &p.cache,
                request.uav,
                request.devices,
                los,
                direct,
                cascaded,
            )?;
        } else {
            // Only the direct gains: the cascade would be thrown away. Same code
            // and the same draws (one per link, in order) as the batch.
            for (d, &i) in direct.iter_mut().zip(request.devices) {
                *d = Complex64::new(
                    p.channel
                        .direct_gain(request.uav, p.cache.devices()[i], los)?,
                    0.0,
                );
            }
        }
        Ok(())
    }
}

impl ChannelModel for PaperChannel {
    fn name(&self) -> &str {
        "paper"
    }

    fn prepare(&mut self, scenario: &Scenario) -> Result<(), EnvError> {
        let params = &scenario.config.channel;
        let channel = match self.prepared.take() {
            Some(p) if p.channel.params() == params => p.channel,
            _ => Channel::new(params.clone())?,
        };
        let m = scenario.config.ris.elements as usize;
        let devices = scenario.device_positions();
        let cache = DeviceRisChannels::new(&channel, scenario.ris_position(), &devices, m)?;
        if self.batch.elements() != m {
            self.batch = ChannelBatch::new(m)?;
        }
        self.prepared = Some(Prepared { channel, cache });
        Ok(())
    }

    fn fill(
        &mut self,
        request: &LinkRequest<'_>,
        draws: SlotDraws<'_>,
        direct: &mut [Complex64],
        cascaded: &mut [Complex64],
    ) -> Result<(), EnvError> {
        self.fill_los(request, draws.los, direct, cascaded)
    }

    fn best_case_bits(
        &self,
        request: &LinkRequest<'_>,
        case: RateCase,
        scratch: &mut RateScratch,
        bits: &mut [f64],
    ) -> Result<(), EnvError> {
        los_best_case_bits(self.prepared()?, request, case, 1.0, scratch, bits)
    }
}

/// Best-case bits with the LoS part of the RIS links, its cascaded amplitude
/// scaled by `ris_scale` (1 for the paper's model).
fn los_best_case_bits(
    p: &Prepared,
    request: &LinkRequest<'_>,
    case: RateCase,
    ris_scale: f64,
    scratch: &mut RateScratch,
    bits: &mut [f64],
) -> Result<(), EnvError> {
    check_request(p, request, ("bits", bits.len()), None)?;
    let k = request.devices.len();
    let m = p.cache.elements();
    let at = request.uav;
    let channel = &p.channel;
    scratch.direct.resize(k, Complex64::default());
    if request.ris && k > 0 {
        scratch.cascaded.resize(k * m, Complex64::default());
        // The batch's direct gains are replaced below: only the cascaded part
        // is used, and it is deterministic, so any RNG will do.
        let mut rng = <ChaCha8Rng as rand::SeedableRng>::seed_from_u64(0);
        let RateScratch {
            batch,
            direct,
            cascaded,
        } = scratch;
        if batch.elements() != m {
            *batch = ChannelBatch::new(m)?;
        }
        batch.fill(
            &p.cache,
            at,
            request.devices,
            &mut rng,
            &mut direct[..k],
            &mut cascaded[..k * m],
        )?;
    }
    let rows = |j: usize| -> &[Complex64] {
        if request.ris {
            &scratch.cascaded[j * m..(j + 1) * m]
        } else {
            &[]
        }
    };
    match case {
        RateCase::Planning => {
            // The expected direct gain (eq. 3, whatever LoS model the world
            // samples, so ranking never draws randomness) plus, with the RIS,
            // the cascaded amplitude with ideally aligned phases.
            for (j, &i) in request.devices.iter().enumerate() {
                let gain = channel.expected_direct_gain(at, p.cache.devices()[i])?;
                let amplitude = if request.ris {
                    ris_scaled_amplitude(gain, rows(j), ris_scale)
                } else {
                    gain
                };
                let snr = channel.snr_scale() * amplitude * amplitude;
                bits[j] = channel.bandwidth_slot_product() * snr.ln_1p() / std::f64::consts::LN_2;
            }
        }
        RateCase::Ceiling => {
            // The larger of the two direct states when they are sampled.
            let params = channel.params();
            for (j, &i) in request.devices.iter().enumerate() {
                let device = p.cache.devices()[i];
                let h = match params.direct_gain {
                    DirectGainModel::Expected => channel.expected_direct_gain(at, device)?,
                    DirectGainModel::Sampled => {
                        let g = channel.direct_geometry(at, device)?;
                        direct_gain_in_state(
                            g.distance_m,
                            LinkState::Los,
                            params.beta_1,
                            params.beta_2,
                        )?
                    }
                    other => {
                        return Err(EnvError::InvalidConfig {
                            field: "channel.direct_gain",
                            value: format!("{other:?}"),
                            expected: "expected or sampled (the direct-gain models whose ceiling this model knows)",
                        });
                    }
                };
                // `P (|h_d| + scale Σ|a_m|)² / σ²`: for scale 1 bit for bit
                // `Channel::aligned_snr`.
                let amplitude = ris_scaled_amplitude(h, rows(j), ris_scale);
                bits[j] = channel.bits_per_slot(channel.snr_scale() * (amplitude * amplitude))?;
            }
        }
    }
    Ok(())
}

/// `|h_d| + scale · Σ_m |a_m|`: for `scale` 1 bit for bit
/// [`aligned_amplitude`](ris_uav_channel::aligned_amplitude) (multiplying by 1 is exact).
fn ris_scaled_amplitude(direct: f64, row: &[Complex64], scale: f64) -> f64 {
    direct.abs() + scale * row.iter().map(|a| a.norm()).sum::<f64>()
}

/// The paper's channel with Rician fading on the RIS links (eqs. 4 and 6 in
/// full): each slot, every element of the UAV-RIS channel and of each
/// device's RIS-device channel gets its scattered part, `sqrt(ρ D^{-α}/(1+K))`
/// times a `CN(0, 1)` draw from the episode's fading stream, on top of the
/// LoS part [`PaperChannel`] uses; `K` is the scenario's `rician_k_db`. The
/// direct link is the paper's (with the same LoS draws).
///
/// Draws: per slot, `M` entries for `h_RU`, then `M` per sender in schedule
/// order, from the fading stream; so a device's fading in a slot depends on
/// who else sends (the stream is the episode's, not the device's).
///
/// Best-case rates: [`RateCase::Planning`] is the mean channel (the LoS part,
/// as [`PaperChannel`]); [`RateCase::Ceiling`] takes each element at its mean
/// power, `Σ_m |a_m| (1+K)/K`. Fading has no finite ceiling, so under this
/// model the upper bound (`ris_uav_plan::upper_bound`) bounds the mean-power channel,
/// not every draw.
#[derive(Debug, Clone, Default)]
pub struct RicianChannel {
    los: PaperChannel,
    /// `h_RU` of the slot (LoS plus scattered).
    h_ru: Vec<Complex64>,
    /// Scattered amplitude of each device's RIS-device link.
    device_scatter: Vec<f64>,
    /// `(1 + K) / K`.
    mean_power_scale: f64,
}

impl RicianChannel {
    /// A model to be prepared with a scenario.
    pub fn new() -> Self {
        Self::default()
    }
}

impl ChannelModel for RicianChannel {
    fn name(&self) -> &str {
        "rician"
    }

    fn prepare(&mut self, scenario: &Scenario) -> Result<(), EnvError> {
        self.los.prepare(scenario)?;
        let p = self.los.prepared()?;
        let ris = scenario.ris_position();
        self.device_scatter.clear();
        for &d in p.cache.devices() {
            let link = p.channel.ris_link(ris, d)?;
            self.device_scatter
                .push(p.channel.scattered_amplitude(&link));
        }
        let k = p.channel.params().rician_k();
        self.mean_power_scale = (1.0 + k) / k;
        self.h_ru
            .resize(scenario.config.ris.elements as usize, Complex64::default());
        Ok(())
    }

    fn fill(
        &mut self,
        request: &LinkRequest<'_>,
        draws: SlotDraws<'_>,
        direct: &mut [Complex64],
        cascaded: &mut [Complex64],
    ) -> Result<(), EnvError> {
        check_request(
            self.los.prepared()?,
            request,
            ("direct", direct.len()),
            Some(cascaded.len()),
        )?;
        // The direct link and its LoS draws exactly as the paper's model.
        let paper = LinkRequest {
            ris: false,
            ..*request
        };
        self.los.fill_los(&paper, draws.los, direct, &mut [])?;
        if !request.ris {
            return Ok(());
        }
        let p = self.los.prepared()?;
        let m = self.h_ru.len();
        let ris = p.cache.ris();
        let link = p.channel.ris_link(ris, request.uav)?;
        link.fill_channel(&mut self.h_ru)?;
        add_scattered(
            p.channel.scattered_amplitude(&link),
            draws.fading,
            &mut self.h_ru,
        );
        for (row, &i) in cascaded.chunks_exact_mut(m.max(1)).zip(request.devices) {
            let los = p.cache.h_ri(i).ok_or(EnvError::UnknownDevice {
                index: i,
                devices: p.cache.len(),
            })?;
            row.copy_from_slice(los);
            add_scattered(self.device_scatter[i], draws.fading, row);
            for (a, u) in row.iter_mut().zip(&self.h_ru) {
                *a *= u.conj();
            }
        }
        Ok(())
    }

    fn best_case_bits(
        &self,
        request: &LinkRequest<'_>,
        case: RateCase,
        scratch: &mut RateScratch,
        bits: &mut [f64],
    ) -> Result<(), EnvError> {
        let scale = match case {
            RateCase::Planning => 1.0,
            RateCase::Ceiling => self.mean_power_scale,
        };
        los_best_case_bits(self.los.prepared()?, request, case, scale, scratch, bits)
    }
}

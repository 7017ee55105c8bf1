//! [`upper_bound`]: a number of served devices that no policy can exceed on a
//! scenario.
//!
//! **The argument.** Let the UAV fly any trajectory `p_1..p_N` (each slot one of
//! the 5 moves or staying, inside the area: the moves span a lattice of spacing
//! `V` around the start) and schedule any `≤ C` devices per slot. Device `i`
//! receives in slot `n` at most `r_i(p_n)` bits: its single-device rate with
//! ideally aligned continuous phases, `B τ log2(1 + P (h_max + Σ_m |a_m|)² / σ²)`,
//! where `h_max` is the direct gain of eq. 3 (or the LoS gain of eq. 2 when LoS
//! states are sampled, the larger of the two states). Every phase method and
//! every co-scheduled set gives it no more (each device has its own channel;
//! only the phases are shared). Write `w_i(p) = min(1, r_i(p) / Z_i)`. Device
//! `i` is served only if the bits it gets in its window reach `Z_i`, so
//! `served_i <= min(1, Σ_{n scheduled} w_i(p_n))`, and for every `λ_i ∈ [0, 1]`,
//! `min(1, S) <= (1 − λ_i) + λ_i S`. Summing over devices,
//!
//! `served <= Σ_i (1 − λ_i) + Σ_n max_{|S| <= C} Σ_{i ∈ S, active at n} λ_i w_i(p_n)`,
//!
//! and the right side, maximised over all trajectories (a dynamic programme on
//! the lattice, slot by slot), is a bound `L(λ)` for every `λ`. The bound
//! minimises `L` over `λ` by projected subgradient steps and keeps the
//! smallest value seen. Devices that even a UAV devoted to them alone cannot
//! serve (the largest sum of `r_i` over any lattice path through their window
//! is below `Z_i`) are left out first. The reported bound is `⌊min L⌋`, since
//! served counts are integers.
//!
//! Rates are inflated by a relative `1e-9` and lattice cells within `1e-9` m of
//! the area count as inside, so float rounding of the environment's positions
//! can only loosen the bound.

use ris_uav_channel::Point3;
use serde::Serialize;

use ris_uav_env::{EnvError, RateCase, RateScratch, WorldView};

/// Projected subgradient steps on the multipliers `λ`.
const ITERATIONS: usize = 60;
/// Largest lattice the bound builds (cells × slots), about 0.5 GB of work.
const MAX_CELL_SLOTS: usize = 50_000_000;
/// Largest rate table (cells × devices, two `f64` each: 320 MB).
const MAX_CELL_DEVICES: usize = 20_000_000;

/// What [`upper_bound`] found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct UpperBound {
    /// No policy serves more devices than this on the scenario.
    pub served: u32,
    /// The smallest Lagrangian value `L(λ)` found (`served = ⌊dual⌋`).
    pub dual: f64,
    /// Devices that a UAV devoted to each of them alone could serve.
    pub servable_alone: u32,
}

/// Lattice coordinates `start + k V` inside `[0, size]`: the smallest `k` and
/// the count.
fn axis(start: f64, v: f64, size: f64) -> (i64, usize) {
    if v <= 0.0 {
        return (0, 1);
    }
    let eps = 1e-9;
    let lo = (-(start + eps) / v).ceil() as i64;
    let hi = ((size + eps - start) / v).floor() as i64;
    (lo, (hi - lo + 1).max(1) as usize)
}

/// An upper bound on the devices any policy serves in an episode of `env`'s
/// current scenario, channel model and phase method (the module docs give
/// the argument; the rates are the channel model's
/// [`RateCase::Ceiling`]). For a fleet of UAVs the relaxation decouples
/// across the UAVs once the multipliers are set: each UAV's best path on
/// the lattice of its own start adds to the dual. Takes a few tens of milliseconds on the paper preset.
///
/// Errors if the move lattice times the horizon exceeds 5·10⁷ cell-slots (a
/// very small move distance in a large area), or the lattice times the devices
/// 2·10⁷ entries.
///
/// ```
/// use ris_uav_env::{EnvConfig, RisUavEnv, run_episode};
/// use ris_uav_plan::{GreedyDeadline, upper_bound};
/// use ris_uav_rl::Environment;
/// use ris_uav_scenario::ScenarioConfig;
///
/// let mut config = ScenarioConfig::preset("paper")?;
/// config.devices.count = 10;
/// config.ris.elements = 16;
/// let mut env = RisUavEnv::new(config, EnvConfig::default())?;
/// let mut greedy = GreedyDeadline::new();
/// let served = run_episode(&mut env, &mut greedy, 5)?.served;
/// let bound = upper_bound(&env)?; // the scenario of the last reset
/// assert!(bound.served >= served);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn upper_bound<W: WorldView + ?Sized>(env: &W) -> Result<UpperBound, EnvError> {
    let mut relaxation = Relaxation::new(env)?;
    Ok(relaxation.solve(ITERATIONS))
}

/// One UAV's move lattice: the cells `start + (a, b) V` inside the area, and
/// each device's best-case bits and slot share in each cell.
#[derive(Debug, Clone)]
struct Lattice {
    nx: usize,
    ny: usize,
    /// Lattice index of the start cell and the coordinates of cell 0.
    start: usize,
    x0: i64,
    y0: i64,
    origin: Point3,
    v: f64,
    cells: usize,
    /// `w[i * cells + c] = min(1, r_i(cell c) / Z_i)`.
    w: Vec<f64>,
    /// `bits[i * cells + c] = r_i(cell c)`, bits per slot.
    bits: Vec<f64>,
}

impl Lattice {
    /// The lattice of a UAV starting at `start`, with its rate table.
    fn new<W: WorldView + ?Sized>(env: &W, start: Point3) -> Result<Self, EnvError> {
        let scenario = env.scenario();
        let sc = &scenario.config;
        let horizon = sc.time.horizon_slots as usize;
        let v = env.move_distance_m();
        let (x0, nx) = axis(start.x, v, sc.area.size_x_m);
        let (y0, ny) = axis(start.y, v, sc.area.size_y_m);
        let cells = nx.saturating_mul(ny);
        if cells.saturating_mul(horizon.max(1)) > MAX_CELL_SLOTS {
            return Err(EnvError::InvalidConfig {
                field: "uav.speed_m_s",
                value: sc.uav.speed_m_s.to_string(),
                expected: "a move distance whose lattice over the area times the horizon \
                           has at most 5e7 cell-slots for the upper bound",
            });
        }
        let count = scenario.devices.len();
        if cells
            .saturating_mul(count)
            .saturating_mul(env.uav_count().max(1))
            > MAX_CELL_DEVICES
        {
            return Err(EnvError::InvalidConfig {
                field: "devices.count",
                value: count.to_string(),
                expected: "a device count whose rate table over the move lattice (of every \
                           UAV) has at most 2e7 entries for the upper bound",
            });
        }
        let mut lattice = Lattice {
            nx,
            ny,
            start: (-y0) as usize * nx + (-x0) as usize,
            x0,
            y0,
            origin: start,
            v,
            cells,
            w: vec![0.0; count * cells],
            bits: vec![0.0; count * cells],
        };
        lattice.fill_shares(env)?;
        Ok(lattice)
    }

    fn cell_position(&self, c: usize) -> Point3 {
        Point3::new(
            self.origin.x + (self.x0 + (c % self.nx) as i64) as f64 * self.v,
            self.origin.y + (self.y0 + (c / self.nx) as i64) as f64 * self.v,
            self.origin.z,
        )
    }

    /// The lattice cell nearest to `p` (clamped to the lattice).
    fn cell_of(&self, p: Point3) -> usize {
        let v = self.v.max(f64::MIN_POSITIVE);
        let a = (((p.x - self.origin.x) / v).round() as i64 - self.x0).clamp(0, self.nx as i64 - 1);
        let b = (((p.y - self.origin.y) / v).round() as i64 - self.y0).clamp(0, self.ny as i64 - 1);
        b as usize * self.nx + a as usize
    }

    /// Calls `f` with the cells one move (or none) away from `c`.
    fn neighbours(&self, c: usize, mut f: impl FnMut(usize)) {
        let (x, y) = (c % self.nx, c / self.nx);
        f(c);
        if x > 0 {
            f(c - 1);
        }
        if x + 1 < self.nx {
            f(c + 1);
        }
        if y > 0 {
            f(c - self.nx);
        }
        if y + 1 < self.ny {
            f(c + self.nx);
        }
    }

    fn fill_shares<W: WorldView + ?Sized>(&mut self, env: &W) -> Result<(), EnvError> {
        let devices = &env.scenario().devices;
        let count = devices.len();
        let cells = self.cells;
        let all: Vec<usize> = (0..count).collect();
        let mut bits = vec![0.0; count];
        let mut scratch = RateScratch::default();
        for c in 0..cells {
            let at = self.cell_position(c);
            env.best_case_bits(at, &all, RateCase::Ceiling, &mut scratch, &mut bits)?;
            for (i, (d, &b)) in devices.iter().zip(&bits).enumerate() {
                self.bits[i * cells + c] = b;
                self.w[i * cells + c] = (b * (1.0 + 1e-9) / d.data_bits).min(1.0);
            }
        }
        Ok(())
    }

    /// The largest share of device `i` that a path of this lattice collects
    /// in `slots` (`-inf` if no path reaches the window).
    fn best_share(
        &self,
        i: usize,
        slots: std::ops::Range<usize>,
        value: &mut [f64],
        next: &mut [f64],
    ) -> f64 {
        let cells = self.cells;
        let (sx, sy) = (self.start % self.nx, self.start / self.nx);
        let (mut value, mut next) = (value, next);
        for (c, val) in value.iter_mut().enumerate() {
            let moves = (c % self.nx).abs_diff(sx) + (c / self.nx).abs_diff(sy);
            *val = if moves <= slots.start {
                0.0
            } else {
                f64::NEG_INFINITY
            };
        }
        for _ in slots {
            for (c, out) in next.iter_mut().enumerate() {
                let mut best = f64::NEG_INFINITY;
                self.neighbours(c, |p| best = best.max(value[p]));
                *out = best + self.w[i * cells + c];
            }
            std::mem::swap(&mut value, &mut next);
        }
        value.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The relaxed problem behind [`upper_bound`]: each UAV's lattice and slot
/// shares `w_i(c)`, which devices are servable, and the multipliers `λ`.
///
/// For a fleet the argument of the module docs holds UAV by UAV: device `i`
/// gets at most `Σ_u Σ_{n: i scheduled by u} w_i(p^u_n)` of its data (a
/// device uploading to at most one UAV a slot, and the separation, only
/// lower what the fleet can do), so `L(λ) = Σ_i (1 − λ_i) + Σ_u L_u(λ)`,
/// where `L_u` is UAV `u`'s best path value on its own lattice: once the
/// multipliers are set the UAVs decouple. A device is servable if the best
/// paths of all UAVs together collect its data.
#[derive(Debug, Clone)]
pub(crate) struct Relaxation {
    /// One lattice per UAV, from its start.
    lattices: Vec<Lattice>,
    horizon: usize,
    c_max: usize,
    count: usize,
    servable: Vec<bool>,
    /// Servable devices awake in each slot (0-based: slot `n + 1`).
    active: Vec<Vec<usize>>,
    /// The multipliers of the smallest dual value found.
    lambda: Vec<f64>,
}

impl Relaxation {
    /// Builds the lattices of the world's UAVs, the slot shares and the
    /// servable test.
    pub(crate) fn new<W: WorldView + ?Sized>(env: &W) -> Result<Self, EnvError> {
        Self::from_starts(env, env.scenario().uav_starts())
    }

    /// The relaxation of UAVs starting at `starts` (at least one) in `env`'s
    /// world: for the fleet planner, one UAV alone at a time.
    pub(crate) fn from_starts<W: WorldView + ?Sized>(
        env: &W,
        starts: Vec<Point3>,
    ) -> Result<Self, EnvError> {
        let scenario = env.scenario();
        let sc = &scenario.config;
        let horizon = sc.time.horizon_slots as usize;
        let count = scenario.devices.len();
        let lattices = starts
            .into_iter()
            .map(|start| Lattice::new(env, start))
            .collect::<Result<Vec<_>, _>>()?;
        let mut r = Relaxation {
            lattices,
            horizon,
            c_max: sc.radio.channels as usize,
            count,
            servable: vec![false; count],
            active: Vec::new(),
            lambda: vec![0.0; count],
        };
        r.find_servable(env);
        r.active = (0..horizon)
            .map(|n| {
                (0..count)
                    .filter(|&i| r.servable[i] && window(env, i, horizon).contains(&n))
                    .collect()
            })
            .collect();
        Ok(r)
    }

    /// The first UAV's lattice (the single-UAV planner's).
    fn first(&self) -> &Lattice {
        &self.lattices[0]
    }

    /// The first UAV's lattice cell nearest to `p` (clamped to the lattice).
    pub(crate) fn cell_of(&self, p: Point3) -> usize {
        self.first().cell_of(p)
    }

    /// A device is servable if the best lattice paths of all UAVs through its
    /// window together collect a share of at least 1.
    fn find_servable<W: WorldView + ?Sized>(&mut self, env: &W) {
        let cells = self.lattices.iter().map(|l| l.cells).max().unwrap_or(0);
        let mut value = vec![f64::NEG_INFINITY; cells];
        let mut next = vec![f64::NEG_INFINITY; cells];
        for i in 0..self.count {
            let slots = window(env, i, self.horizon);
            if slots.is_empty() {
                continue;
            }
            let mut share = 0.0;
            for l in &self.lattices {
                share += l.best_share(
                    i,
                    slots.clone(),
                    &mut value[..l.cells],
                    &mut next[..l.cells],
                );
            }
            self.servable[i] = share >= 1.0;
        }
    }

    /// Minimises the dual `L(λ)` by `iterations` projected subgradient steps,
    /// keeping the multipliers of the smallest value.
    pub(crate) fn solve(&mut self, iterations: usize) -> UpperBound {
        let servable_alone = self.servable.iter().filter(|&&s| s).count() as u32;
        let mut lambda: Vec<f64> = self
            .servable
            .iter()
            .map(|&s| if s { 0.5 } else { 0.0 })
            .collect();
        // λ = 0 gives the servable count itself.
        let mut best_dual = f64::from(servable_alone);
        self.lambda = vec![0.0; self.count];
        let cells = self.lattices.iter().map(|l| l.cells).max().unwrap_or(0);
        let mut value = vec![f64::NEG_INFINITY; cells];
        let mut next = vec![f64::NEG_INFINITY; cells];
        let mut back = vec![0u32; self.horizon * cells];
        let mut top = Vec::with_capacity(self.c_max + 1);
        let mut grad = vec![0.0; self.count];
        for k in 0..iterations {
            for (g, &s) in grad.iter_mut().zip(&self.servable) {
                *g = if s { -1.0 } else { 0.0 };
            }
            let mut paths = 0.0;
            for l in &self.lattices {
                paths += self
                    .best_path(
                        l, &lambda, &mut value, &mut next, &mut back, &mut top, &mut grad,
                    )
                    .max(0.0);
            }
            let dual = (0..self.count)
                .filter(|&i| self.servable[i])
                .map(|i| 1.0 - lambda[i])
                .sum::<f64>()
                + paths;
            if dual < best_dual {
                best_dual = dual;
                self.lambda.copy_from_slice(&lambda);
            }
            let step = 0.5 / ((k + 1) as f64).sqrt();
            for ((l, g), &s) in lambda.iter_mut().zip(&grad).zip(&self.servable) {
                if s {
                    *l = (*l - step * g).clamp(0.0, 1.0);
                }
            }
        }
        UpperBound {
            served: (best_dual + 1e-9).floor() as u32,
            dual: best_dual,
            servable_alone,
        }
    }

    /// The best path value `L_u(λ)` of lattice `l` (a dynamic programme slot
    /// by slot from its start), adding its slot shares along the maximising
    /// path to the subgradient `grad` (`-1 + Σ_n [i in top set] w_i`).
    #[allow(clippy::too_many_arguments)]
    fn best_path(
        &self,
        l: &Lattice,
        lambda: &[f64],
        value: &mut [f64],
        next: &mut [f64],
        back: &mut [u32],
        top: &mut Vec<(f64, usize)>,
        grad: &mut [f64],
    ) -> f64 {
        let cells = l.cells;
        let (mut value, mut next) = (&mut value[..cells], &mut next[..cells]);
        // Forward: value[c] = best sum of slot rewards ending in cell c.
        value.fill(f64::NEG_INFINITY);
        value[l.start] = 0.0;
        for n in 0..self.horizon {
            for (c, out) in next.iter_mut().enumerate() {
                let mut best = (f64::NEG_INFINITY, c);
                l.neighbours(c, |p| {
                    if value[p] > best.0 {
                        best = (value[p], p);
                    }
                });
                back[n * cells + c] = best.1 as u32;
                *out = best.0 + self.top_sum(l, n, lambda, c, top);
            }
            std::mem::swap(&mut value, &mut next);
        }
        let (end, paths) =
            value.iter().enumerate().fold(
                (0, f64::NEG_INFINITY),
                |b, (c, &x)| if x > b.1 { (c, x) } else { b },
            );
        let mut c = end;
        for n in (0..self.horizon).rev() {
            self.top_sum(l, n, lambda, c, top);
            for &(_, i) in top.iter() {
                grad[i] += l.w[i * cells + c];
            }
            c = back[n * cells + c] as usize;
        }
        paths
    }

    /// The relaxed value still to come from each cell of the first UAV's
    /// lattice after each slot, with the best multipliers: `to_go[n * cells +
    /// c]` is the largest sum of slot rewards over slots `n + 1..=N` of a
    /// trajectory at cell `c` after slot `n`.
    pub(crate) fn value_to_go(&self) -> Vec<f64> {
        self.value_to_go_of_uav(0)
    }

    /// [`value_to_go`](Self::value_to_go) on UAV `u`'s lattice.
    pub(crate) fn value_to_go_of_uav(&self, u: usize) -> Vec<f64> {
        let l = &self.lattices[u];
        let cells = l.cells;
        let mut to_go = vec![0.0; (self.horizon + 1) * cells];
        let mut top = Vec::with_capacity(self.c_max + 1);
        // Slot n + 1's reward plus what follows, per landing cell.
        let mut landing = vec![0.0; cells];
        for n in (0..self.horizon).rev() {
            for (p, x) in landing.iter_mut().enumerate() {
                *x = self.top_sum(l, n, &self.lambda, p, &mut top) + to_go[(n + 1) * cells + p];
            }
            for c in 0..cells {
                let mut best = f64::NEG_INFINITY;
                l.neighbours(c, |p| best = best.max(landing[p]));
                to_go[n * cells + c] = best;
            }
        }
        to_go
    }

    /// The best-case bits per slot `r_i` of device `i` with the first UAV in
    /// cell `c`.
    pub(crate) fn bits(&self, i: usize, c: usize) -> f64 {
        let l = self.first();
        l.bits[i * l.cells + c]
    }

    /// Number of cells of the first UAV's lattice.
    pub(crate) fn cells(&self) -> usize {
        self.first().cells
    }

    /// The largest sum of at most `C` values `λ_i w_i(c)` over the devices awake
    /// in slot `n + 1`, on lattice `l`; the chosen `(value, device)` pairs are
    /// left in `top`.
    fn top_sum(
        &self,
        l: &Lattice,
        n: usize,
        lambda: &[f64],
        c: usize,
        top: &mut Vec<(f64, usize)>,
    ) -> f64 {
        top.clear();
        for &i in &self.active[n] {
            let x = lambda[i] * l.w[i * l.cells + c];
            if x <= 0.0 {
                continue;
            }
            if top.len() < self.c_max {
                top.push((x, i));
            } else if let Some(min) = top
                .iter_mut()
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .filter(|m| m.0 < x)
            {
                *min = (x, i);
            }
        }
        top.iter().map(|t| t.0).sum()
    }
}

/// Slots (0-based: index `n - 1`) in which device `i` is awake, within the horizon.
fn window<W: WorldView + ?Sized>(env: &W, i: usize, horizon: usize) -> std::ops::Range<usize> {
    let d = &env.scenario().devices[i];
    (d.window_start as usize).min(horizon)..(d.deadline as usize).min(horizon)
}

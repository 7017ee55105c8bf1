//! The policy's action distributions in scalar form, written once: the
//! log-probability, the entropy and their gradients with respect to the logits
//! of one observation, for the masked categorical and the Plackett-Luce schedule
//! of an [`ActionHead`](crate::ActionHead).
//!
//! Sampling ([`ActionHead::sample`](crate::ActionHead::sample) and
//! [`ActionHead::log_prob`](crate::ActionHead::log_prob)) and the
//! hand-differentiated loss score actions through [`ActionScore`]; the tensor
//! form, [`ActionHead::evaluate`](crate::ActionHead::evaluate), is autograd's
//! reference, and the tests check the two agree.
//!
//! Arithmetic is `f64` on the network's `f32` logits. A categorical over the
//! allowed options is `p_j = exp(l_j - s) / sum_allowed exp(l - s)` with `s` the
//! largest allowed logit. The schedule's draws are categoricals over the items
//! still allowed, all from the same scores, so their exponentials are computed
//! once, shifted by the largest score the first draw allows; a later draw whose
//! items all lie so far below it that their exponentials underflow gets its own
//! shift.
//!
//! Gradients, with `p` the probabilities and `a` the option taken:
//! `d log p_a / d l_j = [j = a] - p_j`; the entropy `H = -sum p ln p`:
//! `dH / d l_j = -p_j (ln p_j + H)`; for the schedule, the sums of those over its
//! draws.

/// One categorical draw of the schedule, as scored.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Draw {
    /// The item drawn.
    item: usize,
    /// The shift of the exponentials.
    shift: f64,
    /// `sum exp(score - shift)` over the items the draw allows.
    total: f64,
    /// `ln total`.
    ln_total: f64,
    /// `sum p ln p` (minus the draw's entropy).
    neg_entropy: f64,
}

/// An action scored under the logits of one observation: its log-probability,
/// entropy and what their gradients need (and the buffers, reused from one
/// action to the next).
#[derive(Debug, Clone, Default)]
pub(crate) struct ActionScore {
    /// The choice taken.
    choice: usize,
    /// Log-probabilities of the choice's options (`-inf` where forbidden).
    lp: Vec<f64>,
    /// Their probabilities (0 where forbidden).
    p: Vec<f64>,
    /// `sum p ln p` of the choice.
    choice_neg_entropy: f64,
    /// Options of the choice that are forbidden.
    options_forbidden: Vec<bool>,
    /// Items the schedule's first draw forbids.
    base: Vec<bool>,
    /// The schedule's draws, in order.
    draws: Vec<Draw>,
    /// `exp(score - exps_shift)` of every item.
    exps: Vec<f64>,
    exps_shift: f64,
    /// Items forbidden at the draw at hand.
    taken: Vec<bool>,
}

/// The largest of `values[j]` over the `j` that `forbidden` allows (`-inf` if none).
fn allowed_max(values: &[f64], forbidden: &[bool]) -> f64 {
    values
        .iter()
        .zip(forbidden)
        .filter(|(_, f)| !**f)
        .map(|(v, _)| *v)
        .fold(f64::NEG_INFINITY, f64::max)
}

impl ActionScore {
    /// Scores option `choice` of a categorical over `logits`, where `forbidden(j)`
    /// rules option `j` out; returns its log-probability (`-inf` if forbidden,
    /// and for every option when all are).
    pub fn score_choice<L: Copy + Into<f64>>(
        &mut self,
        logits: &[L],
        forbidden: impl Fn(usize) -> bool,
        choice: usize,
    ) -> f64 {
        let n = logits.len();
        self.choice = choice;
        self.draws.clear();
        self.lp.clear();
        self.lp.extend(logits.iter().map(|&l| l.into()));
        self.options_forbidden.clear();
        self.options_forbidden.extend((0..n).map(&forbidden));
        let shift = allowed_max(&self.lp, &self.options_forbidden);
        self.p.clear();
        self.p.resize(n, 0.0);
        self.choice_neg_entropy = 0.0;
        if shift == f64::NEG_INFINITY {
            self.lp.fill(f64::NEG_INFINITY);
            return f64::NEG_INFINITY;
        }
        let mut total = 0.0;
        for ((p, &l), &f) in self.p.iter_mut().zip(&self.lp).zip(&self.options_forbidden) {
            if !f {
                *p = (l - shift).exp();
                total += *p;
            }
        }
        let ln_total = total.ln();
        let options = self.p.iter_mut().zip(&mut self.lp);
        for ((p, lp), &f) in options.zip(&self.options_forbidden) {
            if f {
                *lp = f64::NEG_INFINITY;
            } else {
                *p /= total;
                *lp = *lp - shift - ln_total;
                self.choice_neg_entropy += *p * *lp;
            }
        }
        self.choice_log_prob(choice)
    }

    /// Scores the ordered draws `items` of the schedule's Plackett-Luce
    /// distribution over `scores`: the first draw allows the items `forbidden`
    /// does not rule out, each later one also excludes the items drawn before.
    /// Returns `logp` (the choice's log-probability) plus the draws'; call after
    /// [`score_choice`](Self::score_choice). The items must be allowed and
    /// distinct (the callers check).
    pub fn score_schedule<L: Copy + Into<f64>>(
        &mut self,
        scores: &[L],
        forbidden: impl Fn(usize) -> bool,
        items: &[usize],
        mut logp: f64,
    ) -> f64 {
        let n = scores.len();
        self.base.clear();
        self.base.extend((0..n).map(&forbidden));
        self.taken.clone_from(&self.base);
        self.exps.resize(n, 0.0);
        self.exps_shift = f64::NAN;
        self.draws.clear();
        for &item in items {
            let mut shift = if self.draws.is_empty() {
                self.allowed_score_max(scores)
            } else {
                self.exps_shift
            };
            if shift != self.exps_shift {
                self.fill_exps(scores, shift);
            }
            let mut total = self.allowed_sum();
            if total.is_nan() || total <= 1e-300 {
                // The shared shift underflowed this draw's items: use its own.
                shift = self.allowed_score_max(scores);
                self.fill_exps(scores, shift);
                total = self.allowed_sum();
            }
            let ln_total = total.ln();
            let mut neg_entropy = 0.0;
            for (j, &e) in self.exps.iter().enumerate() {
                if !self.taken[j] {
                    neg_entropy += e / total * (scores[j].into() - shift - ln_total);
                }
            }
            logp += scores[item].into() - shift - ln_total;
            self.draws.push(Draw {
                item,
                shift,
                total,
                ln_total,
                neg_entropy,
            });
            self.taken[item] = true;
        }
        logp
    }

    /// The entropy of the scored action's distribution: exact for the choice,
    /// the sum of the draws' conditional entropies for the schedule.
    pub fn entropy(&self) -> f64 {
        let draws = self.draws.iter().map(|d| d.neg_entropy);
        -draws.fold(self.choice_neg_entropy, |sum, ne| sum + ne)
    }

    /// The log-probability of option `j` of the choice.
    pub fn choice_log_prob(&self, j: usize) -> f64 {
        self.lp.get(j).copied().unwrap_or(f64::NEG_INFINITY)
    }

    /// The probability of option `j` of the choice.
    pub fn choice_prob(&self, j: usize) -> f64 {
        self.p.get(j).copied().unwrap_or(0.0)
    }

    /// Writes `w_logp d log p / d l + w_entropy dH / d l` of the choice's part
    /// into `d` (one entry per option).
    pub fn choice_gradient(&self, w_logp: f64, w_entropy: f64, d: &mut [f64]) {
        let ne = self.choice_neg_entropy;
        for (j, (d, (&lp, &p))) in d.iter_mut().zip(self.lp.iter().zip(&self.p)).enumerate() {
            *d = -w_logp * (p - f64::from(u8::from(j == self.choice)));
            if w_entropy != 0.0 && p > 0.0 {
                *d += -w_entropy * p * (lp - ne);
            }
        }
    }

    /// Adds `scale d(-log p_t) / d l = scale (p - [j = t])` of option `t` to `d`.
    pub fn add_cross_entropy_gradient(&self, t: usize, scale: f64, d: &mut [f64]) {
        for (j, (d, &p)) in d.iter_mut().zip(&self.p).enumerate() {
            *d += scale * (p - f64::from(u8::from(j == t)));
        }
    }

    /// Writes `w_logp d log p / d s + w_entropy dH / d s` of the schedule's
    /// part into `d` (one entry per item), for the `scores` it was scored with.
    pub fn schedule_gradient<L: Copy + Into<f64>>(
        &mut self,
        scores: &[L],
        w_logp: f64,
        w_entropy: f64,
        d: &mut [f64],
    ) {
        d.fill(0.0);
        self.taken.clone_from(&self.base);
        for k in 0..self.draws.len() {
            let draw = self.draws[k];
            if draw.shift != self.exps_shift {
                self.fill_exps(scores, draw.shift);
            }
            for (j, d) in d.iter_mut().enumerate() {
                if !self.taken[j] {
                    *d -= w_logp * (self.exps[j] / draw.total);
                }
            }
            d[draw.item] += w_logp;
            if w_entropy != 0.0 {
                for (j, d) in d.iter_mut().enumerate() {
                    if !self.taken[j] {
                        let p = self.exps[j] / draw.total;
                        let lp = scores[j].into() - draw.shift - draw.ln_total;
                        *d += -w_entropy * p * (lp - draw.neg_entropy);
                    }
                }
            }
            self.taken[draw.item] = true;
        }
    }

    /// `exps[j] = exp(scores[j] - shift)`, remembered as computed for `shift`.
    fn fill_exps<L: Copy + Into<f64>>(&mut self, scores: &[L], shift: f64) {
        for (e, &s) in self.exps.iter_mut().zip(scores) {
            *e = (s.into() - shift).exp();
        }
        self.exps_shift = shift;
    }

    /// The largest score the draw at hand allows.
    fn allowed_score_max<L: Copy + Into<f64>>(&self, scores: &[L]) -> f64 {
        scores
            .iter()
            .zip(&self.taken)
            .filter(|(_, f)| !**f)
            .map(|(s, _)| (*s).into())
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// `sum exps` over the items the draw at hand allows.
    fn allowed_sum(&self) -> f64 {
        self.exps
            .iter()
            .zip(&self.taken)
            .filter(|(_, f)| !**f)
            .map(|(e, _)| *e)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `w_logp log p + w_entropy H` of choice 1 and draws [3, 0] (of 5 items,
    /// item 2 forbidden) under `logits` (3 choices, then the scores), with
    /// choice 0 forbidden.
    fn objective(logits: &[f64], w_logp: f64, w_entropy: f64) -> f64 {
        let mut s = ActionScore::default();
        let lp = s.score_choice(&logits[..3], |j| j == 0, 1);
        let lp = s.score_schedule(&logits[3..], |j| j == 2, &[3, 0], lp);
        w_logp * lp + w_entropy * s.entropy()
    }

    /// The gradients equal central finite differences of the log-probability
    /// and the entropy, and the log-probability and entropy are the ones worked
    /// out by hand for uniform logits.
    #[test]
    fn gradients_are_finite_differences_and_values_are_exact() {
        let logits = [0.3, -0.7, 1.1, 0.4, -1.2, 2.0, 0.9, -0.1];
        for (w_logp, w_entropy) in [(1.0, 0.0), (0.0, 1.0), (-0.6, 0.25)] {
            let mut s = ActionScore::default();
            let lp = s.score_choice(&logits[..3], |j| j == 0, 1);
            s.score_schedule(&logits[3..], |j| j == 2, &[3, 0], lp);
            let mut d = [0.0; 8];
            s.choice_gradient(w_logp, w_entropy, &mut d[..3]);
            s.schedule_gradient(&logits[3..], w_logp, w_entropy, &mut d[3..]);
            for j in 0..8 {
                let h = 1e-6;
                let (mut up, mut down) = (logits, logits);
                up[j] += h;
                down[j] -= h;
                let fd = (objective(&up, w_logp, w_entropy) - objective(&down, w_logp, w_entropy))
                    / (2.0 * h);
                assert!(
                    (d[j] - fd).abs() < 1e-7,
                    "logit {j} ({w_logp}, {w_entropy}): {} vs {fd}",
                    d[j]
                );
            }
        }
        // Uniform logits: choice 1 of the 2 allowed, then item 3 of the 4
        // allowed, then item 0 of the 3 left.
        let mut s = ActionScore::default();
        let lp = s.score_choice(&[0.5f32; 3], |j| j == 0, 1);
        let lp = s.score_schedule(&[0.5f32; 5], |j| j == 2, &[3, 0], lp);
        let want = -(2.0f64 * 4.0 * 3.0).ln();
        assert!((lp - want).abs() < 1e-12, "{lp} vs {want}");
        assert!((s.entropy() + want).abs() < 1e-12, "{}", s.entropy());
        assert_eq!(s.choice_prob(0), 0.0);
        assert_eq!(s.choice_log_prob(0), f64::NEG_INFINITY);
        // The cross-entropy gradient of option 2: p - [j = 2].
        let mut d = [0.0; 3];
        s.add_cross_entropy_gradient(2, 2.0, &mut d);
        assert_eq!(d, [0.0, 1.0, -1.0]);
    }

    /// A categorical that forbids every option gives `-inf` and no probability.
    #[test]
    fn fully_forbidden_choice_is_impossible() {
        let mut s = ActionScore::default();
        assert_eq!(
            s.score_choice(&[1.0f32, 2.0], |_| true, 0),
            f64::NEG_INFINITY
        );
        assert_eq!(s.choice_prob(1), 0.0);
        assert_eq!(s.entropy(), 0.0);
    }
}

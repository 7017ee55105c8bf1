//! The action distributions: probabilities of all outcomes sum to 1 (by
//! enumeration), masked options have probability 0, the libtorch scorer agrees
//! with the Rust reference, sampling follows the probabilities, and the schedule
//! entropy estimator is unbiased.

use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use ris_uav_ppo::{ActionBatch, ActionHead, Sample};
use ris_uav_rl::ActionSpace;
use tch::{Kind, Tensor};

fn subset_head(choices: usize, items: usize, max_chosen: usize) -> ActionHead {
    ActionHead::new(ActionSpace::ChoiceAndSubset {
        choices,
        items,
        max_chosen,
    })
    .unwrap()
}

/// All ordered draws of `k` distinct allowed items.
fn ordered_draws(mask: &[bool], k: usize) -> Vec<Vec<usize>> {
    if k == 0 {
        return vec![vec![]];
    }
    let mut out = Vec::new();
    for first in (0..mask.len()).filter(|&i| mask[i]) {
        let mut rest = mask.to_vec();
        rest[first] = false;
        for mut tail in ordered_draws(&rest, k - 1) {
            tail.insert(0, first);
            out.push(tail);
        }
    }
    out
}

/// Scores `actions` (all with the same mask) with the libtorch evaluator.
fn evaluate(
    head: &ActionHead,
    logits: &[f32],
    mask: &[bool],
    actions: &[Sample],
) -> (Vec<f64>, Vec<f64>) {
    let (b, k, items) = (actions.len(), head.max_drawn(), head.mask_len());
    let mut subset = vec![0i64; b * k];
    let mut drawn = vec![0f32; b * k];
    let mut forbidden = vec![false; b * k * items];
    let mut choice_forbidden = Vec::new();
    for (r, a) in actions.iter().enumerate() {
        head.write_subset_row(
            mask,
            a,
            &mut subset[r * k..(r + 1) * k],
            &mut drawn[r * k..(r + 1) * k],
            &mut forbidden[r * k * items..(r + 1) * k * items],
        );
        choice_forbidden.extend(mask.iter().map(|m| !m));
    }
    let (b, k, i, w) = (b as i64, k as i64, items as i64, logits.len() as i64);
    let batch = match head {
        ActionHead::Categorical { .. } => ActionBatch {
            choice: Tensor::from_slice(
                &actions.iter().map(|a| a.choice as i64).collect::<Vec<_>>(),
            ),
            choice_forbidden: Some(Tensor::from_slice(&choice_forbidden).view([b, i])),
            subset: None,
            drawn: None,
            subset_forbidden: None,
        },
        ActionHead::ChoiceAndSubset { .. } => ActionBatch {
            choice: Tensor::from_slice(
                &actions.iter().map(|a| a.choice as i64).collect::<Vec<_>>(),
            ),
            choice_forbidden: None,
            subset: Some(Tensor::from_slice(&subset).view([b, k])),
            drawn: Some(Tensor::from_slice(&drawn).view([b, k])),
            subset_forbidden: Some(Tensor::from_slice(&forbidden).view([b, k, i])),
        },
    };
    let l = Tensor::from_slice(logits)
        .view([1, w])
        .expand([b, w], false)
        .contiguous();
    let (lp, ent) = head.evaluate(&l, &batch);
    let v = |t: Tensor| Vec::<f64>::try_from(t.to_kind(Kind::Double)).unwrap();
    (v(lp), v(ent))
}

/// Every (move, ordered schedule) outcome of a small head, with its probability
/// from both implementations: the probabilities sum to 1.
#[test]
fn plackett_luce_probabilities_sum_to_one() {
    let head = subset_head(3, 5, 3);
    let logits = [0.3f32, -1.0, 0.5, 1.2, -0.4, 0.0, 2.0, -2.5];
    for mask in [
        [true; 5],
        [true, false, true, true, false],
        [false, false, true, false, false],
        [false; 5],
    ] {
        let allowed = mask.iter().filter(|&&m| m).count();
        let k = allowed.min(3);
        let mut actions = Vec::new();
        for choice in 0..3 {
            for s in ordered_draws(&mask, k) {
                actions.push(Sample::new(choice, s));
            }
        }
        let rust: f64 = actions
            .iter()
            .map(|a| head.log_prob(&logits, &mask, a).unwrap().exp())
            .sum();
        let (lp, _) = evaluate(&head, &logits, &mask, &actions);
        let torch: f64 = lp.iter().map(|l| l.exp()).sum();
        assert!((rust - 1.0).abs() < 1e-12, "mask {mask:?}: Rust sum {rust}");
        assert!(
            (torch - 1.0).abs() < 1e-5,
            "mask {mask:?}: libtorch sum {torch}"
        );
    }
}

/// A schedule containing a masked item has probability exactly 0, and the
/// masked categorical gives masked choices probability exactly 0.
#[test]
fn masked_options_have_probability_zero() {
    let head = subset_head(2, 4, 2);
    let logits = [0.0f32, 0.0, 5.0, 0.1, 3.0, -1.0];
    let mask = [true, true, false, true];
    let bad = [Sample::new(0, vec![2, 0]), Sample::new(1, vec![0, 2])];
    for a in &bad {
        assert_eq!(head.log_prob(&logits, &mask, a).unwrap(), f64::NEG_INFINITY);
    }
    let (lp, _) = evaluate(&head, &logits, &mask, &bad);
    for l in lp {
        assert_eq!(l.exp(), 0.0, "log-prob {l}");
    }
    let cat = ActionHead::new(ActionSpace::Discrete { n: 3 }).unwrap();
    let (lp, _) = evaluate(
        &cat,
        &[9.0, 0.0, 1.0],
        &[false, true, true],
        &[Sample::new(0, vec![])],
    );
    assert_eq!(lp[0].exp(), 0.0);
}

/// Draws never contain masked items, hold `min(C, #allowed)` distinct items, and
/// their frequencies match the probabilities (I = 4, C = 2: 12 ordered outcomes).
#[test]
fn sampling_follows_the_distribution() {
    let head = subset_head(1, 4, 2);
    let logits = [0.0f32, 1.0, 0.2, -0.5, 0.7];
    let mask = [true, true, false, true];
    let outcomes = ordered_draws(&mask, 2);
    let mut counts = vec![0usize; outcomes.len()];
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut s = Sample::default();
    let n = 60_000;
    for _ in 0..n {
        let lp = head
            .sample(&logits, &mask, false, &mut rng, &mut s)
            .unwrap();
        assert!(s.subset.iter().all(|&i| mask[i]));
        let idx = outcomes
            .iter()
            .position(|o| *o == s.subset)
            .expect("a valid draw");
        assert!((lp - head.log_prob(&logits, &mask, &s).unwrap()).abs() < 1e-12);
        counts[idx] += 1;
    }
    for (o, &c) in outcomes.iter().zip(&counts) {
        let p = head
            .log_prob(&logits, &mask, &Sample::new(0, o.clone()))
            .unwrap()
            .exp();
        let freq = c as f64 / n as f64;
        // 5 standard errors.
        let tol = 5.0 * (p * (1.0 - p) / n as f64).sqrt();
        assert!(
            (freq - p).abs() < tol,
            "{o:?}: frequency {freq}, probability {p}"
        );
    }
    // Fewer allowed items than C: all of them are drawn; none allowed: none.
    head.sample(
        &logits,
        &[false, false, true, false],
        false,
        &mut rng,
        &mut s,
    )
    .unwrap();
    assert_eq!(s.subset, vec![2]);
    head.sample(&logits, &[false; 4], false, &mut rng, &mut s)
        .unwrap();
    assert!(s.subset.is_empty());
}

/// Greedy: the most probable move and the C highest allowed logits, in order.
#[test]
fn greedy_takes_the_mode() {
    let head = subset_head(5, 5, 3);
    let logits = [0.0f32, 0.0, 3.0, 0.0, 0.0, 0.5, 9.0, 2.0, 1.0, 4.0];
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut s = Sample::default();
    head.sample(
        &logits,
        &[true, false, true, true, true],
        true,
        &mut rng,
        &mut s,
    )
    .unwrap();
    assert_eq!((s.choice, s.subset.clone()), (2, vec![4, 2, 3]));
}

/// The schedule entropy estimator (sum of conditional entropies along the draw)
/// averaged over all draws with their probabilities equals the exact entropy of
/// the ordered draw, `-sum p ln p`; the categorical part is exact.
#[test]
fn entropy_estimator_is_unbiased() {
    let head = subset_head(2, 4, 2);
    let logits = [0.4f32, -0.3, 1.0, 0.0, -1.0, 0.5];
    let mask = [true, true, true, false];
    let actions: Vec<Sample> = (0..2)
        .flat_map(|c| {
            ordered_draws(&mask, 2)
                .into_iter()
                .map(move |s| Sample::new(c, s))
        })
        .collect();
    let (lp, ent) = evaluate(&head, &logits, &mask, &actions);
    let exact: f64 = lp.iter().map(|l| -l.exp() * l).sum();
    let expected: f64 = lp.iter().zip(&ent).map(|(l, e)| l.exp() * e).sum();
    assert!(
        (exact - expected).abs() < 1e-5,
        "exact {exact}, estimator mean {expected}"
    );
    // Categorical by hand: logits (0, ln 3) -> p = (1/4, 3/4).
    let cat = ActionHead::new(ActionSpace::Discrete { n: 2 }).unwrap();
    let (_, ent) = evaluate(
        &cat,
        &[0.0, 3f32.ln()],
        &[true, true],
        &[Sample::new(0, vec![])],
    );
    let want = -(0.25f64 * 0.25f64.ln() + 0.75 * 0.75f64.ln());
    assert!((ent[0] - want).abs() < 1e-6);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// libtorch's batched scorer equals the f64 reference on random logits, masks
    /// and sampled actions.
    #[test]
    fn torch_scorer_matches_reference(
        logits in proptest::collection::vec(-4.0f32..4.0, 11),
        mask in proptest::collection::vec(any::<bool>(), 6),
        seed in any::<u64>(),
    ) {
        let head = subset_head(5, 6, 3);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut s = Sample::default();
        let lp_ref = head.sample(&logits, &mask, false, &mut rng, &mut s).unwrap();
        let (lp, _) = evaluate(&head, &logits, &mask, std::slice::from_ref(&s));
        prop_assert!((lp[0] - lp_ref).abs() < 1e-4, "torch {} reference {}", lp[0], lp_ref);
    }
}

#[test]
fn bad_inputs_are_errors() {
    let head = subset_head(5, 3, 2);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut s = Sample::default();
    assert!(
        head.sample(&[0.0; 7], &[true; 3], false, &mut rng, &mut s)
            .is_err()
    );
    assert!(
        head.sample(&[0.0; 8], &[true; 2], false, &mut rng, &mut s)
            .is_err()
    );
    let cat = ActionHead::new(ActionSpace::Discrete { n: 2 }).unwrap();
    assert_eq!(
        cat.sample(&[0.0; 2], &[false; 2], false, &mut rng, &mut s)
            .unwrap_err()
            .to_string(),
        "the action mask of `choice` allows nothing"
    );
    assert!(ActionHead::new(ActionSpace::Discrete { n: 0 }).is_err());
}

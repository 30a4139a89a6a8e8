//! Choosing an action from its values: the greedy choice, ε-greedy and softmax (Boltzmann)
//! exploration. Ties break toward the lower action index, so a choice depends only on the
//! values and the random number drawn.

/// The index of the largest value (the first of equal ones).
pub fn argmax(values: &[f32]) -> usize {
    let mut best = 0;
    for (i, &v) in values.iter().enumerate() {
        if v > values[best] {
            best = i;
        }
    }
    best
}

/// Softmax choice at temperature `tau` (> 0) with a uniform draw `u` in [0, 1): action i
/// with probability exp(Q_i / τ) / Σ exp(Q_j / τ). Only actions with `allowed[i]` count
/// (all, when `allowed` is empty).
pub fn softmax_pick(values: &[f32], tau: f32, allowed: &[bool], u: f64) -> usize {
    let ok = |i: usize| allowed.is_empty() || allowed[i];
    let top = values
        .iter()
        .enumerate()
        .filter(|(i, _)| ok(*i))
        .map(|(_, &v)| v)
        .fold(f32::NEG_INFINITY, f32::max);
    let tau = tau.max(1e-6) as f64;
    let weight = |i: usize| {
        if ok(i) {
            ((values[i] - top) as f64 / tau).exp()
        } else {
            0.0
        }
    };
    let total: f64 = (0..values.len()).map(weight).sum();
    let mut left = u * total;
    let mut last = 0;
    for i in 0..values.len() {
        let w = weight(i);
        if w > 0.0 {
            last = i;
            if left < w {
                return i;
            }
            left -= w;
        }
    }
    last
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn argmax_breaks_ties_toward_the_first() {
        assert_eq!(argmax(&[1.0, 3.0, 3.0, 2.0]), 1);
        assert_eq!(argmax(&[0.0, 0.0]), 0);
    }

    #[test]
    fn softmax_picks_in_proportion_to_exp_q_over_tau() {
        let q = [0.0f32, (3.0f32).ln()];
        // P(1) = 3/4 at τ = 1: draws below 0.25 pick action 0.
        assert_eq!(softmax_pick(&q, 1.0, &[], 0.2), 0);
        assert_eq!(softmax_pick(&q, 1.0, &[], 0.3), 1);
        // A low temperature is greedy, a high one uniform.
        assert_eq!(softmax_pick(&q, 0.001, &[], 0.01), 1);
        assert_eq!(softmax_pick(&q, 1000.0, &[], 0.49), 0);
        // Masked actions are never chosen.
        assert_eq!(softmax_pick(&q, 1.0, &[true, false], 0.99), 0);
    }
}

//! The exploration noise of Lemma 1: each activation Jacobian of a backward pass is replaced by
//! Ā = U(I + δ)ΣWᵀ with δ uniform in [−δ0, δ0], drawn from the run's RNG.

use crate::sim::config::SvdPath;
use crate::sim::network::{RankOrder, modified_jacobian_general, rank_by_magnitude};
use nalgebra::DMatrix;
use rand::{Rng, RngExt};

#[derive(Clone, Debug, PartialEq)]
pub struct SvdNoise {
    pub delta0: f64,
    pub path: SvdPath,
    /// The random words of one Jacobian's δ, and δ itself.
    scratch: std::cell::RefCell<(Vec<u64>, Vec<f64>)>,
}

impl SvdNoise {
    pub fn new(delta0: f64, path: SvdPath) -> SvdNoise {
        SvdNoise {
            delta0,
            path,
            scratch: Default::default(),
        }
    }

    /// Ā of the diagonal Jacobian diag(a) into `out` (a copy of `a` when δ0 = 0). `order` is
    /// this Jacobian's own rank order, kept by the caller between steps.
    #[inline(always)]
    pub fn apply(&self, a: &[f64], rng: &mut impl Rng, order: &mut RankOrder, out: &mut [f64]) {
        if self.delta0 == 0.0 {
            out.copy_from_slice(a);
            return;
        }
        match self.path {
            SvdPath::Diagonal => {
                // δ of rank r is the r-th word drawn, as `uniform_block` would give it, straight
                // into Ā: no buffers.
                rank_by_magnitude(a, order);
                let width = self.delta0 - -self.delta0;
                for &(_, i) in order.iter() {
                    let d = unit(rng.next_u64()) * width + -self.delta0;
                    out[i] = a[i] * (1.0 + d);
                }
            }
            SvdPath::General => {
                let mut scratch = self.scratch.borrow_mut();
                let (words, delta) = &mut *scratch;
                uniform_block(rng, self.delta0, a.len(), words, delta);
                let abar =
                    modified_jacobian_general(&DMatrix::from_diagonal(&a.to_vec().into()), delta);
                for (i, o) in out.iter_mut().enumerate() {
                    *o = abar[(i, i)];
                }
            }
        }
    }
}

/// `n` values uniform in [−δ0, δ0] into `out`: exactly what `n` calls of
/// `rng.random_range(-δ0..=δ0)` give, from one block of `n` words (rand's mapping of a word:
/// its top 52 bits as a mantissa in [1, 2), minus 1, times the width 2δ0, plus −δ0).
fn uniform_block(
    rng: &mut impl Rng,
    delta0: f64,
    n: usize,
    words: &mut Vec<u64>,
    out: &mut Vec<f64>,
) {
    words.resize(n, 0);
    rng.fill(&mut words[..]);
    let width = delta0 - -delta0;
    out.clear();
    out.extend(words.iter().map(|w| unit(*w) * width + -delta0));
}

/// rand's map of a word to [0, 1): its top 52 bits as a mantissa in [1, 2), minus 1.
#[inline(always)]
fn unit(w: u64) -> f64 {
    f64::from_bits((w >> 12) | (1023 << 52)) - 1.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// The diagonal path's word-by-word draw gives Ā = diag(a_i(1 + δ_rank(i))) with δ the
    /// block draw, value for value, step after step (the rank order carried over; an odd
    /// 32-bit draw between steps so the words straddle ChaCha8's blocks at every offset).
    #[test]
    fn diagonal_apply_equals_block_draw_then_rank() {
        use crate::sim::network::modified_jacobian_diagonal;
        let noise = SvdNoise::new(0.06, SvdPath::Diagonal);
        let mut a_rng = ChaCha8Rng::seed_from_u64(9);
        let mut b_rng = a_rng.clone();
        let mut data = ChaCha8Rng::seed_from_u64(1);
        let (mut order_a, mut order_b) = (Vec::new(), Vec::new());
        let (mut words, mut delta) = (Vec::new(), Vec::new());
        for _ in 0..50 {
            let a: Vec<f64> = (0..22).map(|_| data.random_range(0.0..0.25)).collect();
            let (mut fast, mut slow) = (vec![0.0; 22], vec![0.0; 22]);
            let _: u32 = a_rng.random();
            let _: u32 = b_rng.random();
            noise.apply(&a, &mut a_rng, &mut order_a, &mut fast);
            uniform_block(&mut b_rng, 0.06, 22, &mut words, &mut delta);
            modified_jacobian_diagonal(&a, &delta, &mut order_b, &mut slow);
            assert_eq!(fast, slow);
        }
    }

    /// The block draw is the run's RNG stream, value for value, as `random_range` draws it one
    /// by one (so the noise is the same however it is drawn), including across block refills.
    #[test]
    fn block_draws_equal_one_by_one_draws() {
        let (mut a, mut b) = (ChaCha8Rng::seed_from_u64(4), ChaCha8Rng::seed_from_u64(4));
        let (mut words, mut block) = (Vec::new(), Vec::new());
        for n in [22usize, 20, 1, 7, 64, 33, 22] {
            let _: u32 = a.random();
            let _: u32 = b.random();
            uniform_block(&mut a, 0.06, n, &mut words, &mut block);
            let single: Vec<f64> = (0..n).map(|_| b.random_range(-0.06..=0.06)).collect();
            assert_eq!(block, single, "n = {n}");
        }
    }
}

//! The exploration noise of Lemma 1: each activation Jacobian of a backward pass is replaced by
//! Ā = U(I + δ)ΣWᵀ with δ uniform in [−δ0, δ0], drawn from the run's RNG.

use crate::scenario::SvdPath;
use crate::sim::network::{modified_jacobian_diagonal, modified_jacobian_general};
use nalgebra::DMatrix;
use rand::{Rng, RngExt};

#[derive(Clone, Debug, PartialEq)]
pub struct SvdNoise {
    pub delta0: f64,
    pub path: SvdPath,
    delta: std::cell::RefCell<Vec<f64>>,
}

impl SvdNoise {
    pub fn new(delta0: f64, path: SvdPath) -> SvdNoise {
        SvdNoise {
            delta0,
            path,
            delta: Default::default(),
        }
    }

    /// Ā of the diagonal Jacobian diag(a) into `out` (a copy of `a` when δ0 = 0). `order` is
    /// this Jacobian's own rank order, kept by the caller between steps.
    pub fn apply(&self, a: &[f64], rng: &mut impl Rng, order: &mut Vec<usize>, out: &mut [f64]) {
        if self.delta0 == 0.0 {
            out.copy_from_slice(a);
            return;
        }
        let mut delta = self.delta.borrow_mut();
        delta.clear();
        delta.extend((0..a.len()).map(|_| rng.random_range(-self.delta0..=self.delta0)));
        match self.path {
            SvdPath::Diagonal => modified_jacobian_diagonal(a, &delta, order, out),
            SvdPath::General => {
                let abar =
                    modified_jacobian_general(&DMatrix::from_diagonal(&a.to_vec().into()), &delta);
                for (i, o) in out.iter_mut().enumerate() {
                    *o = abar[(i, i)];
                }
            }
        }
    }
}

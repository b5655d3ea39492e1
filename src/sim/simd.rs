//! Runtime CPU-feature dispatch for the controllers' numeric kernels: where the CPU has AVX2
//! (checked once per process by `is_x86_feature_detected!`), a step runs compiled for it, so the
//! layer-wide loops (σ's exponential, the pre-activations, the tuning laws) go four lanes wide
//! instead of SSE2's two. The results are the same bits on either path: the code is the same,
//! no fused multiply-add is enabled (Rust never contracts `a * b + c`), and every lane does the
//! IEEE operations of the scalar code in the same order; reductions stay in source order. No
//! `target-cpu` is needed by users; other targets (wasm) run the baseline path.

/// `f()`, compiled with AVX2 where the CPU has it (x86-64), else as built. The kernels `f` calls
/// must be inlined into it (`#[inline(always)]`) to get the wider code.
#[inline(always)]
pub fn dispatch<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        return avx2::run(f);
    }
    f()
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    /// `f()` compiled with AVX2 enabled.
    #[target_feature(enable = "avx2")]
    fn with_avx2<R>(f: impl FnOnce() -> R) -> R {
        f()
    }

    #[inline(always)]
    #[expect(
        unsafe_code,
        reason = "calling a `target_feature` function needs the feature, checked by the caller"
    )]
    pub(super) fn run<R>(f: impl FnOnce() -> R) -> R {
        // SAFETY: only called after `is_x86_feature_detected!("avx2")` returned true.
        unsafe { with_avx2(f) }
    }
}

/// `f()` on the baseline path, whatever the CPU (for tests that compare the two paths).
#[cfg(test)]
pub fn baseline<R>(f: impl FnOnce() -> R) -> R {
    f()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::activation::sigmoid_layer;
    use crate::sim::network::{Hidden, TwoLayerNet};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// The dispatched path (AVX2 on a CPU that has it) gives the baseline's bits for σ over a
    /// layer and a whole hidden pass.
    #[test]
    fn dispatched_kernels_equal_the_baseline() {
        let xs: Vec<f64> = (0..45).map(|i| 9.1 * (0.37 * i as f64).sin()).collect();
        let layer = |s: &mut Vec<f64>| {
            let mut ds = vec![0.0; s.len()];
            sigmoid_layer(s, &mut ds);
            ds
        };
        let (mut a, mut b) = (xs.clone(), xs);
        let da = dispatch(|| layer(&mut a));
        let db = baseline(|| layer(&mut b));
        assert_eq!(a, b);
        assert_eq!(da, db);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for n_in in [5, 7, 8, 6] {
            let net = TwoLayerNet::random(n_in, 22, 1, 1.0, 1.0, &mut rng);
            let phi: Vec<f64> = (0..n_in).map(|i| 0.4 * i as f64 - 1.1).collect();
            let (mut ha, mut hb) = (Hidden::new(22), Hidden::new(22));
            dispatch(|| net.hidden(&phi, &mut ha));
            baseline(|| net.hidden(&phi, &mut hb));
            assert_eq!(ha, hb, "n_in = {n_in}");
        }
    }
}

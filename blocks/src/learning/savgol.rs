//! Savitzky-Golay smoothing differentiator: value, first and second derivative
//! at the centre of a window of `2m + 1` equally spaced samples, from the
//! least-squares polynomial of degree 4 through them. Pure math, used by
//! `periodic_dmp` for the demonstration's velocity and acceleration in eq. (15).
//!
//! The filter is a symmetric FIR: no phase distortion, an exact delay of `m`
//! samples (the estimate is for the window's centre), and exact for polynomials up
//! to degree 4. For a sine of frequency `w` and half-width `T = m dt` the relative
//! gain error is `~(w T)^6`: with the `periodic_dmp` default `T = 0.1 s` it is below
//! 1e-5 for the value, 1.3e-4 for the velocity and 8e-5 for the acceleration at
//! `w = 5 rad/s`. White noise of standard deviation `sigma` comes out with standard
//! deviations `0.13 sigma`, `3.0 sigma / s` and `164 sigma / s^2` at 1 kHz.

use nalgebra::DMatrix;

/// Polynomial degree of the fit.
pub const DEGREE: usize = 4;

/// Coefficients of a degree-4 Savitzky-Golay filter. See the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct SavitzkyGolay {
    m: usize,
    /// `c[d][k]`: weight of sample `k` (0 = oldest) in the `d`-th derivative.
    c: [Vec<f64>; 3],
    /// `[c[0][k], c[1][k], c[2][k], 0]`: sample `k`'s three weights side by side, for
    /// [`Self::apply3`]'s four-lane loop.
    c4: Vec<[f64; 4]>,
    /// The CPU has AVX (four-lane `f64` arithmetic): [`Self::apply3`] takes the wide loop.
    wide: bool,
}

impl SavitzkyGolay {
    /// A window of `2m + 1` samples spaced `dt` seconds. `None` unless
    /// `m >= 3` (more points than coefficients) and `dt > 0` is finite.
    pub fn new(m: usize, dt: f64) -> Option<Self> {
        if m < 3 || !(dt.is_finite() && dt > 0.0) {
            return None;
        }
        let len = 2 * m + 1;
        // Normalised abscissae u in [-1, 1] keep V^T V well conditioned.
        let v = DMatrix::from_fn(len, DEGREE + 1, |k, d| ((k as f64 - m as f64) / m as f64).powi(d as i32));
        let vt = v.transpose();
        let g = (&vt * &v).try_inverse()?;
        let pinv = g * vt; // (DEGREE + 1) x len: polynomial coefficients in u
        let scale = m as f64 * dt;
        let c: [Vec<f64>; 3] = [
            pinv.row(0).iter().copied().collect(),
            pinv.row(1).iter().map(|x| x / scale).collect(),
            pinv.row(2).iter().map(|x| 2.0 * x / (scale * scale)).collect(),
        ];
        let c4 = (0..len).map(|k| [c[0][k], c[1][k], c[2][k], 0.0]).collect();
        Some(Self { m, c, c4, wide: has_avx() })
    }

    /// Half-width `m`: the delay of the estimate, in samples.
    pub fn half_width(&self) -> usize {
        self.m
    }

    /// Window length `2m + 1`.
    pub fn len(&self) -> usize {
        2 * self.m + 1
    }

    /// Always false (a window has at least 7 samples).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// `[value, first derivative, second derivative]` at the window's centre, for
    /// the samples of a ring buffer `ring` (length `2m + 1`) whose oldest sample is
    /// at index `oldest`.
    pub fn apply(&self, ring: &[f64], oldest: usize) -> [f64; 3] {
        // Oldest to newest, in two contiguous runs (no index arithmetic per sample).
        let (newer, older) = ring.split_at(oldest % ring.len().max(1));
        let mut out = [0.0; 3];
        let [c0, c1, c2] = &self.c;
        for (((x, a), b), c) in older.iter().chain(newer).zip(c0).zip(c1).zip(c2) {
            out[0] += a * x;
            out[1] += b * x;
            out[2] += c * x;
        }
        out
    }

    /// [`Self::apply`] on three rings at once (the same `oldest`), bit for bit its
    /// three results: one pass over the coefficients with nine independent sums,
    /// where three passes queue each sum's additions one after another (the DMP's
    /// filter was 201 x 3 dependent additions per axis and tick).
    pub fn apply3(&self, rings: [&[f64]; 3], oldest: usize) -> [[f64; 3]; 3] {
        let len = self.len();
        let [r0, r1, r2] = rings;
        assert!(r0.len() == len && r1.len() == len && r2.len() == len, "rings of the window's length");
        let split = oldest % len;
        #[cfg(target_arch = "x86_64")]
        if self.wide {
            // SAFETY: `wide` is set only where the CPU reports AVX (`has_avx`).
            return unsafe { self.apply3_wide(rings, split) };
        }
        let mut out = [[0.0; 3]; 3];
        let [c0, c1, c2] = &self.c;
        // Oldest to newest, in two contiguous runs: ring[split..] with the first
        // coefficients, then ring[..split] with the rest.
        for (from, to, first) in [(split, len, 0), (0, split, len - split)] {
            let coef = first..first + (to - from);
            let samples = r0[from..to].iter().zip(&r1[from..to]).zip(&r2[from..to]);
            let coefs = c0[coef.clone()].iter().zip(&c1[coef.clone()]).zip(&c2[coef]);
            for (((x0, x1), x2), ((a, b), c)) in samples.zip(coefs) {
                for (o, x) in out.iter_mut().zip([x0, x1, x2]) {
                    o[0] += a * x;
                    o[1] += b * x;
                    o[2] += c * x;
                }
            }
        }
        out
    }

    /// [`Self::apply3`] with AVX: per sample and axis one four-lane product of the sample
    /// with its three weights (and a 0) added to the axis' four-lane sum. Each lane is the
    /// scalar loop's `o[d] += c_d * x`, the same products added in the same order (no
    /// fused multiply-add), so the result is bit for bit the scalar loop's: 14 instructions
    /// per sample instead of 28 with two-lane SSE2 and its shuffles.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn apply3_wide(&self, rings: [&[f64]; 3], split: usize) -> [[f64; 3]; 3] {
        use std::arch::x86_64::{__m256d, _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_set1_pd};
        use std::arch::x86_64::{_mm256_setzero_pd, _mm256_storeu_pd};
        let len = self.len();
        let [r0, r1, r2] = rings;
        let mut acc: [__m256d; 3] = [_mm256_setzero_pd(); 3];
        for (from, to, first) in [(split, len, 0), (0, split, len - split)] {
            let samples = r0[from..to].iter().zip(&r1[from..to]).zip(&r2[from..to]);
            for (((x0, x1), x2), c) in samples.zip(&self.c4[first..first + (to - from)]) {
                // SAFETY: `c` is four contiguous f64 (an unaligned load).
                let c = unsafe { _mm256_loadu_pd(c.as_ptr()) };
                for (a, x) in acc.iter_mut().zip([*x0, *x1, *x2]) {
                    *a = _mm256_add_pd(*a, _mm256_mul_pd(c, _mm256_set1_pd(x)));
                }
            }
        }
        acc.map(|a| {
            let mut lanes = [0.0f64; 4];
            // SAFETY: `lanes` holds four f64 (an unaligned store).
            unsafe { _mm256_storeu_pd(lanes.as_mut_ptr(), a) };
            [lanes[0], lanes[1], lanes[2]]
        })
    }
}

/// Whether the CPU has AVX (checked once, when a filter is built).
fn has_avx() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_on_a_quartic_from_a_rotated_ring() {
        let (m, dt) = (10, 0.01);
        let sg = SavitzkyGolay::new(m, dt).unwrap();
        let f = |t: f64| 1.0 - 2.0 * t + 3.0 * t * t + 0.5 * t.powi(3) - 4.0 * t.powi(4);
        let t0 = 0.37; // the centre sample's time
        let len = sg.len();
        let mut ring = vec![0.0; len];
        let oldest = 6;
        for k in 0..len {
            ring[(oldest + k) % len] = f(t0 + (k as f64 - m as f64) * dt);
        }
        let [v, d1, d2] = sg.apply(&ring, oldest);
        let df = -2.0 + 6.0 * t0 + 1.5 * t0 * t0 - 16.0 * t0.powi(3);
        let ddf = 6.0 + 3.0 * t0 - 48.0 * t0 * t0;
        assert!((v - f(t0)).abs() < 1e-10 && (d1 - df).abs() < 1e-8 && (d2 - ddf).abs() < 1e-6, "{v} {d1} {d2}");
    }

    #[test]
    fn sine_gain_error_is_small() {
        let (m, dt, w) = (100, 0.001, 5.0);
        let sg = SavitzkyGolay::new(m, dt).unwrap();
        let ring: Vec<f64> = (0..sg.len()).map(|k| (w * (k as f64 - m as f64) * dt + 0.3).sin()).collect();
        let [v, d1, d2] = sg.apply(&ring, 0);
        assert!((v - 0.3f64.sin()).abs() < 1e-5);
        assert!((d1 - w * 0.3f64.cos()).abs() < 2e-4 * w);
        assert!((d2 + w * w * 0.3f64.sin()).abs() < 2e-4 * w * w);
    }

    #[test]
    fn three_rings_at_once_are_three_single_passes_bit_for_bit() {
        let sg = SavitzkyGolay::new(10, 0.001).unwrap();
        let len = sg.len();
        let rings: Vec<Vec<f64>> = (0..3)
            .map(|a| (0..len).map(|k| ((k * 7 + a * 3) as f64 * 0.37).sin() * (a + 1) as f64).collect())
            .collect();
        for oldest in [0, 1, 5, len - 1, len, 3 * len + 2] {
            let all = sg.apply3([&rings[0], &rings[1], &rings[2]], oldest);
            for (a, ring) in rings.iter().enumerate() {
                assert_eq!(all[a], sg.apply(ring, oldest), "axis {a}, oldest {oldest}");
            }
        }
    }

    #[test]
    fn the_wide_loop_is_the_scalar_loop_bit_for_bit() {
        let mut sg = SavitzkyGolay::new(100, 0.001).unwrap();
        let len = sg.len();
        let rings: Vec<Vec<f64>> = (0..3)
            .map(|a| (0..len).map(|k| ((k * 13 + a * 5) as f64 * 0.011).sin() * (0.3 + a as f64)).collect())
            .collect();
        let r = [&rings[0][..], &rings[1][..], &rings[2][..]];
        let wide = sg.wide;
        let fast: Vec<_> = (0..len + 3).map(|o| sg.apply3(r, o)).collect();
        sg.wide = false;
        for (o, f) in fast.iter().enumerate() {
            let scalar = sg.apply3(r, o);
            let bits = |x: &[[f64; 3]; 3]| x.map(|v| v.map(f64::to_bits));
            assert_eq!(bits(f), bits(&scalar), "oldest {o} (wide loop taken: {wide})");
        }
    }

    #[test]
    fn rejects_short_windows() {
        assert!(SavitzkyGolay::new(2, 0.001).is_none());
        assert!(SavitzkyGolay::new(5, 0.0).is_none());
    }
}

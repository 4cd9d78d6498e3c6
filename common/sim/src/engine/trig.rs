//! Which trigonometry the rotation functions of [`super::math`] use, and the engine's own.
//!
//! The `paper` profile calls libm, lane by lane, as the reference does: its bits are the
//! reference's. libm's `acos` is the largest cost of a strongly bent beam (every bond past the
//! small-angle limits needs one or two per step, and a pack of four lanes makes four calls), so
//! the `physical` profile, which has no reference to match, uses the engine's own: an arccosine
//! in IEEE operations only (one instruction stream for every lane of a pack, within 2 ulp of
//! libm's), and the half-angle cosine and sine of `FromAngleToPosX` by their square-root
//! identities instead of an arccosine, a sine and a cosine. Every engine path (one run, two bonds
//! at once, a batch of fields) computes the same operations, so a batch lane still gives the
//! single run's bits.

use std::f64::consts::{FRAC_PI_2, PI};

use crate::engine::lanes::Lane;
use crate::settings::SimSettings;

/// The trigonometry of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trig {
    /// libm's `acos`, `sin` and `cos`, per lane, in the reference's formulas.
    Libm,
    /// [`acos`] and the half-angle identities.
    Own,
}

impl Trig {
    /// The reference's trigonometry where the settings reproduce its roundings (the `paper`
    /// profile), else the engine's own.
    pub fn of(s: &SimSettings) -> Trig {
        if s.reference_rounding {
            Trig::Libm
        } else {
            Trig::Own
        }
    }

    /// acos(x) in this trigonometry.
    #[inline(always)]
    pub fn acos<L: Lane>(self, x: L) -> L {
        match self {
            Trig::Libm => x.acos(),
            Trig::Own => acos(x),
        }
    }
}

/// P(z) = (asin(√z) − √z)/(z·√z) on [0, ¼], highest power first: the Chebyshev fit of degree 12
/// (mpmath's `chebyfit` at 40 digits, rounded to `f64`), whose asin is within 1e-17 relative.
const ASIN_POLY: [f64; 13] = [
    0.028757851367421566,
    -0.014851887071247204,
    0.01740087944269402,
    0.005457506718640358,
    0.01032281435018578,
    0.011479177415184906,
    0.013971212973552933,
    0.017352392720869973,
    0.02237217294214989,
    0.030381944138531247,
    0.04464285714635543,
    0.07499999999998433,
    0.16666666666666669,
];

/// The arccosine of `x` ∈ [−1, 1] (NaN outside, as libm's) in IEEE operations only. With
/// a = |x|: for a ≤ ½, acos = π/2 ∓ asin(a) with asin(a) = a + a·z·P(z), z = a²; for a > ½,
/// acos(a) = 2·asin(√z) with z = (1 − a)/2 (exact for a > ½), and acos(−a) = π − acos(a).
#[inline(always)]
pub fn acos<L: Lane>(x: L) -> L {
    let (one, half, two) = (L::splat(1.0), L::splat(0.5), L::splat(2.0));
    let a = x.abs();
    let far = a.gt(half);
    let z = L::select(far, (one - a) * half, a * a);
    let r = L::select(far, z.sqrt(), a);
    // Horner's rule in a plain loop: no closure, so that it inlines into the batch engine's
    // instruction-set functions.
    let mut p = L::splat(ASIN_POLY[0]);
    let mut k = 1;
    while k < ASIN_POLY.len() {
        p = p * z + L::splat(ASIN_POLY[k]);
        k += 1;
    }
    let asin_r = r + r * (z * p);
    let negative = x.lt(L::splat(0.0));
    let near_val = L::select(
        negative,
        L::splat(FRAC_PI_2) + asin_r,
        L::splat(FRAC_PI_2) - asin_r,
    );
    let far_val = L::select(negative, L::splat(PI) - two * asin_r, two * asin_r);
    L::select(far, far_val, near_val)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::lanes::{F64x2, F64x4, F64x8, Pack};

    /// Distance in units in the last place between two finite doubles of the same sign.
    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    fn samples() -> Vec<f64> {
        let mut xs: Vec<f64> = (0..=200_000).map(|k| -1.0 + k as f64 * 1e-5).collect();
        for edge in [
            -1.0,
            -0.5,
            0.0,
            0.5,
            1.0,
            1e-300,
            -1e-300,
            0.4999999999999999,
        ] {
            xs.push(edge);
            xs.push(f64::from_bits(f64::to_bits(edge).wrapping_add(1)));
        }
        // Near ±1, where the angle is small and the relative error matters most.
        for k in 1..2000 {
            let d = 2f64.powi(-(k % 52) - 1) * (1.0 + k as f64 * 1e-4);
            xs.push(1.0 - d);
            xs.push(-1.0 + d);
        }
        xs.retain(|x| x.abs() <= 1.0);
        xs
    }

    #[test]
    fn acos_is_within_two_ulp_of_libm() {
        let mut worst = (0, 0.0);
        for x in samples() {
            let (own, libm) = (acos(x), x.acos());
            let u = ulps(own, libm);
            if u > worst.0 {
                worst = (u, x);
            }
        }
        assert!(worst.0 <= 2, "{} ulp at x = {:e}", worst.0, worst.1);
    }

    #[test]
    fn acos_outside_the_domain_is_nan_and_ends_are_exact() {
        assert!(acos(1.0 + 1e-15).is_nan() && acos(-1.5).is_nan() && acos(f64::NAN).is_nan());
        assert_eq!(acos(1.0), 0.0);
        assert_eq!(acos(-1.0), PI);
        assert_eq!(acos(0.0), FRAC_PI_2);
    }

    #[test]
    fn every_lane_gives_the_number_bits() {
        fn check<P: Pack>(xs: &[f64]) {
            for chunk in xs.chunks_exact(P::LANES) {
                let packed = acos(P::from_fn(|l| chunk[l]));
                for (l, &x) in chunk.iter().enumerate() {
                    assert_eq!(packed.lane(l).to_bits(), acos(x).to_bits(), "x = {x:e}");
                }
            }
        }
        let xs = samples();
        check::<F64x2>(&xs);
        check::<F64x4>(&xs);
        check::<F64x8>(&xs);
    }

    #[test]
    fn the_profiles_choose_their_trigonometry() {
        assert_eq!(Trig::of(&SimSettings::paper()), Trig::Libm);
        assert_eq!(Trig::of(&SimSettings::physical()), Trig::Own);
        assert_eq!(Trig::Libm.acos(0.3).to_bits(), 0.3f64.acos().to_bits());
    }
}

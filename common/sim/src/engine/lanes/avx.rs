//! [`F64x4`] on x86-64: four `f64` lanes in one AVX register, each operation one AVX
//! instruction (`vaddpd`, `vcmppd`, `vblendvpd`, `vmovmskpd`, …).
//!
//! Safety. The operations (not the conversions to and from arrays) execute AVX instructions.
//! The type is private to the engine, which computes with it only on the batch path it takes
//! after finding that the CPU has AVX2 (`BatchPath::Avx2`, `batch::run_avx2`). That path is
//! compiled with AVX2, so there the intrinsics are inlined and each pack operation is one
//! instruction; the few helpers outside it (a lane's outcome, a lane's contact forces) run only
//! from it.
#![allow(unsafe_code)]

use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Sub};

use super::{Lane, Pack};

/// Four `f64` lanes in an AVX register (`__m256d`). Every operation is the per-lane IEEE
/// operation of scalar code; comparisons are ordered and quiet, as Rust's `<` is.
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct F64x4(__m256d);

impl F64x4 {
    /// The four values (a reinterpretation of the register's bits, no instruction).
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        // SAFETY: `__m256d` and `[f64; 4]` are 32 bytes, and every bit pattern is valid for both.
        unsafe { std::mem::transmute::<__m256d, [f64; 4]>(self.0) }
    }

    /// The pack of four values.
    #[inline(always)]
    fn from_array(a: [f64; 4]) -> Self {
        // SAFETY: as in `to_array`.
        F64x4(unsafe { std::mem::transmute::<[f64; 4], __m256d>(a) })
    }

    /// A comparison with predicate `P` (ordered and quiet: false where a lane is NaN).
    #[inline(always)]
    fn cmp<const P: i32>(self, other: F64x4) -> F64x4 {
        // SAFETY: see the module documentation.
        F64x4(unsafe { _mm256_cmp_pd::<P>(self.0, other.0) })
    }

    /// Bit `i` set where lane `i` has its sign bit set.
    #[inline(always)]
    fn sign_bits(self) -> u32 {
        // SAFETY: see the module documentation.
        unsafe { _mm256_movemask_pd(self.0) as u32 }
    }
}

impl std::fmt::Debug for F64x4 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("F64x4").field(&self.to_array()).finish()
    }
}

impl Default for F64x4 {
    #[inline(always)]
    fn default() -> Self {
        F64x4::splat(0.0)
    }
}

impl PartialEq for F64x4 {
    fn eq(&self, other: &Self) -> bool {
        self.to_array() == other.to_array()
    }
}

/// `$intrinsic(a, b)` on the registers of two packs: one AVX instruction.
macro_rules! op {
    ($intrinsic:ident($a:expr, $b:expr)) => {
        // SAFETY: see the module documentation.
        F64x4(unsafe { $intrinsic($a.0, $b.0) })
    };
}

/// The arithmetic operators, each one instruction.
macro_rules! arith {
    ($($trait:ident, $method:ident, $intrinsic:ident;)+) => {
        $(
            impl $trait for F64x4 {
                type Output = F64x4;
                #[inline(always)]
                fn $method(self, rhs: F64x4) -> F64x4 {
                    op!($intrinsic(self, rhs))
                }
            }
        )+
    };
}

arith! {
    Add, add, _mm256_add_pd;
    Sub, sub, _mm256_sub_pd;
    Mul, mul, _mm256_mul_pd;
    Div, div, _mm256_div_pd;
}

impl Lane for F64x4 {
    /// All bits set in a lane where the mask holds.
    type Mask = F64x4;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        // SAFETY: see the module documentation.
        F64x4(unsafe { _mm256_set1_pd(x) })
    }
    #[inline(always)]
    fn splat_mask(m: bool) -> Self {
        F64x4::splat(f64::from_bits(if m { u64::MAX } else { 0 }))
    }
    #[inline(always)]
    fn neg(self) -> Self {
        op!(_mm256_xor_pd(self, F64x4::splat(-0.0)))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        op!(_mm256_andnot_pd(F64x4::splat(-0.0), self))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: see the module documentation.
        F64x4(unsafe { _mm256_sqrt_pd(self.0) })
    }
    #[inline(always)]
    fn acos(self) -> Self {
        F64x4::from_array(self.to_array().map(f64::acos))
    }
    #[inline(always)]
    fn sin(self) -> Self {
        F64x4::from_array(self.to_array().map(f64::sin))
    }
    #[inline(always)]
    fn cos(self) -> Self {
        F64x4::from_array(self.to_array().map(f64::cos))
    }
    compare!(|a, b| lt: a.cmp::<_CMP_LT_OQ>(b), gt: a.cmp::<_CMP_GT_OQ>(b),
        le: a.cmp::<_CMP_LE_OQ>(b), ge: a.cmp::<_CMP_GE_OQ>(b), eq: a.cmp::<_CMP_EQ_OQ>(b));
    #[inline(always)]
    fn select(m: Self, t: Self, f: Self) -> Self {
        // SAFETY: see the module documentation. A mask lane is all ones or all zeros, so its
        // sign bit, which the blend reads, decides.
        F64x4(unsafe { _mm256_blendv_pd(f.0, t.0, m.0) })
    }
    #[inline(always)]
    fn select_mask(m: Self, t: Self, f: Self) -> Self {
        Self::select(m, t, f)
    }
    #[inline(always)]
    fn and(a: Self, b: Self) -> Self {
        op!(_mm256_and_pd(a, b))
    }
    #[inline(always)]
    fn or(a: Self, b: Self) -> Self {
        op!(_mm256_or_pd(a, b))
    }
    #[inline(always)]
    fn not(m: Self) -> Self {
        op!(_mm256_xor_pd(m, F64x4::splat_mask(true)))
    }
    #[inline(always)]
    fn all(m: Self) -> bool {
        m.sign_bits() == 0b1111
    }
    #[inline(always)]
    fn any(m: Self) -> bool {
        m.sign_bits() != 0
    }
}

impl Pack for F64x4 {
    const LANES: usize = 4;
    #[inline(always)]
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        F64x4::from_array(std::array::from_fn(f))
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.to_array()[i]
    }
    #[inline(always)]
    fn mask_bits(m: Self) -> u32 {
        m.sign_bits()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every operation of the pack gives, lane by lane, the bits of the scalar operation, on
    /// special values too (signed zeros, infinities, NaN, subnormals).
    #[test]
    fn every_operation_matches_scalar_bits() {
        if !std::is_x86_feature_detected!("avx2") {
            eprintln!("this CPU has no AVX2: the AVX pack is not tested here");
            return;
        }
        let values = [
            0.3,
            -0.0,
            0.0,
            -1e-310,
            7.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -2.5,
            1.0,
            0.999,
            -1.0,
        ];
        let pack = |i: usize| F64x4::from_fn(|l| values[(i + l) % values.len()]);
        let bits = |v: F64x4| v.to_array().map(f64::to_bits);
        let scalar = |v: [f64; 4]| v.map(f64::to_bits);
        let truth = |b: bool| if b { u64::MAX } else { 0 };
        for i in 0..values.len() {
            for j in 0..values.len() {
                let (a, b) = (pack(i), pack(j));
                let (x, y) = (a.to_array(), b.to_array());
                let each = |f: fn(f64, f64) -> f64| scalar(std::array::from_fn(|l| f(x[l], y[l])));
                assert_eq!(bits(a + b), each(|p, q| p + q));
                assert_eq!(bits(a - b), each(|p, q| p - q));
                assert_eq!(bits(a * b), each(|p, q| p * q));
                assert_eq!(bits(a / b), each(|p, q| p / q));
                assert_eq!(bits(a.neg()), each(|p, _| -p));
                assert_eq!(bits(a.abs()), each(|p, _| p.abs()));
                assert_eq!(bits(a.sqrt()), each(|p, _| p.sqrt()));
                assert_eq!(bits(a.acos()), each(|p, _| p.acos()));
                assert_eq!(bits(a.sin()), each(|p, _| p.sin()));
                assert_eq!(bits(a.cos()), each(|p, _| p.cos()));
                let cmp = |f: fn(f64, f64) -> bool| std::array::from_fn(|l| truth(f(x[l], y[l])));
                assert_eq!(bits(a.lt(b)), cmp(|p, q| p < q));
                assert_eq!(bits(a.gt(b)), cmp(|p, q| p > q));
                assert_eq!(bits(a.le(b)), cmp(|p, q| p <= q));
                assert_eq!(bits(a.ge(b)), cmp(|p, q| p >= q));
                assert_eq!(bits(a.eq(b)), cmp(|p, q| p == q));
                let m = a.lt(b);
                let picked: [f64; 4] =
                    std::array::from_fn(|l| if x[l] < y[l] { x[l] } else { y[l] });
                assert_eq!(bits(F64x4::select(m, a, b)), scalar(picked));
                let lanes: u32 = (0..4).map(|l| u32::from(x[l] < y[l]) << l).sum();
                assert_eq!(F64x4::mask_bits(m), lanes);
                assert_eq!(F64x4::any(m), lanes != 0);
                assert_eq!(F64x4::all(m), lanes == 0b1111);
                assert_eq!(bits(F64x4::not(m)), cmp(|p, q| p < q).map(|b| !b));
                assert_eq!(
                    bits(F64x4::and(m, a.gt(b))),
                    [0; 4],
                    "nothing is both less and greater"
                );
                assert_eq!(bits(F64x4::or(m, a.ge(b))), cmp(|p, q| p < q || p >= q));
                assert_eq!(
                    (0..4).map(|l| a.lane(l).to_bits()).collect::<Vec<_>>(),
                    scalar(x)
                );
            }
        }
    }
}

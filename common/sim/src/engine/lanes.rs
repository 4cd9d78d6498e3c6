//! Lanes: the number type the bond kernel is written over, so that one source serves one bond
//! (`f64`), two bonds at once in the two lanes of an SSE2 register ([`F64x2`]), and two or four
//! simulations at once, one per lane ([`Pack`]: [`F64x2`], [`F64x4`]).
//!
//! Every operation is one IEEE operation per lane (add, sub, mul, div, sqrt, sign flips and
//! selections), or a per-lane call of the same libm function (acos, sin, cos), so a bond computed in
//! either lane of an [`F64x2`] gives bit for bit what it gives as an `f64`. Branches become
//! selections: both sides are computed and each lane keeps its own.

use std::ops::{Add, Div, Mul, Sub};

use wide::f64x2;

/// A number, or a pack of numbers processed in lock step.
pub trait Lane:
    Copy
    + std::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
{
    /// A per-lane truth value.
    type Mask: Copy + std::fmt::Debug;
    fn splat(x: f64) -> Self;
    /// The mask that holds in every lane if `m`, in none otherwise.
    fn splat_mask(m: bool) -> Self::Mask;
    /// −x (a sign flip, so −0 stays distinct from +0 as in scalar code).
    fn neg(self) -> Self;
    fn abs(self) -> Self;
    fn sqrt(self) -> Self;
    fn acos(self) -> Self;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
    fn lt(self, other: Self) -> Self::Mask;
    fn gt(self, other: Self) -> Self::Mask;
    fn le(self, other: Self) -> Self::Mask;
    fn ge(self, other: Self) -> Self::Mask;
    fn eq(self, other: Self) -> Self::Mask;
    /// `t` in the lanes where `m` holds, else `f`.
    fn select(m: Self::Mask, t: Self, f: Self) -> Self;
    /// `t` in the lanes where `m` holds, else `f`, for masks.
    #[inline(always)]
    fn select_mask(m: Self::Mask, t: Self::Mask, f: Self::Mask) -> Self::Mask {
        Self::or(Self::and(m, t), Self::and(Self::not(m), f))
    }
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    fn not(m: Self::Mask) -> Self::Mask;
    /// True if `m` holds in every lane.
    fn all(m: Self::Mask) -> bool;
    /// True if `m` holds in some lane.
    fn any(m: Self::Mask) -> bool;
}

/// The five comparison methods of a [`Lane`] impl, each given as an expression in `a`, `b`.
macro_rules! compare {
    (|$a:ident, $b:ident| $($name:ident: $e:expr),+ $(,)?) => {
        $(
            #[inline(always)]
            fn $name(self, other: Self) -> Self::Mask {
                let ($a, $b) = (self, other);
                $e
            }
        )+
    };
}

impl Lane for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn splat_mask(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn neg(self) -> Self {
        -self
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn acos(self) -> Self {
        f64::acos(self)
    }
    #[inline(always)]
    fn sin(self) -> Self {
        f64::sin(self)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        f64::cos(self)
    }
    compare!(|a, b| lt: a < b, gt: a > b, le: a <= b, ge: a >= b, eq: a == b);
    #[inline(always)]
    fn select(m: bool, t: Self, f: Self) -> Self {
        if m {
            t
        } else {
            f
        }
    }
    #[inline(always)]
    fn and(a: bool, b: bool) -> bool {
        a & b
    }
    #[inline(always)]
    fn or(a: bool, b: bool) -> bool {
        a | b
    }
    #[inline(always)]
    fn not(m: bool) -> bool {
        !m
    }
    #[inline(always)]
    fn all(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn any(m: bool) -> bool {
        m
    }
}

/// Two `f64` lanes (an SSE2 register on x86-64, part of the baseline instruction set).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct F64x2(f64x2);

impl F64x2 {
    /// The pack of two values.
    #[inline(always)]
    pub fn new(lanes: [f64; 2]) -> Self {
        F64x2(f64x2::from_array(lanes))
    }

    /// The two values.
    #[inline(always)]
    pub fn lanes(self) -> [f64; 2] {
        self.0.to_array()
    }

    /// A mask of the given per-lane truth values.
    #[inline(always)]
    pub fn mask(lanes: [bool; 2]) -> F64x2 {
        let bit = |b: bool| if b { f64::from_bits(u64::MAX) } else { 0.0 };
        F64x2::new([bit(lanes[0]), bit(lanes[1])])
    }

    /// The per-lane truth values of a mask.
    #[inline(always)]
    pub fn mask_lanes(self) -> [bool; 2] {
        let m = self.0.to_bitmask();
        [m & 1 != 0, m & 2 != 0]
    }
}

macro_rules! f64x2_op {
    ($trait:ident, $method:ident) => {
        impl $trait for F64x2 {
            type Output = F64x2;
            #[inline(always)]
            fn $method(self, rhs: F64x2) -> F64x2 {
                F64x2(self.0.$method(rhs.0))
            }
        }
    };
}
f64x2_op!(Add, add);
f64x2_op!(Sub, sub);
f64x2_op!(Mul, mul);
f64x2_op!(Div, div);

impl Lane for F64x2 {
    /// All bits set in a lane where the mask holds.
    type Mask = F64x2;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        F64x2(f64x2::splat(x))
    }
    #[inline(always)]
    fn splat_mask(m: bool) -> Self {
        F64x2::mask([m, m])
    }
    #[inline(always)]
    fn neg(self) -> Self {
        F64x2(self.0 ^ f64x2::splat(-0.0))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        F64x2(self.0.abs())
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F64x2(self.0.sqrt())
    }
    #[inline(always)]
    fn acos(self) -> Self {
        let [a, b] = self.lanes();
        F64x2::new([a.acos(), b.acos()])
    }
    #[inline(always)]
    fn sin(self) -> Self {
        let [a, b] = self.lanes();
        F64x2::new([a.sin(), b.sin()])
    }
    #[inline(always)]
    fn cos(self) -> Self {
        let [a, b] = self.lanes();
        F64x2::new([a.cos(), b.cos()])
    }
    compare!(|a, b| lt: F64x2(a.0.simd_lt(b.0)), gt: F64x2(a.0.simd_gt(b.0)),
        le: F64x2(a.0.simd_le(b.0)), ge: F64x2(a.0.simd_ge(b.0)), eq: F64x2(a.0.simd_eq(b.0)));
    #[inline(always)]
    fn select(m: F64x2, t: Self, f: Self) -> Self {
        F64x2(m.0.select(t.0, f.0))
    }
    #[inline(always)]
    fn and(a: F64x2, b: F64x2) -> F64x2 {
        F64x2(a.0 & b.0)
    }
    #[inline(always)]
    fn or(a: F64x2, b: F64x2) -> F64x2 {
        F64x2(a.0 | b.0)
    }
    #[inline(always)]
    fn not(m: F64x2) -> F64x2 {
        F64x2(!m.0)
    }
    #[inline(always)]
    fn all(m: F64x2) -> bool {
        m.0.all()
    }
    #[inline(always)]
    fn any(m: F64x2) -> bool {
        m.0.any()
    }
}

/// A pack of `LANES` numbers that the batch engine spreads independent simulations over, one
/// per lane ([`F64x2`], [`F64x4`]); masks are packs with all bits set where they hold.
pub trait Pack: Lane<Mask = Self> + Default + PartialEq {
    /// Number of lanes.
    const LANES: usize;
    /// The pack whose lane `i` is `f(i)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// The value in lane `i` (`i < LANES`).
    fn lane(self, i: usize) -> f64;
    /// Bit `i` set where mask `m` holds in lane `i`.
    fn mask_bits(m: Self) -> u32;
    /// This pack with lane `i` replaced by `x`.
    #[inline(always)]
    fn with_lane(self, i: usize, x: f64) -> Self {
        Self::from_fn(|j| if j == i { x } else { self.lane(j) })
    }
}

impl Pack for F64x2 {
    const LANES: usize = 2;
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        F64x2::new([f(0), f(1)])
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.lanes()[i]
    }
    #[inline(always)]
    fn mask_bits(m: Self) -> u32 {
        m.0.to_bitmask()
    }
}

/// All bits set: a mask lane that holds.
const TRUE_BITS: u64 = u64::MAX;

/// A pack of `$n` `f64` lanes written lane by lane (an array), so that the compiler packs them
/// into one vector register where the function that uses it is compiled for a wide enough
/// instruction set (and into several narrower registers elsewhere). Every operation is the
/// per-lane IEEE operation, as for [`F64x2`].
macro_rules! array_pack {
    ($(#[$doc:meta])* $name:ident, $n:literal, $align:literal, $mask_bits:path) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        #[repr(C, align($align))]
        pub struct $name([f64; $n]);

        impl Default for $name {
            #[inline(always)]
            fn default() -> Self {
                $name([0.0; $n])
            }
        }

        impl $name {
            #[inline(always)]
            fn map(self, f: impl Fn(f64) -> f64) -> Self {
                let mut out = self.0;
                for x in &mut out {
                    *x = f(*x);
                }
                $name(out)
            }

            #[inline(always)]
            fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
                let mut out = self.0;
                for (x, y) in out.iter_mut().zip(other.0) {
                    *x = f(*x, y);
                }
                $name(out)
            }

            #[inline(always)]
            fn bits(self, other: Self, f: impl Fn(u64, u64) -> u64) -> Self {
                self.zip(other, |a, b| f64::from_bits(f(a.to_bits(), b.to_bits())))
            }

            #[inline(always)]
            fn test(self, other: Self, f: impl Fn(f64, f64) -> bool) -> Self {
                self.zip(other, |a, b| {
                    f64::from_bits(if f(a, b) { TRUE_BITS } else { 0 })
                })
            }
        }

        array_pack!(@op $name, Add, add, +);
        array_pack!(@op $name, Sub, sub, -);
        array_pack!(@op $name, Mul, mul, *);
        array_pack!(@op $name, Div, div, /);

        impl Lane for $name {
            /// All bits set in a lane where the mask holds.
            type Mask = $name;
            #[inline(always)]
            fn splat(x: f64) -> Self {
                $name([x; $n])
            }
            #[inline(always)]
            fn splat_mask(m: bool) -> Self {
                $name([f64::from_bits(if m { TRUE_BITS } else { 0 }); $n])
            }
            #[inline(always)]
            fn neg(self) -> Self {
                self.map(|a| -a)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                self.map(f64::abs)
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                self.map(f64::sqrt)
            }
            #[inline(always)]
            fn acos(self) -> Self {
                self.map(f64::acos)
            }
            #[inline(always)]
            fn sin(self) -> Self {
                self.map(f64::sin)
            }
            #[inline(always)]
            fn cos(self) -> Self {
                self.map(f64::cos)
            }
            compare!(|a, b| lt: a.test(b, |x, y| x < y), gt: a.test(b, |x, y| x > y),
                le: a.test(b, |x, y| x <= y), ge: a.test(b, |x, y| x >= y),
                eq: a.test(b, |x, y| x == y));
            #[inline(always)]
            fn select(m: $name, t: Self, f: Self) -> Self {
                let tf = t.bits(f, |t, f| t ^ f); // t ^ f where m holds, 0 elsewhere, then ^ f
                m.bits(tf, |m, d| m & d).bits(f, |d, f| d ^ f)
            }
            #[inline(always)]
            fn select_mask(m: $name, t: $name, f: $name) -> $name {
                Self::select(m, t, f)
            }
            #[inline(always)]
            fn and(a: $name, b: $name) -> $name {
                a.bits(b, |a, b| a & b)
            }
            #[inline(always)]
            fn or(a: $name, b: $name) -> $name {
                a.bits(b, |a, b| a | b)
            }
            #[inline(always)]
            fn not(m: $name) -> $name {
                m.map(|a| f64::from_bits(!a.to_bits()))
            }
            #[inline(always)]
            fn all(m: $name) -> bool {
                $name::mask_bits(m) == (1 << $n) - 1
            }
            #[inline(always)]
            fn any(m: $name) -> bool {
                $name::mask_bits(m) != 0
            }
        }

        impl Pack for $name {
            const LANES: usize = $n;
            #[inline(always)]
            fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
                let mut out = [0.0; $n];
                for (i, x) in out.iter_mut().enumerate() {
                    *x = f(i);
                }
                $name(out)
            }
            #[inline(always)]
            fn lane(self, i: usize) -> f64 {
                self.0[i]
            }
            #[inline(always)]
            fn mask_bits(m: Self) -> u32 {
                $mask_bits(m.0)
            }
        }
    };
    (@op $name:ident, $trait:ident, $method:ident, $op:tt) => {
        impl $trait for $name {
            type Output = $name;
            #[inline(always)]
            fn $method(self, rhs: $name) -> $name {
                self.zip(rhs, |a, b| a $op b)
            }
        }
    };
}

/// The sign bits of four lanes (bit i: lane i), by two SSE2 sign-mask instructions: the
/// compiler does not find them for a lane-by-lane loop.
#[inline(always)]
fn sign_bits4(m: [f64; 4]) -> u32 {
    wide::f64x4::from_array(m).to_bitmask()
}

/// The sign bits of eight lanes (bit i: lane i).
#[inline(always)]
fn sign_bits8(m: [f64; 8]) -> u32 {
    let [a0, a1, a2, a3, b0, b1, b2, b3] = m;
    sign_bits4([a0, a1, a2, a3]) | sign_bits4([b0, b1, b2, b3]) << 4
}

#[cfg(target_arch = "x86_64")]
mod avx;
#[cfg(target_arch = "x86_64")]
pub use avx::F64x4;

#[cfg(not(target_arch = "x86_64"))]
array_pack!(
    /// Four `f64` lanes, written lane by lane (x86-64 has its own, in `lanes/avx.rs`).
    F64x4, 4, 32, sign_bits4
);
array_pack!(
    /// Eight `f64` lanes: one AVX-512 register where compiled with AVX-512F.
    F64x8, 8, 64, sign_bits8
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_match_scalar_bits() {
        let (a, b) = (F64x2::new([0.3, -0.0]), F64x2::new([-1e-300, 7.0]));
        for (i, (x, y)) in [(0.3f64, -1e-300f64), (-0.0, 7.0)].into_iter().enumerate() {
            let pick = |v: F64x2| v.lanes()[i].to_bits();
            assert_eq!(pick(a + b), (x + y).to_bits());
            assert_eq!(pick(a - b), (x - y).to_bits());
            assert_eq!(pick(a * b), (x * y).to_bits());
            assert_eq!(pick(a / b), (x / y).to_bits());
            assert_eq!(pick(a.neg()), (-x).to_bits());
            assert_eq!(pick(b.abs().sqrt()), y.abs().sqrt().to_bits());
            let m = a.lt(b);
            assert_eq!(m.mask_lanes()[i], x < y);
            assert_eq!(
                pick(F64x2::select(m, a, b)),
                if x < y { x } else { y }.to_bits()
            );
        }
        assert_eq!(F64x2::mask([true, false]).mask_lanes(), [true, false]);
        assert!(F64x2::all(F64x2::mask([true, true])));
        assert!(!F64x2::any(F64x2::mask([false, false])));
    }
}

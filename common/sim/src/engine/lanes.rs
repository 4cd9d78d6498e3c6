//! Lanes: the number type the bond kernel is written over, so that one source serves one bond
//! (`f64`), two bonds at once in the two lanes of an SSE2 register ([`F64x2`]), and two or four
//! simulations at once, one per lane ([`Pack`]: [`F64x2`], [`F64x4`]).
//!
//! Every operation is one IEEE operation per lane (add, sub, mul, div, sqrt, sign flips and
//! selections), or a per-lane call of the same libm function (acos), so a bond computed in
//! either lane of an [`F64x2`] gives bit for bit what it gives as an `f64`. Branches become
//! selections: both sides are computed and each lane keeps its own.

use std::ops::{Add, Div, Mul, Sub};

use wide::{f64x2, CmpEq, CmpGe, CmpGt, CmpLe, CmpLt};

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
    fn lt(self, other: Self) -> Self::Mask;
    fn gt(self, other: Self) -> Self::Mask;
    fn le(self, other: Self) -> Self::Mask;
    fn ge(self, other: Self) -> Self::Mask;
    fn eq(self, other: Self) -> Self::Mask;
    /// `t` in the lanes where `m` holds, else `f`.
    fn select(m: Self::Mask, t: Self, f: Self) -> Self;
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
        F64x2(f64x2::new(lanes))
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
        let m = self.0.move_mask();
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
    compare!(|a, b| lt: F64x2(a.0.cmp_lt(b.0)), gt: F64x2(a.0.cmp_gt(b.0)),
        le: F64x2(a.0.cmp_le(b.0)), ge: F64x2(a.0.cmp_ge(b.0)), eq: F64x2(a.0.cmp_eq(b.0)));
    #[inline(always)]
    fn select(m: F64x2, t: Self, f: Self) -> Self {
        F64x2(m.0.blend(t.0, f.0))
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
        m.0.move_mask() as u32
    }
}

/// Four `f64` lanes, written lane by lane so that the compiler packs them into one AVX register
/// where the function is compiled with AVX2 (and into two SSE2 registers elsewhere). Every
/// operation is the per-lane IEEE operation, as for [`F64x2`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub struct F64x4([f64; 4]);

/// All bits set: a mask lane that holds.
const TRUE_BITS: u64 = u64::MAX;

impl F64x4 {
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let a = self.0;
        F64x4([f(a[0]), f(a[1]), f(a[2]), f(a[3])])
    }

    #[inline(always)]
    fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let (a, b) = (self.0, other.0);
        F64x4([f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])])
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

macro_rules! f64x4_op {
    ($trait:ident, $method:ident, $op:tt) => {
        impl $trait for F64x4 {
            type Output = F64x4;
            #[inline(always)]
            fn $method(self, rhs: F64x4) -> F64x4 {
                self.zip(rhs, |a, b| a $op b)
            }
        }
    };
}
f64x4_op!(Add, add, +);
f64x4_op!(Sub, sub, -);
f64x4_op!(Mul, mul, *);
f64x4_op!(Div, div, /);

impl Lane for F64x4 {
    /// All bits set in a lane where the mask holds.
    type Mask = F64x4;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        F64x4([x; 4])
    }
    #[inline(always)]
    fn splat_mask(m: bool) -> Self {
        F64x4([f64::from_bits(if m { TRUE_BITS } else { 0 }); 4])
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
    compare!(|a, b| lt: a.test(b, |x, y| x < y), gt: a.test(b, |x, y| x > y),
        le: a.test(b, |x, y| x <= y), ge: a.test(b, |x, y| x >= y), eq: a.test(b, |x, y| x == y));
    #[inline(always)]
    fn select(m: F64x4, t: Self, f: Self) -> Self {
        let tf = t.bits(f, |t, f| t ^ f); // t ^ f where m holds, 0 elsewhere, then ^ f
        m.bits(tf, |m, d| m & d).bits(f, |d, f| d ^ f)
    }
    #[inline(always)]
    fn and(a: F64x4, b: F64x4) -> F64x4 {
        a.bits(b, |a, b| a & b)
    }
    #[inline(always)]
    fn or(a: F64x4, b: F64x4) -> F64x4 {
        a.bits(b, |a, b| a | b)
    }
    #[inline(always)]
    fn not(m: F64x4) -> F64x4 {
        m.map(|a| f64::from_bits(!a.to_bits()))
    }
    #[inline(always)]
    fn all(m: F64x4) -> bool {
        F64x4::mask_bits(m) == 0b1111
    }
    #[inline(always)]
    fn any(m: F64x4) -> bool {
        F64x4::mask_bits(m) != 0
    }
}

impl Pack for F64x4 {
    const LANES: usize = 4;
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        F64x4([f(0), f(1), f(2), f(3)])
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.0[i]
    }
    #[inline(always)]
    fn mask_bits(m: Self) -> u32 {
        let sign = |i: usize| (m.0[i].to_bits() >> 63) as u32;
        sign(0) | sign(1) << 1 | sign(2) << 2 | sign(3) << 3
    }
}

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

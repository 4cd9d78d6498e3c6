//! Vector and quaternion arithmetic of the engine.
//!
//! Every function is its namesake in the reference engine (`Utils/Vec3D.h`), with the same
//! operations in the same order, including the reference's approximations (the √ shortcut of
//! `ToRotationVector`, the first-order quaternion of `FromAngleToPosX`) and its way of dividing
//! (a vector divided by s is multiplied by 1/s). Algebraically equal but cheaper forms (rotation
//! matrices, half-angle identities) round differently and are not used with [`Trig::Libm`]: the
//! `paper` profile reproduces the reference bit for bit. [`Trig::Own`] (the `physical` profile)
//! takes the engine's own arccosine and the half-angle identities ([`super::trig`]).

use crate::engine::lanes::Lane;
pub use crate::engine::trig::Trig;

/// A 3-vector (x, y, z), of numbers or of lane packs.
pub type V3<L = f64> = [L; 3];

/// The reference's π macro (`PI` in Vec3D.h), used only in `FromAngleToPosX`'s 180° test.
#[allow(clippy::approx_constant)] // the reference's truncated value, on purpose
const PI_MACRO: f64 = 3.14159265358979;
/// The π the reference writes in its time-step rule and waveform (`3.1415926`).
#[allow(clippy::approx_constant)] // the reference's truncated value, on purpose
pub const REFERENCE_PI: f64 = 3.1415926;
/// The same literal as a `float` (`3.1415926f` in `getNewScale`).
#[allow(clippy::approx_constant)] // the reference's truncated value, on purpose
pub const REFERENCE_PI_F32: f32 = 3.1415926;
/// Angles below this get small-angle approximations (`SMALL_ANGLE_RAD`, PREC_MED), in rad.
pub const SMALL_ANGLE_RAD: f64 = 1.732e-2;
/// Anything below this angle counts as zero (`DISCARD_ANGLE_RAD`, PREC_MED), in rad.
const DISCARD_ANGLE_RAD: f64 = 1e-7;
/// Quaternion w above which acos(w) is replaced by √(2 − 2w) (`W_THRESH_ACOS2SQRT`).
const W_THRESH_ACOS2SQRT: f64 = 0.9988;
/// How far a value must pass a threshold to switch back (`VEC3D_HYSTERESIS_FACTOR`).
pub const HYSTERESIS_FACTOR: f64 = 1.1;

/// Squared-length threshold of the √ shortcut for acos (`SLTHRESH_ACOS2SQRT`).
#[inline]
fn slthresh_acos2sqrt() -> f64 {
    1.0 - W_THRESH_ACOS2SQRT * W_THRESH_ACOS2SQRT
}

#[inline(always)]
pub fn sub<L: Lane>(a: V3<L>, b: V3<L>) -> V3<L> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline(always)]
pub fn length2<L: Lane>(v: V3<L>) -> L {
    v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
}

#[inline(always)]
pub fn length<L: Lane>(v: V3<L>) -> L {
    length2(v).sqrt()
}

/// Per-lane choice between two vectors.
#[inline(always)]
pub fn select3<L: Lane>(m: L::Mask, t: V3<L>, f: V3<L>) -> V3<L> {
    [
        L::select(m, t[0], f[0]),
        L::select(m, t[1], f[1]),
        L::select(m, t[2], f[2]),
    ]
}

/// A unit quaternion (w, x, y, z) for orientations, of numbers or of lane packs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quat<L = f64> {
    pub w: L,
    pub x: L,
    pub y: L,
    pub z: L,
}

impl Quat {
    /// No rotation.
    #[cfg(test)]
    pub const IDENTITY: Quat = Quat {
        w: 1.0,
        x: 0.0,
        y: 0.0,
        z: 0.0,
    };

    /// The quaternion of a rotation vector (`FromRotationVector`).
    #[cfg(test)]
    pub fn from_rotation_vector(v: V3) -> Quat {
        let mut axis = v;
        let angle = length(axis);
        if angle > 0.0 {
            axis = [axis[0] / angle, axis[1] / angle, axis[2] / angle];
        }
        let a = angle * 0.5;
        let s = a.sin();
        Quat {
            w: a.cos(),
            x: axis[0] * s,
            y: axis[1] * s,
            z: axis[2] * s,
        }
    }
}

impl<L: Lane> Quat<L> {
    /// No rotation (in every lane).
    #[inline(always)]
    pub fn identity() -> Quat<L> {
        let (zero, one) = (L::splat(0.0), L::splat(1.0));
        Quat::new(one, zero, zero, zero)
    }

    /// Normalise; snap to identity when w reaches 1 (`NormalizeFast`). Both branches of the
    /// reference become per-lane selections (a zero length keeps the quaternion as it is).
    #[inline(always)]
    pub fn normalize_fast(self) -> Quat<L> {
        let l = (self.x * self.x + self.y * self.y + self.z * self.z + self.w * self.w).sqrt();
        let li = L::splat(1.0) / l;
        let scaled = Quat::new(self.w * li, self.x * li, self.y * li, self.z * li);
        let q = Quat::select(L::not(l.eq(L::splat(0.0))), scaled, self);
        Quat::select(q.w.ge(L::splat(1.0)), Quat::identity(), q)
    }

    #[inline(always)]
    pub fn new(w: L, x: L, y: L, z: L) -> Quat<L> {
        Quat { w, x, y, z }
    }

    /// Hamilton product `self * f`.
    #[inline(always)]
    pub fn mul(self, f: Quat<L>) -> Quat<L> {
        let Quat { w, x, y, z } = self;
        Quat {
            w: w * f.w - x * f.x - y * f.y - z * f.z,
            x: w * f.x + x * f.w + y * f.z - z * f.y,
            y: w * f.y - x * f.z + y * f.w + z * f.x,
            z: w * f.z + x * f.y - y * f.x + z * f.w,
        }
    }

    #[inline(always)]
    pub fn conjugate(self) -> Quat<L> {
        Quat {
            w: self.w,
            x: self.x.neg(),
            y: self.y.neg(),
            z: self.z.neg(),
        }
    }

    /// Every component times `f`.
    #[inline(always)]
    pub fn scaled(self, f: L) -> Quat<L> {
        Quat {
            w: self.w * f,
            x: self.x * f,
            y: self.y * f,
            z: self.z * f,
        }
    }

    /// Per-lane choice between two quaternions.
    #[inline(always)]
    pub fn select(m: L::Mask, t: Quat<L>, f: Quat<L>) -> Quat<L> {
        Quat {
            w: L::select(m, t.w, f.w),
            x: L::select(m, t.x, f.x),
            y: L::select(m, t.y, f.y),
            z: L::select(m, t.z, f.z),
        }
    }

    /// Rotate `f` by the inverse of this quaternion, q*·f·q (`RotateVec3DInv`): two quaternion
    /// products.
    #[inline(always)]
    pub fn rotate_inv(self, f: V3<L>) -> V3<L> {
        let Quat { w, x, y, z } = self;
        let tw = x * f[0] + y * f[1] + z * f[2];
        let tx = w * f[0] - y * f[2] + z * f[1];
        let ty = w * f[1] + x * f[2] - z * f[0];
        let tz = w * f[2] - x * f[1] + y * f[0];
        [
            tw * x + tx * w + ty * z - tz * y,
            tw * y - tx * z + ty * w + tz * x,
            tw * z + tx * y - ty * x + tz * w,
        ]
    }

    /// The rotation vector (axis · angle) of this quaternion (`ToRotationVector`): the vector
    /// part times 2·acos(w)/√(1 − w²), or for 1 − w² below `SLTHRESH_ACOS2SQRT` times the
    /// reference's approximation 2·√((2 − 2w)/(1 − w²)); zero when 1 − w² ≤ 0. The acos (of
    /// `trig`) runs only when some lane needs it.
    #[inline(always)]
    pub fn to_rotation_vector(self, trig: Trig) -> V3<L> {
        let (zero, one, two) = (L::splat(0.0), L::splat(1.0), L::splat(2.0));
        let square_length = one - self.w * self.w;
        let w = L::select(self.w.gt(one), one, self.w);
        let doubled = [self.x * two, self.y * two, self.z * two];
        let near = square_length.lt(L::splat(slthresh_acos2sqrt()));
        let root = ((two - two * w) / square_length).sqrt();
        let mut v = [doubled[0] * root, doubled[1] * root, doubled[2] * root];
        if !L::all(near) {
            let angle = trig.acos(w);
            let inv = one / square_length.sqrt();
            let far = [
                inv * (doubled[0] * angle),
                inv * (doubled[1] * angle),
                inv * (doubled[2] * angle),
            ];
            v = select3(near, v, far);
        }
        select3(square_length.le(zero), [zero; 3], v)
    }

    /// The quaternion that rotates `v` onto +x (`FromAngleToPosX`), identity for a zero vector.
    ///
    /// A vector within `SMALL_ANGLE_RAD` of +x (in y/x and z/x) gets the reference's
    /// first-order quaternion (1 − (y² + z²)/2, 0, z/2x, −y/2x); otherwise v is normalised,
    /// θ = acos(n_x), and the quaternion is (cos θ/2, 0, sin θ/2 · axis), or the 180° turn
    /// (0, 0, 1, 0) when θ > π − `DISCARD_ANGLE_RAD`. Each case is computed only when some
    /// lane needs it. With [`Trig::Own`], cos θ/2 = √((1 + n_x)/2) and sin θ/2 = √((1 − n_x)/2),
    /// and the 180° test is n_x < cos(π − `DISCARD_ANGLE_RAD`).
    #[inline(always)]
    pub fn from_angle_to_pos_x(v: V3<L>, trig: Trig) -> Quat<L> {
        let (zero, one, half) = (L::splat(0.0), L::splat(1.0), L::splat(0.5));
        let y_over_x = v[1] / v[0];
        let z_over_x = v[2] / v[0];
        let (lo, hi) = (L::splat(-SMALL_ANGLE_RAD), L::splat(SMALL_ANGLE_RAD));
        let first_order = L::and(
            L::and(y_over_x.lt(hi), y_over_x.gt(lo)),
            L::and(z_over_x.lt(hi), z_over_x.gt(lo)),
        );
        let y = half * z_over_x;
        let z = L::splat(-0.5) * y_over_x;
        let mut q = Quat {
            w: one + half * (y.neg() * y - z * z),
            x: zero,
            y,
            z,
        };
        if !L::all(first_order) {
            let l = length(v);
            let li = one / l;
            let positive = l.gt(zero);
            let n = [
                L::select(positive, v[0] * li, v[0]),
                L::select(positive, v[1] * li, v[1]),
                L::select(positive, v[2] * li, v[2]),
            ];
            let axis_mag_inv = one / (n[2] * n[2] + n[1] * n[1]).sqrt();
            let (c, s, antiparallel) = match trig {
                Trig::Libm => {
                    let theta = n[0].acos();
                    let a = half * theta;
                    (
                        a.cos(),
                        a.sin(),
                        theta.gt(L::splat(PI_MACRO - DISCARD_ANGLE_RAD)),
                    )
                }
                Trig::Own => (
                    ((one + n[0]) * half).sqrt(),
                    ((one - n[0]) * half).sqrt(),
                    n[0].lt(L::splat((PI_MACRO - DISCARD_ANGLE_RAD).cos())),
                ),
            };
            let turn = Quat {
                w: c,
                x: zero,
                y: n[2] * axis_mag_inv * s,
                z: n[1].neg() * axis_mag_inv * s,
            };
            let turn = Quat::select(antiparallel, Quat::new(zero, zero, one, zero), turn);
            q = Quat::select(first_order, q, turn);
        }
        let is_zero = L::and(L::and(v[0].eq(zero), v[1].eq(zero)), v[2].eq(zero));
        if L::any(is_zero) {
            Quat::select(is_zero, Quat::identity(), q)
        } else {
            q
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: V3, b: V3, tol: f64) -> bool {
        let scale = length(a).max(length(b)).max(1e-300);
        (0..3).all(|k| (a[k] - b[k]).abs() <= tol * scale)
    }

    fn sample_quats() -> Vec<Quat> {
        let mut out = vec![Quat::IDENTITY];
        for v in [
            [0.3, -0.2, 0.1],
            [1e-4, 2e-4, -3e-5],
            [0.0, 0.0, 1.2],
            [0.01, 0.005, -0.007],
            [2.5, 0.4, -1.0],
            [3e-9, 0.0, 1e-9],
        ] {
            out.push(Quat::from_rotation_vector(v));
        }
        // A slightly non-unit quaternion, as the first-order `FromAngleToPosX` produces.
        out.push(Quat::new(1.0 - 2e-5, 0.0, 0.004, -0.003));
        out
    }

    #[test]
    fn rotating_back_undoes_a_rotation_and_keeps_lengths() {
        for q in sample_quats().into_iter().take(7) {
            for v in [[1.0, 0.0, 0.0], [0.05, -0.001, 0.002], [-3.0, 7.0, 0.5]] {
                let r = q.rotate_inv(v);
                assert!(
                    (length(r) - length(v)).abs() <= 1e-14 * length(v),
                    "{q:?} {v:?}"
                );
                assert!(close(q.conjugate().rotate_inv(r), v, 1e-14), "{q:?} {v:?}");
            }
        }
    }

    const TRIGS: [Trig; 2] = [Trig::Libm, Trig::Own];

    #[test]
    fn rotation_vectors_of_the_samples_round_trip() {
        for (q, trig) in sample_quats().into_iter().take(7).zip(TRIGS.iter().cycle()) {
            let back = Quat::from_rotation_vector(q.to_rotation_vector(*trig));
            let d = [back.w - q.w, back.x - q.x, back.y - q.y, back.z - q.z];
            assert!(d.iter().all(|c| c.abs() < 1e-7), "{q:?} -> {back:?}");
        }
    }

    #[test]
    fn rotation_vector_round_trip() {
        for trig in TRIGS {
            for v in [[0.3, -0.2, 0.1], [1e-4, 2e-4, -3e-5], [0.0, 0.0, 1.2]] {
                let q = Quat::from_rotation_vector(v);
                let back = q.to_rotation_vector(trig);
                for a in 0..3 {
                    assert!((back[a] - v[a]).abs() < 1e-5, "{v:?} -> {back:?}");
                }
            }
        }
    }

    /// The engine's own trigonometry is the reference's to within a few ulp: the rotation
    /// vectors and the turns onto +x agree to 1e-14 relative.
    #[test]
    fn own_trigonometry_agrees_with_libm() {
        for q in sample_quats() {
            let (libm, own) = (
                q.to_rotation_vector(Trig::Libm),
                q.to_rotation_vector(Trig::Own),
            );
            assert!(close(libm, own, 1e-14), "{q:?}: {libm:?} {own:?}");
        }
        for v in [
            [1.0, 0.3, -0.4],
            [0.2, -0.5, 0.1],
            [-1.0, 0.2, 0.3],
            [0.01, 0.9, 0.0],
        ] {
            let (a, b) = (
                Quat::from_angle_to_pos_x(v, Trig::Libm),
                Quat::from_angle_to_pos_x(v, Trig::Own),
            );
            let d = [a.w - b.w, a.x - b.x, a.y - b.y, a.z - b.z];
            assert!(d.iter().all(|c| c.abs() < 1e-14), "{v:?}: {a:?} {b:?}");
        }
    }

    #[test]
    fn to_pos_x_aligns() {
        for (v, trig) in [[1.0, 0.3, -0.4], [0.05, 0.0001, 0.0002], [0.2, -0.5, 0.1]]
            .into_iter()
            .flat_map(|v| TRIGS.map(|t| (v, t)))
        {
            let q = Quat::from_angle_to_pos_x(v, trig);
            // rotate v by q: q v q*  ==  rotate_inv by q*
            let r = q.conjugate().rotate_inv(v);
            assert!(
                r[1].abs() < 1e-4 * length(v) && r[2].abs() < 1e-4 * length(v),
                "{r:?}"
            );
            assert!(r[0] > 0.0);
        }
    }
}

//! Vector, matrix and quaternion arithmetic of the engine.
//!
//! Every function computes the same quantity as its namesake in the reference engine
//! (`Utils/Vec3D.h`, `Utils/Quat3D.h`), including the reference's approximations (the √ shortcut
//! of `ToRotationVector`, the first-order quaternion of `FromAngleToPosX`), but through an
//! algebraically equal, cheaper form where one exists: a rotation matrix instead of two
//! quaternion products per rotated vector, half-angle identities instead of acos/sin/cos. The
//! results differ from the reference's only by rounding (~1e-16 relative), far inside the 1e-6 m
//! conformance tolerance; the conformance test checks this on every case.

use crate::engine::lanes::Lane;

/// A 3-vector (x, y, z), of numbers or of lane packs.
pub type V3<L = f64> = [L; 3];

/// The reference's π macro (`PI` in Vec3D.h), used only in the 180° test (see
/// `ANTIPARALLEL_COS`).
#[cfg(test)]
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
/// Anything below this angle counts as zero (`DISCARD_ANGLE_RAD`), in rad.
#[cfg(test)]
const DISCARD_ANGLE_RAD: f64 = 1e-7;
/// `FromAngleToPosX` treats a vector within `DISCARD_ANGLE_RAD` of −x as exactly antiparallel:
/// acos(n_x) > π − δ, i.e. n_x < cos(π − δ) = −cos(δ) (with the reference's truncated π,
/// whose error 3e-15 is far below δ; the test is never met by a sane simulation).
const ANTIPARALLEL_COS: f64 = -0.999_999_999_999_995;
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

/// A 3×3 matrix, by rows.
pub type M3<L = f64> = [[L; 3]; 3];

/// `m · v`.
#[inline(always)]
pub fn mat_vec<L: Lane>(m: &M3<L>, v: V3<L>) -> V3<L> {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

/// `mᵀ · v`.
#[inline(always)]
pub fn mat_t_vec<L: Lane>(m: &M3<L>, v: V3<L>) -> V3<L> {
    [
        m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
        m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
        m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
    ]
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

    /// Rotate `f` by the inverse of this quaternion (`RotateVec3DInv`), by two quaternion
    /// products as the reference does (kept as the test oracle for [`Quat::sandwich_matrix`]).
    #[cfg(test)]
    pub fn rotate_inv(self, f: V3) -> V3 {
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

    /// The reference's `FromAngleToPosX` (acos, sin, cos), the test oracle for the fast form.
    #[cfg(test)]
    fn from_angle_to_pos_x_reference(v: V3) -> Quat {
        if v == [0.0; 3] {
            return Quat::IDENTITY;
        }
        let (first_order, q) = Quat::first_order_to_pos_x(v);
        if first_order {
            return q;
        }
        let l = length(v);
        let n = [v[0] / l, v[1] / l, v[2] / l];
        let theta = n[0].acos();
        if theta > PI_MACRO - DISCARD_ANGLE_RAD {
            return Quat::new(0.0, 0.0, 1.0, 0.0);
        }
        let axis_mag_inv = 1.0 / (n[2] * n[2] + n[1] * n[1]).sqrt();
        let a = 0.5 * theta;
        let s = a.sin();
        Quat {
            w: a.cos(),
            x: 0.0,
            y: n[2] * axis_mag_inv * s,
            z: -n[1] * axis_mag_inv * s,
        }
    }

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

    /// The matrix S of the sandwich product v ↦ q·v·q*, in its homogeneous form: a rotation
    /// for a unit q, and for any q exactly the map the reference's two quaternion products
    /// compute (a rotation scaled by |q|²). `RotateVec3D(v)` is S·v and `RotateVec3DInv(v)`,
    /// q*·v·q, is Sᵀ·v. Building S once costs about as much as one quaternion rotation; every
    /// further vector then costs 9 products instead of 24.
    #[inline(always)]
    pub fn sandwich_matrix(self) -> M3<L> {
        let Quat { w, x, y, z } = self;
        let two = L::splat(2.0);
        let (ww, xx, yy, zz) = (w * w, x * x, y * y, z * z);
        let (wx, wy, wz) = (w * x, w * y, w * z);
        let (xy, xz, yz) = (x * y, x * z, y * z);
        [
            [ww + xx - yy - zz, two * (xy - wz), two * (xz + wy)],
            [two * (xy + wz), ww - xx + yy - zz, two * (yz - wx)],
            [two * (xz - wy), two * (yz + wx), ww - xx - yy + zz],
        ]
    }

    /// The rotation vector (axis · angle) of this quaternion (`ToRotationVector`).
    ///
    /// The reference scales the vector part by 2·acos(w)/√(1 − w²), and for w > 0.9988 by its
    /// approximation 2·√((2 − 2w)/(1 − w²)). Since 1 − w² = (1 − w)(1 + w), the latter is
    /// 2·√(2/(1 + w)): the same value without the cancellation in 1 − w², and no acos (which
    /// runs only when some lane needs it).
    #[inline(always)]
    pub fn to_rotation_vector(self) -> V3<L> {
        let (one, two) = (L::splat(1.0), L::splat(2.0));
        let square_length = one - self.w * self.w;
        // square_length > 0 implies |w| < 1, so the reference's clamp of w to 1 never applies.
        let near = square_length.lt(L::splat(slthresh_acos2sqrt()));
        let mut f = two * (two / (one + self.w)).sqrt();
        if !L::all(near) {
            let far = two * self.w.acos() / square_length.sqrt();
            f = L::select(near, f, far);
        }
        let v = [self.x * f, self.y * f, self.z * f];
        select3(square_length.le(L::splat(0.0)), [L::splat(0.0); 3], v)
    }

    /// The reference's first-order `FromAngleToPosX` for a vector within `SMALL_ANGLE_RAD` of
    /// +x (in y/x and z/x): whether it applies, and the (not quite unit) quaternion
    /// (1 − (y² + z²)/2, 0, z/2x, −y/2x).
    #[inline(always)]
    fn first_order_to_pos_x(v: V3<L>) -> (L::Mask, Quat<L>) {
        let y_over_x = v[1] / v[0];
        let z_over_x = v[2] / v[0];
        let (lo, hi) = (L::splat(-SMALL_ANGLE_RAD), L::splat(SMALL_ANGLE_RAD));
        let applies = L::and(
            L::and(y_over_x.lt(hi), y_over_x.gt(lo)),
            L::and(z_over_x.lt(hi), z_over_x.gt(lo)),
        );
        let half = L::splat(0.5);
        let y = half * z_over_x;
        let z = L::splat(-0.5) * y_over_x;
        let q = Quat {
            w: L::splat(1.0) + half * (y.neg() * y - z * z),
            x: L::splat(0.0),
            y,
            z,
        };
        (applies, q)
    }

    /// The quaternion that rotates `v` onto +x (`FromAngleToPosX`), identity for a zero vector.
    ///
    /// Like the reference, a vector within `SMALL_ANGLE_RAD` of +x gets the first-order
    /// quaternion. Otherwise the reference normalises v, takes θ = acos(n_x) and builds
    /// (cos θ/2, 0, sin θ/2 · axis); the same unit quaternion is (L + v_x, 0, v_z, −v_y)/√(2L(L +
    /// v_x)) with L = |v|, which needs one square root instead of acos, sin and cos. L + v_x is
    /// formed as (v_y² + v_z²)/(L − v_x) when v_x < 0, so a nearly antiparallel vector keeps its
    /// accuracy.
    #[inline(always)]
    pub fn from_angle_to_pos_x(v: V3<L>) -> Quat<L> {
        let (zero, one) = (L::splat(0.0), L::splat(1.0));
        let (first_order, first) = Quat::first_order_to_pos_x(v);
        // Each special case is computed only when some lane needs it.
        let q = if L::all(first_order) {
            first
        } else {
            let l = length(v);
            let ahead = v[0].ge(zero);
            let h = if L::all(ahead) {
                l + v[0]
            } else {
                let lateral2 = v[1] * v[1] + v[2] * v[2];
                L::select(ahead, l + v[0], lateral2 / (l - v[0]))
            };
            let inv = one / (L::splat(2.0) * l * h).sqrt();
            let mut exact = Quat {
                w: h * inv,
                x: zero,
                y: v[2] * inv,
                z: v[1].neg() * inv,
            };
            let antiparallel = v[0].lt(L::splat(ANTIPARALLEL_COS) * l);
            if L::any(antiparallel) {
                exact = Quat::select(antiparallel, Quat::new(zero, zero, one, zero), exact);
            }
            Quat::select(first_order, first, exact)
        };
        let is_zero = L::and(L::and(v[0].eq(zero), v[1].eq(zero)), v[2].eq(zero));
        if L::any(is_zero) {
            Quat::select(is_zero, Quat::new(one, zero, zero, zero), q)
        } else {
            q
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference's `ToRotationVector`, the oracle of the fast form.
    fn rotation_vector_reference(q: Quat) -> V3 {
        let square_length = 1.0 - q.w * q.w;
        if square_length <= 0.0 {
            return [0.0; 3];
        }
        let w = if q.w > 1.0 { 1.0 } else { q.w };
        if square_length < slthresh_acos2sqrt() {
            let f = ((2.0 - 2.0 * w) / square_length).sqrt();
            [q.x * 2.0 * f, q.y * 2.0 * f, q.z * 2.0 * f]
        } else {
            let a = w.acos();
            let inv = 1.0 / square_length.sqrt();
            [
                q.x * 2.0 * a * inv,
                q.y * 2.0 * a * inv,
                q.z * 2.0 * a * inv,
            ]
        }
    }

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
    fn sandwich_matrix_matches_quaternion_products() {
        for q in sample_quats() {
            let m = q.sandwich_matrix();
            for v in [[1.0, 0.0, 0.0], [0.05, -0.001, 0.002], [-3.0, 7.0, 0.5]] {
                assert!(
                    close(mat_t_vec(&m, v), q.rotate_inv(v), 1e-15),
                    "{q:?} {v:?}"
                );
                assert!(
                    close(mat_vec(&m, v), q.conjugate().rotate_inv(v), 1e-15),
                    "{q:?} {v:?}"
                );
            }
        }
    }

    #[test]
    fn rotation_vector_matches_the_reference_formula() {
        for q in sample_quats() {
            let (fast, slow) = (q.to_rotation_vector(), rotation_vector_reference(q));
            // The reference's 1 − w² loses digits for tiny angles; the fast form does not.
            assert!(close(fast, slow, 1e-8), "{q:?}: {fast:?} vs {slow:?}");
        }
    }

    #[test]
    fn to_pos_x_matches_the_reference_formula() {
        for v in [
            [1.0, 0.3, -0.4],
            [0.05, 0.0001, 0.0002],
            [0.05, 0.003, -0.0001],
            [0.2, -0.5, 0.1],
            [-0.3, 0.2, 0.1],
            [-1.0, 1e-6, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0],
        ] {
            let (fast, slow) = (
                Quat::from_angle_to_pos_x(v),
                Quat::from_angle_to_pos_x_reference(v),
            );
            let d = [fast.w - slow.w, fast.y - slow.y, fast.z - slow.z];
            assert!(
                fast.x == 0.0 && length(d) < 1e-9,
                "{v:?}: {fast:?} vs {slow:?}"
            );
        }
        assert!(ANTIPARALLEL_COS == (PI_MACRO - DISCARD_ANGLE_RAD).cos());
    }

    #[test]
    fn rotation_vector_round_trip() {
        for v in [[0.3, -0.2, 0.1], [1e-4, 2e-4, -3e-5], [0.0, 0.0, 1.2]] {
            let q = Quat::from_rotation_vector(v);
            let back = q.to_rotation_vector();
            for a in 0..3 {
                assert!((back[a] - v[a]).abs() < 1e-5, "{v:?} -> {back:?}");
            }
        }
    }

    #[test]
    fn to_pos_x_aligns() {
        for v in [[1.0, 0.3, -0.4], [0.05, 0.0001, 0.0002], [0.2, -0.5, 0.1]] {
            let q = Quat::from_angle_to_pos_x(v);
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

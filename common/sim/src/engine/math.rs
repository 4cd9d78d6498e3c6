//! Vector and quaternion arithmetic with the reference engine's operation order.
//!
//! The paper profile must match the reference to 1e-6 m after chaotic-free but branchy dynamics
//! (small/large-angle bonds, collision rebuilds), so every formula here evaluates its terms in the
//! order of `Utils/Vec3D.h` of the reference: the same operations give the same rounding.

/// A 3-vector (x, y, z).
pub type V3 = [f64; 3];

/// The reference's π macro (`PI` in Vec3D.h), used only in the 180° test.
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

#[inline]
pub fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub fn length2(v: V3) -> f64 {
    v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
}

#[inline]
pub fn length(v: V3) -> f64 {
    length2(v).sqrt()
}

/// A unit quaternion (w, x, y, z) for orientations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quat {
    pub w: f64,
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Quat {
    /// No rotation.
    pub const IDENTITY: Quat = Quat {
        w: 1.0,
        x: 0.0,
        y: 0.0,
        z: 0.0,
    };

    #[inline]
    pub fn new(w: f64, x: f64, y: f64, z: f64) -> Quat {
        Quat { w, x, y, z }
    }

    /// Hamilton product `self * f`.
    #[inline]
    pub fn mul(self, f: Quat) -> Quat {
        let Quat { w, x, y, z } = self;
        Quat {
            w: w * f.w - x * f.x - y * f.y - z * f.z,
            x: w * f.x + x * f.w + y * f.z - z * f.y,
            y: w * f.y - x * f.z + y * f.w + z * f.x,
            z: w * f.z + x * f.y - y * f.x + z * f.w,
        }
    }

    #[inline]
    pub fn conjugate(self) -> Quat {
        Quat {
            w: self.w,
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }

    /// Every component times `f`.
    #[inline]
    pub fn scaled(self, f: f64) -> Quat {
        Quat {
            w: self.w * f,
            x: self.x * f,
            y: self.y * f,
            z: self.z * f,
        }
    }

    /// Rotate `f` by the inverse of this quaternion (`RotateVec3DInv`).
    #[inline]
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

    /// The rotation vector (axis · angle) of this quaternion (`ToRotationVector`), with the
    /// reference's √(2 − 2w) shortcut for small angles.
    #[inline]
    pub fn to_rotation_vector(self) -> V3 {
        let square_length = 1.0 - self.w * self.w;
        if square_length <= 0.0 {
            return [0.0; 3];
        }
        let w = if self.w > 1.0 { 1.0 } else { self.w };
        if square_length < slthresh_acos2sqrt() {
            let f = ((2.0 - 2.0 * w) / square_length).sqrt();
            [self.x * 2.0 * f, self.y * 2.0 * f, self.z * 2.0 * f]
        } else {
            let a = w.acos();
            let inv = 1.0 / square_length.sqrt();
            [
                self.x * 2.0 * a * inv,
                self.y * 2.0 * a * inv,
                self.z * 2.0 * a * inv,
            ]
        }
    }

    /// The quaternion that rotates `v` onto +x (`FromAngleToPosX`), identity for a zero vector.
    #[inline]
    pub fn from_angle_to_pos_x(v: V3) -> Quat {
        if v == [0.0; 3] {
            return Quat::IDENTITY;
        }
        let y_over_x = v[1] / v[0];
        let z_over_x = v[2] / v[0];
        if y_over_x < SMALL_ANGLE_RAD
            && y_over_x > -SMALL_ANGLE_RAD
            && z_over_x < SMALL_ANGLE_RAD
            && z_over_x > -SMALL_ANGLE_RAD
        {
            let y = 0.5 * z_over_x;
            let z = -0.5 * y_over_x;
            return Quat {
                w: 1.0 + 0.5 * (-y * y - z * z),
                x: 0.0,
                y,
                z,
            };
        }
        let mut n = v;
        let l = length(n);
        if l > 0.0 {
            let li = 1.0 / l;
            n = [n[0] * li, n[1] * li, n[2] * li];
        }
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

    /// Normalise; snap to identity when w reaches 1 (`NormalizeFast`).
    #[inline]
    pub fn normalize_fast(self) -> Quat {
        let l = (self.x * self.x + self.y * self.y + self.z * self.z + self.w * self.w).sqrt();
        let mut q = self;
        if l != 0.0 {
            let li = 1.0 / l;
            q = Quat {
                w: q.w * li,
                x: q.x * li,
                y: q.y * li,
                z: q.z * li,
            };
        }
        if q.w >= 1.0 {
            Quat::IDENTITY
        } else {
            q
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

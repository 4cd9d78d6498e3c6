//! The permanent (beam) bond: forces and moments from the two voxels' poses and sizes
//! (`CVXS_BondInternal::CalcLinForce`, design/physics.md sections 3-4).

use crate::engine::math::{sub, Quat, HYSTERESIS_FACTOR, SMALL_ANGLE_RAD, V3};
use crate::engine::topology::{Axis, BondConst};

/// Small-angle test on the bend ratio (|d̃_y| + |d̃_z|)/d̃_x (`SA_BOND_BEND_RAD`, PREC_MED).
const SA_BOND_BEND_RAD: f64 = 0.05;
/// Small-angle test on the extension ratio d̃_x/ℓ₀ (`SA_BOND_EXT_PERC`).
const SA_BOND_EXT_PERC: f64 = 1.30;

/// Quaternion w thresholds of the small/smallish angle tests, computed once per run.
#[derive(Clone, Copy, Debug)]
pub struct AngleThresholds {
    small_w: f64,
    smallish_w: f64,
}

impl AngleThresholds {
    pub fn new() -> Self {
        AngleThresholds {
            small_w: (SMALL_ANGLE_RAD * 0.5).cos(),
            smallish_w: (HYSTERESIS_FACTOR * SMALL_ANGLE_RAD * 0.5).cos(),
        }
    }
}

/// Per-bond state that survives from step to step.
#[derive(Clone, Copy, Debug)]
pub struct BondMemory {
    /// Small-angle mode (the reference starts every bond in it).
    pub small_angle: bool,
    /// Previous Δ, θ₁, θ₂ for the finite-difference damping.
    pub last_pos2: V3,
    pub last_angle1: V3,
    pub last_angle2: V3,
}

impl Default for BondMemory {
    fn default() -> Self {
        BondMemory {
            small_angle: true,
            last_pos2: [0.0; 3],
            last_angle1: [0.0; 3],
            last_angle2: [0.0; 3],
        }
    }
}

/// What one bond update produces, in world axes.
#[derive(Clone, Copy, Debug, Default)]
pub struct BondOutput {
    pub force1: V3,
    pub force2: V3,
    pub moment1: V3,
    pub moment2: V3,
    /// Engineering strain Δ_x / L_b (the divergence test reads it).
    pub strain: f64,
}

#[inline]
fn quat_to_x(axis: Axis, q: Quat) -> Quat {
    let [x, y, z] = axis.to_x([q.x, q.y, q.z]);
    Quat { w: q.w, x, y, z }
}

/// Compute one bond. `damping` is `Some((½·ζ_b, 1/dt))` when damping applies this step (the
/// reference skips it while dt is still 0, i.e. in step 1).
#[allow(clippy::too_many_arguments)]
// `!(w > threshold)` must also be true for NaN, as in the reference.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
#[inline]
pub fn update(
    c: &BondConst,
    mem: &mut BondMemory,
    thresholds: AngleThresholds,
    p1: V3,
    p2: V3,
    q1: Quat,
    q2: Quat,
    s1: f64,
    s2: f64,
    damping: Option<(f64, f64)>,
) -> BondOutput {
    let rel = c.axis.to_x(sub(p2, p1));
    let q1 = quat_to_x(c.axis, q1);
    let q2 = quat_to_x(c.axis, q2);
    let aligned = q1.rotate_inv(rel);
    let new_ang2 = q1.conjugate().mul(q2);
    let nom_distance = (s1 + s2) * 0.5;

    let small_turn = (aligned[2].abs() + aligned[1].abs()) / aligned[0];
    let extend_perc = aligned[0] / nom_distance;
    let mut changed = false;
    if !mem.small_angle
        && new_ang2.w > thresholds.small_w
        && small_turn < SA_BOND_BEND_RAD
        && extend_perc < SA_BOND_EXT_PERC
    {
        mem.small_angle = true;
        changed = true;
    } else if mem.small_angle
        && (!(new_ang2.w > thresholds.smallish_w)
            || small_turn > HYSTERESIS_FACTOR * SA_BOND_BEND_RAD
            || extend_perc > HYSTERESIS_FACTOR * SA_BOND_EXT_PERC)
    {
        mem.small_angle = false;
        changed = true;
    }

    let (pos2, angle1, angle2, total_rot);
    if mem.small_angle {
        angle1 = [0.0; 3];
        angle2 = new_ang2.to_rotation_vector();
        pos2 = [aligned[0] - nom_distance, aligned[1], aligned[2]];
        total_rot = q1.conjugate();
    } else {
        let to_x = Quat::from_angle_to_pos_x(aligned);
        total_rot = to_x.mul(q1.conjugate());
        let length = crate::engine::math::length(rel);
        pos2 = [length - nom_distance, 0.0, 0.0];
        angle1 = to_x.to_rotation_vector();
        angle2 = total_rot.mul(q2).to_rotation_vector();
    }

    let strain = pos2[0] / c.length;
    let stress = stress(c, strain);

    let mut f1 = [
        stress * c.cs_area_sum / 2.0,
        c.b1 * pos2[1] - c.b2 * (angle1[2] + angle2[2]),
        c.b1 * pos2[2] + c.b2 * (angle1[1] + angle2[1]),
    ];
    let mut f2 = [-f1[0], -f1[1], -f1[2]];
    let mut m1 = [
        c.a2 * (angle1[0] - angle2[0]),
        c.b2 * pos2[2] + c.b3 * (2.0 * angle1[1] + angle2[1]),
        -c.b2 * pos2[1] + c.b3 * (2.0 * angle1[2] + angle2[2]),
    ];
    let mut m2 = [
        c.a2 * (angle2[0] - angle1[0]),
        c.b2 * pos2[2] + c.b3 * (angle1[1] + 2.0 * angle2[1]),
        -c.b2 * pos2[1] + c.b3 * (angle1[2] + 2.0 * angle2[2]),
    ];

    if !changed {
        if let Some((bond_z, dt_inv)) = damping {
            let v = [
                (pos2[0] - mem.last_pos2[0]) * dt_inv,
                (pos2[1] - mem.last_pos2[1]) * dt_inv,
                (pos2[2] - mem.last_pos2[2]) * dt_inv,
            ];
            let w1 = [
                (angle1[0] - mem.last_angle1[0]) * dt_inv,
                (angle1[1] - mem.last_angle1[1]) * dt_inv,
                (angle1[2] - mem.last_angle1[2]) * dt_inv,
            ];
            let w2 = [
                (angle2[0] - mem.last_angle2[0]) * dt_inv,
                (angle2[1] - mem.last_angle2[1]) * dt_inv,
                (angle2[2] - mem.last_angle2[2]) * dt_inv,
            ];
            f1[0] += bond_z * (c.d_a1_m[0] * v[0]);
            f1[1] += bond_z * (c.d_b1_m[0] * v[1] - c.d_b2_fm[0] * (w1[2] + w2[2]));
            f1[2] += bond_z * (c.d_b1_m[0] * v[2] + c.d_b2_fm[0] * (w1[1] + w2[1]));
            if !c.symmetric {
                f2[0] += bond_z * (-c.d_a1_m[1] * v[0]);
                f2[1] += bond_z * (-c.d_b1_m[1] * v[1] + c.d_b2_fm[1] * (w1[2] + w2[2]));
                f2[2] += bond_z * (-c.d_b1_m[1] * v[2] - c.d_b2_fm[1] * (w1[1] + w2[1]));
            }
            let hz = 0.5 * bond_z;
            m1[0] += hz * (-c.d_a2_i[0] * (w2[0] - w1[0]));
            m1[1] += hz * (c.d_b2_fm[0] * v[2] + c.d_b3_i[0] * (2.0 * w1[1] + w2[1]));
            m1[2] += hz * (-c.d_b2_fm[0] * v[1] + c.d_b3_i[0] * (2.0 * w1[2] + w2[2]));
            m2[0] += hz * (c.d_a2_i[1] * (w2[0] - w1[0]));
            m2[1] += hz * (c.d_b2_fm[1] * v[2] + c.d_b3_i[1] * (w1[1] + 2.0 * w2[1]));
            m2[2] += hz * (-c.d_b2_fm[1] * v[1] + c.d_b3_i[1] * (w1[2] + 2.0 * w2[2]));
        }
        mem.last_pos2 = pos2;
        mem.last_angle1 = angle1;
        mem.last_angle2 = angle2;
    }

    let f1 = c.axis.back_from_x(total_rot.rotate_inv(f1));
    let f2 = if c.symmetric {
        [-f1[0], -f1[1], -f1[2]]
    } else {
        c.axis.back_from_x(total_rot.rotate_inv(f2))
    };
    BondOutput {
        force1: f1,
        force2: f2,
        moment1: c.axis.back_from_x(total_rot.rotate_inv(m1)),
        moment2: c.axis.back_from_x(total_rot.rotate_inv(m2)),
        strain,
    }
}

/// Bond stress σ for a strain (`UpdateBondStrain`, linear material): for unequal moduli the
/// strain is split so that both voxels carry the same stress (up to 3 refinements), then averaged.
#[inline]
fn stress(c: &BondConst, strain: f64) -> f64 {
    if c.symmetric {
        return c.e1_f32 * strain;
    }
    let (mut s1, mut s2) = (strain, strain);
    let mut st1 = c.e1_f32 * s1;
    let mut st2 = c.e2_f32 * s2;
    let mut diff = if st1 >= st2 { st1 - st2 } else { st2 - st1 };
    let mut sum = (st1 + st2).abs();
    let mut count = 0;
    while diff > sum * 0.0005 && count < 3 {
        s1 *= 2.0 * st2 / (st1 + st2);
        s2 *= 2.0 * st1 / (st1 + st2);
        st1 = c.e1_f32 * s1;
        st2 = c.e2_f32 * s2;
        diff = if st1 >= st2 { st1 - st2 } else { st2 - st1 };
        sum = (st1 + st2).abs();
        count += 1;
    }
    (st1 + st2) / 2.0
}

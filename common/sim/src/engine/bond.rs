//! The permanent (beam) bond: forces and moments from the two voxels' poses and sizes
//! (`CVXS_BondInternal::CalcLinForce`, design/physics.md sections 3-4).
//!
//! Frames. The reference relabels the axes so that the bond lies along +x (`ToXDirBond`: a
//! rotation P), rotates d = p₂ − p₁ into voxel 1's frame with the relabelled q₁, and finally
//! rotates the local forces back with the frame rotation R and un-relabels them. Because P is a
//! proper rotation, relabelling q₁ is the same as conjugating its matrix by P, so
//!
//! * d̃ = P · S₁ᵀ · d, where S₁ is voxel 1's rotation matrix ([`Quat::sandwich_matrix`],
//!   built once per voxel and step instead of once per bond and use);
//! * a local vector f goes back to world axes as S₁ · Pᵀ · f (small angle), or
//!   S₁ · Pᵀ · S_Qᵀ · f with the large-angle alignment Q (large angle).
//!
//! The relative rotation q₁*·q₂ is relabelled the same way. These are the reference's
//! quantities up to rounding; the per-bond work drops from ~400 to ~200 flops.
//!
//! Per-run constants ([`BondCoeffs`]) fold the material constants with the damping ratio and
//! 1/dt, and the stress–strain split of `UpdateBondStrain`, which is linear in the strain, into
//! one effective axial stiffness.

use crate::engine::math::{
    length, mat_t_vec, mat_vec, sub, Quat, HYSTERESIS_FACTOR, M3, M3_IDENTITY, SMALL_ANGLE_RAD, V3,
};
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

/// Per-run coefficients of a bond kind: [`BondConst`] combined with the settings and dt.
#[derive(Clone, Copy, Debug)]
pub struct BondCoeffs {
    /// See [`BondConst::symmetric`].
    pub symmetric: bool,
    /// 1/L_b, in 1/m (strain = Δ_x/L_b).
    inv_length: f64,
    /// F₁ₓ per unit Δ_x, σ·(A₁ + A₂)/2/Δ_x, in N/m. σ/ε is the same for every strain (the
    /// reference's split of the strain between unequal moduli only rescales it), so it is
    /// computed once from ε = 1.
    axial: f64,
    a2: f64,
    b1: f64,
    b2: f64,
    b3: f64,
    /// Damping per unit change of Δ or θ over one step, for voxel 1 and 2:
    /// ½ζ_b·2√(k·M)/dt for forces and ¼ζ_b·2√(k·M)/dt for moments (`AddDampForces`).
    da1: [f64; 2],
    db1: [f64; 2],
    db2_force: [f64; 2],
    db2_moment: [f64; 2],
    da2: [f64; 2],
    db3: [f64; 2],
}

impl BondCoeffs {
    /// Coefficients for bond damping ratio `bond_damping_z` and time step `dt` (s).
    pub fn new(c: &BondConst, bond_damping_z: f64, dt: f64) -> Self {
        let force = 0.5 * bond_damping_z / dt;
        let moment = 0.5 * force;
        let scaled = |d: [f64; 2], f: f64| [d[0] * f, d[1] * f];
        BondCoeffs {
            symmetric: c.symmetric,
            inv_length: 1.0 / c.length,
            axial: stress(c, 1.0) * c.cs_area_sum / 2.0 / c.length,
            a2: c.a2,
            b1: c.b1,
            b2: c.b2,
            b3: c.b3,
            da1: scaled(c.d_a1_m, force),
            db1: scaled(c.d_b1_m, force),
            db2_force: scaled(c.d_b2_fm, force),
            db2_moment: scaled(c.d_b2_fm, moment),
            da2: scaled(c.d_a2_i, moment),
            db3: scaled(c.d_b3_i, moment),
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

/// What one bond update produces, in world axes: the force and moment on voxel 1 (index 0)
/// and voxel 2 (index 1).
#[derive(Clone, Copy, Debug, Default)]
pub struct BondOutput {
    pub force: [V3; 2],
    pub moment: [V3; 2],
}

/// A voxel's orientation as the bonds read it: the quaternion and its rotation matrix, built
/// once per voxel and step rather than once per bond end.
#[derive(Clone, Copy, Debug)]
pub struct Orientation {
    pub q: Quat,
    /// [`Quat::sandwich_matrix`] of `q`.
    pub rot: M3,
}

impl Orientation {
    pub const IDENTITY: Orientation = Orientation {
        q: Quat::IDENTITY,
        rot: M3_IDENTITY,
    };

    pub fn new(q: Quat) -> Self {
        Orientation {
            q,
            rot: q.sandwich_matrix(),
        }
    }
}

/// One end voxel of a bond.
#[derive(Clone, Copy, Debug)]
pub struct End<'a> {
    /// Position, in m.
    pub pos: V3,
    pub orient: &'a Orientation,
    /// Current size, in m.
    pub scale: f64,
}

#[inline]
fn relabel(axis: Axis, q: Quat) -> Quat {
    let [x, y, z] = axis.to_x([q.x, q.y, q.z]);
    Quat { w: q.w, x, y, z }
}

/// Compute one bond along axis `Axis::ALL[A]` into `out` and return its strain Δ_x/L_b (the
/// divergence test reads it). The axis is a constant so that the relabelling compiles to
/// register moves. `damping` is false in step 1, where the reference's dt is still 0 and it
/// skips damping.
// `!(w > threshold)` must also be true for NaN, as in the reference.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
#[inline(always)]
pub fn update<const A: usize>(
    k: &BondCoeffs,
    mem: &mut BondMemory,
    thresholds: AngleThresholds,
    e1: End<'_>,
    e2: End<'_>,
    damping: bool,
    out: &mut BondOutput,
) -> f64 {
    let axis = Axis::ALL[A];
    let d = sub(e2.pos, e1.pos);
    // B = S₁·Pᵀ takes bond-frame vectors to world axes; row i of B is P applied to row i of S₁.
    let s1 = &e1.orient.rot;
    let back: M3 = [axis.to_x(s1[0]), axis.to_x(s1[1]), axis.to_x(s1[2])];
    let aligned = mat_t_vec(&back, d);
    let new_ang2 = relabel(axis, e1.orient.q.conjugate().mul(e2.orient.q));
    let nom_distance = (e1.scale + e2.scale) * 0.5;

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

    // Δ, θ₁, θ₂ in the bond frame, and the matrix from the bond frame to world axes.
    let (pos2, angle1, angle2, to_world) = if mem.small_angle {
        (
            [aligned[0] - nom_distance, aligned[1], aligned[2]],
            [0.0; 3],
            new_ang2.to_rotation_vector(),
            back,
        )
    } else {
        // R = Q·q₁*: world = B·S_Qᵀ·local, so row i of the matrix is S_Q·(row i of B).
        let to_x = Quat::from_angle_to_pos_x(aligned);
        let s_q = to_x.sandwich_matrix();
        (
            [length(d) - nom_distance, 0.0, 0.0],
            to_x.to_rotation_vector(),
            to_x.mul(new_ang2).to_rotation_vector(),
            [
                mat_vec(&s_q, back[0]),
                mat_vec(&s_q, back[1]),
                mat_vec(&s_q, back[2]),
            ],
        )
    };

    let strain = pos2[0] * k.inv_length;
    let mut f1 = [
        k.axial * pos2[0],
        k.b1 * pos2[1] - k.b2 * (angle1[2] + angle2[2]),
        k.b1 * pos2[2] + k.b2 * (angle1[1] + angle2[1]),
    ];
    let mut f2 = [-f1[0], -f1[1], -f1[2]];
    let mut m1 = [
        k.a2 * (angle1[0] - angle2[0]),
        k.b2 * pos2[2] + k.b3 * (2.0 * angle1[1] + angle2[1]),
        -k.b2 * pos2[1] + k.b3 * (2.0 * angle1[2] + angle2[2]),
    ];
    let mut m2 = [
        k.a2 * (angle2[0] - angle1[0]),
        k.b2 * pos2[2] + k.b3 * (angle1[1] + 2.0 * angle2[1]),
        -k.b2 * pos2[1] + k.b3 * (angle1[2] + 2.0 * angle2[2]),
    ];

    if !changed {
        if damping {
            // Changes over the last step (the reference divides them by dt; BondCoeffs does).
            let v = sub(pos2, mem.last_pos2);
            let w1 = sub(angle1, mem.last_angle1);
            let w2 = sub(angle2, mem.last_angle2);
            let (wy, wz) = (w1[1] + w2[1], w1[2] + w2[2]);
            f1[0] += k.da1[0] * v[0];
            f1[1] += k.db1[0] * v[1] - k.db2_force[0] * wz;
            f1[2] += k.db1[0] * v[2] + k.db2_force[0] * wy;
            if !k.symmetric {
                f2[0] -= k.da1[1] * v[0];
                f2[1] += -k.db1[1] * v[1] + k.db2_force[1] * wz;
                f2[2] += -k.db1[1] * v[2] - k.db2_force[1] * wy;
            }
            let twist = w2[0] - w1[0];
            m1[0] -= k.da2[0] * twist;
            m1[1] += k.db2_moment[0] * v[2] + k.db3[0] * (2.0 * w1[1] + w2[1]);
            m1[2] += -k.db2_moment[0] * v[1] + k.db3[0] * (2.0 * w1[2] + w2[2]);
            m2[0] += k.da2[1] * twist;
            m2[1] += k.db2_moment[1] * v[2] + k.db3[1] * (w1[1] + 2.0 * w2[1]);
            m2[2] += -k.db2_moment[1] * v[1] + k.db3[1] * (w1[2] + 2.0 * w2[2]);
        }
        mem.last_pos2 = pos2;
        mem.last_angle1 = angle1;
        mem.last_angle2 = angle2;
    }

    let f1 = mat_vec(&to_world, f1);
    out.force = [
        f1,
        if k.symmetric {
            [-f1[0], -f1[1], -f1[2]]
        } else {
            mat_vec(&to_world, f2)
        },
    ];
    out.moment = [mat_vec(&to_world, m1), mat_vec(&to_world, m2)];
    strain
}

/// Bond stress σ for a strain (`UpdateBondStrain`, linear material): for unequal moduli the
/// strain is split so that both voxels carry the same stress (up to 3 refinements), then averaged.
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

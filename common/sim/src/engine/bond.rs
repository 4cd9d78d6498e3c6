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
//!
//! Lanes. [`update`] is written over a [`Lane`] type; the engine runs it on [`F64x2`], two bonds
//! of the same axis per SSE2 register. The reference's branches (small or large angle, mode
//! switch, damping skipped, asymmetric F₂) become per-lane selections; each side is computed only
//! when some lane takes it, so a pair whose bonds agree costs one path. Every lane operation is
//! the IEEE operation of scalar code, so a bond's bits do not depend on its partner (tested
//! against the `f64` instantiation).

use crate::engine::lanes::{F64x2, Lane};
use crate::engine::math::{
    length, mat_t_vec, mat_vec, select3, sub, Quat, HYSTERESIS_FACTOR, M3, SMALL_ANGLE_RAD, V3,
};
use crate::engine::topology::{Axis, BondConst};

/// Small-angle test on the bend ratio (|d̃_y| + |d̃_z|)/d̃_x (`SA_BOND_BEND_RAD`, PREC_MED).
const SA_BOND_BEND_RAD: f64 = 0.05;
/// Small-angle test on the extension ratio d̃_x/ℓ₀ (`SA_BOND_EXT_PERC`).
const SA_BOND_EXT_PERC: f64 = 1.30;

/// Per-run coefficients of a bond kind: [`BondConst`] combined with the settings and dt (per
/// lane when two bonds are computed together).
#[derive(Clone, Copy, Debug)]
pub struct BondCoeffs<L: Lane = f64> {
    /// See [`BondConst::symmetric`].
    pub symmetric: L::Mask,
    /// 1/L_b, in 1/m (strain = Δ_x/L_b).
    inv_length: L,
    /// F₁ₓ per unit Δ_x, σ·(A₁ + A₂)/2/Δ_x, in N/m. σ/ε is the same for every strain (the
    /// reference's split of the strain between unequal moduli only rescales it), so it is
    /// computed once from ε = 1.
    axial: L,
    a2: L,
    b1: L,
    b2: L,
    b3: L,
    /// Damping per unit change of Δ or θ over one step, for voxel 1 and 2:
    /// ½ζ_b·2√(k·M)/dt for forces and ¼ζ_b·2√(k·M)/dt for moments (`AddDampForces`).
    da1: [L; 2],
    db1: [L; 2],
    db2_force: [L; 2],
    db2_moment: [L; 2],
    da2: [L; 2],
    db3: [L; 2],
    /// The mode switch's limits (and ½), carried with the coefficients so that the kernel reads
    /// them from memory: the AVX2 kernel has no register to spare for them.
    limits: ModeLimits<L>,
}

/// The limits of the small-angle mode tests: quaternion w of the small and smallish angle, the
/// bend ratio and the extension ratio to enter the mode and to stay in it (the latter times
/// `HYSTERESIS_FACTOR`); and ½ for the nominal bond length.
#[derive(Clone, Copy, Debug)]
struct ModeLimits<L> {
    small_w: L,
    smallish_w: L,
    enter_bend: L,
    stay_bend: L,
    enter_ext: L,
    stay_ext: L,
    half: L,
}

impl ModeLimits<f64> {
    fn new() -> Self {
        ModeLimits {
            small_w: (SMALL_ANGLE_RAD * 0.5).cos(),
            smallish_w: (HYSTERESIS_FACTOR * SMALL_ANGLE_RAD * 0.5).cos(),
            enter_bend: SA_BOND_BEND_RAD,
            stay_bend: HYSTERESIS_FACTOR * SA_BOND_BEND_RAD,
            enter_ext: SA_BOND_EXT_PERC,
            stay_ext: HYSTERESIS_FACTOR * SA_BOND_EXT_PERC,
            half: 0.5,
        }
    }

    /// The limits in every lane.
    fn splat<L: Lane>(&self) -> ModeLimits<L> {
        let one = L::splat;
        ModeLimits {
            small_w: one(self.small_w),
            smallish_w: one(self.smallish_w),
            enter_bend: one(self.enter_bend),
            stay_bend: one(self.stay_bend),
            enter_ext: one(self.enter_ext),
            stay_ext: one(self.stay_ext),
            half: one(self.half),
        }
    }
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
            limits: ModeLimits::new(),
        }
    }
}

impl BondCoeffs<F64x2> {
    /// The coefficients of bond `a` in lane 0 and of bond `b` in lane 1.
    pub fn lanes(a: &BondCoeffs, b: &BondCoeffs) -> Self {
        let one = |x: f64, y: f64| F64x2::new([x, y]);
        let two = |x: [f64; 2], y: [f64; 2]| [one(x[0], y[0]), one(x[1], y[1])];
        BondCoeffs {
            symmetric: F64x2::mask([a.symmetric, b.symmetric]),
            inv_length: one(a.inv_length, b.inv_length),
            axial: one(a.axial, b.axial),
            a2: one(a.a2, b.a2),
            b1: one(a.b1, b.b1),
            b2: one(a.b2, b.b2),
            b3: one(a.b3, b.b3),
            da1: two(a.da1, b.da1),
            db1: two(a.db1, b.db1),
            db2_force: two(a.db2_force, b.db2_force),
            db2_moment: two(a.db2_moment, b.db2_moment),
            da2: two(a.da2, b.da2),
            db3: two(a.db3, b.db3),
            // The same for every kind.
            limits: a.limits.splat(),
        }
    }
}

impl<L: Lane> BondCoeffs<L> {
    /// The coefficients of bond kind `k` in every lane (the batch engine: one bond, one
    /// simulation per lane).
    pub fn splat(k: &BondCoeffs) -> Self {
        let one = L::splat;
        let two = |x: [f64; 2]| [one(x[0]), one(x[1])];
        BondCoeffs {
            symmetric: L::splat_mask(k.symmetric),
            inv_length: one(k.inv_length),
            axial: one(k.axial),
            a2: one(k.a2),
            b1: one(k.b1),
            b2: one(k.b2),
            b3: one(k.b3),
            da1: two(k.da1),
            db1: two(k.db1),
            db2_force: two(k.db2_force),
            db2_moment: two(k.db2_moment),
            da2: two(k.da2),
            db3: two(k.db3),
            limits: k.limits.splat(),
        }
    }
}

/// Per-bond state that survives from step to step (per lane).
#[derive(Clone, Copy, Debug)]
pub struct BondMemory<L: Lane = f64> {
    /// Small-angle mode (the reference starts every bond in it).
    pub small_angle: L::Mask,
    /// Previous Δ, θ₁, θ₂ for the finite-difference damping.
    pub last_pos2: V3<L>,
    pub last_angle1: V3<L>,
    pub last_angle2: V3<L>,
}

impl<L: Lane> BondMemory<L> {
    /// The state of a bond (per lane) at the start of a run.
    pub fn start() -> Self {
        let zero = [L::splat(0.0); 3];
        BondMemory {
            small_angle: L::splat_mask(true),
            last_pos2: zero,
            last_angle1: zero,
            last_angle2: zero,
        }
    }
}

/// What one bond update produces, in world axes: the force and moment on voxel 1 (index 0)
/// and voxel 2 (index 1).
#[derive(Clone, Copy, Debug, Default)]
pub struct BondOutput<L = f64> {
    pub force: [V3<L>; 2],
    pub moment: [V3<L>; 2],
}

impl BondOutput<F64x2> {
    /// The output of the bond in lane `lane`.
    #[inline(always)]
    pub fn lane(&self, lane: usize) -> BondOutput {
        let v = |v: V3<F64x2>| [v[0].lanes()[lane], v[1].lanes()[lane], v[2].lanes()[lane]];
        BondOutput {
            force: [v(self.force[0]), v(self.force[1])],
            moment: [v(self.moment[0]), v(self.moment[1])],
        }
    }
}

/// A voxel's orientation as the bonds read it: the quaternion and its rotation matrix, built
/// once per voxel and step rather than once per bond end (per lane in the batch engine).
#[derive(Clone, Copy, Debug)]
pub struct Orientation<L = f64> {
    pub q: Quat<L>,
    /// [`Quat::sandwich_matrix`] of `q`.
    pub rot: M3<L>,
}

impl<L: Lane> Orientation<L> {
    #[inline(always)]
    pub fn new(q: Quat<L>) -> Self {
        Orientation {
            q,
            rot: q.sandwich_matrix(),
        }
    }

    /// No rotation (in every lane).
    #[inline(always)]
    pub fn identity() -> Self {
        Orientation::new(Quat::identity())
    }
}

/// One end voxel of a bond (per lane).
#[derive(Clone, Copy, Debug)]
pub struct End<L = f64> {
    /// Position, in m.
    pub pos: V3<L>,
    /// Orientation quaternion and its matrix.
    pub q: Quat<L>,
    pub rot: M3<L>,
    /// Current size, in m.
    pub scale: L,
}

impl End<F64x2> {
    /// Voxel `v[0]` in lane 0 and voxel `v[1]` in lane 1.
    #[inline(always)]
    pub fn gather(pos: &[V3], orient: &[Orientation], scale: &[f64], v: [u32; 2]) -> Self {
        let (a, b) = (v[0] as usize, v[1] as usize);
        let pair = |x: f64, y: f64| F64x2::new([x, y]);
        let vec = |x: V3, y: V3| [pair(x[0], y[0]), pair(x[1], y[1]), pair(x[2], y[2])];
        let (oa, ob) = (&orient[a], &orient[b]);
        End {
            pos: vec(pos[a], pos[b]),
            q: Quat::new(
                pair(oa.q.w, ob.q.w),
                pair(oa.q.x, ob.q.x),
                pair(oa.q.y, ob.q.y),
                pair(oa.q.z, ob.q.z),
            ),
            rot: [
                vec(oa.rot[0], ob.rot[0]),
                vec(oa.rot[1], ob.rot[1]),
                vec(oa.rot[2], ob.rot[2]),
            ],
            scale: pair(scale[a], scale[b]),
        }
    }
}

#[inline(always)]
fn relabel<L: Lane>(axis: Axis, q: Quat<L>) -> Quat<L> {
    let [x, y, z] = axis.to_x([q.x, q.y, q.z]);
    Quat { w: q.w, x, y, z }
}

#[inline(always)]
fn neg3<L: Lane>(v: V3<L>) -> V3<L> {
    [v[0].neg(), v[1].neg(), v[2].neg()]
}

/// A bond in its local frame: Δ, θ₁, θ₂, the undamped local force and moments of voxel 1
/// (F₂ = −F₁ before damping) and voxel 2, and the matrix from the bond frame to world axes.
#[derive(Clone, Copy)]
struct Local<L> {
    pos2: V3<L>,
    angle1: V3<L>,
    angle2: V3<L>,
    f1: V3<L>,
    m1: V3<L>,
    m2: V3<L>,
    to_world: M3<L>,
}

impl<L: Lane> Local<L> {
    #[inline(always)]
    fn select(m: L::Mask, t: Local<L>, f: Local<L>) -> Local<L> {
        Local {
            pos2: select3(m, t.pos2, f.pos2),
            angle1: select3(m, t.angle1, f.angle1),
            angle2: select3(m, t.angle2, f.angle2),
            f1: select3(m, t.f1, f.f1),
            m1: select3(m, t.m1, f.m1),
            m2: select3(m, t.m2, f.m2),
            to_world: [
                select3(m, t.to_world[0], f.to_world[0]),
                select3(m, t.to_world[1], f.to_world[1]),
                select3(m, t.to_world[2], f.to_world[2]),
            ],
        }
    }
}

/// Small angle: θ₁ = 0, θ₂ = rotvec(q₁*·q₂), Δ = d̃ − (ℓ₀, 0, 0), frame R = q₁*. The force
/// formulas of section 3 with the θ₁ terms dropped.
#[inline(always)]
fn small_angle<L: Lane>(
    k: &BondCoeffs<L>,
    aligned: V3<L>,
    rel: Quat<L>,
    nom: L,
    back: M3<L>,
) -> Local<L> {
    let pos2 = [aligned[0] - nom, aligned[1], aligned[2]];
    let angle2 = rel.to_rotation_vector();
    let two = L::splat(2.0);
    let bend_y = k.b2 * pos2[2];
    let bend_z = k.b2.neg() * pos2[1];
    Local {
        pos2,
        angle1: [L::splat(0.0); 3],
        angle2,
        f1: [
            k.axial * pos2[0],
            k.b1 * pos2[1] - k.b2 * angle2[2],
            k.b1 * pos2[2] + k.b2 * angle2[1],
        ],
        m1: [
            k.a2 * angle2[0].neg(),
            bend_y + k.b3 * angle2[1],
            bend_z + k.b3 * angle2[2],
        ],
        m2: [
            k.a2 * angle2[0],
            bend_y + k.b3 * (two * angle2[1]),
            bend_z + k.b3 * (two * angle2[2]),
        ],
        to_world: back,
    }
}

/// Large angle: Q rotates d̃ onto +x, Δ = (|d| − ℓ₀, 0, 0), θ₁ = rotvec(Q), θ₂ = rotvec(Q·q₁*·q₂),
/// frame R = Q·q₁*. The force formulas of section 3 with the Δ_y, Δ_z terms dropped.
#[inline(always)]
fn large_angle<L: Lane>(
    k: &BondCoeffs<L>,
    aligned: V3<L>,
    d: V3<L>,
    rel: Quat<L>,
    nom: L,
    back: M3<L>,
) -> Local<L> {
    // world = B·S_Qᵀ·local, so row i of the matrix is S_Q·(row i of B).
    let to_x = Quat::from_angle_to_pos_x(aligned);
    let s_q = to_x.sandwich_matrix();
    let zero = L::splat(0.0);
    let two = L::splat(2.0);
    let pos2 = [length(d) - nom, zero, zero];
    let angle1 = to_x.to_rotation_vector();
    let angle2 = to_x.mul(rel).to_rotation_vector();
    Local {
        pos2,
        angle1,
        angle2,
        f1: [
            k.axial * pos2[0],
            (k.b2 * (angle1[2] + angle2[2])).neg(),
            k.b2 * (angle1[1] + angle2[1]),
        ],
        m1: [
            k.a2 * (angle1[0] - angle2[0]),
            k.b3 * (two * angle1[1] + angle2[1]),
            k.b3 * (two * angle1[2] + angle2[2]),
        ],
        m2: [
            k.a2 * (angle2[0] - angle1[0]),
            k.b3 * (angle1[1] + two * angle2[1]),
            k.b3 * (angle1[2] + two * angle2[2]),
        ],
        to_world: [
            mat_vec(&s_q, back[0]),
            mat_vec(&s_q, back[1]),
            mat_vec(&s_q, back[2]),
        ],
    }
}

/// Compute one bond (or one per lane) along axis `Axis::ALL[A]` into `out`, and return its
/// strain Δ_x/L_b (the divergence test reads it). The axis is a constant so that the
/// relabelling compiles to register moves. `damping` is false in step 1, where the reference's
/// dt is still 0 and it skips damping.
///
/// Each mode (every lane small angle, every lane large, or mixed) runs to its own end
/// ([`finish`]), so that no join has to merge the whole local state.
#[inline(always)]
pub fn update<L: Lane, const A: usize>(
    k: &BondCoeffs<L>,
    mem: &mut BondMemory<L>,
    e1: &End<L>,
    e2: &End<L>,
    damping: bool,
    out: &mut BondOutput<L>,
) -> L {
    let axis = Axis::ALL[A];
    let d = sub(e2.pos, e1.pos);
    // B = S₁·Pᵀ takes bond-frame vectors to world axes; row i of B is P applied to row i of S₁.
    let s1 = &e1.rot;
    let back: M3<L> = [axis.to_x(s1[0]), axis.to_x(s1[1]), axis.to_x(s1[2])];
    let aligned = mat_t_vec(&back, d);
    let rel = relabel(axis, e1.q.conjugate().mul(e2.q));
    let lim = &k.limits;
    let nom_distance = (e1.scale + e2.scale) * lim.half;

    // Mode switch with hysteresis: a small-angle bond stays unless a test fails (`!(w > t)` is
    // also true for NaN, as in the reference); a large-angle bond enters if all pass.
    let small_turn = (aligned[2].abs() + aligned[1].abs()) / aligned[0];
    let extend_perc = aligned[0] / nom_distance;
    let was_small = mem.small_angle;
    let stay = L::and(
        L::and(
            rel.w.gt(lim.smallish_w),
            L::not(small_turn.gt(lim.stay_bend)),
        ),
        L::not(extend_perc.gt(lim.stay_ext)),
    );
    let enter = L::and(
        L::and(rel.w.gt(lim.small_w), small_turn.lt(lim.enter_bend)),
        extend_perc.lt(lim.enter_ext),
    );
    let small = L::select_mask(was_small, stay, enter);
    // A bond keeps its mode (and so its damping and memory) where `small` equals `was_small`.
    let keep = L::select_mask(was_small, stay, L::not(enter));
    mem.small_angle = small;
    let modes = Modes {
        keep,
        damp: L::and(keep, L::splat_mask(damping)),
    };

    if L::all(small) {
        let local = small_angle(k, aligned, rel, nom_distance, back);
        finish(k, mem, modes, local, out)
    } else if !L::any(small) {
        let local = large_angle(k, aligned, d, rel, nom_distance, back);
        finish(k, mem, modes, local, out)
    } else {
        let local = Local::select(
            small,
            small_angle(k, aligned, rel, nom_distance, back),
            large_angle(k, aligned, d, rel, nom_distance, back),
        );
        finish(k, mem, modes, local, out)
    }
}

/// Per lane: the bond kept its mode (it updates its memory), and it is damped (it kept its mode
/// and this is not step 1).
#[derive(Clone, Copy)]
struct Modes<M> {
    keep: M,
    damp: M,
}

/// The rest of [`update`] from the local state: damping, memory, and the output in world axes;
/// returns the strain.
#[inline(always)]
fn finish<L: Lane>(
    k: &BondCoeffs<L>,
    mem: &mut BondMemory<L>,
    modes: Modes<L::Mask>,
    local: Local<L>,
    out: &mut BondOutput<L>,
) -> L {
    let Local {
        pos2,
        angle1,
        angle2,
        f1,
        m1,
        m2,
        to_world,
    } = local;
    let strain = pos2[0] * k.inv_length;
    let all_symmetric = L::all(k.symmetric);

    // Damping, skipped in the lanes whose bond switched mode and in step 1. Changes over the
    // last step (the reference divides them by dt; BondCoeffs does).
    let two = L::splat(2.0);
    let v = sub(pos2, mem.last_pos2);
    let w1 = sub(angle1, mem.last_angle1);
    let w2 = sub(angle2, mem.last_angle2);
    let (wy, wz) = (w1[1] + w2[1], w1[2] + w2[2]);
    let damp = modes.damp;
    let f1d = select3(
        damp,
        [
            f1[0] + k.da1[0] * v[0],
            f1[1] + (k.db1[0] * v[1] - k.db2_force[0] * wz),
            f1[2] + (k.db1[0] * v[2] + k.db2_force[0] * wy),
        ],
        f1,
    );
    // F₂ = −F₁ before damping; asymmetric bonds damp it with voxel 2's coefficients.
    let f2d = if all_symmetric {
        None
    } else {
        let f2 = neg3(f1);
        Some(select3(
            damp,
            [
                f2[0] - k.da1[1] * v[0],
                f2[1] + (k.db1[1].neg() * v[1] + k.db2_force[1] * wz),
                f2[2] + (k.db1[1].neg() * v[2] - k.db2_force[1] * wy),
            ],
            f2,
        ))
    };
    let twist = w2[0] - w1[0];
    let m1d = select3(
        damp,
        [
            m1[0] - k.da2[0] * twist,
            m1[1] + (k.db2_moment[0] * v[2] + k.db3[0] * (two * w1[1] + w2[1])),
            m1[2] + (k.db2_moment[0].neg() * v[1] + k.db3[0] * (two * w1[2] + w2[2])),
        ],
        m1,
    );
    let m2d = select3(
        damp,
        [
            m2[0] + k.da2[1] * twist,
            m2[1] + (k.db2_moment[1] * v[2] + k.db3[1] * (w1[1] + two * w2[1])),
            m2[2] + (k.db2_moment[1].neg() * v[1] + k.db3[1] * (w1[2] + two * w2[2])),
        ],
        m2,
    );
    let keep = modes.keep;
    mem.last_pos2 = select3(keep, pos2, mem.last_pos2);
    mem.last_angle1 = select3(keep, angle1, mem.last_angle1);
    mem.last_angle2 = select3(keep, angle2, mem.last_angle2);

    // To world axes, one row of the matrix at a time (`mat_vec`'s sums, in its order).
    for (i, row) in to_world.iter().enumerate() {
        let dot = |v: V3<L>| row[0] * v[0] + row[1] * v[1] + row[2] * v[2];
        let f1w = dot(f1d);
        out.force[0][i] = f1w;
        out.force[1][i] = match f2d {
            None => f1w.neg(),
            Some(f2d) => L::select(k.symmetric, f1w.neg(), dot(f2d)),
        };
        out.moment[0][i] = dot(m1d);
        out.moment[1][i] = dot(m2d);
    }
    strain
}

/// True if some lane's strain exceeds `max_strain` or is not finite (divergence).
#[inline(always)]
pub fn diverged<L: Lane>(strain: L, max_strain: f64) -> bool {
    L::any(diverged_lanes(strain, max_strain))
}

/// The lanes whose strain exceeds `max_strain` or is not finite.
#[inline(always)]
pub fn diverged_lanes<L: Lane>(strain: L, max_strain: f64) -> L::Mask {
    L::or(
        strain.gt(L::splat(max_strain)),
        L::not(strain.abs().lt(L::splat(f64::INFINITY))),
    )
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

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    /// A bond kind with the paper's material (or a stiffer, heavier voxel 2 when asymmetric).
    fn coeffs(symmetric: bool) -> BondCoeffs {
        let (e1, e2) = if symmetric { (5e6, 5e6) } else { (5e6, 8e6) };
        let l = 0.05;
        let e = 2.0 * e1 * e2 / (e1 + e2);
        let (m1, m2) = (125.0, if symmetric { 125.0 } else { 180.0 });
        let d = |k: f64, m: f64| 2.0 * (k * m).sqrt();
        let (a1, a2, b1, b2, b3) = (
            e * l,
            e * l * l * l / 6.0 / 2.0,
            e * l,
            e * l * l / 2.0,
            e * l * l * l / 6.0,
        );
        let c = BondConst {
            symmetric,
            e1_f32: e1 as f32 as f64,
            e2_f32: e2 as f32 as f64,
            length: l,
            cs_area_sum: 2.0 * l * l,
            a1,
            a2,
            b1,
            b2,
            b3,
            d_a1_m: [d(a1, m1), d(a1, m2)],
            d_a2_i: [d(a2, m1 * l * l / 6.0), d(a2, m2 * l * l / 6.0)],
            d_b1_m: [d(b1, m1), d(b1, m2)],
            d_b2_fm: [d(b2, m1 * l / 2.0), d(b2, m2 * l / 2.0)],
            d_b3_i: [d(b3, m1 * l * l / 6.0), d(b3, m2 * l * l / 6.0)],
        };
        BondCoeffs::new(&c, 1.0, 0.0032)
    }

    fn quat(v: [f64; 3]) -> Quat {
        let angle = length(v);
        if angle == 0.0 {
            return Quat::IDENTITY;
        }
        let s = (0.5 * angle).sin() / angle;
        Quat::new((0.5 * angle).cos(), v[0] * s, v[1] * s, v[2] * s)
    }

    /// One bond's inputs: the two ends' positions, rotation vectors and sizes, and the memory.
    #[derive(Clone, Debug)]
    struct Case {
        d: [f64; 3],
        turn1: [f64; 3],
        turn2: [f64; 3],
        scale: [f64; 2],
        small: bool,
        last: [f64; 9],
        symmetric: bool,
    }

    fn case() -> impl Strategy<Value = Case> {
        let v = |r: f64| proptest::array::uniform3(-r..r);
        (
            v(0.02),
            prop_oneof![v(0.004), v(0.3)],
            prop_oneof![v(0.004), v(0.3)],
            proptest::array::uniform2(0.045..0.056f64),
            any::<bool>(),
            proptest::array::uniform9(-1e-3..1e-3f64),
            any::<bool>(),
        )
            .prop_map(|(d, turn1, turn2, scale, small, last, symmetric)| Case {
                d: [0.05 + d[0], d[1], d[2]],
                turn1,
                turn2,
                scale,
                small,
                last,
                symmetric,
            })
    }

    fn memory(c: &Case) -> BondMemory {
        let l = c.last;
        BondMemory {
            small_angle: c.small,
            last_pos2: [l[0], l[1], l[2]],
            last_angle1: [l[3], l[4], l[5]],
            last_angle2: [l[6], l[7], l[8]],
        }
    }

    /// The bits of everything a bond update produces.
    fn bits(out: &BondOutput, strain: f64, mem: &BondMemory) -> Vec<u64> {
        let mut v = vec![strain.to_bits(), u64::from(mem.small_angle)];
        for x in out.force.iter().chain(&out.moment) {
            v.extend(x.iter().map(|c| c.to_bits()));
        }
        for x in [mem.last_pos2, mem.last_angle1, mem.last_angle2] {
            v.extend(x.iter().map(|c| c.to_bits()));
        }
        v
    }

    fn lane<const A: usize>(cases: [&Case; 2], damping: bool) -> [Vec<u64>; 2] {
        let p1 = [0.3, 0.1, 0.2];
        let pos: Vec<V3> = cases
            .iter()
            .map(|_| p1)
            .chain(
                cases
                    .iter()
                    .map(|c| [p1[0] + c.d[0], p1[1] + c.d[1], p1[2] + c.d[2]]),
            )
            .collect();
        let orient: Vec<Orientation> = cases
            .iter()
            .map(|c| c.turn1)
            .chain(cases.iter().map(|c| c.turn2))
            .map(|t| Orientation::new(quat(t)))
            .collect();
        let scale: Vec<f64> = cases
            .iter()
            .map(|c| c.scale[0])
            .chain(cases.iter().map(|c| c.scale[1]))
            .collect();
        let [a, b] = cases.map(memory);
        let pair = |x: V3, y: V3| std::array::from_fn(|i| F64x2::new([x[i], y[i]]));
        let mut mem = BondMemory::<F64x2> {
            small_angle: F64x2::mask([a.small_angle, b.small_angle]),
            last_pos2: pair(a.last_pos2, b.last_pos2),
            last_angle1: pair(a.last_angle1, b.last_angle1),
            last_angle2: pair(a.last_angle2, b.last_angle2),
        };
        let k = BondCoeffs::lanes(&coeffs(cases[0].symmetric), &coeffs(cases[1].symmetric));
        let e1 = End::gather(&pos, &orient, &scale, [0, 1]);
        let e2 = End::gather(&pos, &orient, &scale, [2, 3]);
        let mut out = BondOutput::default();
        let strain = update::<F64x2, A>(&k, &mut mem, &e1, &e2, damping, &mut out);
        std::array::from_fn(|l| {
            let pick = |v: V3<F64x2>| v.map(|c| c.lanes()[l]);
            let one = BondOutput {
                force: out.force.map(pick),
                moment: out.moment.map(pick),
            };
            let m = BondMemory {
                small_angle: mem.small_angle.mask_lanes()[l],
                last_pos2: pick(mem.last_pos2),
                last_angle1: pick(mem.last_angle1),
                last_angle2: pick(mem.last_angle2),
            };
            bits(&one, strain.lanes()[l], &m)
        })
    }

    fn single<const A: usize>(c: &Case, damping: bool) -> Vec<u64> {
        let q1 = quat(c.turn1);
        let q2 = quat(c.turn2);
        let p1 = [0.3, 0.1, 0.2];
        let end = |p: V3, q: Quat, s: f64| End {
            pos: p,
            q,
            rot: q.sandwich_matrix(),
            scale: s,
        };
        let e1 = end(p1, q1, c.scale[0]);
        let e2 = end(
            [p1[0] + c.d[0], p1[1] + c.d[1], p1[2] + c.d[2]],
            q2,
            c.scale[1],
        );
        let mut mem = memory(c);
        let k = coeffs(c.symmetric);
        let mut out = BondOutput::default();
        let strain = update::<f64, A>(&k, &mut mem, &e1, &e2, damping, &mut out);
        bits(&out, strain, &mem)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        /// A bond gives the same bits alone and in either lane of a pair, whatever its partner
        /// (small or large angle, switching mode or not, symmetric or not).
        #[test]
        fn lanes_are_bit_identical_to_single_bonds(a in case(), b in case(), damping in any::<bool>()) {
            let [la, lb] = lane::<1>([&a, &b], damping);
            prop_assert_eq!(la, single::<1>(&a, damping));
            prop_assert_eq!(lb, single::<1>(&b, damping));
            let [la, lb] = lane::<2>([&b, &a], damping);
            prop_assert_eq!(la, single::<2>(&b, damping));
            prop_assert_eq!(lb, single::<2>(&a, damping));
        }
    }
}

//! The permanent (beam) bond: forces and moments from the two voxels' poses and sizes
//! (`CVXS_BondInternal::CalcLinForce`, `UpdateBondStrain` and `AddDampForces`, docs/design/physics.md
//! sections 3-4).
//!
//! Every quantity is computed by the reference's operations in the reference's order: the axes
//! relabelled so that the bond lies along +x (`ToXDirBond`), d = p₂ − p₁ rotated into voxel 1's
//! frame by two quaternion products (`RotateVec3DInv`), the relative rotation q₁*·q₂, the strain
//! Δₓ/L_b, the stress of the material model, the local forces, the finite-difference damping,
//! and the forces rotated back by the frame rotation and un-relabelled (`ToOrigDirBond`). No
//! product is folded into another and no sum is regrouped, so the `paper` profile gives the
//! reference engine's bits, not values within rounding of them (conformance test).
//!
//! Lanes. [`update`] is written over a [`Lane`] type; the engine runs it on [`F64x2`], two bonds
//! of the same axis per SSE2 register, and the batch engine on packs of one bond in several
//! simulations. The reference's branches (small or large angle, mode switch, damping skipped,
//! asymmetric F₂, the strain split of unequal moduli) become per-lane selections; each side is
//! computed only when some lane takes it. Every lane operation is the IEEE operation of scalar
//! code (or the same libm call per lane), so a bond's bits do not depend on its partner (tested
//! against the `f64` instantiation).

use crate::engine::lanes::{F64x2, Lane};
use crate::engine::math::{
    length, select3, sub, Quat, Trig, HYSTERESIS_FACTOR, SMALL_ANGLE_RAD, V3,
};
use crate::engine::topology::{Axis, BondConst};

/// Small-angle test on the bend ratio (|d̃_y| + |d̃_z|)/d̃_x (`SA_BOND_BEND_RAD`, PREC_MED).
const SA_BOND_BEND_RAD: f64 = 0.05;
/// Small-angle test on the extension ratio d̃_x/ℓ₀ (`SA_BOND_EXT_PERC`).
const SA_BOND_EXT_PERC: f64 = 1.30;
/// `UpdateBondStrain` refines the strain split of unequal moduli until the two stresses differ
/// by at most this fraction of their sum, at most `STRAIN_SPLIT_ROUNDS` times.
const STRAIN_SPLIT_TOLERANCE: f64 = 0.0005;
const STRAIN_SPLIT_ROUNDS: usize = 3;

/// Per-run coefficients of a bond kind: [`BondConst`] with the damping settings and dt (per
/// lane when two bonds are computed together).
#[derive(Clone, Copy, Debug)]
pub struct BondCoeffs<L: Lane = f64> {
    /// See [`BondConst::symmetric`].
    pub symmetric: L::Mask,
    /// The two voxels' moduli are equal as `float`s: the stress is E₁·ε (the reference's strain
    /// split then ends before its first refinement and averages two equal stresses).
    same_modulus: L::Mask,
    /// Moduli of voxel 1 and 2 as `float`s, in Pa.
    e1: L,
    e2: L,
    /// Nominal bond length L_b, in m (strain = Δₓ/L_b).
    length: L,
    /// `CSArea1 + CSArea2`, in m².
    cs_area_sum: L,
    a2: L,
    b1: L,
    b2: L,
    b3: L,
    /// The damping factors 2√(k·M) of `AddDampForces`, for voxel 1 and 2.
    d_a1_m: [L; 2],
    d_a2_i: [L; 2],
    d_b1_m: [L; 2],
    d_b2_fm: [L; 2],
    d_b3_i: [L; 2],
    /// `BondZ` = ½·ζ_b, and ½·BondZ for the moments.
    bond_z: L,
    half_bond_z: L,
    /// 1/dt, in 1/s.
    dt_inv: L,
    /// The mode switch's limits (and ½), carried with the coefficients so that the kernel reads
    /// them from memory.
    limits: ModeLimits<L>,
}

/// The limits of the small-angle mode tests: quaternion w of the small and smallish angle, the
/// bend ratio and the extension ratio to enter the mode and to stay in it (the latter times
/// `HYSTERESIS_FACTOR`); ½ for the nominal bond length; and the run's trigonometry.
#[derive(Clone, Copy, Debug)]
struct ModeLimits<L> {
    small_w: L,
    smallish_w: L,
    enter_bend: L,
    stay_bend: L,
    enter_ext: L,
    stay_ext: L,
    half: L,
    trig: Trig,
}

impl ModeLimits<f64> {
    fn new(trig: Trig) -> Self {
        ModeLimits {
            small_w: (SMALL_ANGLE_RAD * 0.5).cos(),
            smallish_w: (HYSTERESIS_FACTOR * SMALL_ANGLE_RAD * 0.5).cos(),
            enter_bend: SA_BOND_BEND_RAD,
            stay_bend: HYSTERESIS_FACTOR * SA_BOND_BEND_RAD,
            enter_ext: SA_BOND_EXT_PERC,
            stay_ext: HYSTERESIS_FACTOR * SA_BOND_EXT_PERC,
            half: 0.5,
            trig,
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
            trig: self.trig,
        }
    }
}

/// The fields of [`BondCoeffs`] from per-lane sources: `one` maps a scalar field getter to a
/// lane value, `mask` a boolean field getter to a lane mask.
macro_rules! coeffs_from {
    ($one:expr, $mask:expr, $limits:expr) => {{
        let one = $one;
        let two = |f: fn(&BondCoeffs) -> [f64; 2]| [one(&|k| f(k)[0]), one(&|k| f(k)[1])];
        BondCoeffs {
            symmetric: $mask(&|k: &BondCoeffs| k.symmetric),
            same_modulus: $mask(&|k: &BondCoeffs| k.same_modulus),
            e1: one(&|k| k.e1),
            e2: one(&|k| k.e2),
            length: one(&|k| k.length),
            cs_area_sum: one(&|k| k.cs_area_sum),
            a2: one(&|k| k.a2),
            b1: one(&|k| k.b1),
            b2: one(&|k| k.b2),
            b3: one(&|k| k.b3),
            d_a1_m: two(|k| k.d_a1_m),
            d_a2_i: two(|k| k.d_a2_i),
            d_b1_m: two(|k| k.d_b1_m),
            d_b2_fm: two(|k| k.d_b2_fm),
            d_b3_i: two(|k| k.d_b3_i),
            bond_z: one(&|k| k.bond_z),
            half_bond_z: one(&|k| k.half_bond_z),
            dt_inv: one(&|k| k.dt_inv),
            limits: $limits,
        }
    }};
}

impl BondCoeffs {
    /// Coefficients for bond damping ratio `bond_damping_z`, time step `dt` (s) and the run's
    /// trigonometry.
    pub fn new(c: &BondConst, bond_damping_z: f64, dt: f64, trig: Trig) -> Self {
        let bond_z = 0.5 * bond_damping_z;
        BondCoeffs {
            symmetric: c.symmetric,
            same_modulus: c.e1_f32 == c.e2_f32,
            e1: c.e1_f32,
            e2: c.e2_f32,
            length: c.length,
            cs_area_sum: c.cs_area_sum,
            a2: c.a2,
            b1: c.b1,
            b2: c.b2,
            b3: c.b3,
            d_a1_m: c.d_a1_m,
            d_a2_i: c.d_a2_i,
            d_b1_m: c.d_b1_m,
            d_b2_fm: c.d_b2_fm,
            d_b3_i: c.d_b3_i,
            bond_z,
            half_bond_z: 0.5 * bond_z,
            dt_inv: 1.0 / dt,
            limits: ModeLimits::new(trig),
        }
    }
}

impl BondCoeffs<F64x2> {
    /// The coefficients of bond `a` in lane 0 and of bond `b` in lane 1.
    pub fn lanes(a: &BondCoeffs, b: &BondCoeffs) -> Self {
        coeffs_from!(
            |f: &dyn Fn(&BondCoeffs) -> f64| F64x2::new([f(a), f(b)]),
            |f: &dyn Fn(&BondCoeffs) -> bool| F64x2::mask([f(a), f(b)]),
            // The same for every kind.
            a.limits.splat()
        )
    }
}

impl<L: Lane> BondCoeffs<L> {
    /// The coefficients of bond kind `k` in every lane (the batch engine: one bond, one
    /// simulation per lane).
    pub fn splat(k: &BondCoeffs) -> Self {
        coeffs_from!(
            |f: &dyn Fn(&BondCoeffs) -> f64| L::splat(f(k)),
            |f: &dyn Fn(&BondCoeffs) -> bool| L::splat_mask(f(k)),
            k.limits.splat()
        )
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

/// One end voxel of a bond (per lane).
#[derive(Clone, Copy, Debug)]
pub struct End<L = f64> {
    /// Position, in m.
    pub pos: V3<L>,
    /// Orientation quaternion.
    pub q: Quat<L>,
    /// Current size, in m.
    pub scale: L,
}

impl End<F64x2> {
    /// Voxel `v[0]` in lane 0 and voxel `v[1]` in lane 1.
    #[inline(always)]
    pub fn gather(pos: &[V3], orient: &[Quat], scale: &[f64], v: [u32; 2]) -> Self {
        let (a, b) = (v[0] as usize, v[1] as usize);
        let pair = |x: f64, y: f64| F64x2::new([x, y]);
        let (oa, ob) = (&orient[a], &orient[b]);
        End {
            pos: [
                pair(pos[a][0], pos[b][0]),
                pair(pos[a][1], pos[b][1]),
                pair(pos[a][2], pos[b][2]),
            ],
            q: Quat::new(
                pair(oa.w, ob.w),
                pair(oa.x, ob.x),
                pair(oa.y, ob.y),
                pair(oa.z, ob.z),
            ),
            scale: pair(scale[a], scale[b]),
        }
    }
}

/// `ToXDirBond` of a quaternion's vector part.
#[inline(always)]
fn relabel<L: Lane>(axis: Axis, q: Quat<L>) -> Quat<L> {
    let [x, y, z] = axis.to_x([q.x, q.y, q.z]);
    Quat { w: q.w, x, y, z }
}

#[inline(always)]
fn neg3<L: Lane>(v: V3<L>) -> V3<L> {
    [v[0].neg(), v[1].neg(), v[2].neg()]
}

#[inline(always)]
fn add3<L: Lane>(a: V3<L>, b: V3<L>) -> V3<L> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `f·v` (the reference's scalar-times-vector).
#[inline(always)]
fn scale3<L: Lane>(f: L, v: V3<L>) -> V3<L> {
    [f * v[0], f * v[1], f * v[2]]
}

/// A bond in its local frame: Δ (`_Pos2`), θ₁, θ₂, and the frame rotation R (`TotalRot`).
#[derive(Clone, Copy)]
struct Local<L> {
    pos2: V3<L>,
    angle1: V3<L>,
    angle2: V3<L>,
    total_rot: Quat<L>,
}

impl<L: Lane> Local<L> {
    #[inline(always)]
    fn select(m: L::Mask, t: Local<L>, f: Local<L>) -> Local<L> {
        Local {
            pos2: select3(m, t.pos2, f.pos2),
            angle1: select3(m, t.angle1, f.angle1),
            angle2: select3(m, t.angle2, f.angle2),
            total_rot: Quat::select(m, t.total_rot, f.total_rot),
        }
    }
}

/// Small angle: θ₁ = 0, θ₂ = rotvec(q₁*·q₂), Δ = d̃ − (ℓ₀, 0, 0), R = q₁*.
#[inline(always)]
fn small_angle<L: Lane>(
    aligned: V3<L>,
    rel: Quat<L>,
    nom: L,
    q1_conj: Quat<L>,
    trig: Trig,
) -> Local<L> {
    Local {
        pos2: [aligned[0] - nom, aligned[1], aligned[2]],
        angle1: [L::splat(0.0); 3],
        angle2: rel.to_rotation_vector(trig),
        total_rot: q1_conj,
    }
}

/// Large angle: Q rotates d̃ onto +x, Δ = (|d| − ℓ₀, 0, 0), θ₁ = rotvec(Q), R = Q·q₁*,
/// θ₂ = rotvec(R·q₂) (with q₂ and d relabelled).
#[inline(always)]
fn large_angle<L: Lane>(
    aligned: V3<L>,
    d: V3<L>,
    q2: Quat<L>,
    nom: L,
    q1_conj: Quat<L>,
    trig: Trig,
) -> Local<L> {
    let to_x = Quat::from_angle_to_pos_x(aligned, trig);
    let total_rot = to_x.mul(q1_conj);
    let zero = L::splat(0.0);
    Local {
        pos2: [length(d) - nom, zero, zero],
        angle1: to_x.to_rotation_vector(trig),
        angle2: total_rot.mul(q2).to_rotation_vector(trig),
        total_rot,
    }
}

/// Compute one bond (or one per lane) along axis `Axis::ALL[A]` into `out`, and return its
/// strain Δₓ/L_b (the divergence test reads it). The axis is a constant so that the
/// relabelling compiles to register moves. `damping` is false in step 1, where the reference's
/// dt is still 0 and it skips damping.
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
    let d = axis.to_x(sub(e2.pos, e1.pos));
    let q1 = relabel(axis, e1.q);
    let q2 = relabel(axis, e2.q);
    let aligned = q1.rotate_inv(d);
    let q1_conj = q1.conjugate();
    let rel = q1_conj.mul(q2);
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

    let trig = lim.trig;
    let local = if L::all(small) {
        small_angle(aligned, rel, nom_distance, q1_conj, trig)
    } else if !L::any(small) {
        large_angle(aligned, d, q2, nom_distance, q1_conj, trig)
    } else {
        Local::select(
            small,
            small_angle(aligned, rel, nom_distance, q1_conj, trig),
            large_angle(aligned, d, q2, nom_distance, q1_conj, trig),
        )
    };
    let damp = L::and(keep, L::splat_mask(damping));
    finish(k, mem, axis, [keep, damp], local, out)
}

/// The rest of [`update`] from the local state: stress, beam forces, damping (in the lanes
/// `damp`), memory (in the lanes `keep`), and the output in world axes; returns the strain.
#[inline(always)]
fn finish<L: Lane>(
    k: &BondCoeffs<L>,
    mem: &mut BondMemory<L>,
    axis: Axis,
    [keep, damp]: [L::Mask; 2],
    local: Local<L>,
    out: &mut BondOutput<L>,
) -> L {
    let Local {
        pos2: p,
        angle1: a1,
        angle2: a2,
        total_rot,
    } = local;
    let strain = p[0] / k.length;
    let stress = bond_stress(k, strain);
    let two = L::splat(2.0);
    let mut f1 = [
        stress * k.cs_area_sum / two,
        k.b1 * p[1] - k.b2 * (a1[2] + a2[2]),
        k.b1 * p[2] + k.b2 * (a1[1] + a2[1]),
    ];
    let mut f2 = neg3(f1);
    let neg_b2 = k.b2.neg();
    let mut m1 = [
        k.a2 * (a1[0] - a2[0]),
        k.b2 * p[2] + k.b3 * (two * a1[1] + a2[1]),
        neg_b2 * p[1] + k.b3 * (two * a1[2] + a2[2]),
    ];
    let mut m2 = [
        k.a2 * (a2[0] - a1[0]),
        k.b2 * p[2] + k.b3 * (a1[1] + two * a2[1]),
        neg_b2 * p[1] + k.b3 * (a1[2] + two * a2[2]),
    ];
    let all_symmetric = L::all(k.symmetric);

    // Damping (`AddDampForces`), skipped in the lanes whose bond switched mode and in step 1.
    if L::any(damp) {
        let rv = scale3(k.dt_inv, sub(p, mem.last_pos2));
        let r1 = scale3(k.dt_inv, sub(a1, mem.last_angle1));
        let r2 = scale3(k.dt_inv, sub(a2, mem.last_angle2));
        let (wy, wz) = (r1[1] + r2[1], r1[2] + r2[2]);
        let c = |d: [L; 2], i: usize| d[i];
        let damped_f1 = add3(
            f1,
            scale3(
                k.bond_z,
                [
                    c(k.d_a1_m, 0) * rv[0],
                    c(k.d_b1_m, 0) * rv[1] - c(k.d_b2_fm, 0) * wz,
                    c(k.d_b1_m, 0) * rv[2] + c(k.d_b2_fm, 0) * wy,
                ],
            ),
        );
        if !all_symmetric {
            let damped_f2 = add3(
                f2,
                scale3(
                    k.bond_z,
                    [
                        c(k.d_a1_m, 1).neg() * rv[0],
                        c(k.d_b1_m, 1).neg() * rv[1] + c(k.d_b2_fm, 1) * wz,
                        c(k.d_b1_m, 1).neg() * rv[2] - c(k.d_b2_fm, 1) * wy,
                    ],
                ),
            );
            f2 = select3(damp, damped_f2, f2);
        }
        f1 = select3(damp, damped_f1, f1);
        let twist = r2[0] - r1[0];
        let damped_m1 = add3(
            m1,
            scale3(
                k.half_bond_z,
                [
                    c(k.d_a2_i, 0).neg() * twist,
                    c(k.d_b2_fm, 0) * rv[2] + c(k.d_b3_i, 0) * (two * r1[1] + r2[1]),
                    c(k.d_b2_fm, 0).neg() * rv[1] + c(k.d_b3_i, 0) * (two * r1[2] + r2[2]),
                ],
            ),
        );
        let damped_m2 = add3(
            m2,
            scale3(
                k.half_bond_z,
                [
                    c(k.d_a2_i, 1) * twist,
                    c(k.d_b2_fm, 1) * rv[2] + c(k.d_b3_i, 1) * (r1[1] + two * r2[1]),
                    c(k.d_b2_fm, 1).neg() * rv[1] + c(k.d_b3_i, 1) * (r1[2] + two * r2[2]),
                ],
            ),
        );
        m1 = select3(damp, damped_m1, m1);
        m2 = select3(damp, damped_m2, m2);
    }
    mem.last_pos2 = select3(keep, p, mem.last_pos2);
    mem.last_angle1 = select3(keep, a1, mem.last_angle1);
    mem.last_angle2 = select3(keep, a2, mem.last_angle2);

    // Back to world axes: rotate by R⁻¹, then undo the relabelling. F₂ of a symmetric bond is
    // −F₁ (the reference's `Force2 = -Force1`).
    let back = |v: V3<L>| axis.to_orig(total_rot.rotate_inv(v));
    out.force[0] = back(f1);
    out.force[1] = if all_symmetric {
        neg3(out.force[0])
    } else {
        select3(k.symmetric, neg3(out.force[0]), back(f2))
    };
    out.moment[0] = back(m1);
    out.moment[1] = back(m2);
    strain
}

/// The bond stress σ for a strain (`UpdateBondStrain` with the linear material model σ = E·ε,
/// E as `float`): for unequal moduli the strain is split between the voxels until their
/// stresses agree (at most three refinements), and the two stresses are averaged.
#[inline(always)]
fn bond_stress<L: Lane>(k: &BondCoeffs<L>, strain: L) -> L {
    let equal = k.e1 * strain;
    if L::all(k.same_modulus) {
        return equal;
    }
    let two = L::splat(2.0);
    let tolerance = L::splat(STRAIN_SPLIT_TOLERANCE);
    let (mut v1, mut v2) = (strain, strain);
    let (mut s1, mut s2) = (k.e1 * v1, k.e2 * v2);
    let spread = |s1: L, s2: L| {
        let diff = L::select(s1.ge(s2), s1 - s2, s2 - s1);
        let sum = s1 + s2;
        (diff, L::select(sum.lt(L::splat(0.0)), sum.neg(), sum))
    };
    let mut going = L::splat_mask(true);
    for _ in 0..STRAIN_SPLIT_ROUNDS {
        let (diff, sum) = spread(s1, s2);
        going = L::and(going, diff.gt(sum * tolerance));
        if !L::any(going) {
            break;
        }
        let n1 = two * s2 / (s1 + s2) * v1;
        let n2 = two * s1 / (s1 + s2) * v2;
        v1 = L::select(going, n1, v1);
        v2 = L::select(going, n2, v2);
        s1 = k.e1 * v1;
        s2 = k.e2 * v2;
    }
    L::select(k.same_modulus, equal, (s1 + s2) / two)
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

#[cfg(test)]
mod tests;

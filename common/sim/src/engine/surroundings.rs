//! The environment's forces on a free voxel (docs/design/physics.md, "The environment"): drag
//! and buoyancy of the fluid, and the wall's penalty contact with Coulomb friction. Constants
//! are computed once per topology ([`Surroundings::of`]); the force code is generic over lanes,
//! branches on the voxel's state becoming per-lane selections.
//!
//! Friction follows the idea of later Voxelyze versions (voxcraft-sim's floor): a per-voxel
//! "stuck" flag. A stuck voxel in contact stays stuck while the tangential force is within
//! μs·N, its tangential momentum held at zero; a larger force breaks it loose. A sliding voxel
//! feels μk·N against its tangential velocity, and sticks in the step that friction stops it
//! (its tangential momentum would reverse). This formulation of the transitions is our own.

use crate::engine::lanes::Lane;
use crate::engine::math::{length2, select3, V3};
use crate::environment::{CUBE_DRAG_COEFFICIENT, STOKES_PER_FACE};
use crate::settings::SimSettings;

/// The environment's constants for the voxel pass.
#[derive(Clone, Debug, Default)]
pub struct Surroundings {
    fluid: Option<FluidForces>,
    wall: Option<WallForces>,
}

/// The fluid's coefficients.
#[derive(Clone, Copy, Debug)]
struct FluidForces {
    /// Viscous drag per exposed face over L·v: STOKES_PER_FACE · μ, in Pa·s.
    viscous: f64,
    /// Pressure drag over (projected exposed area · |v| · v): ½ ρ C_d, in kg/m³.
    pressure: f64,
    /// Buoyancy along z per m³ of voxel, −ρ·g_z, in N/m³ (0 without gravity).
    buoyancy: f64,
}

/// The wall plane and its friction.
#[derive(Clone, Copy, Debug)]
pub(super) struct WallForces {
    /// Unit normal, towards the body's side.
    n: V3,
    /// Signed distance of the plane from the origin along `n`, in m.
    offset: f64,
    mu_static: f64,
    mu_kinetic: f64,
}

/// What the wall's contact decided while the forces were summed, for the momentum update.
pub(super) struct Grip<L: Lane> {
    /// Lanes where static friction holds: the tangential momentum is set to zero.
    holds: L::Mask,
    /// Lanes that slide in contact with a tangential velocity (their velocity, `v_t`).
    sliding: L::Mask,
    v_t: V3<L>,
}

impl Surroundings {
    /// The constants of the settings' environment.
    pub fn of(s: &SimSettings) -> Surroundings {
        let env = &s.environment;
        let fluid = env.fluid.map(|fl| FluidForces {
            viscous: STOKES_PER_FACE * fl.viscosity_pa_s,
            pressure: 0.5 * fl.density_kg_m3 * CUBE_DRAG_COEFFICIENT,
            buoyancy: if s.gravity_on() {
                -fl.density_kg_m3 * s.grav_acc_m_s2
            } else {
                0.0
            },
        });
        let wall = env.wall.map(|w| {
            let n = w.unit_normal();
            WallForces {
                n,
                offset: w.point_m[0] * n[0] + w.point_m[1] * n[1] + w.point_m[2] * n[2],
                mu_static: w.mu_static,
                mu_kinetic: w.mu_kinetic,
            }
        });
        Surroundings { fluid, wall }
    }

    /// The wall, if there is one.
    #[inline(always)]
    pub(super) fn wall(&self) -> Option<&WallForces> {
        self.wall.as_ref()
    }

    /// Adds the fluid's drag and buoyancy on a voxel of edge `l` with the exposed faces
    /// `exposed` (bit i for slot i: +x, −x, +y, −y, +z, −z) moving at `u`, to `f`.
    #[inline(always)]
    pub(super) fn add_fluid<L: Lane>(&self, exposed: u8, l: L, u: V3<L>, f: &mut V3<L>) {
        let Some(fluid) = self.fluid else {
            return;
        };
        let c = L::splat;
        let face = |slot: usize| c(f64::from((exposed >> slot) & 1));
        // Viscous: STOKES_PER_FACE · μ · L per exposed face, against the velocity.
        let faces = f64::from(exposed.count_ones());
        if fluid.viscous > 0.0 && faces > 0.0 {
            let k = c(fluid.viscous * faces) * l;
            *f = [f[0] - k * u[0], f[1] - k * u[1], f[2] - k * u[2]];
        }
        // Pressure: ½ ρ C_d A |v| v, A the exposed area projected on the direction of motion.
        // A·|v| = L² Σ_a |u_a| · (the face on the side u_a points to is exposed), no division.
        if fluid.pressure > 0.0 && faces > 0.0 {
            let mut area_speed = c(0.0);
            for (a, &ua) in u.iter().enumerate() {
                let windward = L::select(ua.gt(c(0.0)), face(2 * a), face(2 * a + 1));
                area_speed = area_speed + ua.abs() * windward;
            }
            let k = c(fluid.pressure) * l * l * area_speed;
            *f = [f[0] - k * u[0], f[1] - k * u[1], f[2] - k * u[2]];
        }
        // Buoyancy: the weight of the displaced fluid (the voxel's current volume), upwards.
        if fluid.buoyancy != 0.0 {
            f[2] = f[2] + c(fluid.buoyancy) * l * l * l;
        }
    }
}

impl WallForces {
    /// Adds the wall's normal force and friction on a voxel of edge `scale` at `pos` moving at
    /// `u` to `f`, which holds every other force on it (static friction balances their
    /// tangential part). `stiffness` and `damping` are the normal spring and dashpot (as the
    /// floor's); `stuck` is the voxel's flag from the previous step.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn add_contact<L: Lane>(
        &self,
        stiffness: f64,
        damping: f64,
        scale: L,
        pos: V3<L>,
        u: V3<L>,
        stuck: L::Mask,
        f: &mut V3<L>,
    ) -> Grip<L> {
        let c = L::splat;
        let n = self.n.map(c);
        let dot = |a: V3<L>, b: V3<L>| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let tangential = |a: V3<L>| {
            let an = dot(a, n);
            [a[0] - an * n[0], a[1] - an * n[1], a[2] - an * n[2]]
        };
        let zero = c(0.0);
        let penetration = c(0.5) * scale - (dot(pos, n) - c(self.offset));
        let contact = penetration.gt(zero);
        // Normal: spring and dashpot; friction's N is the spring part (never negative).
        let normal = c(stiffness) * penetration;
        let pushed = normal - c(damping) * dot(u, n);
        let f_n = [pushed * n[0], pushed * n[1], pushed * n[2]];
        let with_normal = [f[0] + f_n[0], f[1] + f_n[1], f[2] + f_n[2]];
        // Static: the tangential force within μs·N (compared squared, no root).
        let f_t = tangential(with_normal);
        let limit = c(self.mu_static) * normal;
        let within = length2(f_t).le(limit * limit);
        let was_stuck = L::and(contact, stuck);
        let holds = L::and(was_stuck, within);
        // Kinetic: μk·N against the tangential velocity; a voxel just broken loose has none
        // yet, and slips along the tangential force.
        let v_t = tangential(u);
        let along = select3(was_stuck, f_t, v_t);
        let along2 = length2(along);
        let unit = L::select(along2.gt(zero), c(1.0) / along2.sqrt(), zero);
        let k = c(-self.mu_kinetic) * normal * unit;
        let kinetic = [k * along[0], k * along[1], k * along[2]];
        let held = f_t.map(L::neg);
        let friction = select3(holds, held, kinetic);
        let total = [
            with_normal[0] + friction[0],
            with_normal[1] + friction[1],
            with_normal[2] + friction[2],
        ];
        *f = select3(contact, total, *f);
        Grip {
            holds,
            sliding: L::and(L::and(contact, L::not(stuck)), length2(v_t).gt(zero)),
            v_t,
        }
    }

    /// The momentum `p` after the step's force, with the tangential part set to zero where
    /// static friction holds or where friction stopped a sliding voxel (its tangential momentum
    /// no longer points along the velocity it had); and the voxel's new stuck flag.
    #[inline(always)]
    pub(super) fn hold<L: Lane>(&self, grip: &Grip<L>, p: V3<L>) -> (V3<L>, L::Mask) {
        let c = L::splat;
        let n = self.n.map(c);
        let pn = p[0] * n[0] + p[1] * n[1] + p[2] * n[2];
        let normal_part = [pn * n[0], pn * n[1], pn * n[2]];
        let p_t = [
            p[0] - normal_part[0],
            p[1] - normal_part[1],
            p[2] - normal_part[2],
        ];
        let v = grip.v_t;
        let along = p_t[0] * v[0] + p_t[1] * v[1] + p_t[2] * v[2];
        let stopped = L::and(grip.sliding, along.le(c(0.0)));
        let stuck = L::or(grip.holds, stopped);
        (select3(stuck, normal_part, p), stuck)
    }
}

//! Self-collision: the candidate pair list (rebuilt on the reference's displacement rule) and the
//! contact forces of the two contact models (docs/design/physics.md section 5 and section 11).
//!
//! The reference tests all pairs of surface voxels; here a uniform grid with cells half a filter
//! distance wide enumerates only neighbouring cells, and each voxel's candidates are sorted, so
//! the pair list (and its order, which fixes the force summation order) is identical. The
//! physical model, whose lists are rebuilt many times in a run, keeps a superset of them (a
//! Verlet list, [`Skin`]) and rebuilds from it while no voxel has moved far enough to leave it.

use crate::engine::math::{length, length2, sub, V3};
use crate::settings::{ContactModel, SimSettings};

/// What the contact search reads of the world of voxels. The topology implements it (and
/// caches the at-rest list built through it), so collision sits beneath the topology.
pub trait ContactWorld {
    /// Number of voxels.
    fn voxel_count(&self) -> usize;
    /// Voxel size (lattice pitch), in m.
    fn voxel_size(&self) -> f64;
    /// The surface voxels, in index order.
    fn surface(&self) -> &[u32];
    /// The nearby list of surface voxel `i` (its index in [`ContactWorld::surface`]).
    fn nearby_of_surface(&self, i: usize) -> &[u32];
    /// Lattice coordinates of voxel `v`.
    fn coords_of(&self, v: usize) -> [i32; 3];
    /// Mass of voxel `v`, in kg.
    fn mass_of(&self, v: usize) -> f64;
    /// Axial stiffness a1 = E·L of a collision bond between voxels `v` and `w`, in N/m.
    fn contact_a1(&self, v: usize, w: usize) -> f64;
    /// The contact list of the voxels at rest, where self-collision is on.
    fn rest_contacts(&self) -> Option<&Contacts>;
}

/// The reference initialises its rebuild accumulator to `FLT_MAX`, forcing a rebuild in step 1.
pub const REBUILD_ACCUMULATOR_START: f64 = f32::MAX as f64;

/// Grid cells are 1/`GRID_REACH` of the filter distance wide, so the candidates of a voxel lie
/// within `GRID_REACH` cells of its own: (2·2 + 1)³ cells of (filter/2)³ cover 2.3× less volume
/// than 3³ cells of filter³.
const GRID_REACH: u32 = 2;

/// The [`Skin`]'s margin beyond the filter distance, in voxel lengths: its superset serves until
/// some surface voxel has moved half of it from where the superset was built. With two, a
/// scrambled field (the beam hardly moves) lists from the at-rest superset for its whole horizon
/// (with one, the superset was built anew at nearly every rebuild); a beam that bends and
/// stretches as one still builds it about ten times per run (BENCHMARKS.md, "The superset on a
/// beam that bends as one").
const SKIN_MARGIN_VOXELS: f64 = 2.0;

/// One candidate contact (voxel `v1` < voxel `v2`).
#[derive(Clone, Copy, Debug)]
pub struct ContactPair {
    pub v1: u32,
    pub v2: u32,
    /// Axial stiffness of the collision bond a1 = E·L, in N/m.
    pub a1: f64,
    /// Normal damping coefficient (physical model), in N·s/m.
    pub damping: f64,
}

/// The contact list with its scratch buffers (reused across rebuilds: no allocation once warm).
#[derive(Clone, Debug, Default)]
pub struct Contacts {
    /// The pairs whose forces are computed, in the reference's order.
    pub pairs: Vec<ContactPair>,
    /// The candidates the contact rule lists (the statistics' list length): `pairs.len()`, plus
    /// the pairs left out as out of reach ([`ContactRule::reach`]).
    listed: usize,
    /// Force on voxel 2 of each pair (voxel 1 gets the negation).
    pub force2: Vec<V3>,
    /// Per-voxel CSR list of `pair << 1 | (voxel is v2)`, in pair order.
    pub voxel_start: Vec<u32>,
    pub voxel_items: Vec<u32>,
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    cell_items: Vec<u32>,
    candidates: Vec<u32>,
    /// Per voxel: 1 + the surface index whose nearby list was marked last.
    near_mark: Vec<u32>,
    grid_dims: [u32; 3],
    /// The physical model's superset of the candidates.
    skin: Skin,
}

/// A superset of the physical model's candidates (a Verlet list): per surface voxel i, the
/// surface voxels j > i, ascending, that the contact rule does not exclude by their lattice
/// positions and that lay within the filter distance plus a margin m when it was built. While
/// no surface voxel has moved m/2 since, every pair within the filter distance is in it (a pair's
/// distance shrinks by at most the sum of its voxels' displacements), so a rebuild tests only
/// these pairs, in the order the grid search would list them, and lists the same pairs.
#[derive(Clone, Debug, Default)]
struct Skin {
    /// Per surface index, the start of its candidates in `items` (one more entry than surface
    /// voxels; empty while no superset is held).
    start: Vec<u32>,
    /// Surface indices.
    items: Vec<u32>,
    /// Positions of the surface voxels (by surface index) when the superset was built.
    anchor: Vec<V3>,
    /// The squared displacement, in m², up to which the superset serves.
    reach2: f64,
}

impl Skin {
    /// True if the superset holds every candidate at positions `pos`.
    #[inline(always)]
    fn holds(&self, surface: &[u32], pos: &[V3]) -> bool {
        self.anchor.len() == surface.len()
            && !surface.is_empty()
            && (surface.iter().zip(&self.anchor))
                .all(|(&v, &a)| length2(sub(pos[v as usize], a)) <= self.reach2)
    }
}

/// Parameters of the contact rule.
#[derive(Clone, Copy, Debug)]
pub struct ContactRule<'a> {
    pub model: ContactModel,
    /// Collision horizon H, in voxel lengths.
    pub horizon: f64,
    /// Damping ratio of the physical model.
    pub damping_z: f64,
    /// The physical model's reach: of the candidates a rebuild lists, it keeps only the pairs
    /// that can touch before the next rebuild ([`ContactRule::with_reach`]). `None` keeps every
    /// candidate.
    pub reach: Option<Reach<'a>>,
}

/// How far apart two voxels can be at a rebuild and still touch before the next one.
#[derive(Clone, Copy, Debug)]
pub struct Reach<'a> {
    /// Per voxel, the largest size it reaches in the run, in m.
    pub max_size: &'a [f64],
    /// By how much the distance of two voxels can shrink while a list is in use, in m.
    pub motion: f64,
}

impl Reach<'_> {
    /// The squared distance below which voxels `v` and `w` are kept, in m²: the mean of their
    /// largest sizes plus the motion, a millionth above it for rounding.
    #[inline(always)]
    pub(super) fn reach2(&self, v: usize, w: usize) -> f64 {
        let r = ((self.max_size[v] + self.max_size[w]) * 0.5 + self.motion) * (1.0 + 1e-6);
        r * r
    }
}

impl<'a> ContactRule<'a> {
    /// The contact rule of these settings, keeping every candidate.
    pub fn of(s: &SimSettings) -> Self {
        ContactRule {
            model: s.contact_model,
            horizon: s.collision_horizon,
            damping_z: s.col_damping_z,
            reach: None,
        }
    }

    /// [`ContactRule::of`] with the physical model's reach for voxels no larger than
    /// `max_size` (m, per voxel: the largest size each reaches in the run) on a lattice of pitch
    /// `voxel_size` (m). Two voxels touch when their distance is below the mean of their sizes;
    /// a list is used until some voxel has moved (H − 1)/2 voxel lengths since its rebuild, so
    /// the distance of a pair shrinks by at most (H − 1) voxel lengths meanwhile. A pair
    /// farther apart at the rebuild than the mean of its largest sizes plus that gets exactly
    /// zero force for the list's life, and leaving it out changes no bit (a voxel's force sum
    /// then lacks a `+0.0`, which its momentum, starting at `+0.0`, never tells apart). The
    /// reference model keeps every candidate.
    pub fn with_reach(s: &SimSettings, max_size: &'a [f64], voxel_size: f64) -> Self {
        let rule = ContactRule::of(s);
        let motion = (rule.horizon - 1.0) * voxel_size;
        ContactRule {
            reach: (rule.model == ContactModel::Physical && motion.is_finite())
                .then_some(Reach { max_size, motion }),
            ..rule
        }
    }
}

impl Contacts {
    /// The at-rest list a run with `rule` starts from: the world's
    /// ([`ContactWorld::rest_contacts`], built by the same [`Contacts::rebuild`] from the same
    /// positions and sizes as a run's first rebuild), left as it is without a reach, else
    /// narrowed to it ([`Contacts::within_reach`] at the rest positions `rest_pos`).
    pub fn rest_list<'w, W: ContactWorld>(
        topo: &'w W,
        rule: ContactRule<'_>,
        rest_pos: &[V3],
    ) -> Option<std::borrow::Cow<'w, Contacts>> {
        let rest = topo.rest_contacts()?;
        Some(match rule.reach {
            None => std::borrow::Cow::Borrowed(rest),
            Some(_) => std::borrow::Cow::Owned(rest.within_reach(topo, rule, rest_pos)),
        })
    }

    /// Rebuild the candidate list for step `step`: every run starts at rest, so its first
    /// rebuild copies `rest` ([`Contacts::rest_list`]) where there is one; else
    /// [`Contacts::rebuild`].
    #[inline(always)]
    pub fn rebuild_at<W: ContactWorld>(
        &mut self,
        step: u64,
        rest: Option<&Contacts>,
        topo: &W,
        rule: ContactRule<'_>,
        pos: &[V3],
        scale: &[f64],
    ) {
        match rest.filter(|_| step == 1) {
            Some(rest) => self.clone_from(rest),
            None => self.rebuild(topo, rule, pos, scale),
        }
    }

    /// Rebuild the candidate list from the current positions and sizes.
    #[inline(always)]
    pub fn rebuild<W: ContactWorld>(
        &mut self,
        topo: &W,
        rule: ContactRule<'_>,
        pos: &[V3],
        scale: &[f64],
    ) {
        self.pairs.clear();
        self.listed = 0;
        let filter = rule.horizon * 1.5 * topo.voxel_size();
        match rule.model {
            ContactModel::Reference => self.list_reference(topo, rule, pos, scale, filter),
            ContactModel::Physical => self.list_physical(topo, rule, pos, filter),
        }
        self.force2.clear();
        self.force2.resize(self.pairs.len(), [0.0; 3]);
        self.index_by_voxel(topo.voxel_count());
    }

    /// The reference model's pairs: the candidates of the grid search that are not in the
    /// voxel's nearby list and lie within the horizon of its size.
    #[inline(always)]
    fn list_reference<W: ContactWorld>(
        &mut self,
        topo: &W,
        rule: ContactRule<'_>,
        pos: &[V3],
        scale: &[f64],
        filter: f64,
    ) {
        let surface = topo.surface();
        if !surface.is_empty() {
            self.fill_grid(surface, pos, filter);
        }
        self.near_mark.clear();
        self.near_mark.resize(topo.voxel_count(), 0);
        for i in 0..surface.len() {
            let v1 = surface[i];
            let p1 = pos[v1 as usize];
            self.collect_candidates(i, surface, pos, p1, filter * filter);
            if !self.candidates.is_empty() {
                for &u in topo.nearby_of_surface(i) {
                    self.near_mark[u as usize] = i as u32 + 1;
                }
            }
            // Only the candidates that pass the distance filter are sorted, so the pairs come
            // out in the reference's (i, j) order.
            self.candidates.sort_unstable();
            for k in 0..self.candidates.len() {
                let v2 = surface[self.candidates[k] as usize];
                if self.near_mark[v2 as usize] == i as u32 + 1 {
                    continue;
                }
                let s1 = scale[v1 as usize];
                let act = rule.horizon * (s1 + s1) * 0.5;
                if length2(sub(p1, pos[v2 as usize])) < act * act {
                    self.listed += 1;
                    self.push_pair(topo, rule, v1, v2);
                }
            }
        }
    }

    /// The physical model's pairs: the surface voxels within the filter distance that are not
    /// lattice neighbours (they differ by more than one cell along some axis), kept where in
    /// reach; tested from the [`Skin`], built anew where it no longer holds.
    #[inline(always)]
    fn list_physical<W: ContactWorld>(
        &mut self,
        topo: &W,
        rule: ContactRule<'_>,
        pos: &[V3],
        filter: f64,
    ) {
        let surface = topo.surface();
        if !self.skin.holds(surface, pos) {
            self.build_skin(topo, pos, filter);
        }
        let filter2 = filter * filter;
        let skin = std::mem::take(&mut self.skin);
        for i in 0..surface.len() {
            let v1 = surface[i];
            let p1 = pos[v1 as usize];
            let (s, e) = (skin.start[i] as usize, skin.start[i + 1] as usize);
            for &j in &skin.items[s..e] {
                let v2 = surface[j as usize];
                let d2 = length2(sub(p1, pos[v2 as usize]));
                if d2 < filter2 {
                    self.listed += 1;
                    let within = rule
                        .reach
                        .is_none_or(|r| d2 < r.reach2(v1 as usize, v2 as usize));
                    if within {
                        self.push_pair(topo, rule, v1, v2);
                    }
                }
            }
        }
        self.skin = skin;
    }

    /// The [`Skin`] at positions `pos`, by the grid search at the filter distance plus the
    /// margin.
    fn build_skin<W: ContactWorld>(&mut self, topo: &W, pos: &[V3], filter: f64) {
        let surface = topo.surface();
        let margin = SKIN_MARGIN_VOXELS * topo.voxel_size();
        let wide = filter + margin;
        let mut skin = std::mem::take(&mut self.skin);
        skin.start.clear();
        skin.items.clear();
        skin.anchor.clear();
        if !surface.is_empty() {
            self.fill_grid(surface, pos, wide);
        }
        for i in 0..surface.len() {
            let v1 = surface[i];
            let p1 = pos[v1 as usize];
            skin.start.push(skin.items.len() as u32);
            skin.anchor.push(p1);
            self.collect_candidates(i, surface, pos, p1, wide * wide);
            self.candidates.sort_unstable();
            let a = topo.coords_of(v1 as usize);
            skin.items
                .extend(self.candidates.iter().copied().filter(|&j| {
                    let b = topo.coords_of(surface[j as usize] as usize);
                    (0..3).any(|ax| (a[ax] - b[ax]).abs() > 1)
                }));
        }
        skin.start.push(skin.items.len() as u32);
        // A millionth below half the margin, for the rounding of the distances.
        let reach = margin * 0.5 * (1.0 - 1e-6);
        skin.reach2 = if pos.iter().all(|p| p.iter().all(|x| x.is_finite())) {
            reach * reach
        } else {
            // Positions that are not finite: the next rebuild builds it again.
            f64::NEG_INFINITY
        };
        self.skin = skin;
    }

    /// Append the pair (v1, v2) with its stiffness and damping.
    #[inline(always)]
    fn push_pair<W: ContactWorld>(&mut self, topo: &W, rule: ContactRule<'_>, v1: u32, v2: u32) {
        let a1 = topo.contact_a1(v1 as usize, v2 as usize);
        let (m1, m2) = (topo.mass_of(v1 as usize), topo.mass_of(v2 as usize));
        let reduced = m1 * m2 / (m1 + m2);
        self.pairs.push(ContactPair {
            v1,
            v2,
            a1,
            damping: rule.damping_z * 2.0 * (a1 * reduced).sqrt(),
        });
    }

    /// The number of candidates the contact rule listed at the last rebuild, pairs out of reach
    /// included.
    pub fn listed(&self) -> usize {
        self.listed
    }

    /// This list with the pairs out of `rule`'s reach left out, for positions `pos` (those of
    /// the list's rebuild): the world's at-rest list ([`ContactWorld::rest_contacts`], which
    /// keeps every candidate) as a run with a reach uses it.
    pub fn within_reach<W: ContactWorld>(
        &self,
        topo: &W,
        rule: ContactRule<'_>,
        pos: &[V3],
    ) -> Self {
        let mut out = Contacts::default();
        let Some(reach) = rule.reach else {
            out.clone_from(self);
            return out;
        };
        out.pairs.extend(self.pairs.iter().filter(|p| {
            let (v, w) = (p.v1 as usize, p.v2 as usize);
            length2(sub(pos[v], pos[w])) < reach.reach2(v, w)
        }));
        out.listed = self.listed;
        out.skin = self.skin.clone();
        out.force2.resize(out.pairs.len(), [0.0; 3]);
        out.index_by_voxel(topo.voxel_count());
        out
    }

    /// Sort the surface voxels into grid cells of width ≥ `filter`.
    #[inline(always)]
    fn fill_grid(&mut self, surface: &[u32], pos: &[V3], filter: f64) {
        let cell = filter / f64::from(GRID_REACH) * 1.0001;
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for &v in surface {
            for a in 0..3 {
                lo[a] = lo[a].min(pos[v as usize][a]);
                hi[a] = hi[a].max(pos[v as usize][a]);
            }
        }
        let dims: [u32; 3] = std::array::from_fn(|a| {
            let span = ((hi[a] - lo[a]) / cell).floor();
            if span.is_finite() && span >= 0.0 {
                (span as u32).saturating_add(1).min(1 << 10)
            } else {
                1
            }
        });
        let coord = |p: V3, a: usize| -> u32 {
            let c = ((p[a] - lo[a]) / cell).floor();
            if c.is_finite() && c > 0.0 {
                (c as u32).min(dims[a] - 1)
            } else {
                0
            }
        };
        let n_cells = (dims[0] * dims[1] * dims[2]) as usize;
        self.cell_start.clear();
        self.cell_start.resize(n_cells + 2, 0);
        self.cell_of.clear();
        for &v in surface {
            let p = pos[v as usize];
            let c = coord(p, 0) + dims[0] * (coord(p, 1) + dims[1] * coord(p, 2));
            self.cell_of.push(c);
            self.cell_start[c as usize + 2] += 1;
        }
        for c in 2..self.cell_start.len() {
            self.cell_start[c] += self.cell_start[c - 1];
        }
        self.cell_items.clear();
        self.cell_items.resize(surface.len(), 0);
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.cell_start[c as usize + 1];
            self.cell_items[*slot as usize] = i as u32;
            *slot += 1;
        }
        // cell_start[c] .. cell_start[c + 1] now spans cell c.
        self.cell_start.truncate(n_cells + 1);
        self.grid_dims = dims;
    }

    /// Surface indices j > i in the cells around surface voxel i whose squared distance to
    /// `p1` is below `filter2` (the reference's first test), unsorted.
    #[inline(always)]
    fn collect_candidates(&mut self, i: usize, surface: &[u32], pos: &[V3], p1: V3, filter2: f64) {
        self.candidates.clear();
        let dims = self.grid_dims;
        let c = self.cell_of[i];
        let cx = c % dims[0];
        let cy = (c / dims[0]) % dims[1];
        let cz = c / (dims[0] * dims[1]);
        let r = GRID_REACH;
        let (x0, x1) = (cx.saturating_sub(r), (cx + r).min(dims[0] - 1));
        for z in cz.saturating_sub(r)..=(cz + r).min(dims[2] - 1) {
            for y in cy.saturating_sub(r)..=(cy + r).min(dims[1] - 1) {
                // Cells x0..=x1 of this row are consecutive, and so are their items.
                let row = dims[0] * (y + dims[1] * z);
                let s = self.cell_start[(row + x0) as usize] as usize;
                let e = self.cell_start[(row + x1) as usize + 1] as usize;
                for &j in &self.cell_items[s..e] {
                    if j as usize > i {
                        let d2 = length2(sub(p1, pos[surface[j as usize] as usize]));
                        if d2 < filter2 {
                            self.candidates.push(j);
                        }
                    }
                }
            }
        }
    }

    #[inline(always)]
    fn index_by_voxel(&mut self, n: usize) {
        self.voxel_start.clear();
        self.voxel_start.resize(n + 2, 0);
        for p in &self.pairs {
            self.voxel_start[p.v1 as usize + 2] += 1;
            self.voxel_start[p.v2 as usize + 2] += 1;
        }
        for v in 2..self.voxel_start.len() {
            self.voxel_start[v] += self.voxel_start[v - 1];
        }
        self.voxel_items.clear();
        self.voxel_items.resize(2 * self.pairs.len(), 0);
        for (k, p) in self.pairs.iter().enumerate() {
            for (v, is_v2) in [(p.v1, 0), (p.v2, 1)] {
                let slot = &mut self.voxel_start[v as usize + 1];
                self.voxel_items[*slot as usize] = (k as u32) << 1 | is_v2;
                *slot += 1;
            }
        }
        self.voxel_start.truncate(n + 1);
    }

    /// Contact forces of every pair from the current state, read voxel by voxel (so that the
    /// batch engine reads one lane of its packed state without copying it out).
    #[inline(always)]
    pub fn compute_forces(
        &mut self,
        model: ContactModel,
        pos: impl Fn(usize) -> V3,
        vel: impl Fn(usize) -> V3,
        scale: impl Fn(usize) -> f64,
    ) {
        for (k, p) in self.pairs.iter().enumerate() {
            let (i, j) = (p.v1 as usize, p.v2 as usize);
            let pos2 = sub(pos(j), pos(i));
            let r = length(pos2);
            self.force2[k] = match model {
                ContactModel::Reference => {
                    let nom = (scale(i) + scale(j)) * 0.75;
                    let rel = nom - r;
                    if rel > 0.0 {
                        let inv = 1.0 / r;
                        [
                            inv * pos2[0] * p.a1 * rel,
                            inv * pos2[1] * p.a1 * rel,
                            inv * pos2[2] * p.a1 * rel,
                        ]
                    } else {
                        [0.0; 3]
                    }
                }
                ContactModel::Physical => {
                    let nom = (scale(i) + scale(j)) * 0.5;
                    let rel = nom - r;
                    if rel > 0.0 && r > 0.0 {
                        let n = [pos2[0] / r, pos2[1] / r, pos2[2] / r];
                        let dv = sub(vel(j), vel(i));
                        let vn = dv[0] * n[0] + dv[1] * n[1] + dv[2] * n[2];
                        let magnitude = (p.a1 * rel - p.damping * vn).max(0.0);
                        [n[0] * magnitude, n[1] * magnitude, n[2] * magnitude]
                    } else {
                        [0.0; 3]
                    }
                }
            };
        }
    }

    /// Sum of contact forces on voxel `v`, in pair order (`CalcTotalForce`).
    #[inline(always)]
    pub fn add_voxel_force(&self, v: usize, total: &mut V3) {
        let (s, e) = (self.voxel_start[v], self.voxel_start[v + 1]);
        for &item in &self.voxel_items[s as usize..e as usize] {
            let f = self.force2[(item >> 1) as usize];
            if item & 1 == 1 {
                total[0] += f[0];
                total[1] += f[1];
                total[2] += f[2];
            } else {
                total[0] += -f[0];
                total[1] += -f[1];
                total[2] += -f[2];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::topology::Topology;

    /// The positions of the builtin bender's voxels at rest, each moved by a pseudo-random
    /// displacement of length up to `amplitude` (m).
    fn shaken(topo: &Topology, amplitude: f64, seed: u64) -> Vec<V3> {
        let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let per_axis = amplitude / 3f64.sqrt();
        topo.voxels()
            .nominal_pos()
            .iter()
            .map(|p| p.map(|x| x + per_axis * next()))
            .collect()
    }

    /// The list as the grid search makes it, with a superset built at these very positions.
    fn fresh(topo: &Topology, rule: ContactRule<'_>, pos: &[V3], scale: &[f64]) -> Contacts {
        let mut c = Contacts::default();
        c.rebuild(topo, rule, pos, scale);
        c
    }

    fn same(a: &Contacts, b: &Contacts) {
        assert_eq!(a.listed, b.listed);
        let key = |c: &Contacts| -> Vec<(u32, u32, u64, u64)> {
            (c.pairs.iter())
                .map(|p| (p.v1, p.v2, p.a1.to_bits(), p.damping.to_bits()))
                .collect()
        };
        assert_eq!(key(a), key(b));
        assert_eq!(
            (&a.voxel_start, &a.voxel_items),
            (&b.voxel_start, &b.voxel_items)
        );
    }

    /// A superset built at rest gives, at shaken positions, the list the grid search gives
    /// there: while no voxel has moved half the margin (it serves), and beyond (it is built
    /// again), with and without the reach.
    #[test]
    fn the_skin_lists_what_the_grid_search_lists() {
        let s = SimSettings::physical();
        let m = crate::builtin::builtin("bender").unwrap();
        let topo = Topology::new(&m, &s).unwrap();
        let size = topo.voxel_size();
        let scale = topo.voxels().nominal_size().to_vec();
        let max_size: Vec<f64> = scale.iter().map(|x| x * 1.3).collect();
        let rules = [
            ContactRule::of(&s),
            ContactRule::with_reach(&s, &max_size, size),
        ];
        for rule in rules {
            let rest = fresh(&topo, rule, topo.voxels().nominal_pos(), &scale);
            for (k, amplitude) in [0.1, 0.45, 0.9, 1.5, 3.0].into_iter().enumerate() {
                // As a run does: the rest list first, then rebuilds at moved positions.
                let mut reused = rest.clone();
                for round in 0..2 {
                    let pos = shaken(&topo, amplitude * size, (2 * k + round) as u64);
                    if round == 0 {
                        let served = reused.skin.holds(topo.surface(), &pos);
                        assert_eq!(served, amplitude < SKIN_MARGIN_VOXELS / 2.0, "{amplitude}");
                    }
                    reused.rebuild(&topo, rule, &pos, &scale);
                    same(&reused, &fresh(&topo, rule, &pos, &scale));
                    assert!(reused.listed > 0);
                }
            }
        }
    }
}

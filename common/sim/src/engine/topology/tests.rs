//! Each step of [`Topology::new`] on tiny lattices whose voxels, bonds and lists are counted by
//! hand from the lattice drawing (the expected values come from the picture, not the code).

use super::bonds::NO_BOND;
use super::*;
use crate::dof::Dof;
use crate::morphology::{BoundaryRegion, Material};

const L: f64 = 0.01;

/// A morphology of lattice `dims` with these cells (x fastest), the paper's palette and its
/// fixed x = 0 face.
fn lattice(dims: [usize; 3], cells: &[u8]) -> Morphology {
    assert_eq!(cells.len(), dims[0] * dims[1] * dims[2]);
    Morphology {
        name: "tiny".to_string(),
        dims,
        voxel_size_m: L,
        cells: cells.to_vec(),
        palette: Morphology::paper_palette(),
        boundary: vec![BoundaryRegion::fixed_x0_face()],
    }
}

fn topology(m: &Morphology) -> Topology {
    Topology::new(m, &SimSettings::paper()).expect("a valid tiny lattice")
}

/// The bonds along axis `a` as (v1, v2) pairs.
fn bonds_along(t: &Topology, a: usize) -> Vec<(u32, u32)> {
    let bonds = t.bonds();
    bonds.list()[bonds.axis_range(a)]
        .iter()
        .map(|b| (b.v1, b.v2))
        .collect()
}

#[test]
fn a_row_of_two_has_one_x_bond_and_a_fixed_end() {
    // x: [0][1], voxel 0 on the fixed face.
    let t = topology(&lattice([2, 1, 1], &[1, 1]));
    let voxels = t.voxels();
    assert_eq!(t.len(), 2);
    assert_eq!(voxels.lattice_index(), &[0, 1]);
    assert_eq!(voxels.coords(), &[[0, 0, 0], [1, 0, 0]]);
    assert_eq!(
        voxels.nominal_pos(),
        &[[0.5 * L, 0.5 * L, 0.5 * L], [1.5 * L, 0.5 * L, 0.5 * L]]
    );
    assert_eq!(voxels.dof_fixed(), &[Dof::ALL, Dof::NONE]);
    assert_eq!(voxels.fully_fixed_count(), 1);

    assert_eq!(t.bonds().len(), 1);
    assert_eq!(bonds_along(&t, 0), [(0, 1)]);
    assert!(bonds_along(&t, 1).is_empty() && bonds_along(&t, 2).is_empty());
    // Voxel 0 holds the bond in +x, voxel 1 in −x; every other slot is empty.
    let n = NO_BOND;
    assert_eq!(t.bonds().slots(), &[[0, n, n, n, n, n], [n, 0, n, n, n, n]]);
    // Empty slots gather the zero output, just after the one bond's.
    assert_eq!(t.bonds().zero_output(), 1);
    assert_eq!(
        t.bonds().gather_slots(),
        &[[0, 1, 1, 1, 1, 1], [1, 0, 1, 1, 1, 1]]
    );
    // One bond makes one lane pair whose second lane writes to the scratch output.
    assert_eq!(t.scratch_output(), 2);
    let pairs = t.bonds().pairs();
    assert_eq!(pairs.len(), 1);
    assert_eq!(
        (pairs[0].v1, pairs[0].v2, pairs[0].out),
        ([0, 0], [1, 1], [0, 2])
    );
    assert_eq!(t.bonds().pair_axis_start(), [0, 1, 1, 1]);

    assert_eq!(t.surface_lists().surface(), &[0, 1]);
    assert_eq!(t.free_end_face(), &[1]);
}

#[test]
fn a_square_has_no_bond_between_its_two_fixed_voxels() {
    // y=1: [2][3]
    // y=0: [0][1]   voxels 0 and 2 on the fixed face.
    let t = topology(&lattice([2, 2, 1], &[1, 1, 1, 1]));
    assert_eq!(t.len(), 4);
    assert_eq!(t.voxels().fully_fixed_count(), 2);
    assert_eq!(bonds_along(&t, 0), [(0, 1), (2, 3)]);
    assert_eq!(bonds_along(&t, 1), [(1, 3)]);
    assert!(bonds_along(&t, 2).is_empty());
    // x: one full pair; y: one bond padded with itself.
    let pairs = t.bonds().pairs();
    assert_eq!(t.bonds().pair_axis_start(), [0, 1, 2, 2]);
    assert_eq!(pairs[0].out, [0, 1]);
    assert_eq!(pairs[1].out, [2, t.scratch_output()]);
    assert_eq!(t.surface_lists().surface(), &[0, 1, 2, 3]);
    assert_eq!(t.free_end_face(), &[1, 3]);
}

#[test]
fn an_l_shape_numbers_voxels_in_lattice_order_and_shares_bond_kinds() {
    // y=1: [ ][ ][3]      materials: y=1: . . 3
    // y=0: [0][1][2]                 y=0: 1 3 1
    let t = topology(&lattice([3, 2, 1], &[1, 3, 1, 0, 0, 3]));
    let voxels = t.voxels();
    assert_eq!(voxels.lattice_index(), &[0, 1, 2, 5]);
    assert_eq!(voxels.material(), &[1, 3, 1, 3]);
    assert_eq!(bonds_along(&t, 0), [(0, 1), (1, 2)]);
    assert_eq!(bonds_along(&t, 1), [(2, 3)]);
    // Kinds by ordered material pair, in order of first appearance: (1, 3), then (3, 1);
    // the y bond 2→3 is (1, 3) again.
    let kinds: Vec<u32> = t.bonds().list().iter().map(|b| b.kind).collect();
    assert_eq!(kinds, [0, 1, 0]);
    assert_eq!(t.bonds().kinds().len(), 2);
    // A pair's coefficient pack: kind of lane 0 · kinds + kind of lane 1.
    let packs: Vec<u32> = t.bonds().pairs().iter().map(|p| p.kinds).collect();
    assert_eq!(packs, [1, 0]);
    // The paper's two materials differ only in expansion: equal moduli and masses make even
    // their mixed bonds symmetric.
    assert!(t.bonds().kinds().iter().all(|k| k.symmetric));
    assert_eq!(
        voxels.dof_fixed(),
        &[Dof::ALL, Dof::NONE, Dof::NONE, Dof::NONE]
    );
    assert_eq!(t.free_end_face(), &[2, 3]);
}

#[test]
fn a_bond_between_different_moduli_is_not_symmetric() {
    let mut m = lattice([2, 1, 1], &[1, 2]);
    let stiff = Material {
        youngs_modulus_pa: 2.0 * Material::paper_passive().youngs_modulus_pa,
        ..Material::paper_passive()
    };
    m.palette.insert(2, stiff);
    let t = topology(&m);
    let kind = &t.bonds().kinds()[0];
    assert!(!kind.symmetric);
    assert_eq!(kind.e2_f32, 2.0 * kind.e1_f32);
}

#[test]
fn only_a_voxel_with_all_six_slots_bonded_is_off_the_surface() {
    // A 3×3×3 cube: the centre (lattice index 13, voxel 13) is bonded on every side.
    let t = topology(&lattice([3, 3, 3], &[1; 27]));
    let surface = t.surface_lists().surface();
    assert_eq!(surface.len(), 26);
    assert!(!surface.contains(&13));
    assert_eq!(t.voxels().fully_fixed_count(), 9);
    // 3 axes × 9 lines × 2 bonds, less the 12 y and z bonds inside the fixed face.
    assert_eq!(t.bonds().len(), 54 - 12);
    assert_eq!(t.free_end_face().len(), 9);
}

#[test]
fn nearby_lists_reach_the_given_hops_breadth_first() {
    // [0][1][2]: every voxel is on the surface.
    let t = topology(&lattice([3, 1, 1], &[1, 1, 1]));
    let one_hop = SurfaceLists::find(t.bonds(), Some(1));
    assert_eq!(one_hop.nearby_of_surface(0), &[0, 1]);
    // Slot order: +x first, then −x.
    assert_eq!(one_hop.nearby_of_surface(1), &[1, 2, 0]);
    assert_eq!(one_hop.nearby_of_surface(2), &[2, 1]);
    let two_hops = SurfaceLists::find(t.bonds(), Some(2));
    assert_eq!(two_hops.nearby_of_surface(0), &[0, 1, 2]);
    let none = SurfaceLists::find(t.bonds(), None);
    assert_eq!(none.surface(), &[0, 1, 2]);
    // The paper's rule (H = 2) reaches ⌊1.5·2⌋ = 3 hops.
    assert_eq!(nearby_hops(&SimSettings::paper()), Some(3));
    assert_eq!(t.surface_lists().nearby_of_surface(0), &[0, 1, 2]);
}

#[test]
fn partly_fixed_regions_share_their_load_and_keep_their_bonds() {
    // [0][1] both touched by a region over the whole lattice that fixes translation only and
    // pulls down with 2 N; the x = 0 face is fully fixed on top.
    let mut m = lattice([2, 1, 1], &[1, 1]);
    m.boundary.push(BoundaryRegion {
        corner: [0.0; 3],
        size: [1.0; 3],
        dof_fixed: Dof::TRANSLATION.bits(),
        force_n: [0.0, 0.0, -2.0],
        torque_nm: [0.0, 0.5, 0.0],
    });
    let t = topology(&m);
    let voxels = t.voxels();
    assert_eq!(voxels.dof_fixed(), &[Dof::ALL, Dof::TRANSLATION]);
    assert_eq!(voxels.ext_force(), &[[0.0, 0.0, -1.0], [0.0, 0.0, -1.0]]);
    assert_eq!(voxels.ext_torque(), &[[0.0, 0.25, 0.0], [0.0, 0.25, 0.0]]);
    assert_eq!(voxels.fully_fixed_count(), 1);
    assert_eq!(t.bonds().len(), 1);

    // Without the fixed face both voxels are only partly fixed: the bond stays.
    m.boundary.remove(0);
    let t = topology(&m);
    assert_eq!(t.voxels().fully_fixed_count(), 0);
    assert_eq!(t.bonds().len(), 1);
    // Bits beyond the six degrees of freedom are ignored.
    m.boundary[0].dof_fixed = 0b1100_0000 | Dof::ALL.bits();
    assert_eq!(topology(&m).voxels().fully_fixed_count(), 2);
    assert_eq!(topology(&m).bonds().len(), 0);
}

#[test]
fn voxel_constants_follow_the_material() {
    let t = topology(&lattice([2, 1, 1], &[1, 3]));
    let voxels = t.voxels();
    for (v, mat) in [Material::paper_passive(), Material::paper_active()]
        .iter()
        .enumerate()
    {
        let mass = mat.density_kg_m3 * L * L * L;
        close(voxels.mass()[v], mass);
        close(voxels.mass_inv()[v], 1.0 / mass);
        close(voxels.inertia(v), mass * L * L / 6.0);
        close(voxels.inertia_inv()[v], 6.0 / (mass * L * L));
        close(voxels.first_moment(v), mass * L / 2.0);
        close(
            voxels.slow_lin()[v],
            2.0 * (mass * mat.youngs_modulus_pa * L).sqrt(),
        );
        assert_eq!(voxels.e_mod()[v], mat.youngs_modulus_pa);
        assert_eq!(voxels.poisson()[v], mat.poisson_ratio);
        assert_eq!(voxels.cte()[v], mat.cte_per_k);
        assert_eq!(voxels.nominal_size()[v], L);
    }
}

#[test]
fn the_time_step_is_a_fraction_of_the_fastest_axial_period() {
    // Two voxels of one material: a1 = E·L, ω² = a1/m, dt = dt_frac / (2π·ω), with the
    // reference engine's π (3.1415926) in the paper profile.
    let s = SimSettings::paper();
    assert!(s.reference_rounding);
    let pi = crate::engine::math::REFERENCE_PI;
    let t = topology(&lattice([2, 1, 1], &[1, 1]));
    let mat = Material::paper_passive();
    let mass = mat.density_kg_m3 * L * L * L;
    let omega = (mat.youngs_modulus_pa * L / mass).sqrt();
    close(t.dt(), s.dt_frac / (2.0 * pi * omega));
    // Angular decay per step: 1 − 10·ζ_s·2√(I·E·L³)/I·dt, I = m·L²/6.
    let i = mass * L * L / 6.0;
    let decay = 1.0
        - 10.0 * s.slow_damping_z * 2.0 * (i * mat.youngs_modulus_pa * L.powi(3)).sqrt() / i
            * t.dt();
    close(t.voxels().ang_mom_fact()[1], decay);

    // A lone voxel has no bond: its own E/m sets the frequency.
    let lone = topology(&lattice([1, 1, 1], &[1]));
    assert!(lone.bonds().is_empty());
    let omega = (mat.youngs_modulus_pa / mass).sqrt();
    close(lone.dt(), s.dt_frac / (2.0 * pi * omega));
}

#[test]
fn every_per_voxel_array_has_the_voxel_count() {
    let t = topology(&lattice([3, 2, 2], &[1, 3, 1, 0, 3, 1, 1, 1, 0, 3, 3, 1]));
    let (v, n) = (t.voxels(), t.len());
    assert_eq!(n, 10);
    let lengths = [
        v.lattice_index().len(),
        v.material().len(),
        v.coords().len(),
        v.nominal_pos().len(),
        v.nominal_size().len(),
        v.mass().len(),
        v.mass_inv().len(),
        v.inertia_inv().len(),
        v.e_mod().len(),
        v.poisson().len(),
        v.cte().len(),
        v.slow_lin().len(),
        v.ang_mom_fact().len(),
        v.dof_fixed().len(),
        v.ext_force().len(),
        v.ext_torque().len(),
        t.bonds().slots().len(),
        t.bonds().gather_slots().len(),
    ];
    assert!(lengths.iter().all(|&len| len == n), "{lengths:?}");
}

#[test]
fn lattices_too_large_for_i32_coordinates_are_refused() {
    let mut m = lattice([1, 1, 1], &[1]);
    m.dims = [usize::MAX / 2, 1, 1];
    assert!(matches!(
        check_dims(&m),
        Err(SimError::InvalidMorphology { .. })
    ));
}

/// Equal to within a few rounding errors.
fn close(a: f64, b: f64) {
    assert!((a - b).abs() <= 1e-12 * b.abs(), "{a} vs {b}");
}

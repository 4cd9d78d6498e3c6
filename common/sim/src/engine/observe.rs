//! A read-only view of the voxels after each step, for pictures and animations
//! ([`World::run_observed`](super::World::run_observed)).
//!
//! The observer is a generic parameter of the step loop: the plain [`World::run`](super::World::run)
//! passes a closure that does nothing, which the compiler removes, so a run nobody watches costs
//! what it did before.

/// The voxels after one step, in simulation order (the order of
/// [`World::voxel_cells`](super::World::voxel_cells)).
#[derive(Clone, Copy, Debug)]
pub struct StepView<'a> {
    /// The step just taken (1-based).
    pub step: u64,
    /// Simulated time after the step, in s.
    pub t_s: f64,
    /// Centre of each voxel, in m.
    pub positions_m: &'a [[f64; 3]],
    /// Current edge length of each voxel (nominal size times actuation), in m.
    pub sizes_m: &'a [f64],
}

#[cfg(test)]
mod tests {
    use crate::builtin::builtin;
    use crate::settings::{SimSettings, TipRule};
    use crate::World;

    #[test]
    fn observing_a_run_changes_nothing_and_sees_every_step() {
        let m = builtin("bender").unwrap();
        let settings = SimSettings::paper();
        assert_eq!(settings.tip, TipRule::LastVoxel);
        let world = World::new(&m, &settings).unwrap();
        let phases: Vec<f64> = (0..m.cell_count()).map(|i| (i % 7) as f64 / 7.0).collect();
        let plain = world.run(&phases).unwrap();
        let mut seen = Vec::new();
        let observed = world
            .run_observed(&phases, &mut |v| {
                assert_eq!(v.positions_m.len(), world.voxels());
                assert_eq!(v.sizes_m.len(), world.voxels());
                seen.push((v.step, v.t_s, v.positions_m[world.voxels() - 1]));
            })
            .unwrap();
        assert_eq!(observed, plain);
        assert_eq!(observed.tip_dz_m.to_bits(), plain.tip_dz_m.to_bits());
        let steps: Vec<u64> = seen.iter().map(|s| s.0).collect();
        assert_eq!(steps, (1..=world.steps()).collect::<Vec<_>>());
        // The tip trace is the last voxel's position: the view shows the same bits.
        for entry in &plain.trace {
            let (_, t, tip) = seen[entry.step as usize - 1];
            assert_eq!(t.to_bits(), entry.t_s.to_bits());
            assert_eq!(tip.map(f64::to_bits), entry.position_m.map(f64::to_bits));
        }
    }

    #[test]
    fn the_fixed_end_stays_at_rest_in_the_view() {
        let m = builtin("bender").unwrap();
        let world = World::new(&m, &SimSettings::paper()).unwrap();
        let rest = world.rest_positions_m().to_vec();
        let x0: Vec<usize> = (0..world.voxels())
            .filter(|&v| m.coords(world.voxel_cells()[v])[0] == 0)
            .collect();
        assert_eq!(x0.len(), 64);
        let mut moved = false;
        world
            .run_observed(&vec![0.0; m.cell_count()], &mut |v| {
                for &i in &x0 {
                    assert_eq!(
                        v.positions_m[i], rest[i],
                        "fixed voxel {i} at step {}",
                        v.step
                    );
                }
                moved |= v.positions_m.iter().zip(&rest).any(|(p, r)| p != r);
            })
            .unwrap();
        assert!(moved, "the free voxels move");
    }
}

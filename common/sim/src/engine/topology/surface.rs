//! The lists the collision rule reads: the surface voxels, and the voxels near each of them; and
//! each voxel's exposed faces, which the fluid of an environment acts on.

use crate::engine::topology::bonds::{Bonds, NO_BOND};

/// Surface voxels and, for the reference contact rule, each one's nearby list (CSR layout).
#[derive(Clone, Debug)]
pub struct SurfaceLists {
    /// Voxels with at least one empty bond slot, in index order.
    surface: Vec<u32>,
    /// Per voxel, its exposed faces (no bond across them): bit i for slot i (+x, −x, +y, −y,
    /// +z, −z).
    exposed: Vec<u8>,
    /// Voxels within ⌊1.5·H⌋ bond hops of each surface voxel (itself included), by surface
    /// index: those of `surface[i]` are `nearby[nearby_start[i]..nearby_start[i + 1]]`. Empty
    /// unless the reference contact rule is on.
    nearby_start: Vec<u32>,
    nearby: Vec<u32>,
}

impl SurfaceLists {
    /// The surface voxels of these bonds and, given `nearby_hops`, each one's nearby list: the
    /// voxels within that many permanent bonds (breadth-first), itself included, in the order
    /// they are reached.
    pub fn find(bonds: &Bonds, nearby_hops: Option<usize>) -> SurfaceLists {
        let slots = bonds.slots();
        let surface: Vec<u32> = (0..slots.len() as u32)
            .filter(|&v| slots[v as usize].contains(&NO_BOND))
            .collect();
        let exposed = slots
            .iter()
            .map(|slot| {
                (slot.iter().enumerate())
                    .filter(|(_, &b)| b == NO_BOND)
                    .fold(0u8, |bits, (i, _)| bits | 1 << i)
            })
            .collect();
        let mut lists = SurfaceLists {
            surface,
            exposed,
            nearby_start: vec![0],
            nearby: Vec::new(),
        };
        if let Some(hops) = nearby_hops {
            lists.nearby_lists(bonds, hops);
        }
        lists
    }

    /// Fill the nearby list of every surface voxel within `hops` bonds.
    fn nearby_lists(&mut self, bonds: &Bonds, hops: usize) {
        // The voxel across each slot: one load per neighbour in the search.
        let neighbours = bonds.neighbours();
        let mut seen = vec![u32::MAX; neighbours.len()];
        // Each list is built in place at the end of `nearby`.
        let list = &mut self.nearby;
        list.reserve(self.surface.len() * 8);
        self.nearby_start.reserve(self.surface.len());
        for (i, &v) in self.surface.iter().enumerate() {
            let stamp = i as u32;
            let base = list.len();
            list.push(v);
            seen[v as usize] = stamp;
            let (mut start, mut stop) = (base, base + 1);
            for _ in 0..hops {
                for j in start..stop {
                    for &other in &neighbours[list[j] as usize] {
                        if let Some(mark) = seen.get_mut(other as usize) {
                            if *mark != stamp {
                                *mark = stamp;
                                list.push(other);
                            }
                        }
                    }
                }
                start = stop;
                stop = list.len();
            }
            self.nearby_start.push(list.len() as u32);
        }
    }

    /// The surface voxels, in index order.
    #[inline(always)]
    pub fn surface(&self) -> &[u32] {
        &self.surface
    }

    /// Per voxel, its exposed faces: bit i set where slot i (+x, −x, +y, −y, +z, −z) has no
    /// bond.
    #[inline(always)]
    pub fn exposed_faces(&self) -> &[u8] {
        &self.exposed
    }

    /// The nearby list of surface voxel `surface[i]` (where nearby lists were asked for).
    #[inline]
    pub fn nearby_of_surface(&self, i: usize) -> &[u32] {
        let s = self.nearby_start[i] as usize;
        let e = self.nearby_start[i + 1] as usize;
        &self.nearby[s..e]
    }
}

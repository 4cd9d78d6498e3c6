//! Spawn allocation (neat-python's `compute_spawn`, docs/design/evolution.md §6.2) made exact: 0.93's
//! total drifts around `pop_size`; like neat-python 2.0's `_adjust_spawn_exact`, shortfalls go to
//! the smallest species first and surpluses come from the largest first, never below the
//! minimum species size. Only if `species × min_size` exceeds the population does a species get
//! fewer (down to 1), so the population size is exactly `pop_size` every generation.

/// Offspring per species: each species moves half-way from its previous size towards its
/// adjusted-fitness share, rounded ties-to-even as Python's `round`, then normalised and made
/// to sum exactly to `pop_size`.
pub fn compute_spawn(
    adjusted_fitness: &[f64],
    previous_sizes: &[usize],
    pop_size: usize,
    min_species_size: usize,
) -> Vec<usize> {
    let af_sum: f64 = adjusted_fitness.iter().sum();
    let min_size = min_species_size as f64;
    let mut spawn: Vec<f64> = adjusted_fitness
        .iter()
        .zip(previous_sizes)
        .map(|(&af, &ps)| {
            let s = if af_sum > 0.0 {
                min_size.max(af / af_sum * pop_size as f64)
            } else {
                min_size
            };
            let ps = ps as f64;
            let d = (s - ps) * 0.5;
            let c = d.round_ties_even();
            if c != 0.0 {
                ps + c
            } else if d > 0.0 {
                ps + 1.0
            } else if d < 0.0 {
                ps - 1.0
            } else {
                ps
            }
        })
        .collect();
    let total: f64 = spawn.iter().sum();
    if total > 0.0 {
        let norm = pop_size as f64 / total;
        for s in &mut spawn {
            *s = (*s * norm).round_ties_even();
        }
    }
    let mut spawn: Vec<usize> = spawn
        .into_iter()
        .map(|s| (s.max(0.0) as usize).max(min_species_size))
        .collect();
    adjust_exact(&mut spawn, pop_size, min_species_size);
    spawn
}

/// Makes `spawn` sum to `pop_size` (see the module doc).
fn adjust_exact(spawn: &mut [usize], pop_size: usize, min_size: usize) {
    if spawn.is_empty() {
        return;
    }
    let total: usize = spawn.iter().sum();
    if total < pop_size {
        let mut deficit = pop_size - total;
        let mut order: Vec<usize> = (0..spawn.len()).collect();
        order.sort_by_key(|&i| (spawn[i], i));
        for &i in order.iter().cycle() {
            if deficit == 0 {
                break;
            }
            spawn[i] += 1;
            deficit -= 1;
        }
    } else if total > pop_size {
        let mut surplus = total - pop_size;
        for floor in [min_size.max(1), 1] {
            while surplus > 0 {
                let mut order: Vec<usize> =
                    (0..spawn.len()).filter(|&i| spawn[i] > floor).collect();
                if order.is_empty() {
                    break;
                }
                order.sort_by_key(|&i| (std::cmp::Reverse(spawn[i]), i));
                for i in order {
                    if surplus == 0 {
                        break;
                    }
                    spawn[i] -= 1;
                    surplus -= 1;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moves_half_way_with_ties_to_even() {
        // Shares 30/20 of 50; previous 25/25: d = 2.5 → round 2 (ties to even), −2.5 → −2.
        assert_eq!(compute_spawn(&[0.6, 0.4], &[25, 25], 50, 1), vec![27, 23]);
    }

    #[test]
    fn sums_exactly_to_pop_size() {
        let s = compute_spawn(&[0.1, 0.2, 0.3, 0.0, 0.05], &[10, 10, 10, 10, 10], 50, 2);
        assert_eq!(s.iter().sum::<usize>(), 50);
        assert!(s.iter().all(|&n| n >= 2));
        let s = compute_spawn(&[0.0, 0.0, 0.0], &[1, 1, 1], 50, 1);
        assert_eq!(s.iter().sum::<usize>(), 50);
        // More species than pop_size / min_size: still exact, at least one each.
        let s = compute_spawn(&[1.0; 6], &[1; 6], 10, 2);
        assert_eq!(s.iter().sum::<usize>(), 10);
        assert!(s.iter().all(|&n| n >= 1));
    }
}

//! Phase offsets from unbounded samples: the actuation is periodic in a voxel's offset, so a
//! sample is brought within the designers' bound by whole periods, which changes no fitness.

/// `x` shifted by whole `period`s into [−`bound`, `bound`] (unchanged when already inside).
/// Needs `bound` ≥ `period`/2 > 0, so that every value has a shift that lands inside; a
/// non-finite `x` is returned as it is (and rejected by the decoder downstream).
pub fn within_bound(x: f64, period: f64, bound: f64) -> f64 {
    if !x.is_finite() || x.abs() <= bound {
        return x;
    }
    // The shift to the principal interval [−period/2, period/2].
    let wrapped = x - period * (x / period).round();
    if wrapped.abs() <= bound {
        wrapped
    } else {
        // Only rounding at ±period/2 can land here; the other end is inside.
        wrapped - period * wrapped.signum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn inside_values_are_kept_bit_for_bit() {
        for x in [0.0, 0.3, -6.2, TAU, -TAU] {
            assert_eq!(within_bound(x, 1.0, TAU).to_bits(), x.to_bits());
        }
    }

    #[test]
    fn outside_values_move_by_whole_periods_into_the_bound() {
        for &(period, bound) in &[(1.0, TAU), (TAU, TAU), (1.0, 0.5)] {
            for k in -2000..2000 {
                let x = f64::from(k) * 0.37 + 0.001;
                let y = within_bound(x, period, bound);
                assert!(y.abs() <= bound, "{x} -> {y}");
                let periods = (x - y) / period;
                assert!((periods - periods.round()).abs() < 1e-9, "{x} -> {y}");
            }
        }
        assert!(within_bound(f64::NAN, 1.0, TAU).is_nan());
    }
}

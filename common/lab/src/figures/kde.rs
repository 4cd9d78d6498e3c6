//! Gaussian kernel density estimate with Scott's bandwidth, as scipy's `gaussian_kde` computes
//! it by default (and seaborn's violins use): bandwidth h = n^(−1/5) · s, with s the sample
//! standard deviation (ddof = 1).

/// A one-dimensional Gaussian KDE of a sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Kde {
    sample: Vec<f64>,
    bandwidth: f64,
}

impl Kde {
    /// The estimate of `sample` (finite values) with Scott's bandwidth; `None` if the sample has
    /// fewer than two values or no spread (the density is then a point, not a curve).
    pub fn scott(sample: &[f64]) -> Option<Kde> {
        let n = sample.len();
        if n < 2 || sample.iter().any(|x| !x.is_finite()) {
            return None;
        }
        let (lo, hi) = sample
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        if hi <= lo {
            return None;
        }
        let mean = sample.iter().sum::<f64>() / n as f64;
        let var = sample.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let bandwidth = (n as f64).powf(-0.2) * var.sqrt();
        (bandwidth > 0.0).then(|| Kde {
            sample: sample.to_vec(),
            bandwidth,
        })
    }

    /// The kernel's standard deviation h, in the sample's unit.
    pub fn bandwidth(&self) -> f64 {
        self.bandwidth
    }

    /// The density at `x`, in 1/(the sample's unit).
    pub fn density(&self, x: f64) -> f64 {
        let h = self.bandwidth;
        let norm = 1.0 / (h * (2.0 * std::f64::consts::PI).sqrt() * self.sample.len() as f64);
        self.sample
            .iter()
            .map(|xi| (-0.5 * ((x - xi) / h).powi(2)).exp())
            .sum::<f64>()
            * norm
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Expected values from scipy 1.17.1: `gaussian_kde(d)` and `k(x)` for the sample below.
    #[test]
    fn matches_scipy_gaussian_kde() {
        let d = [0.08, 0.095, 0.1, 0.11, 0.12, 0.0, 0.15, 0.13, 0.09];
        let k = Kde::scott(&d).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
        assert!(
            close(k.bandwidth(), 0.027297099747443394),
            "{}",
            k.bandwidth()
        );
        for (x, want) in [
            (0.0, 1.6594944823138864),
            (0.05, 2.6965124296430796),
            (0.1, 9.933965582955274),
            (0.125, 8.744044035685816),
            (0.2, 0.39679751145792824),
        ] {
            assert!(
                close(k.density(x), want),
                "x = {x}: {} vs {want}",
                k.density(x)
            );
        }
    }

    #[test]
    fn degenerate_samples_have_no_curve() {
        assert_eq!(Kde::scott(&[0.1]), None);
        assert_eq!(Kde::scott(&[0.1, 0.1, 0.1]), None);
        assert_eq!(Kde::scott(&[0.1, f64::NAN]), None);
    }
}

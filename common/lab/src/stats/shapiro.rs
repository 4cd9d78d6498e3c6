//! The Shapiro–Wilk test of normality by Royston's approximation (AS R94), as scipy uses it.

use statrs::distribution::{ContinuousCDF, Normal};

use super::{check, StatsError};

/// Smallest and largest sample sizes that AS R94 covers.
pub const SHAPIRO_MIN_N: usize = 3;
/// See [`SHAPIRO_MIN_N`]; beyond 5000 scipy only warns, we refuse.
pub const SHAPIRO_MAX_N: usize = 5000;

/// A range below this counts as zero (AS R94's `SMALL`, its fault 6); also its p-value floor.
const SMALL: f64 = 1e-19;

/// The result of [`shapiro`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shapiro {
    /// The W statistic, in (0, 1].
    pub w: f64,
    /// Probability of a W this small under normality.
    pub p: f64,
}

/// Shapiro–Wilk test of the hypothesis that `x` comes from a normal distribution.
///
/// Follows `scipy.stats.shapiro` 1.17, which runs Royston (1995), "Remark AS R94", Applied
/// Statistics 44, on the sorted data minus `x[n / 2]` (the input-order element scipy subtracts
/// for conditioning): the coefficients from Royston's polynomials over the Beasley–Springer (AS 111)
/// normal quantiles, W as the squared correlation of data and coefficients, and p from Royston's
/// normalising transformation (exact for n = 3, where W < 0.75 is reported as W = 0.75, p = 0).
/// The final normal tail comes from `statrs` rather than AS 66. Needs 3 ≤ n ≤ 5000 values that are
/// not all equal.
pub fn shapiro(x: &[f64]) -> Result<Shapiro, StatsError> {
    const TEST: &str = "shapiro";
    check::finite_sample(x, 0)?;
    let n = x.len();
    if n < SHAPIRO_MIN_N {
        return Err(StatsError::TooFew {
            test: TEST,
            need: SHAPIRO_MIN_N,
            got: n,
        });
    }
    if n > SHAPIRO_MAX_N {
        return Err(StatsError::TooMany {
            test: TEST,
            max: SHAPIRO_MAX_N,
            got: n,
        });
    }
    let shift = x[n / 2];
    let mut y: Vec<f64> = x.iter().map(|v| v - shift).collect();
    y.sort_by(f64::total_cmp);
    let range = y[n - 1] - y[0];
    if range < SMALL {
        return Err(StatsError::Constant { test: TEST });
    }
    let half = coefficients(n);
    let full: Vec<f64> = (0..n)
        .map(|i| {
            let mirror = n - 1 - i;
            match i.cmp(&mirror) {
                std::cmp::Ordering::Less => -half[i],
                std::cmp::Ordering::Greater => half[mirror],
                std::cmp::Ordering::Equal => 0.0,
            }
        })
        .collect();
    let scaled: Vec<f64> = y.iter().map(|v| v / range).collect();
    let nf = n as f64;
    let mean_a = full.iter().sum::<f64>() / nf;
    let mean_x = scaled.iter().sum::<f64>() / nf;
    let (mut ssa, mut ssx, mut sax) = (0.0, 0.0, 0.0);
    for (a, v) in full.iter().zip(&scaled) {
        let (da, dx) = (a - mean_a, v - mean_x);
        ssa += da * da;
        ssx += dx * dx;
        sax += da * dx;
    }
    let root = (ssa * ssx).sqrt();
    let w1 = (root - sax) * (root + sax) / (ssa * ssx);
    let w = 1.0 - w1;
    if n == 3 {
        if w < 0.75 {
            return Ok(Shapiro { w: 0.75, p: 0.0 });
        }
        let p = 1.0 - 6.0 / std::f64::consts::PI * w.sqrt().acos();
        return Ok(Shapiro {
            w,
            p: p.clamp(0.0, 1.0),
        });
    }
    Ok(Shapiro {
        w,
        p: p_value(n, w1),
    })
}

/// Royston's coefficients a₁ … a_{n/2} (the upper half, positive, a₁ largest).
fn coefficients(n: usize) -> Vec<f64> {
    const C1: [f64; 6] = [0.0, 0.221157, -0.147981, -2.07119, 4.434685, -2.706056];
    const C2: [f64; 6] = [0.0, 0.042981, -0.293762, -1.752461, 5.682633, -3.582633];
    if n == 3 {
        return vec![std::f64::consts::FRAC_1_SQRT_2];
    }
    let half = n / 2;
    let nf = n as f64;
    // m[i] are the expected normal order statistics (negative for the lower half).
    let m: Vec<f64> = (0..half)
        .map(|i| ppnd((i as f64 + 1.0 - 0.375) / (nf + 0.25)))
        .collect();
    let summ2 = 2.0 * m.iter().map(|v| v * v).sum::<f64>();
    let ssumm2 = summ2.sqrt();
    let rsn = 1.0 / nf.sqrt();
    let a1 = poly(&C1, rsn) - m[0] / ssumm2;
    let mut a = vec![0.0; half];
    let (start, fac) = if n > 5 {
        let a2 = -m[1] / ssumm2 + poly(&C2, rsn);
        let fac = ((summ2 - 2.0 * m[0].powi(2) - 2.0 * m[1].powi(2))
            / (1.0 - 2.0 * a1.powi(2) - 2.0 * a2.powi(2)))
        .sqrt();
        a[1] = a2;
        (2, fac)
    } else {
        (
            1,
            ((summ2 - 2.0 * m[0].powi(2)) / (1.0 - 2.0 * a1.powi(2))).sqrt(),
        )
    };
    a[0] = a1;
    for i in start..half {
        a[i] = -m[i] / fac;
    }
    a
}

/// Royston's normalising transformation of 1 − W to a normal upper tail.
fn p_value(n: usize, w1: f64) -> f64 {
    const C3: [f64; 4] = [0.544, -0.39978, 0.025054, -6.714e-4];
    const C4: [f64; 4] = [1.3822, -0.77857, 0.062767, -0.0020322];
    const C5: [f64; 4] = [-1.5861, -0.31082, -0.083751, 0.0038915];
    const C6: [f64; 3] = [-0.4803, -0.082676, 0.0030302];
    const G: [f64; 2] = [-2.273, 0.459];
    let nf = n as f64;
    let mut y = w1.ln();
    let (m, s) = if n <= 11 {
        let gamma = poly(&G, nf);
        if y >= gamma {
            return SMALL;
        }
        y = -(gamma - y).ln();
        (poly(&C3, nf), poly(&C4, nf).exp())
    } else {
        let ln_n = nf.ln();
        (poly(&C5, ln_n), poly(&C6, ln_n).exp())
    };
    let normal = Normal::new(0.0, 1.0).expect("the standard normal is valid");
    normal.sf((y - m) / s).clamp(0.0, 1.0)
}

/// c₀ + c₁x + c₂x² + … by Horner's rule.
fn poly(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ci| acc * x + ci)
}

/// The normal quantile of Beasley & Springer (1977), "Algorithm AS 111", which AS R94 calls
/// (about 7 digits; kept so that the coefficients match scipy's to the last digits).
fn ppnd(p: f64) -> f64 {
    const SPLIT: f64 = 0.42;
    const A: [f64; 4] = [
        2.50662823884,
        -18.61500062529,
        41.39119773534,
        -25.44106049637,
    ];
    const B: [f64; 5] = [
        1.0,
        -8.47351093090,
        23.08336743743,
        -21.06224101826,
        3.13082909833,
    ];
    const C: [f64; 4] = [-2.78718931138, -2.29796479134, 4.85014127135, 2.32121276858];
    const D: [f64; 3] = [1.0, 3.54388924762, 1.63706781897];
    let q = p - 0.5;
    if q.abs() <= SPLIT {
        let r = q * q;
        return q * poly(&A, r) / poly(&B, r);
    }
    let tail = if q > 0.0 { 1.0 - p } else { p };
    if tail <= 0.0 {
        return 0.0;
    }
    let r = (-tail.ln()).sqrt();
    let v = poly(&C, r) / poly(&D, r);
    if q < 0.0 {
        -v
    } else {
        v
    }
}

//! CMA-ES on functions with known optima, against the evaluation counts published for the
//! standard CMA-ES in 10 dimensions, and its determinism and checkpoint round trip.
//!
//! Published counts (λ = 10, to f < 10⁻¹⁰, n = 10; Hansen and Ostermeier, "Completely
//! derandomized self-adaptation in evolution strategies", Evol. Comput. 9(2), 2001, figures 4–6;
//! Hansen, Müller and Koumoutsakos, Evol. Comput. 11(1), 2003, table 2): about 1.1–1.3 · 10³ on
//! the sphere, about 6 · 10³ on the ellipsoid of condition 10⁶ (rotated or not, full C), about
//! 6–7 · 10³ on Rosenbrock's function. The bounds below allow those with a margin of about 50 %.

use bha_evo::cmaes::{Cmaes, CmaesConfig, CovarianceModel};
use bha_evo::generation_rng;
use nalgebra::DMatrix;
use rand::distr::Distribution;
use rand_distr::StandardNormal;

const N: usize = 10;
const TARGET: f64 = 1e-10;

fn config(covariance: CovarianceModel) -> CmaesConfig {
    CmaesConfig {
        population_size: None,
        covariance,
    }
}

/// Minimises `f` from `mean` with step `sigma` until the best value is below [`TARGET`] or
/// `budget` evaluations are spent; returns (evaluations, best value, best point).
fn minimise(
    f: &dyn Fn(&[f64]) -> f64,
    covariance: CovarianceModel,
    mean: Vec<f64>,
    sigma: f64,
    seed: u64,
    budget: u64,
) -> (u64, f64, Vec<f64>) {
    let mut es = Cmaes::new(config(covariance), mean, sigma, seed).unwrap();
    let mut best = (f64::INFINITY, Vec::new());
    let mut evaluations = 0;
    while evaluations < budget {
        let values: Vec<f64> = es.samples().iter().map(|x| f(x)).collect();
        for (x, &v) in es.samples().iter().zip(&values) {
            evaluations += 1;
            if v < best.0 {
                best = (v, x.clone());
            }
            if best.0 < TARGET {
                eprintln!(
                    "{covariance:?} seed {seed}: f < {TARGET} after {evaluations} evaluations"
                );
                return (evaluations, best.0, best.1);
            }
        }
        let ranks: Vec<Option<f64>> = values.iter().map(|v| Some(-v)).collect();
        es.tell(&ranks).unwrap();
    }
    (evaluations, best.0, best.1)
}

fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

fn ellipsoid_weights() -> Vec<f64> {
    (0..N)
        .map(|i| 10f64.powf(6.0 * i as f64 / (N - 1) as f64))
        .collect()
}

/// A random rotation (the Q of a QR decomposition of a Gaussian matrix, seeded).
fn rotation() -> DMatrix<f64> {
    let mut rng = generation_rng(99, 0);
    let a = DMatrix::from_fn(N, N, |_, _| StandardNormal.sample(&mut rng));
    a.qr().q()
}

fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| 100.0 * (w[0] * w[0] - w[1]).powi(2) + (w[0] - 1.0).powi(2))
        .sum()
}

#[test]
fn sphere_within_the_published_count() {
    for seed in 1..=3 {
        let (evaluations, best, _) = minimise(
            &sphere,
            CovarianceModel::Full,
            vec![1.0; N],
            1.0,
            seed,
            10_000,
        );
        assert!(best < TARGET, "seed {seed}: {best} after {evaluations}");
        assert!(
            evaluations <= 2_000,
            "seed {seed}: {evaluations} evaluations"
        );
    }
}

#[test]
fn rotated_ellipsoid_within_the_published_count() {
    let q = rotation();
    let weights = ellipsoid_weights();
    let f = |x: &[f64]| {
        let y = &q * DMatrix::from_column_slice(N, 1, x);
        y.iter().zip(&weights).map(|(v, w)| w * v * v).sum()
    };
    for seed in 1..=3 {
        let (evaluations, best, _) =
            minimise(&f, CovarianceModel::Full, vec![1.0; N], 1.0, seed, 20_000);
        assert!(best < TARGET, "seed {seed}: {best} after {evaluations}");
        assert!(
            evaluations <= 9_000,
            "seed {seed}: {evaluations} evaluations"
        );
    }
}

#[test]
fn rosenbrock_within_the_published_count() {
    for seed in 1..=3 {
        let (evaluations, best, x) = minimise(
            &rosenbrock,
            CovarianceModel::Full,
            vec![0.0; N],
            0.5,
            seed,
            20_000,
        );
        assert!(best < TARGET, "seed {seed}: {best} after {evaluations}");
        assert!(
            evaluations <= 10_000,
            "seed {seed}: {evaluations} evaluations"
        );
        assert!(
            x.iter().all(|v| (v - 1.0).abs() < 1e-3),
            "seed {seed}: {x:?}"
        );
    }
}

#[test]
fn separable_model_learns_an_axis_parallel_ellipsoid() {
    // sep-CMA-ES is exact for separable problems: it must solve the axis-parallel ellipsoid
    // within the full model's published count too (Ros and Hansen 2008 report it faster).
    let weights = ellipsoid_weights();
    let f = |x: &[f64]| x.iter().zip(&weights).map(|(v, w)| w * v * v).sum();
    let (evaluations, best, _) =
        minimise(&f, CovarianceModel::Separable, vec![1.0; N], 1.0, 7, 20_000);
    assert!(best < TARGET, "{best} after {evaluations}");
    assert!(evaluations <= 9_000, "{evaluations} evaluations");
}

fn bits(es: &Cmaes) -> Vec<u64> {
    es.samples()
        .iter()
        .flatten()
        .chain(es.mean())
        .chain(std::iter::once(&es.sigma()))
        .map(|v| v.to_bits())
        .collect()
}

fn step(es: &mut Cmaes) {
    let ranks: Vec<Option<f64>> = es.samples().iter().map(|x| Some(-rosenbrock(x))).collect();
    es.tell(&ranks).unwrap();
}

#[test]
fn same_seed_same_run_bit_for_bit_and_another_seed_differs() {
    for covariance in [CovarianceModel::Full, CovarianceModel::Separable] {
        let mut a = Cmaes::new(config(covariance), vec![0.0; N], 0.5, 11).unwrap();
        let mut b = Cmaes::new(config(covariance), vec![0.0; N], 0.5, 11).unwrap();
        let c = Cmaes::new(config(covariance), vec![0.0; N], 0.5, 12).unwrap();
        assert_ne!(bits(&a), bits(&c));
        for _ in 0..50 {
            step(&mut a);
            step(&mut b);
            assert_eq!(bits(&a), bits(&b));
        }
    }
}

#[test]
fn checkpoint_round_trip_continues_bit_for_bit() {
    for covariance in [CovarianceModel::Full, CovarianceModel::Separable] {
        let mut a = Cmaes::new(config(covariance), vec![0.0; N], 0.5, 5).unwrap();
        for _ in 0..37 {
            step(&mut a);
        }
        let text = serde_json::to_string(&a).unwrap();
        let mut b: Cmaes = serde_json::from_str(&text).unwrap();
        assert_eq!(a, b);
        for _ in 0..40 {
            step(&mut a);
            step(&mut b);
        }
        assert_eq!(bits(&a), bits(&b));
        assert_eq!(a, b);
    }
}

#[test]
fn damaged_states_are_refused_with_the_field_named() {
    let es = Cmaes::new(config(CovarianceModel::Separable), vec![0.0; N], 0.5, 5).unwrap();
    let mut value: serde_json::Value = serde_json::to_value(&es).unwrap();
    value["sigma"] = serde_json::json!(-1.0);
    let e = serde_json::from_value::<Cmaes>(value)
        .unwrap_err()
        .to_string();
    assert!(e.contains("sigma"), "{e}");
    let mut value: serde_json::Value = serde_json::to_value(&es).unwrap();
    value["path_c"] = serde_json::json!([0.0]);
    let e = serde_json::from_value::<Cmaes>(value)
        .unwrap_err()
        .to_string();
    assert!(e.contains("path_c"), "{e}");
    let mut value: serde_json::Value = serde_json::to_value(&es).unwrap();
    value["samples"].as_array_mut().unwrap().pop();
    let e = serde_json::from_value::<Cmaes>(value)
        .unwrap_err()
        .to_string();
    assert!(e.contains("samples"), "{e}");
}

#[test]
fn failed_evaluations_rank_last_and_bad_input_is_an_error() {
    let mut es = Cmaes::new(config(CovarianceModel::Separable), vec![0.0; N], 0.5, 5).unwrap();
    let lambda = es.lambda();
    assert!(es.tell(&vec![Some(1.0); lambda - 1]).is_err());
    // A failed evaluation ranks like a fitness below every other one (ties in sample order).
    let mut failed = es.clone();
    let mut lowest = es.clone();
    let mut ranks: Vec<Option<f64>> = (0..lambda).map(|i| Some(i as f64)).collect();
    let mut low = ranks.clone();
    for i in [1, 4, 6] {
        ranks[i] = None;
        low[i] = Some(-1e300);
    }
    failed.tell(&ranks).unwrap();
    lowest.tell(&low).unwrap();
    assert_eq!(bits(&failed), bits(&lowest));
    assert!(Cmaes::new(config(CovarianceModel::Full), vec![], 0.5, 5).is_err());
    assert!(Cmaes::new(config(CovarianceModel::Full), vec![0.0], 0.0, 5).is_err());
    assert!(Cmaes::new(config(CovarianceModel::Full), vec![f64::NAN], 0.1, 5).is_err());
}

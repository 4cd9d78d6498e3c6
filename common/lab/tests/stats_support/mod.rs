//! Shared by the stats test targets: the reference values computed by scipy 1.17.1 and
//! scikit-posthocs 0.19.0 (`tests/data/make_reference.py` wrote `tests/data/reference.json`;
//! each case carries its data and the Python call that made its values) and a tolerance check.

#![allow(dead_code)]

use serde::Deserialize;

/// The whole reference file.
#[derive(Deserialize)]
pub struct Reference {
    pub versions: serde_json::Value,
    pub describe: Vec<DescribeCase>,
    pub shapiro: Vec<ShapiroCase>,
    pub wilcoxon: Vec<WilcoxonCase>,
    pub groups: Vec<GroupsCase>,
    pub study_example: StudyCase,
}

#[derive(Deserialize)]
pub struct DescribeCase {
    pub name: String,
    pub x: Vec<f64>,
    pub n: usize,
    pub mean: f64,
    pub median: f64,
    pub std: f64,
    pub min: f64,
    pub max: f64,
    pub ci95: [f64; 2],
}

#[derive(Deserialize)]
pub struct ShapiroCase {
    pub name: String,
    pub x: Vec<f64>,
    #[serde(rename = "W")]
    pub w: f64,
    pub p: f64,
}

#[derive(Deserialize)]
pub struct WilcoxonCase {
    pub name: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// scipy's `method=` argument.
    pub method_arg: String,
    /// The method that produced the p-value.
    pub method: String,
    pub statistic: f64,
    pub p: f64,
}

#[derive(Deserialize)]
pub struct Dunn {
    pub none: Vec<f64>,
    pub bonferroni: Vec<f64>,
    pub holm: Vec<f64>,
}

#[derive(Deserialize)]
pub struct GroupsCase {
    pub name: String,
    pub groups: Vec<Vec<f64>>,
    #[serde(rename = "H")]
    pub h: f64,
    pub p: f64,
    pub dunn: Dunn,
}

#[derive(Deserialize)]
pub struct StudyCase {
    pub names: Vec<String>,
    pub describe: Vec<DescribeCase>,
    pub shapiro: Vec<ShapiroCase>,
    pub wilcoxon: Vec<WilcoxonCase>,
    pub kruskal_dunn: GroupsCase,
}

pub fn reference() -> Reference {
    let text = include_str!("../data/reference.json");
    serde_json::from_str(text).expect("tests/data/reference.json parses")
}

/// Relative tolerance. The issue asks for 4 significant digits (5e-5); the implementation
/// agrees to about 10 digits (the largest gap, 1.2e-10, is Shapiro's normal tail from statrs
/// instead of AS 66), so a regression shows long before the requirement is broken.
pub const REL: f64 = 1e-8;

/// Asserts that `got` agrees with scipy's `want` to [`REL`] (absolutely, for `want` = 0).
pub fn close(what: &str, got: f64, want: f64) {
    let err = if want == 0.0 {
        got.abs()
    } else {
        ((got - want) / want).abs()
    };
    assert!(
        err <= REL,
        "{what}: got {got:e}, scipy says {want:e} (relative error {err:e})"
    );
}

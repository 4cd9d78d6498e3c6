//! The analysis behind `bha-server stats FILE [--paired] [--format text|json]`: read a table of
//! groups ([`parse`]), run every test on it ([`Report::compute`]), and render it as JSON
//! ([`Report::to_json`]) or as a text table ([`Report::to_text`]). No I/O: the caller reads the
//! file and prints the result.
//!
//! The JSON object (pairs `"A-B"` for every pair in input order, A before B; every map in input
//! order; `wilcoxon` only for paired data with two or more groups, `kruskal` and `dunn` only
//! with two or more groups):
//!
//! ```json
//! {"groups":   {"A": {"n": 20, "mean": 0.0, "median": 0.0, "std": 0.0, "min": 0.0, "max": 0.0, "ci95": [0.0, 0.0]}},
//!  "shapiro":  {"A": {"W": 0.0, "p": 0.0}},
//!  "wilcoxon": {"A-B": {"statistic": 0.0, "p": 0.0}},
//!  "kruskal":  {"H": 0.0, "p": 0.0},
//!  "dunn":     {"none": {"A-B": 0.0}, "bonferroni": {"A-B": 0.0}, "holm": {"A-B": 0.0}}}
//! ```
//!
//! A test that cannot be computed on some group or pair (Shapiro–Wilk on fewer than 3 or on
//! identical values, Wilcoxon when every difference is zero, a group of one value for
//! `describe`, Kruskal–Wallis and Dunn when all values are identical) does not fail the
//! report: its entry holds the error message instead (`{"error": "..."}` in JSON, the message
//! in the text table).
//!
//! ```
//! use bha_lab::stats::report::{parse, InputFormat, Report};
//! let csv = "NEAT,SGA\n0.150,0.119\n0.147,0.121\n0.149,0.117\n0.152,0.120\n";
//! let report = Report::compute(&parse(csv, InputFormat::Csv, true)?);
//! let json: serde_json::Value = serde_json::from_str(&report.to_json()).unwrap();
//! assert_eq!(json["groups"]["NEAT"]["n"], 4);
//! assert_eq!(json["wilcoxon"]["NEAT-SGA"]["p"], 0.125); // exact: 2 / 2⁴
//! let ranking = report.ranking().unwrap(); // Dunn: z = 2.31, p = 0.021
//! assert_eq!(ranking.statement, "NEAT > SGA (Dunn, Holm, p < 0.05)");
//! # Ok::<(), bha_lab::stats::report::ReportError>(())
//! ```

mod data;
mod error;
mod json;
mod parse;
mod ranking;
mod text;

pub use data::{Dataset, Group};
pub use error::ReportError;
pub use parse::{parse, parse_csv, parse_json, InputFormat};
pub use ranking::{ranking, RankStep, Ranking, RANKING_ALPHA};

use super::{describe, dunn, kruskal, shapiro, wilcoxon};
use super::{Describe, Dunn, Kruskal, Shapiro, StatsError, Wilcoxon};

/// The format the command prints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputFormat {
    /// A readable table ([`Report::to_text`]).
    Text,
    /// One JSON object ([`Report::to_json`]).
    Json,
}

impl std::str::FromStr for OutputFormat {
    type Err = ReportError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "text" => Ok(OutputFormat::Text),
            "json" => Ok(OutputFormat::Json),
            other => Err(ReportError::UnknownOutput(other.to_string())),
        }
    }
}

/// The per-group results.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupReport {
    /// The group's name.
    pub name: String,
    /// Its descriptive statistics.
    pub describe: Result<Describe, StatsError>,
    /// Its Shapiro–Wilk test.
    pub shapiro: Result<Shapiro, StatsError>,
}

/// The paired Wilcoxon test of groups `i` < `j`.
#[derive(Debug, Clone, PartialEq)]
pub struct PairReport {
    /// `"A-B"`: the two names joined by `-`, first group first.
    pub name: String,
    /// Index of the first group.
    pub i: usize,
    /// Index of the second group.
    pub j: usize,
    /// The test of A − B.
    pub wilcoxon: Result<Wilcoxon, StatsError>,
}

/// Every result of the analysis of one [`Dataset`].
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Per group, in input order.
    pub groups: Vec<GroupReport>,
    /// Every pair i < j in input order; empty unless the data are paired.
    pub wilcoxon: Vec<PairReport>,
    /// Kruskal–Wallis over all groups; `None` with fewer than two groups.
    pub kruskal: Option<Result<Kruskal, StatsError>>,
    /// Dunn's test over all groups; `None` with fewer than two groups.
    pub dunn: Option<Result<Dunn, StatsError>>,
    paired: bool,
}

impl Report {
    /// Runs every test on `data`.
    pub fn compute(data: &Dataset) -> Report {
        let gs = data.groups();
        let samples: Vec<&[f64]> = gs.iter().map(|g| g.values.as_slice()).collect();
        let groups = gs
            .iter()
            .map(|g| GroupReport {
                name: g.name.clone(),
                describe: describe(&g.values),
                shapiro: shapiro(&g.values),
            })
            .collect();
        let mut pairs = Vec::new();
        if data.paired() {
            for i in 0..gs.len() {
                for j in i + 1..gs.len() {
                    pairs.push(PairReport {
                        name: pair_name(&gs[i].name, &gs[j].name),
                        i,
                        j,
                        wilcoxon: wilcoxon(samples[i], samples[j]),
                    });
                }
            }
        }
        let several = samples.len() >= 2;
        Report {
            groups,
            wilcoxon: pairs,
            kruskal: several.then(|| kruskal(&samples)),
            dunn: several.then(|| dunn(&samples)),
            paired: data.paired(),
        }
    }

    /// Whether the data were paired (and so [`Report::wilcoxon`] is filled).
    pub fn paired(&self) -> bool {
        self.paired
    }

    /// The groups' names, in input order.
    pub fn names(&self) -> Vec<&str> {
        self.groups.iter().map(|g| g.name.as_str()).collect()
    }

    /// The ranking statement from Dunn–Holm at α = [`RANKING_ALPHA`]; `None` when Dunn's test is
    /// absent (one group) or failed.
    pub fn ranking(&self) -> Option<Ranking> {
        match &self.dunn {
            Some(Ok(d)) => Some(ranking(&self.names(), d, RANKING_ALPHA)),
            _ => None,
        }
    }
}

/// The name of the pair (A, B): `"A-B"`.
pub fn pair_name(a: &str, b: &str) -> String {
    format!("{a}-{b}")
}

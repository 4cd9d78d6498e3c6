//! The paper's statistics, exact to scipy: descriptive statistics with a 95 % confidence
//! interval, Shapiro–Wilk, the paired Wilcoxon signed-rank test, Kruskal–Wallis and Dunn's
//! post-hoc test with p-value adjustment; and [`report`], the whole analysis of a table of groups
//! (what `bha-server stats` prints). No I/O: everything takes slices or `&str`.
//!
//! Each function follows scipy 1.17 with default arguments (Dunn: scikit-posthocs 0.19) and says
//! so in its doc comment; the tests compare them with values computed by those libraries
//! (`tests/data/make_reference.py`). Bad input (empty, NaN, ±∞, mismatched pairs, too few values,
//! all values equal) is a [`StatsError`], never a panic or a NaN.
//!
//! ```
//! use bha_lab::stats::{wilcoxon, WilcoxonMethod};
//! // Five positive differences: R⁻ = 0 and, exactly, p = 2 / 2⁵ (scipy.stats.wilcoxon agrees).
//! let w = wilcoxon(&[5.0, 6.0, 7.0, 8.0, 9.0], &[1.0, 1.5, 2.1, 2.7, 3.6]).unwrap();
//! assert_eq!((w.statistic, w.p, w.method), (0.0, 0.0625, WilcoxonMethod::Exact));
//! ```

mod check;
mod describe;
mod dunn;
mod error;
mod kruskal;
mod rank;
pub mod report;
mod shapiro;
mod wilcoxon;

pub use describe::{describe, Describe, CI_LEVEL};
pub use dunn::{dunn, p_adjust, Dunn, DunnPair, PAdjust};
pub use error::StatsError;
pub use kruskal::{kruskal, Kruskal};
pub use shapiro::{shapiro, Shapiro, SHAPIRO_MAX_N, SHAPIRO_MIN_N};
pub use wilcoxon::{
    wilcoxon, wilcoxon_with, Wilcoxon, WilcoxonMethod, WILCOXON_EXACT_MAX_N,
    WILCOXON_PERMUTATION_MAX_N,
};

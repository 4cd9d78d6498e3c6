//! The text form of a [`Report`]: one aligned table per test.

use std::fmt::Write;

use super::Report;
use crate::stats::{PAdjust, StatsError, WilcoxonMethod};

impl Report {
    /// The report as readable tables, ending with the ranking statement when there is one.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let mut rows = vec![row(&[
            "group",
            "n",
            "mean",
            "median",
            "std",
            "min",
            "max",
            "95% CI of mean",
        ])];
        for g in &self.groups {
            rows.push(match &g.describe {
                Ok(d) => vec![
                    g.name.clone(),
                    d.n.to_string(),
                    num(d.mean),
                    num(d.median),
                    num(d.std),
                    num(d.min),
                    num(d.max),
                    format!("[{}, {}]", num(d.ci95.0), num(d.ci95.1)),
                ],
                Err(e) => failed(&g.name, e),
            });
        }
        section(&mut out, "Descriptive statistics", &rows);
        let mut rows = vec![row(&["group", "W", "p"])];
        for g in &self.groups {
            rows.push(match &g.shapiro {
                Ok(s) => vec![g.name.clone(), num(s.w), num(s.p)],
                Err(e) => failed(&g.name, e),
            });
        }
        section(&mut out, "Shapiro-Wilk normality test", &rows);
        if self.paired() && !self.wilcoxon.is_empty() {
            let mut rows = vec![row(&["pair", "statistic", "p", "method", "zeros"])];
            for pair in &self.wilcoxon {
                rows.push(match &pair.wilcoxon {
                    Ok(w) => vec![
                        pair.name.clone(),
                        num(w.statistic),
                        num(w.p),
                        method(w.method).to_string(),
                        w.n_zero.to_string(),
                    ],
                    Err(e) => failed(&pair.name, e),
                });
            }
            section(
                &mut out,
                "Wilcoxon signed-rank test (paired, two-sided)",
                &rows,
            );
        }
        match &self.kruskal {
            Some(Ok(k)) => {
                let _ = writeln!(
                    out,
                    "Kruskal-Wallis H test\n  H = {}, df = {}, p = {}\n",
                    num(k.h),
                    k.df,
                    num(k.p)
                );
            }
            Some(Err(e)) => {
                let _ = writeln!(out, "Kruskal-Wallis H test\n  {e}\n");
            }
            None => {}
        }
        match &self.dunn {
            Some(Ok(d)) => {
                let names = self.names();
                let mut rows = vec![row(&["pair", "z", "p", "p (Bonferroni)", "p (Holm)"])];
                let adjusted = PAdjust::ALL.map(|m| d.adjusted(m));
                for (k, pair) in d.pairs.iter().enumerate() {
                    let mut r = vec![super::pair_name(names[pair.i], names[pair.j]), num(pair.z)];
                    r.extend(adjusted.iter().map(|ps| num(ps[k])));
                    rows.push(r);
                }
                section(
                    &mut out,
                    "Dunn's test (mean ranks, tie-corrected, two-sided)",
                    &rows,
                );
            }
            Some(Err(e)) => {
                let _ = writeln!(out, "Dunn's test\n  {e}\n");
            }
            None => {}
        }
        if let Some(r) = self.ranking() {
            let _ = writeln!(out, "Ranking: {}", r.statement);
        }
        out
    }
}

fn row(cells: &[&str]) -> Vec<String> {
    cells.iter().map(|c| c.to_string()).collect()
}

fn failed(name: &str, e: &StatsError) -> Vec<String> {
    vec![name.to_string(), format!("({e})")]
}

fn method(m: WilcoxonMethod) -> &'static str {
    match m {
        WilcoxonMethod::Auto => "auto",
        WilcoxonMethod::Exact => "exact",
        WilcoxonMethod::Permutation => "permutation",
        WilcoxonMethod::Asymptotic => "normal",
    }
}

/// Five significant digits; scientific notation outside [1e-3, 1e6).
fn num(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 {
        "0".into()
    } else if !(1e-3..1e6).contains(&a) {
        format!("{x:.4e}")
    } else {
        let decimals = (4 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    }
}

/// A titled table: the first row is the header; columns are left-aligned to their widest cell
/// (a row of two cells, an error, spans the rest).
fn section(out: &mut String, title: &str, rows: &[Vec<String>]) {
    let columns = rows[0].len();
    let widths: Vec<usize> = (0..columns)
        .map(|c| {
            rows.iter()
                .filter(|r| r.len() == columns)
                .map(|r| r[c].chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let _ = writeln!(out, "{title}");
    for r in rows {
        let cells: Vec<String> = r
            .iter()
            .enumerate()
            .map(|(c, cell)| {
                if r.len() == columns {
                    format!("{cell:<w$}", w = widths[c])
                } else {
                    cell.clone()
                }
            })
            .collect();
        let _ = writeln!(out, "  {}", cells.join("  ").trim_end());
    }
    out.push('\n');
}

//! `report.md`: the study in one readable file — what was run, Tables 2 and 3 beside the
//! paper's, the statistics and ranking, the robustness, the figures, and where the results
//! differ from the paper's.

use std::fmt::Write;

use super::content::Content;
use super::{paper, tables, Written};
use crate::experiment::ledger::{total_wall_seconds, Invocation};
use crate::experiment::matrix::Experiment;
use crate::experiment::progress::duration_text;
use crate::figures::palette::{algorithm_label, scenario_label};

/// Facts about the invocation that wrote the report (not part of the results).
#[derive(Clone, Debug, Default)]
pub struct RunFacts {
    /// The command line, as given.
    pub command: String,
    /// Wall time of this invocation, in s.
    pub wall_seconds: f64,
    /// Workers at the end (embedded plus remote).
    pub workers: usize,
    /// Every invocation of the experiment that ran trials, this one included
    /// ([`crate::experiment::ledger`]).
    pub invocations: Vec<Invocation>,
}

/// Renders `report.md`.
pub fn report_md(
    experiment: &Experiment,
    content: &Content,
    figures: &Written,
    facts: &RunFacts,
) -> Result<String, std::fmt::Error> {
    let spec = &experiment.spec;
    let stats = &content.stats;
    let mut md = String::new();
    header(&mut md, experiment, content, facts)?;

    writeln!(
        md,
        "## Table 2: best displacement (voxel lengths), mean over trials\n"
    )?;
    md.push_str(&tables::table2_md(content));
    writeln!(
        md,
        "\n## Table 3: size of the fittest controllers\n\nNEAT counts the CPPN (hidden node genes, \
         enabled connections); HyperNEAT the substrate network the CPPN expresses (hidden neurons \
         on a path to the output, expressed links). The paper counts every hidden node of the \
         substrate (always 13). A uniform phase field is a fittest controller that paints one \
         phase offset (bit for bit) on every acting voxel of the scenario's first morphology: \
         whatever its size, it computes a constant.\n"
    )?;
    md.push_str(&tables::table3_md(content));

    statistics(&mut md, stats)?;

    if !spec.robustness.is_empty() {
        let names: Vec<String> = spec.robustness.iter().map(|m| m.label()).collect();
        writeln!(
            md,
            "\n## Robustness\n\nEach trial's fittest controller on each of {} morphologies ({}); \
             the aptitude is the mean. Per trial and morphology: `robustness.csv`.\n",
            names.len(),
            names.join(", ")
        )?;
        md.push_str(&tables::robustness_md(content));
    }

    figures_section(&mut md, figures)?;
    differences(&mut md, content)?;

    writeln!(
        md,
        "\n## Spec\n\n`{}`:\n\n```toml\n{}```",
        spec.path.display(),
        spec.text
    )?;
    Ok(md)
}

/// The lines on what was run: sizes, command, wall times, completeness.
fn header(
    md: &mut String,
    experiment: &Experiment,
    content: &Content,
    facts: &RunFacts,
) -> std::fmt::Result {
    let spec = &experiment.spec;
    writeln!(md, "# Experiment `{}`\n", spec.name)?;
    writeln!(
        md,
        "* bha {} · profile `{}` · {} algorithms × {} scenarios × {} trials × {} generations × {} genomes · base seed {}",
        env!("CARGO_PKG_VERSION"),
        spec.profile.name(),
        spec.algorithms.len(),
        spec.scenarios.len(),
        spec.trials,
        spec.generations,
        spec.population,
        spec.base_seed
    )?;
    if !spec.environment.is_none() {
        writeln!(
            md,
            "* environment `{}` (docs/design/physics.md §13)",
            spec.environment
        )?;
    }
    writeln!(md, "* command: `{}`", facts.command)?;
    writeln!(
        md,
        "* this invocation: wall time {} ({:.0} s) with {} workers",
        duration_text(facts.wall_seconds),
        facts.wall_seconds,
        facts.workers
    )?;
    let total = total_wall_seconds(&facts.invocations);
    writeln!(
        md,
        "* all {} recorded invocations (`{}`): wall time {} ({total:.0} s) summed",
        facts.invocations.len(),
        crate::experiment::ledger::FILE,
        duration_text(total)
    )?;
    writeln!(
        md,
        "* the {} complete trials: {} evaluations, {:.0} s of trial wall time summed \
         over trials (trials run concurrently, so this exceeds the elapsed time)",
        content.trials, content.evaluations, content.trial_seconds
    )?;
    if content.incomplete.is_empty() {
        writeln!(md, "* every cell of the matrix is complete\n")?;
    } else {
        writeln!(
            md,
            "* **not complete yet** (left out of every table): {}\n",
            content
                .incomplete
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        )?;
    }
    Ok(())
}

/// The statistics section: ranking, Kruskal–Wallis and the paired Wilcoxon tests per scenario.
fn statistics(md: &mut String, stats: &[super::content::ScenarioStats]) -> std::fmt::Result {
    writeln!(
        md,
        "\n## Statistics (paired by trial, per scenario)\n\nThe paper's ranking: {}.\n",
        paper::RANKING
    )?;
    md.push_str(
        "| scenario | ranking | Kruskal–Wallis | paired Wilcoxon |\n| --- | --- | --- | --- |\n",
    );
    for s in stats {
        let ranking = s
            .report
            .ranking()
            .map_or_else(|| "–".into(), |r| r.statement);
        let kruskal = match &s.report.kruskal {
            Some(Ok(k)) => format!("H = {:.3}, p = {:.3e}", k.h, k.p),
            Some(Err(e)) => e.to_string(),
            None => "–".into(),
        };
        let wilcoxon: Vec<String> = s
            .report
            .wilcoxon
            .iter()
            .map(|p| match &p.wilcoxon {
                Ok(w) => format!("{}: p = {:.3e}", p.name, w.p),
                Err(e) => format!("{}: {e}", p.name),
            })
            .collect();
        writeln!(
            md,
            "| {} | {ranking} | {kruskal} | {} |",
            scenario_label(s.scenario.as_str()),
            if wilcoxon.is_empty() {
                "–".into()
            } else {
                wilcoxon.join("; ")
            }
        )?;
    }
    md.push_str("\nEvery test with its statistics: `stats.json`.\n");
    Ok(())
}

/// The figures written beside the report.
fn figures_section(md: &mut String, figures: &Written) -> std::fmt::Result {
    md.push_str("\n## Figures\n\n");
    if figures.figure3 {
        md.push_str(
            "Figure 3: best-so-far fitness, mean over trials with 95 % CI (`curves.csv`).\n\n\
             ![Figure 3](figure3.png)\n\n",
        );
    }
    for (scenario, stem) in &figures.figure4 {
        writeln!(
            md,
            "Figure 4: robustness of the fittest controllers evolved on {} (`robustness.csv`).\n\n\
             ![Figure 4, {}]({stem}.png)\n",
            scenario_label(scenario),
            scenario_label(scenario)
        )?;
    }
    Ok(())
}

/// Where Table 2 and the ranking differ from the paper's.
fn differences(md: &mut String, content: &Content) -> std::fmt::Result {
    let stats = &content.stats;
    md.push_str("\n## Differences from the paper\n\n");
    let mut any = false;
    for row in &content.table2 {
        let Some(p) = row.paper else {
            continue;
        };
        any = true;
        let s = &row.fitness;
        let inside = s.ci.0 <= p && p <= s.ci.1;
        writeln!(
            md,
            "* {} {}: {:.4} vs the paper's {p:.4} ({:+.4}, {:+.1} %); the paper's value is {} our 95 % CI",
            scenario_label(row.cell.scenario.as_str()),
            algorithm_label(row.cell.algorithm),
            s.mean,
            s.mean - p,
            100.0 * (s.mean - p) / p,
            if inside { "inside" } else { "outside" }
        )?;
    }
    if !any {
        md.push_str("No scenario of this spec has a value in the paper (they are matched by the names bha1, bha2, bha3, set9).\n");
    }
    for s in stats {
        if let Some(r) = s.report.ranking() {
            let ours = r.order.join(" > ");
            if ours != paper::RANKING {
                writeln!(
                    md,
                    "* {}: our order by mean rank is {ours} ({}), the paper's {}",
                    scenario_label(s.scenario.as_str()),
                    r.statement,
                    paper::RANKING
                )?;
            }
        }
    }
    Ok(())
}

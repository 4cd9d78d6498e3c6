//! The `bha-server stats` data model: reading CSV/JSON tables, the report's JSON shape and
//! values (against scipy / scikit-posthocs for the study-shaped example of docs/guide/stats.md),
//! the text table and the ranking statement.

mod stats_support;

use bha_lab::stats::report::{
    parse, parse_csv, parse_json, ranking, Dataset, Group, InputFormat, OutputFormat, Report,
    ReportError, RANKING_ALPHA,
};
use bha_lab::stats::{dunn, StatsError};
use stats_support::{close, reference};

const STUDY_CSV: &str = include_str!("data/study_example.csv");

fn study() -> Report {
    Report::compute(&parse(STUDY_CSV, InputFormat::Csv, true).unwrap())
}

/// The keys of a JSON object in the order the text writes them (serde_json's `Value` would sort).
fn keys_in_order(json: &str, keys: &[&str]) -> bool {
    let positions: Vec<Option<usize>> = keys
        .iter()
        .map(|k| json.find(&format!("\"{k}\":")))
        .collect();
    positions.iter().all(Option::is_some) && positions.windows(2).all(|w| w[0] < w[1])
}

#[test]
fn study_report_matches_scipy_and_scikit_posthocs() {
    let reference = reference().study_example;
    let json: serde_json::Value = serde_json::from_str(&study().to_json()).unwrap();
    for (name, c) in reference.names.iter().zip(&reference.describe) {
        let g = &json["groups"][name];
        assert_eq!(g["n"], 20);
        for (key, want) in [
            ("mean", c.mean),
            ("median", c.median),
            ("std", c.std),
            ("min", c.min),
            ("max", c.max),
        ] {
            close(&format!("{name} {key}"), g[key].as_f64().unwrap(), want);
        }
        close(
            &format!("{name} ci low"),
            g["ci95"][0].as_f64().unwrap(),
            c.ci95[0],
        );
        close(
            &format!("{name} ci high"),
            g["ci95"][1].as_f64().unwrap(),
            c.ci95[1],
        );
    }
    for (name, c) in reference.names.iter().zip(&reference.shapiro) {
        close(
            &format!("{name} W"),
            json["shapiro"][name]["W"].as_f64().unwrap(),
            c.w,
        );
        close(
            &format!("{name} p"),
            json["shapiro"][name]["p"].as_f64().unwrap(),
            c.p,
        );
    }
    for c in &reference.wilcoxon {
        let w = &json["wilcoxon"][&c.name];
        close(
            &format!("{} statistic", c.name),
            w["statistic"].as_f64().unwrap(),
            c.statistic,
        );
        close(&format!("{} p", c.name), w["p"].as_f64().unwrap(), c.p);
    }
    let kd = &reference.kruskal_dunn;
    close("H", json["kruskal"]["H"].as_f64().unwrap(), kd.h);
    close("p", json["kruskal"]["p"].as_f64().unwrap(), kd.p);
    let pairs = ["NEAT-HyperNEAT", "NEAT-SGA", "HyperNEAT-SGA"];
    for (method, want) in [
        ("none", &kd.dunn.none),
        ("bonferroni", &kd.dunn.bonferroni),
        ("holm", &kd.dunn.holm),
    ] {
        for (pair, w) in pairs.iter().zip(want) {
            close(
                &format!("dunn {method} {pair}"),
                json["dunn"][method][pair].as_f64().unwrap(),
                *w,
            );
        }
    }
}

#[test]
fn json_has_exactly_the_documented_keys_in_header_order() {
    let text = study().to_json();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let top: Vec<&String> = json.as_object().unwrap().keys().collect();
    assert_eq!(top.len(), 5);
    assert!(keys_in_order(
        &text,
        &["groups", "shapiro", "wilcoxon", "kruskal", "dunn"]
    ));
    let group_keys = ["n", "mean", "median", "std", "min", "max", "ci95"];
    assert_eq!(
        json["groups"]["SGA"].as_object().unwrap().len(),
        group_keys.len()
    );
    assert!(keys_in_order(&text, &group_keys));
    assert!(
        keys_in_order(&text, &["NEAT", "HyperNEAT", "SGA"]),
        "header order, not sorted"
    );
    assert!(keys_in_order(
        &text,
        &["NEAT-HyperNEAT", "NEAT-SGA", "HyperNEAT-SGA"]
    ));
    assert!(keys_in_order(&text, &["none", "bonferroni", "holm"]));
    assert_eq!(json["shapiro"]["NEAT"].as_object().unwrap().len(), 2);
    assert_eq!(json["wilcoxon"]["NEAT-SGA"].as_object().unwrap().len(), 2);
    assert_eq!(json["kruskal"].as_object().unwrap().len(), 2);
    assert_eq!(json["dunn"]["holm"].as_object().unwrap().len(), 3);
    // Two identical rows of differences: no statistic prints as "-0".
    assert_eq!(json["wilcoxon"]["NEAT-SGA"]["statistic"].to_string(), "0.0");
}

#[test]
fn unpaired_reports_have_no_wilcoxon_and_one_group_no_kruskal_or_dunn() {
    let unpaired = Report::compute(&parse(STUDY_CSV, InputFormat::Csv, false).unwrap());
    let json: serde_json::Value = serde_json::from_str(&unpaired.to_json()).unwrap();
    assert!(json.get("wilcoxon").is_none());
    assert!(json.get("kruskal").is_some() && json.get("dunn").is_some());
    let one = Report::compute(&parse_csv("A\n1\n2\n4\n", true).unwrap());
    let json: serde_json::Value = serde_json::from_str(&one.to_json()).unwrap();
    let keys: Vec<&String> = json.as_object().unwrap().keys().collect();
    assert_eq!(keys, ["groups", "shapiro"]);
    assert!(one.ranking().is_none());
}

#[test]
fn tests_that_cannot_run_leave_an_error_entry() {
    let data = parse_csv("short,flat,ok\n1,5,1\n2,5,3\n,5,2\n,5,7\n", false).unwrap();
    let report = Report::compute(&data);
    let json: serde_json::Value = serde_json::from_str(&report.to_json()).unwrap();
    assert_eq!(
        json["shapiro"]["short"]["error"],
        "shapiro needs at least 3 values, got 2"
    );
    assert_eq!(
        json["shapiro"]["flat"]["error"],
        "shapiro is undefined when all values are identical"
    );
    assert!(json["shapiro"]["ok"]["W"].is_f64());
    assert_eq!(json["groups"]["flat"]["std"], 0.0);
    let flat = Report::compute(&parse_csv("a,b\n1,1\n1,1\n", true).unwrap());
    let json: serde_json::Value = serde_json::from_str(&flat.to_json()).unwrap();
    assert_eq!(
        json["wilcoxon"]["a-b"]["error"],
        "wilcoxon: every paired difference is zero"
    );
    assert_eq!(
        json["kruskal"]["error"],
        "kruskal is undefined when all values are identical"
    );
    assert_eq!(
        json["dunn"]["error"],
        "dunn is undefined when all values are identical"
    );
    assert!(flat
        .to_text()
        .contains("(wilcoxon: every paired difference is zero)"));
}

#[test]
fn text_table_names_every_group_pair_and_the_ranking() {
    let text = study().to_text();
    for needle in [
        "Descriptive statistics",
        "Shapiro-Wilk",
        "Wilcoxon signed-rank",
        "Kruskal-Wallis",
        "Dunn's test",
        "NEAT-HyperNEAT",
        "HyperNEAT-SGA",
        "Ranking: ",
    ] {
        assert!(text.contains(needle), "{needle} missing from\n{text}");
    }
    let ranking = study().ranking().unwrap();
    assert!(text.trim_end().ends_with(&ranking.statement));
}

#[test]
fn csv_allows_blank_cells_quotes_and_crlf_unless_paired() {
    let text = "\u{feff}\"alpha, one\", beta ,\"ga\"\"mma\"\r\n1,2,3\r\n4,,6\r\n\r\n7\r\n";
    let d = parse_csv(text, false).unwrap();
    let names: Vec<&str> = d.names();
    assert_eq!(names, ["alpha, one", "beta", "ga\"mma"]);
    assert_eq!(d.groups()[0].values, [1.0, 4.0, 7.0]);
    assert_eq!(d.groups()[1].values, [2.0]);
    assert_eq!(d.groups()[2].values, [3.0, 6.0]);
    let err = parse_csv(text, true).unwrap_err();
    assert_eq!(
        err.to_string(),
        "line 3, column 2: blank cell in group \"beta\": paired groups need a value in every row"
    );
}

#[test]
fn csv_errors_name_line_and_column() {
    let cases: [(&str, &str); 6] = [
        (
            "a,b\n1,2\n3,x1\n",
            "line 3, column 2: \"x1\" in group \"b\" is not a number",
        ),
        (
            "a,b\n1,nan\n",
            "line 2, column 2: \"nan\" in group \"b\" is not a finite number",
        ),
        (
            "a,b\n1,-inf\n",
            "line 2, column 2: \"-inf\" in group \"b\" is not a finite number",
        ),
        (
            "a,b\n1,2,3\n",
            "line 2, column 3: 3 cells in a row, but the header names 2 groups",
        ),
        ("a,\"b\n1,2\n", "line 1, column 2: unterminated quoted cell"),
        (
            "a,\"b\"c\n1,2\n",
            "line 1, column 2: text after a closing quote",
        ),
    ];
    for (text, message) in cases {
        assert_eq!(
            parse_csv(text, false).unwrap_err().to_string(),
            message,
            "{text:?}"
        );
    }
    assert_eq!(
        parse_csv("a,a\n1,2\n", false),
        Err(ReportError::DuplicateGroup { name: "a".into() })
    );
    assert_eq!(
        parse_csv("a,b\n1,\n", false),
        Err(ReportError::EmptyGroup { name: "b".into() })
    );
    assert_eq!(
        parse_csv("a,,c\n1,2,3\n", false),
        Err(ReportError::EmptyName { index: 2 })
    );
    assert_eq!(parse_csv("\n\n", false), Err(ReportError::NoGroups));
}

#[test]
fn json_keeps_group_order_and_checks_pairing() {
    let text = r#"{"groups": {"zeta": [3, 1.5, 2], "alpha": [1, 2, 4]}}"#;
    let d = parse_json(text, true).unwrap();
    assert_eq!(d.names(), ["zeta", "alpha"]);
    assert_eq!(d.groups()[0].values, [3.0, 1.5, 2.0]);
    let ragged = r#"{"groups": {"a": [1, 2, 3], "b": [1, 2]}}"#;
    assert!(parse_json(ragged, false).is_ok());
    assert_eq!(
        parse_json(ragged, true).unwrap_err().to_string(),
        "paired groups must have equal length: \"a\" has 3 values, \"b\" has 2"
    );
}

#[test]
fn json_errors_name_line_and_column() {
    let text = "{\"groups\": {\n  \"a\": [1, 2],\n  \"b\": [1, \"x\"]\n}}";
    let err = parse_json(text, false).unwrap_err();
    match &err {
        ReportError::Json {
            line,
            column,
            message,
        } => {
            assert_eq!((*line, *column), (3, 14), "{err}");
            assert!(message.contains("invalid type: string \"x\""), "{message}");
        }
        other => panic!("expected a JSON error, got {other:?}"),
    }
    assert!(err
        .to_string()
        .starts_with("line 3, column 14: invalid type"));
    let unknown = parse_json(r#"{"groups": {}, "extra": 1}"#, false).unwrap_err();
    assert!(
        unknown.to_string().contains("unknown field `extra`"),
        "{unknown}"
    );
    assert_eq!(
        parse_json(r#"{"groups": {}}"#, false),
        Err(ReportError::NoGroups)
    );
    assert!(matches!(
        parse_json("[1, 2]", false),
        Err(ReportError::Json { line: 1, .. })
    ));
}

#[test]
fn formats_come_from_the_file_name_and_the_flag() {
    assert_eq!(
        InputFormat::from_path("runs/best.CSV"),
        Ok(InputFormat::Csv)
    );
    assert_eq!(InputFormat::from_path("stats.json"), Ok(InputFormat::Json));
    let err = InputFormat::from_path("data.xlsx").unwrap_err();
    assert_eq!(
        err.to_string(),
        "data.xlsx: unknown format (expected a .csv or .json file)"
    );
    assert!(InputFormat::from_path("noextension").is_err());
    assert_eq!("json".parse::<OutputFormat>(), Ok(OutputFormat::Json));
    assert_eq!("text".parse::<OutputFormat>(), Ok(OutputFormat::Text));
    assert_eq!(
        "yaml".parse::<OutputFormat>(),
        Err(ReportError::UnknownOutput("yaml".into()))
    );
}

#[test]
fn datasets_built_in_code_are_validated_too() {
    let group = |name: &str, values: &[f64]| Group {
        name: name.into(),
        values: values.to_vec(),
    };
    let err = Dataset::new(vec![group("A", &[1.0, f64::NAN])], false).unwrap_err();
    assert_eq!(
        err.to_string(),
        "group \"A\", value 2: NaN is not a finite number"
    );
    assert!(Dataset::new(vec![], false).is_err());
    assert!(Dataset::new(vec![group("A", &[1.0]), group("B", &[1.0, 2.0])], true).is_err());
}

fn spread(base: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| base + k as f64 * 0.01).collect()
}

#[test]
fn ranking_orders_by_mean_rank_and_marks_significant_steps() {
    let (a, b, c) = (spread(0.0, 20), spread(1.0, 20), spread(2.0, 20));
    let d = dunn(&[&a, &b, &c]).unwrap();
    let r = ranking(&["SGA", "HyperNEAT", "NEAT"], &d, RANKING_ALPHA);
    assert_eq!(r.order, ["NEAT", "HyperNEAT", "SGA"]);
    assert!(r.steps.iter().all(|s| s.significant));
    assert!(r.largest_significant_p.unwrap() < 0.001);
    assert_eq!(
        r.statement,
        "NEAT > HyperNEAT > SGA (Dunn, Holm, p < 0.001)"
    );

    // Two overlapping groups above a third.
    let (low, x, y) = (spread(0.0, 20), spread(1.0, 20), spread(1.005, 20));
    let d = dunn(&[&low, &x, &y]).unwrap();
    let r = ranking(&["SGA", "HyperNEAT", "NEAT"], &d, RANKING_ALPHA);
    assert_eq!(r.order, ["NEAT", "HyperNEAT", "SGA"]);
    assert!(!r.steps[0].significant && r.steps[1].significant);
    let holm = d.adjusted(bha_lab::stats::PAdjust::Holm);
    assert_eq!(
        r.steps[0].p_holm, holm[2],
        "NEAT vs HyperNEAT is pair (1, 2)"
    );
    assert_eq!(r.smallest_insignificant_p, Some(holm[2]));
    let floor = (holm[2] * 100.0).floor() / 100.0;
    assert_eq!(
        r.statement,
        format!("NEAT ~ HyperNEAT > SGA (Dunn, Holm, >: p < 0.001, ~: p >= {floor:.2})")
    );
}

#[test]
fn ranking_without_any_significant_step_says_so() {
    let (a, b) = (vec![1.0, 3.0, 5.0], vec![2.0, 4.0, 6.0]);
    let d = dunn(&[&a, &b]).unwrap();
    let r = ranking(&["A", "B"], &d, RANKING_ALPHA);
    assert_eq!(r.order, ["B", "A"]);
    assert_eq!(r.largest_significant_p, None);
    let p = d.adjusted(bha_lab::stats::PAdjust::Holm)[0];
    assert_eq!(
        r.statement,
        format!(
            "B ~ A (Dunn, Holm, no step significant at 0.05, p >= {:.2})",
            (p * 100.0).floor() / 100.0
        )
    );
}

#[test]
fn report_entries_are_the_library_results() {
    let report = study();
    let a = &report.groups[0];
    assert_eq!(a.name, "NEAT");
    let values = &parse(STUDY_CSV, InputFormat::Csv, true).unwrap().groups()[0]
        .values
        .clone();
    assert_eq!(a.describe, bha_lab::stats::describe(values));
    assert_eq!(report.wilcoxon.len(), 3);
    assert_eq!((report.wilcoxon[2].i, report.wilcoxon[2].j), (1, 2));
    assert!(matches!(report.kruskal, Some(Ok(_))));
    assert!(!matches!(
        report.dunn,
        Some(Err(StatsError::Constant { .. }))
    ));
}

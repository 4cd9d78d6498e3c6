//! `bha-server simulate`, `bha-server bench sim` and `bench replay`, run as the built binary: results on good
//! input, and a clear error, a non-zero exit and no output file on every kind of bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use bha_sim::builtin;
use bha_sim::formats::vxa::{export_vxa, VxaSettings};
use serde_json::Value;

/// A morphology file of the project's own (`data/morphologies/`).
fn project_morphology(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../data/morphologies")
        .join(name)
}

fn bha(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bha-server"))
        .args(args)
        .output()
        .expect("run bha-server")
}

fn stdout_json(output: &Output) -> Value {
    assert!(
        output.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).expect("one JSON object on stdout")
}

/// A scratch directory with an input file written into it.
struct Scratch {
    dir: tempfile::TempDir,
}

impl Scratch {
    fn new() -> Self {
        Scratch {
            dir: tempfile::tempdir().unwrap(),
        }
    }

    fn file(&self, name: &str, contents: &str) -> String {
        let path = self.dir.path().join(name);
        std::fs::write(&path, contents).unwrap();
        path.display().to_string()
    }

    fn path(&self, name: &str) -> String {
        self.dir.path().join(name).display().to_string()
    }

    fn names(&self) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(self.dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }
}

/// Runs `simulate` with `args` plus `--trace` and `--export-vxa` into `scratch`, expects a failure
/// whose message contains every one of `needles`, and checks that no output file was left.
fn assert_rejected(scratch: &Scratch, args: &[&str], needles: &[&str]) {
    let before = scratch.names();
    let trace = scratch.path("out-trace.csv");
    let vxa = scratch.path("out-world.vxa");
    let mut all = vec!["simulate"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--trace", &trace, "--export-vxa", &vxa]);
    let output = bha(&all);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        !output.status.success(),
        "{args:?} succeeded; stdout: {}",
        String::from_utf8_lossy(&output.stdout)
    );
    for needle in needles {
        assert!(
            stderr.contains(needle),
            "{args:?}: {needle:?} not in stderr: {stderr}"
        );
    }
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert_eq!(scratch.names(), before, "{args:?} left files behind");
}

/// The paper's JSON format with the given layers.
fn paper_json(layers: &[String]) -> String {
    serde_json::json!({ "T": layers }).to_string()
}

fn full_layers(c: char) -> Vec<String> {
    vec![c.to_string().repeat(160); 8]
}

fn bender_vxa(with_phases: bool) -> String {
    let m = builtin::builtin("bender").unwrap();
    let phases: Vec<f64> = (0..m.cell_count()).map(|i| (i % 7) as f64 * 0.1).collect();
    export_vxa(
        &m,
        with_phases.then_some(phases.as_slice()),
        &VxaSettings::paper(),
    )
    .unwrap()
}

#[test]
fn builtin_simulation_reports_the_json_fields() {
    let report = stdout_json(&bha(&[
        "simulate",
        "--morphology",
        "builtin:bender",
        "--phase",
        "0",
        "--format",
        "json",
    ]));
    for key in [
        "tip_dz_m",
        "tip_dz_voxels",
        "tip_final",
        "steps",
        "dt_s",
        "voxels",
        "bonds",
        "diverged",
        "profile",
        "seconds",
    ] {
        assert!(report.get(key).is_some(), "{key} missing in {report}");
    }
    assert_eq!(report["profile"], "paper");
    assert_eq!(report["voxels"], 1280);
    assert_eq!(report["steps"], 22);
    assert_eq!(report["tip_final"].as_array().unwrap().len(), 3);
    assert_eq!(report["diverged"], false);
    let dz = report["tip_dz_m"].as_f64().unwrap();
    assert!((report["tip_dz_voxels"].as_f64().unwrap() - dz / 0.05).abs() < 1e-12);
}

#[test]
fn text_report_for_a_paper_catheter() {
    let Some([cath]) = bha_paper_data::test_files(["morphologies/catheter_2.json"]) else {
        return;
    };
    let output = bha(&[
        "simulate",
        "--morphology",
        cath.to_str().unwrap(),
        "--phase",
        "0",
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(text.contains("1253 (3182 bonds)"), "{text}");
    assert!(text.contains("tip dz"), "{text}");
}

#[test]
fn offsets_file_phase_flag_and_profiles_agree() {
    let scratch = Scratch::new();
    let zeros = scratch.file("zeros.txt", &"0 ".repeat(1280));
    let json_zeros = scratch.file(
        "zeros.json",
        &serde_json::to_string(&vec![0.0; 1280]).unwrap(),
    );
    let run = |extra: &[&str]| {
        let mut args = vec![
            "simulate",
            "--morphology",
            "builtin:bender",
            "--format",
            "json",
        ];
        args.extend_from_slice(extra);
        stdout_json(&bha(&args))
    };
    let by_flag = run(&["--phase", "0"]);
    assert_eq!(run(&["--offsets", &zeros])["tip_dz_m"], by_flag["tip_dz_m"]);
    assert_eq!(
        run(&["--offsets", &json_zeros])["tip_dz_m"],
        by_flag["tip_dz_m"]
    );
    let physical = run(&["--phase", "0", "--profile", "physical"]);
    assert_eq!(physical["profile"], "physical");
    assert_eq!(physical["environment"], "vacuum");
    // `--environment vacuum` is today's world to the bit; blood and its wall move the tip.
    let vacuum = run(&[
        "--phase",
        "0",
        "--profile",
        "physical",
        "--environment",
        "vacuum",
    ]);
    assert_eq!(vacuum["tip_final"], physical["tip_final"]);
    let vessel = run(&[
        "--phase",
        "0",
        "--profile",
        "physical",
        "--environment",
        "blood_vessel",
    ]);
    assert_eq!(vessel["environment"], "blood_vessel");
    assert_eq!(vessel["diverged"], false);
    assert_ne!(vessel["tip_final"], physical["tip_final"]);
}

#[test]
fn an_environment_is_refused_where_it_does_not_fit() {
    let scratch = Scratch::new();
    let base = ["--morphology", "builtin:bender", "--phase", "0"];
    assert_rejected(
        &scratch,
        &[&base[..], &["--environment", "blood_vessel"]].concat(),
        &["--environment blood_vessel", "paper profile"],
    );
    assert_rejected(
        &scratch,
        &[
            &base[..],
            &["--profile", "physical", "--environment", "lake"],
        ]
        .concat(),
        &["--environment", "lake", "vacuum, blood_vessel, water_tank"],
    );
}

#[test]
fn trace_and_export_round_trip_through_the_vxa() {
    let scratch = Scratch::new();
    let trace = scratch.path("trace.csv");
    let vxa = scratch.path("world.vxa");
    let offsets: String = (0..1280)
        .map(|i| format!("{}\n", (i % 11) as f64 * 0.09 - 0.4))
        .collect();
    let offsets = scratch.file("phases.txt", &offsets);
    let direct = stdout_json(&bha(&[
        "simulate",
        "--morphology",
        "builtin:bender",
        "--offsets",
        &offsets,
        "--trace",
        &trace,
        "--export-vxa",
        &vxa,
        "--format",
        "json",
    ]));
    let csv = std::fs::read_to_string(&trace).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "step,t_s,x_m,y_m,z_m");
    assert_eq!(lines.len(), 1 + 6, "{csv}");
    // The exported world carries its phases: simulating it needs no --offsets, and gives the
    // same result bit for bit.
    let from_vxa = stdout_json(&bha(&[
        "simulate",
        "--morphology",
        &vxa,
        "--format",
        "json",
    ]));
    assert_eq!(from_vxa["tip_dz_m"], direct["tip_dz_m"]);
    assert_eq!(from_vxa["tip_final"], direct["tip_final"]);
    assert_eq!(scratch.names(), ["phases.txt", "trace.csv", "world.vxa"]);
}

#[test]
fn bad_paper_json_is_rejected() {
    let s = Scratch::new();
    let mut short = full_layers('1');
    short.pop();
    let seven = s.file("seven.json", &paper_json(&short));
    assert_rejected(
        &s,
        &["--morphology", &seven, "--phase", "0"],
        &["seven.json", "expected 8 layers"],
    );
    let mut layers = full_layers('1');
    layers[3].pop();
    let short_layer = s.file("short_layer.json", &paper_json(&layers));
    assert_rejected(
        &s,
        &["--morphology", &short_layer, "--phase", "0"],
        &["short_layer.json", "159 characters"],
    );
    let mut layers = full_layers('1');
    layers[2].replace_range(5..6, "7");
    let unknown = s.file("unknown.json", &paper_json(&layers));
    assert_rejected(
        &s,
        &["--morphology", &unknown, "--phase", "0"],
        &["unknown.json", "'7'"],
    );
    let empty = s.file("empty.json", &paper_json(&full_layers('0')));
    assert_rejected(
        &s,
        &["--morphology", &empty, "--phase", "0"],
        &["empty.json", "no voxel"],
    );
    let free: Vec<String> = full_layers('1')
        .iter()
        .map(|l| {
            l.chars()
                .enumerate()
                .map(|(i, c)| if i % 20 == 0 { '0' } else { c })
                .collect()
        })
        .collect();
    let free = s.file("free.json", &paper_json(&free));
    assert_rejected(
        &s,
        &["--morphology", &free, "--phase", "0"],
        &["free.json", "no fixed voxel"],
    );
    let broken = s.file("broken.json", "{\"T\": [");
    assert_rejected(
        &s,
        &["--morphology", &broken, "--phase", "0"],
        &["broken.json", "JSON"],
    );
}

#[test]
fn bad_phase_input_is_rejected() {
    let s = Scratch::new();
    let short = s.file("short.txt", &"0.5 ".repeat(1279));
    assert_rejected(
        &s,
        &["--morphology", "builtin:bender", "--offsets", &short],
        &["short.txt", "expected 1280 values", "found 1279"],
    );
    let word = s.file("word.txt", &format!("0 0 zero {}", "0 ".repeat(1277)));
    assert_rejected(
        &s,
        &["--morphology", "builtin:bender", "--offsets", &word],
        &["word.txt", "value 3", "\"zero\""],
    );
    let nan = s.file("nan.txt", &format!("0, NaN, {}", "0, ".repeat(1278)));
    assert_rejected(
        &s,
        &["--morphology", "builtin:bender", "--offsets", &nan],
        &["nan.txt", "not a finite number"],
    );
    let json = s.file(
        "short.json",
        &serde_json::to_string(&vec![0.0; 160]).unwrap(),
    );
    assert_rejected(
        &s,
        &["--morphology", "builtin:bender", "--offsets", &json],
        &["short.json", "expected 1280 values"],
    );
    for value in ["nan", "inf", "-inf"] {
        assert_rejected(
            &s,
            &["--morphology", "builtin:bender", "--phase", value],
            &["--phase", "finite"],
        );
    }
    assert_rejected(
        &s,
        &["--morphology", "builtin:bender"],
        &["no phase offsets", "--offsets FILE or --phase VALUE"],
    );
    let missing = s.path("missing.txt");
    assert_rejected(
        &s,
        &["--morphology", "builtin:bender", "--offsets", &missing],
        &["missing.txt", "cannot read"],
    );
}

#[test]
fn bad_vxa_is_rejected() {
    let s = Scratch::new();
    let good = bender_vxa(true);
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "unknown_setting.vxa",
            good.replacen("<MinTempFact>", "<Turbo>1</Turbo><MinTempFact>", 1),
            vec!["unknown setting", "VXA/Simulator/Turbo"],
        ),
        (
            "mat_model.vxa",
            good.replacen("<MatModel>0</MatModel>", "<MatModel>2</MatModel>", 1),
            vec!["MatModel", "not supported"],
        ),
        (
            "fluid.vxa",
            good.replacen("<FluidDampEnabled>0", "<FluidDampEnabled>1", 1),
            vec!["FluidDampEnabled", "not supported"],
        ),
        (
            "num_bcs.vxa",
            good.replacen("<NumBCs>1</NumBCs>", "<NumBCs>3</NumBCs>", 1),
            vec!["contradictory", "NumBCs"],
        ),
        (
            "non_finite.vxa",
            good.replacen("<Density>1000000.0</Density>", "<Density>nan</Density>", 1),
            vec!["Density", "not a finite number"],
        ),
        (
            "layer_length.vxa",
            good.replacen("<Layer><![CDATA[11111", "<Layer><![CDATA[1111", 1),
            vec!["Data layer z = 0", "expected 160 characters", "found 159"],
        ),
        (
            "layer_char.vxa",
            good.replacen("<Layer><![CDATA[11111", "<Layer><![CDATA[11511", 1),
            vec!["'5'", "not a material"],
        ),
        (
            "phase_value.vxa",
            good.replacen(
                "<PhaseOffset>\n        <Layer><![CDATA[",
                "<PhaseOffset>\n        <Layer><![CDATA[inf",
                1,
            ),
            vec!["PhaseOffset layer z = 0", "not a finite number"],
        ),
        (
            "no_fixed.vxa",
            good.replacen("<DofFixed>63</DofFixed>", "<DofFixed>0</DofFixed>", 1),
            vec!["no fixed voxel"],
        ),
        ("not_xml.vxa", "<VXA><Simulator>".to_owned(), vec!["XML"]),
    ];
    for (name, text, needles) in &cases {
        let path = s.file(name, text);
        let mut needles = needles.clone();
        needles.push(name);
        assert_rejected(&s, &["--morphology", &path], &needles);
    }
    // One layer too few.
    let start = good.find("      <Data>\n").unwrap() + "      <Data>\n".len();
    let end = start + good[start..].find('\n').unwrap() + 1;
    let seven = s.file("seven.vxa", &format!("{}{}", &good[..start], &good[end..]));
    assert_rejected(
        &s,
        &["--morphology", &seven],
        &["seven.vxa", "expected 8 <Layer>", "found 7"],
    );
    // A world without phases needs --offsets or --phase; with --phase it runs.
    let no_phases = s.file("no_phases.vxa", &bender_vxa(false));
    assert_rejected(&s, &["--morphology", &no_phases], &["no phase offsets"]);
    stdout_json(&bha(&[
        "simulate",
        "--morphology",
        &no_phases,
        "--phase",
        "0.25",
        "--format",
        "json",
    ]));
}

#[test]
fn the_paper_template_is_not_a_world() {
    let Some([template]) = bha_paper_data::test_files(["reference/base_controller.vxa"]) else {
        return;
    };
    let s = Scratch::new();
    assert_rejected(
        &s,
        &["--morphology", template.to_str().unwrap(), "--phase", "0"],
        &["base_controller.vxa", "no structure", "template"],
    );
}

#[test]
fn a_missing_paper_file_says_where_the_papers_data_comes_from() {
    let s = Scratch::new();
    let missing = s.path("catheter_1.json");
    assert_rejected(
        &s,
        &["--morphology", &missing, "--phase", "0"],
        &[
            &missing,
            "cannot read",
            "oguh1-61803/biomeld-catheter-controller",
            "BHA_PAPER_DATA",
            "README, The paper's data",
        ],
    );
    // Any other missing file is only named.
    let other = s.path("mine.json");
    let output = bha(&["simulate", "--morphology", &other, "--phase", "0"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success());
    assert!(
        stderr.contains(&other) && !stderr.contains("BHA_PAPER_DATA"),
        "{stderr}"
    );
}

#[test]
fn unknown_builtin_and_unknown_format() {
    let s = Scratch::new();
    assert_rejected(
        &s,
        &["--morphology", "builtin:nope", "--phase", "0"],
        &["\"nope\"", "bender", "swell"],
    );
    let odd = s.file("odd.dat", "hello");
    assert_rejected(
        &s,
        &["--morphology", &odd, "--phase", "0"],
        &["odd.dat", "cannot tell the morphology format"],
    );
}

#[test]
fn missing_output_directory_fails_before_simulating() {
    let s = Scratch::new();
    let trace = s.path("no/such/dir/trace.csv");
    let output = bha(&[
        "simulate",
        "--morphology",
        "builtin:bender",
        "--phase",
        "0",
        "--trace",
        &trace,
    ]);
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("does not exist"));
    assert!(s.names().is_empty());
}

#[test]
fn bench_sim_reports_ms_per_sim_per_morphology() {
    // The project's BHA 8: a paper-format file with 956 voxels (data/morphologies/designs.csv).
    let file = project_morphology("bha_8.json");
    let report = stdout_json(&bha(&[
        "bench",
        "sim",
        "--morphology",
        "builtin:swell",
        "--morphology",
        file.to_str().unwrap(),
        "--repeat",
        "2",
        "--format",
        "json",
    ]));
    let rows = report["morphologies"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["morphology"], "builtin:swell");
    assert_eq!(rows[1]["voxels"], 956);
    for row in rows {
        assert!(row["ms_per_sim"].as_f64().unwrap() > 0.0, "{row}");
        assert!(row["sims_per_s"].as_f64().unwrap() > 0.0, "{row}");
    }
    let output = bha(&["bench", "sim", "--repeat", "0"]);
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("--repeat 0"));
}

#[test]
fn bench_sim_batch_runs_on_the_path_its_lanes_fill() {
    // Two lanes are the portable path on every CPU; 3 fills none, so the default runs them.
    for (lanes, path) in [(2, "baseline".to_owned()), (3, default_path())] {
        let report = stdout_json(&bha(&[
            "bench",
            "sim",
            "--morphology",
            "builtin:swell",
            "--repeat",
            "3",
            "--batch",
            &lanes.to_string(),
            "--format",
            "json",
        ]));
        let batch = &report["morphologies"][0]["batch"];
        assert_eq!(batch["lanes"], lanes, "{batch}");
        assert_eq!(batch["path"], path.as_str(), "{batch}");
        assert!(batch["run_ms_per_sim"].as_f64().unwrap() > 0.0, "{batch}");
    }
}

#[test]
fn bench_replay_splits_each_designers_cost_and_checks_the_replay() {
    let report = stdout_json(&bha(&[
        "bench",
        "replay",
        "--algorithm",
        "ga,hyperneat",
        "--morphology",
        "builtin:swell",
        "--generations",
        "2",
        "--population",
        "4",
        "--format",
        "json",
    ]));
    let rows = report["rows"].as_array().unwrap();
    let designers: Vec<&str> = rows
        .iter()
        .map(|r| r["algorithm"].as_str().unwrap())
        .collect();
    assert_eq!(designers, ["ga", "hyperneat"]);
    for row in rows {
        // 2 generations x 4 genomes on one morphology, replayed and re-simulated.
        assert_eq!(row["simulations"], 8, "{row}");
        assert!(
            row["best_fitness_voxels"].as_f64().unwrap().is_finite(),
            "{row}"
        );
        let engine = row["engine_cpu_ms_per_sim"].as_f64().unwrap();
        let replay = row["replay_cpu_ms_per_sim"].as_f64().unwrap();
        assert!(engine > 0.0 && replay > 0.0, "{row}");
        let ratio = row["run_over_engine"].as_f64().unwrap();
        // The process CPU time has a resolution of 10 ms: this tiny run may read 0.
        assert!(ratio.is_finite() && ratio >= 0.0, "{row}");
    }
    assert_eq!(report["lanes"], bha_sim::World::batch_lanes());
    let output = bha(&["bench", "replay", "--population", "1"]);
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("--population 1"));
    let output = bha(&["bench", "replay", "--environment", "blood_vessel"]);
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("--environment"));
}

/// The name of the batch path this CPU runs by default.
fn default_path() -> String {
    bha_sim::BatchPath::default_for_cpu().name().to_owned()
}

#[test]
fn a_vxa_world_brings_its_settings() {
    let s = Scratch::new();
    let short = bender_vxa(true).replacen(
        "<StopConditionValue>0.07</StopConditionValue>",
        "<StopConditionValue>0.035</StopConditionValue>",
        1,
    );
    let path = s.file("short.vxa", &short);
    let paper = stdout_json(&bha(&[
        "simulate",
        "--morphology",
        &path,
        "--format",
        "json",
    ]));
    assert_eq!(paper["steps"], 11, "{paper}");
    assert_eq!(paper["phase_source"], "the .vxa's PhaseOffset");
    // The physical profile keeps its horizon in actuation periods.
    let physical = stdout_json(&bha(&[
        "simulate",
        "--morphology",
        &path,
        "--profile",
        "physical",
        "--format",
        "json",
    ]));
    assert_eq!(physical["profile"], "physical");
    assert!(physical["steps"].as_u64().unwrap() > 100, "{physical}");
}

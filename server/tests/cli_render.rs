//! `bha-server render`, run as the built binary (issue 12): its pictures are the library's
//! (`bha_lab::figures::actuator`, whose drawings are tested in common/lab/tests/figures_*.rs),
//! `--run DIR` draws the run's best controller, and every kind of bad input is refused with a
//! clear message, a non-zero exit and no file written.

use std::path::Path;
use std::process::{Command, Output};

use bha_lab::figures::actuator::{render, Colouring, Pose, RenderOptions, View};
use bha_lab::input::{load_morphology, load_offsets};
use bha_sim::SimSettings;

fn bha(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bha-server"))
        .args(args)
        .output()
        .expect("run bha-server")
}

fn succeeded(output: &Output) -> String {
    assert!(
        output.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn path(dir: &Path, name: &str) -> String {
    dir.join(name).display().to_string()
}

fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn a_deformed_png_and_a_rest_svg_are_the_librarys_pictures() {
    let tmp = tempfile::tempdir().unwrap();
    let out = path(tmp.path(), "bent.png");
    let stdout = succeeded(&bha(&[
        "render",
        "--morphology",
        "builtin:bender",
        "--phase",
        "0",
        "--view",
        "side",
        "--step",
        "final",
        "--colour",
        "material",
        "--exaggerate",
        "20",
        "--out",
        &out,
    ]));
    assert!(
        stdout.contains("wrote") && stdout.contains("1600 × 900"),
        "{stdout}"
    );
    let bender = load_morphology("builtin:bender").unwrap().morphology;
    let zero = vec![0.0; bender.cell_count()];
    let options = RenderOptions {
        view: View::Side,
        pose: Pose::Final,
        colouring: Colouring::Material,
        exaggeration: 20.0,
        ..RenderOptions::default()
    };
    let want = render(&bender, &zero, &options).unwrap().png().unwrap();
    assert!(
        std::fs::read(&out).unwrap() == want,
        "the CLI's PNG differs"
    );

    let svg = path(tmp.path(), "rest.svg");
    succeeded(&bha(&[
        "render",
        "--morphology",
        "builtin:bender",
        "--phase",
        "0.25",
        "--cut",
        "4",
        "--out",
        &svg,
    ]));
    let options = RenderOptions {
        cut_front_layers: 4,
        ..RenderOptions::default()
    };
    let quarter = vec![0.25; bender.cell_count()];
    let want = render(&bender, &quarter, &options).unwrap().svg().unwrap();
    let got = std::fs::read_to_string(&svg).unwrap();
    assert!(got.contains("<svg"), "{}", &got[..got.len().min(80)]);
    assert!(got == want, "the CLI's SVG differs");
    assert_eq!(entries(tmp.path()), ["bent.png", "rest.svg"]);
}

#[test]
fn animate_writes_a_gif_of_the_asked_size() {
    let tmp = tempfile::tempdir().unwrap();
    let gif = path(tmp.path(), "bend.gif");
    let stdout = succeeded(&bha(&[
        "render",
        "--morphology",
        "builtin:bender",
        "--phase",
        "0",
        "--view",
        "side",
        "--animate",
        &gif,
        "--every",
        "5",
        "--width",
        "320",
        "--height",
        "180",
    ]));
    assert!(stdout.contains("a frame every 5 step(s)"), "{stdout}");
    let bytes = std::fs::read(&gif).unwrap();
    assert_eq!(&bytes[..6], b"GIF89a");
    let size = (
        u16::from_le_bytes([bytes[6], bytes[7]]),
        u16::from_le_bytes([bytes[8], bytes[9]]),
    );
    assert_eq!(size, (320, 180));
    // 22 steps, a frame every 5 and the last: 5 frames after the rest frame, each with its
    // graphic control extension (0x21 0xF9).
    let controls = bytes.windows(2).filter(|w| *w == [0x21u8, 0xF9]).count();
    assert!(controls >= 6, "{controls} frames");
}

#[test]
fn run_draws_the_best_controller_of_a_run_directory() {
    let tmp = tempfile::tempdir().unwrap();
    let run = path(tmp.path(), "run");
    succeeded(&bha(&[
        "evolve",
        "--generations",
        "2",
        "--population",
        "4",
        "--local-workers",
        "1",
        "--out",
        &run,
    ]));
    // The run's own pictures, drawn when it completed.
    for picture in ["best.png", "fitness.png"] {
        let bytes = std::fs::read(tmp.path().join("run").join(picture)).unwrap();
        assert_eq!(&bytes[1..4], b"PNG", "{picture}");
    }
    let out = path(tmp.path(), "best-side.png");
    succeeded(&bha(&[
        "render", "--run", &run, "--view", "side", "--step", "final", "--out", &out,
    ]));
    // The same picture from the run's best_offsets.txt (written by the run, read back).
    let bender = load_morphology("builtin:bender").unwrap().morphology;
    let offsets = load_offsets(&tmp.path().join("run/best_offsets.txt"), &bender).unwrap();
    let options = RenderOptions {
        view: View::Side,
        pose: Pose::Final,
        settings: SimSettings::paper(),
        ..RenderOptions::default()
    };
    let want = render(&bender, &offsets, &options).unwrap().png().unwrap();
    assert!(std::fs::read(&out).unwrap() == want, "not the run's best");

    // The run's profile is the paper's: another one is refused, and nothing is written.
    let refused = path(tmp.path(), "physical.png");
    let output = bha(&[
        "render",
        "--run",
        &run,
        "--profile",
        "physical",
        "--out",
        &refused,
    ]);
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("the paper profile"));
    assert!(!Path::new(&refused).exists());
}

/// Runs `render` with `args` (where `OUT` stands for a file in a fresh, empty directory) and
/// expects a failure naming every one of `needles`, with the directory still empty.
fn refused(args: &[&str], needles: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let out_dir = tmp.path().join("out");
    std::fs::create_dir(&out_dir).unwrap();
    let mut all = vec!["render".to_string()];
    all.extend(
        args.iter()
            .map(|a| a.replace("OUT", &out_dir.display().to_string())),
    );
    let all: Vec<&str> = all.iter().map(String::as_str).collect();
    let output = bha(&all);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success(), "{args:?} succeeded");
    for needle in needles {
        assert!(
            stderr.contains(needle),
            "{args:?}: {needle:?} not in {stderr}"
        );
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(
        entries(&out_dir),
        Vec::<String>::new(),
        "{args:?} wrote a file"
    );
}

#[test]
fn bad_input_is_refused_before_anything_is_written() {
    let inputs = tempfile::tempdir().unwrap();
    let short = path(inputs.path(), "short.txt");
    std::fs::write(&short, "0 0.5 0.25").unwrap();
    let bender = ["--morphology", "builtin:bender"];
    let with = |rest: &[&'static str]| -> Vec<&'static str> {
        let mut v = bender.to_vec();
        v.extend_from_slice(rest);
        v
    };
    refused(
        &[
            "--morphology",
            "builtin:nope",
            "--phase",
            "0",
            "--out",
            "OUT/a.png",
        ],
        &["unknown built-in morphology \"nope\""],
    );
    refused(
        &[
            "--morphology",
            "builtin:bender",
            "--offsets",
            short.as_str(),
            "--out",
            "OUT/a.png",
        ],
        &["short.txt", "1280"],
    );
    refused(
        &with(&["--phase", "0", "--view", "front", "--out", "OUT/a.png"]),
        &["--view front", "iso, side, top"],
    );
    refused(
        &with(&["--phase", "0", "--out", "OUT/a.jpg"]),
        &["--out", "a.jpg", ".png or .svg"],
    );
    refused(
        &with(&["--phase", "0", "--out", "OUT/missing/a.png"]),
        &["does not exist"],
    );
    refused(
        &with(&["--phase", "0", "--out", "OUT"]),
        &["--out", ".png or .svg"],
    );
    for step in ["0", "23"] {
        refused(
            &with(&["--phase", "0", "--step", step, "--out", "OUT/a.png"]),
            &["--step", "steps 1..=22"],
        );
    }
    refused(
        &with(&["--phase", "0", "--step", "last", "--out", "OUT/a.png"]),
        &["--step last", "`final`"],
    );
    refused(
        &with(&["--phase", "0", "--animate", "OUT/a.png"]),
        &["--animate", ".gif"],
    );
    refused(
        &with(&["--phase", "0", "--animate", "OUT/a.gif", "--every", "0"]),
        &["--every 0"],
    );
    refused(
        &with(&["--phase", "0", "--exaggerate", "0", "--out", "OUT/a.png"]),
        &["--exaggerate 0", "positive"],
    );
    refused(
        &with(&["--phase", "NaN", "--out", "OUT/a.png"]),
        &["finite"],
    );
    refused(&with(&["--out", "OUT/a.png"]), &["no phase offsets"]);
    refused(
        &["--run", "OUT", "--out", "OUT/a.png"],
        &["not a run directory"],
    );
    refused(&with(&["--phase", "0", "--step", "3"]), &["--out"]);
}

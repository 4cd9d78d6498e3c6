//! The pictures every run directory gets when it completes (issue 12): `fitness.png` holds the
//! best and mean curves in its plot area, `best.png` the best controller's phase field above
//! its deformed shape; one `best.<name>.png` per morphology; stacking figures into a column.

mod figures_support;

use std::path::Path;

use bha_lab::figures::actuator::{render, RenderOptions, View};
use bha_lab::figures::palette::{self, okabe_ito};
use bha_lab::figures::{Figure, FigureError};
use bha_lab::input::load_morphology;
use bha_lab::run::designer::{AlgorithmKind, Designer};
use bha_lab::run::dir::RunDir;
use bha_lab::run::pictures::PictureSettings;
use bha_lab::run::plan::{plan_run, DesignerOptions, RunParams};
use bha_lab::run::progress::Progress;
use bha_lab::run::session::{Ending, Session};
use bha_lab::InlineEvaluator;
use bha_sim::Profile;
use figures_support::*;

const GENERATIONS: u32 = 3;

/// Runs a small run of `algorithm` on `specs` to its end in `dir`, through the session's own
/// completion path.
fn complete_run(dir: &Path, algorithm: AlgorithmKind, specs: &[&str]) {
    let specs: Vec<String> = specs.iter().map(|s| s.to_string()).collect();
    let morphologies: Vec<_> = specs
        .iter()
        .map(|s| load_morphology(s).unwrap().morphology)
        .collect();
    let params = RunParams {
        algorithm,
        seed: 5,
        generations: GENERATIONS,
        population: Some(6),
        profile: Profile::Paper,
        environment: bha_sim::Environment::none(),
        options: DesignerOptions::default(),
    };
    let config = plan_run(&params, &specs, &morphologies).unwrap();
    let designer = Designer::new(&config.designer, config.run.seed).unwrap();
    let mut session =
        Session::create(RunDir::create(dir).unwrap(), config, morphologies, designer).unwrap();
    let ending = session
        .run(&InlineEvaluator::default(), &Progress::new(GENERATIONS, 0))
        .unwrap();
    assert!(matches!(ending, Ending::Complete(_)));
}

fn png_of(path: &Path) -> Image {
    decode_png(&std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
}

/// A pixel of the passive (blue) faces, shaded or not.
fn bluish(p: [u8; 3]) -> bool {
    let [r, g, b] = p.map(i32::from);
    b > r + 60 && b > g + 40
}

fn bluish_in_rows(image: &Image, y0: u32, y1: u32) -> usize {
    (y0..y1)
        .flat_map(|y| (0..image.width).map(move |x| (x, y)))
        .filter(|&(x, y)| bluish(image.pixel(x, y)))
        .count()
}

#[test]
fn a_completed_run_draws_its_fitness_curves_and_best_controller() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    complete_run(&dir, AlgorithmKind::Neat, &["builtin:bender"]);
    let settings = PictureSettings::default();

    let fitness = png_of(&dir.join("fitness.png"));
    assert_eq!(fitness.width, settings.width_px);
    assert!(fitness.height >= settings.panel_height_px);
    // The plot area (inside the axes, left of nothing but the legend) holds the best-of-
    // generation line (vermillion) and the mean line (blue).
    let (x0, x1) = (fitness.width / 8, fitness.width * 7 / 8);
    for (colour, what) in [
        (okabe_ito::VERMILLION, "best of generation"),
        (okabe_ito::BLUE, "mean of generation"),
    ] {
        let n = fitness.count(colour, x0, x1);
        assert!(n > 200, "{what}: {n} px of {colour:?} in the plot area");
    }

    let best = png_of(&dir.join("best.png"));
    assert_eq!(best.width, settings.width_px);
    assert!(
        best.height >= 2 * settings.panel_height_px,
        "two panels: {} px high",
        best.height
    );
    // Both panels show the beam (passive blue) and the phase legend's cyclic map.
    let middle = best.height - settings.panel_height_px;
    assert!(bluish_in_rows(&best, 0, middle) > 20_000, "the phase field");
    assert!(
        bluish_in_rows(&best, middle, best.height) > 20_000,
        "the deformed shape"
    );
    for f in [0.0052, 0.5052] {
        let c = palette::cyclic(f);
        assert!(best.count(c, 0, best.width) > 20, "phase {f} in a legend");
    }
    assert!(best.inked() > best.rgb.len() / 10, "not blank");
}

#[test]
fn a_run_on_several_morphologies_draws_one_best_picture_per_morphology() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    complete_run(
        &dir,
        AlgorithmKind::Ga,
        &["builtin:bender", "builtin:swell"],
    );
    for name in ["best.builtin_bender.png", "best.builtin_swell.png"] {
        let image = png_of(&dir.join(name));
        assert!(image.inked() > 0, "{name} is blank");
        assert!(dir.join(name.replace(".png", ".vxa")).is_file());
    }
    assert!(!dir.join("best.png").exists());
    assert!(dir.join("fitness.png").is_file());
}

/// `builtin:bender` with φ = 0.25 everywhere and 400 × 240 px render options with 10 px text.
fn small_bender() -> (bha_sim::Morphology, Vec<f64>, RenderOptions) {
    let m = bha_sim::builtin::builtin("bender").unwrap();
    let offsets = vec![0.25; m.cell_count()];
    let small = RenderOptions {
        width_px: 400,
        height_px: 240,
        font_px: 10.0,
        ..RenderOptions::default()
    };
    (m, offsets, small)
}

#[test]
fn figures_stack_into_a_column_under_a_title() {
    let (m, offsets, small) = small_bender();
    let side = RenderOptions {
        view: View::Side,
        ..small.clone()
    };
    let column = Figure::column(
        Some("two views"),
        10.0,
        vec![
            render(&m, &offsets, &small).unwrap(),
            render(&m, &offsets, &side).unwrap(),
        ],
    )
    .unwrap();
    let (w, h) = column.size();
    assert_eq!(w, 400);
    assert!(h > 480, "the title band and two panels: {h}");
    let image = decode_png(&column.png().unwrap());
    assert_eq!((image.width, image.height), (w, h));
    assert!(bluish_in_rows(&image, 0, h / 2) > 1000 && bluish_in_rows(&image, h / 2, h) > 1000);
    let svg = parse_svg(&column.svg().unwrap());
    assert!(
        svg.texts.iter().any(|t| t == "two views"),
        "{:?}",
        svg.texts
    );
    assert!(svg.texts.iter().any(|t| t.contains("iso view")));
    assert!(svg.texts.iter().any(|t| t.contains("side view")));

    let wide = RenderOptions {
        width_px: 500,
        ..small.clone()
    };
    let err = Figure::column(
        None,
        10.0,
        vec![
            render(&m, &offsets, &small).unwrap(),
            render(&m, &offsets, &wide).unwrap(),
        ],
    )
    .unwrap_err();
    assert!(matches!(err, FigureError::Invalid(_)), "{err}");
    assert!(matches!(
        Figure::column(None, 10.0, Vec::new()),
        Err(FigureError::NoData(_))
    ));
}

#[test]
fn a_long_title_is_made_to_fit_the_figure_not_cut_off() {
    let (m, offsets, small) = small_bender();
    let title = "Best of neat on builtin:bender, seed 18446744073709551615: \
                 0.1234 voxel lengths, generation 199; on builtin:bender";
    let column = Figure::column(
        Some(title),
        10.0,
        vec![render(&m, &offsets, &small).unwrap()],
    )
    .unwrap();
    let image = decode_png(&column.png().unwrap());
    let band = 30; // the title band of 10 px text
    let dark = |x: u32| (0..band).any(|y| image.pixel(x, y).iter().all(|&c| c < 96));
    let inked: Vec<u32> = (0..image.width).filter(|&x| dark(x)).collect();
    let (first, last) = (inked[0], *inked.last().unwrap());
    assert!(
        first >= 4 && last < image.width - 4,
        "title spans x {first}..={last}"
    );
    assert!(
        last - first > image.width / 2,
        "title spans x {first}..={last}"
    );
}

//! Figures 3 and 4 and the run figure (issue 12, "It must show" 1): each PNG decodes to the
//! expected size and holds its series' colours in the plot area; each SVG parses and holds the
//! labels and colours.

mod figures_support;

use bha_lab::figures::palette::{algorithm_colour, okabe_ito};
use bha_lab::figures::{
    figure3, figure4, fitness, parse_curves, parse_generations, parse_robustness, FigureError,
    FitnessPoint, Style,
};
use bha_lab::run::designer::AlgorithmKind;
use figures_support::*;

#[test]
fn figure3_png_has_a_panel_per_scenario_and_every_algorithm_colour() {
    let style = Style::default();
    let figure = figure3(&synthetic_curves(), &style).unwrap();
    let image = decode_png(&figure.png().unwrap());
    assert_eq!((image.width, image.height), figure.size());
    assert!(image.width >= 1200);
    // Four scenarios in two columns: two rows of panels below the title.
    assert!(image.height >= 2 * style.panel_height_px);
    for (i, algorithm) in ALGORITHMS.iter().enumerate() {
        let colour = algorithm_colour(*algorithm, i);
        // The lines of each algorithm appear in both columns of panels.
        let half = image.width / 2;
        assert!(image.count(colour, 0, half) > 500, "{algorithm} left");
        assert!(
            image.count(colour, half, image.width) > 500,
            "{algorithm} right"
        );
    }
    assert!(image.inked() > 20_000);
    // The title is drawn with the embedded font: dark text pixels in the top band.
    let dark = (0..image.width)
        .flat_map(|x| (0..style.font_px as u32 * 2).map(move |y| (x, y)))
        .filter(|&(x, y)| image.pixel(x, y).iter().all(|&c| c < 80))
        .count();
    assert!(dark > 500, "title text pixels: {dark}");
}

#[test]
fn figure3_svg_names_scenarios_algorithms_and_axes() {
    let figure = figure3(&synthetic_curves(), &Style::default()).unwrap();
    let svg = parse_svg(&figure.svg().unwrap());
    assert_eq!(svg.width, figure.size().0.to_string());
    for label in ["BHA 1", "BHA 2", "BHA 3", "set of 9"] {
        assert!(svg.texts.iter().any(|t| t == label), "caption {label}");
    }
    for label in ["SGA (n = 20)", "NEAT (n = 20)", "HyperNEAT (n = 20)"] {
        assert_eq!(
            svg.texts.iter().filter(|t| *t == label).count(),
            4,
            "legend {label} in every panel"
        );
    }
    assert!(svg
        .texts
        .iter()
        .any(|t| t == "tip displacement (voxel lengths)"));
    assert!(svg.texts.iter().any(|t| t == "generation"));
    for (i, algorithm) in ALGORITHMS.iter().enumerate() {
        let colour = hex(algorithm_colour(*algorithm, i));
        assert!(svg.colours.contains(&colour), "{algorithm} {colour}");
    }
}

#[test]
fn figure3_draws_from_parsed_csv_and_any_number_of_panels() {
    let csv = "algorithm,scenario,generation,n,mean,ci_low,ci_high\n\
               neat,bha1,0,1,0.05,0.05,0.05\nneat,bha1,1,1,0.07,0.07,0.07\n";
    let rows = parse_curves(csv).unwrap();
    let figure = figure3(&rows, &Style::default()).unwrap();
    let image = decode_png(&figure.png().unwrap());
    assert!(image.count(algorithm_colour(AlgorithmKind::Neat, 0), 0, image.width) > 200);
    assert!(matches!(
        figure3(&[], &Style::default()),
        Err(FigureError::NoData(_))
    ));
}

#[test]
fn run_figure_shows_best_mean_and_best_so_far() {
    let csv = "generation,best,mean,median,std,best_so_far,species,evaluations,failed,seconds\n\
               0,0.05,0.01,0.01,0.01,0.05,3,50,0,1.0\n\
               1,,,,,0.05,3,50,50,1.0\n\
               2,0.08,0.03,0.02,0.02,0.08,3,50,1,1.0\n\
               3,0.07,0.04,0.03,0.02,0.08,4,50,0,1.0\n";
    let points: Vec<FitnessPoint> = parse_generations(csv).unwrap();
    let figure = fitness(&points, "runs/demo", &Style::default()).unwrap();
    let image = decode_png(&figure.png().unwrap());
    assert_eq!((image.width, image.height), figure.size());
    for colour in [okabe_ito::VERMILLION, okabe_ito::BLUE, okabe_ito::BLACK] {
        assert!(image.count(colour, 0, image.width) > 100, "{colour:?}");
    }
    let svg = parse_svg(&figure.svg().unwrap());
    for label in ["best of generation", "mean of generation", "best so far"] {
        assert!(svg.texts.iter().any(|t| t == label), "{label}");
    }
    assert!(svg.texts.iter().any(|t| t.contains("runs/demo")));
}

#[test]
fn a_short_runs_generation_axis_is_labelled_once_per_whole_generation() {
    for generations in [2u32, 3, 5, 12, 200] {
        let points: Vec<FitnessPoint> = (0..generations)
            .map(|g| FitnessPoint {
                generation: g,
                best: Some(0.1 + f64::from(g) * 1e-3),
                mean: Some(0.05),
                best_so_far: Some(0.1 + f64::from(g) * 1e-3),
            })
            .collect();
        let figure = fitness(&points, "runs/short", &Style::default()).unwrap();
        let svg = parse_svg(&figure.svg().unwrap());
        // The x tick labels are the texts that are whole numbers (the y labels have decimals).
        let ticks: Vec<u32> = svg.texts.iter().filter_map(|t| t.parse().ok()).collect();
        let mut distinct = ticks.clone();
        distinct.dedup();
        assert_eq!(
            distinct, ticks,
            "{generations} generations: a repeated tick {ticks:?}"
        );
        assert!(
            ticks.len() >= 2,
            "{generations} generations: ticks {ticks:?}"
        );
        assert!(
            ticks.iter().all(|&t| t < generations),
            "{generations} generations: ticks {ticks:?}"
        );
        assert!(
            ticks.len() <= 11,
            "{generations} generations: ticks {ticks:?}"
        );
    }
}

#[test]
fn figure4_png_has_one_violin_per_algorithm_in_order_and_a_close_up() {
    let figure = figure4(&synthetic_robustness(), &Style::default()).unwrap();
    let image = decode_png(&figure.png().unwrap());
    assert_eq!((image.width, image.height), figure.size());
    assert!(image.width >= 1200);
    // The main panel takes the left 55 %, the close-up the rest.
    let split = image.width * 55 / 100;
    let xs: Vec<f64> = ALGORITHMS
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let colour = algorithm_colour(*a, i);
            assert!(
                image.count(colour, 0, split) > 300,
                "{a} violin in the main panel"
            );
            image.mean_x(colour, 0, split).unwrap()
        })
        .collect();
    assert!(
        xs[0] < xs[1] && xs[1] < xs[2],
        "violins left to right: {xs:?}"
    );
    let sga = algorithm_colour(AlgorithmKind::Ga, 0);
    assert_eq!(
        image.count(sga, split, image.width),
        0,
        "no SGA in the close-up"
    );
    for (i, a) in ALGORITHMS.iter().enumerate().skip(1) {
        let colour = algorithm_colour(*a, i);
        assert!(
            image.count(colour, split, image.width) > 300,
            "{a} in the close-up"
        );
    }
}

#[test]
fn figure4_svg_parses_with_labels() {
    let figure = figure4(&synthetic_robustness(), &Style::default()).unwrap();
    let svg = parse_svg(&figure.svg().unwrap());
    assert!(svg.texts.iter().any(|t| t == "SGA (n = 180)"));
    assert_eq!(
        svg.texts.iter().filter(|t| *t == "NEAT (n = 180)").count(),
        2
    );
    assert!(svg.texts.iter().any(|t| t.starts_with("close-up")));
    assert!(svg
        .texts
        .iter()
        .any(|t| t == "tip displacement (voxel lengths)"));
    assert!(svg
        .texts
        .iter()
        .any(|t| t.contains("set of 9") && t.contains("9 morphologies")));
}

#[test]
fn figure4_reads_robustness_csv_and_writes_files() {
    let mut csv = String::from("algorithm,scenario,trial,seed,morphology,tip_dz_voxels,aptitude\n");
    for (t, v) in [0.1, 0.12, 0.11, 0.13].iter().enumerate() {
        csv.push_str(&format!("neat,set9,{t},{t},catheter_1,{v},{v}\n"));
    }
    let rows = parse_robustness(&csv).unwrap();
    let figure = figure4(&rows, &Style::default()).unwrap();
    let dir = std::env::temp_dir().join(format!("bha-figures-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    figure.write(&dir.join("violins.png")).unwrap();
    figure.write(&dir.join("violins.svg")).unwrap();
    let image = decode_png(&std::fs::read(dir.join("violins.png")).unwrap());
    assert!(image.count(algorithm_colour(AlgorithmKind::Neat, 0), 0, image.width) > 100);
    parse_svg(&std::fs::read_to_string(dir.join("violins.svg")).unwrap());
    let err = figure.write(&dir.join("violins.jpg")).unwrap_err();
    assert!(matches!(err, FigureError::Extension(_)), "{err}");
    let err = figure.write(&dir.join("missing/violins.png")).unwrap_err();
    assert!(err.to_string().contains("missing/violins.png"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

//! The actuator picture and animation (issue 12, "It must show" 1): the drawn tip of a deformed
//! `builtin:bender` moves the way the simulation's tip does; renders decode and parse; bad
//! input is refused before anything is drawn.

mod figures_support;

use bha_lab::figures::actuator::{
    animate, render, AnimateOptions, Colouring, Pose, RenderOptions, View,
};
use bha_lab::figures::palette;
use bha_lab::figures::FigureError;
use bha_sim::{builtin::builtin, Morphology, SimSettings, World};
use figures_support::*;

fn bender() -> Morphology {
    builtin("bender").unwrap()
}

/// The oracle: the simulation's own tip (last voxel) z displacement after the last step, in
/// voxel lengths, read from the engine's positions view.
fn simulated_tip_dz(m: &Morphology, offsets: &[f64], settings: &SimSettings) -> f64 {
    let world = World::new(m, settings).unwrap();
    let mut last = None;
    world
        .run_observed(offsets, &mut |view| {
            last = Some(view.positions_m[view.positions_m.len() - 1][2]);
        })
        .unwrap();
    let rest = world.rest_positions_m()[world.voxels() - 1][2];
    (last.unwrap() - rest) / m.voxel_size_m
}

/// A pixel of the beam's passive (blue) faces, shaded or not.
fn bluish(p: [u8; 3]) -> bool {
    let [r, g, b] = p.map(i32::from);
    b > r + 60 && b > g + 40
}

/// Per column of the drawing area (left of the legend), the topmost bluish pixel row.
fn beam_tops(image: &Image) -> Vec<(u32, u32)> {
    let legend_left = (f64::from(image.width) * 0.76) as u32;
    (0..legend_left)
        .filter_map(|x| {
            (0..image.height)
                .find(|&y| bluish(image.pixel(x, y)))
                .map(|y| (x, y))
        })
        .collect()
}

/// The bounding box and count of the fixed wall's grey pixels below the title (the wall never
/// moves, so two renders share a frame exactly when these agree).
fn wall_box(image: &Image) -> (u32, u32, u32, u32, usize) {
    let mut b = (u32::MAX, 0, u32::MAX, 0, 0);
    for y in image.height / 8..image.height {
        for x in 0..image.width / 10 {
            let [r, g, b2] = image.pixel(x, y);
            if r == g && g == b2 && (40..160).contains(&r) {
                b = (b.0.min(x), b.1.max(x), b.2.min(y), b.3.max(y), b.4 + 1);
            }
        }
    }
    b
}

#[test]
fn drawn_tip_of_a_deformed_bender_moves_like_the_simulated_tip() {
    let m = bender();
    let settings = SimSettings::paper();
    let offsets = vec![0.0; m.cell_count()];
    let sim_dz = simulated_tip_dz(&m, &offsets, &settings);
    assert!(
        sim_dz > 0.0,
        "builtin:bender's tip rises in the paper profile: {sim_dz}"
    );
    let exaggeration = 20.0;
    let rest = RenderOptions {
        view: View::Side,
        pose: Pose::Rest,
        colouring: Colouring::Material,
        show_rest: false,
        exaggeration,
        settings: settings.clone(),
        ..RenderOptions::default()
    };
    let deformed = RenderOptions {
        pose: Pose::Final,
        ..rest.clone()
    };
    let at_rest = decode_png(&render(&m, &offsets, &rest).unwrap().png().unwrap());
    let bent = decode_png(&render(&m, &offsets, &deformed).unwrap().png().unwrap());
    let wall = wall_box(&at_rest);
    assert!(wall.4 > 1000, "the wall is drawn: {wall:?}");
    assert_eq!(wall, wall_box(&bent), "both renders in one frame");

    // The rest beam spans 20 voxel lengths: that gives the scale and the tip's column.
    let tops = beam_tops(&at_rest);
    let (first, last) = (tops[0].0, tops[tops.len() - 1].0);
    let px_per_voxel = f64::from(last - first + 1) / 20.0;
    let column = |x_voxels: f64| first + (x_voxels * px_per_voxel) as u32;
    let top = |image: &Image, x: u32| {
        (0..image.height)
            .find(|&y| bluish(image.pixel(x, y)))
            .unwrap()
    };
    let (root, tip) = (column(0.5), column(19.5));
    assert_eq!(
        top(&at_rest, root),
        top(&at_rest, tip),
        "a straight beam at rest"
    );
    // The root voxel is fixed; its top edge's far corner is shared with the next voxel.
    let root_moved = f64::from(top(&at_rest, root)) - f64::from(top(&bent, root));
    assert!(
        root_moved.abs() <= 2.0,
        "the fixed end stays: {root_moved} px"
    );
    let drawn_up_px = f64::from(top(&at_rest, tip)) - f64::from(top(&bent, tip));
    let want_px = sim_dz * exaggeration * px_per_voxel;
    assert!(
        drawn_up_px > 0.0 && (drawn_up_px - want_px).abs() < 0.25 * want_px + 2.0,
        "drawn tip rise {drawn_up_px} px, simulated {want_px} px"
    );
}

#[test]
fn side_view_marks_the_fixed_end_left_of_the_beam() {
    let m = bender();
    let options = RenderOptions {
        view: View::Side,
        colouring: Colouring::Material,
        ..RenderOptions::default()
    };
    let image = decode_png(
        &render(&m, &vec![0.0; 1280], &options)
            .unwrap()
            .png()
            .unwrap(),
    );
    let tops = beam_tops(&image);
    let beam_left = tops[0].0;
    let row = tops[0].1 + 10;
    let wall = (0..beam_left)
        .filter(|&x| {
            let [r, g, b] = image.pixel(x, row);
            r == g && g == b && (40..160).contains(&r)
        })
        .count();
    assert!(wall >= 5, "a grey wall left of the beam: {wall} px");
}

#[test]
fn iso_render_colours_contractile_voxels_by_phase_with_a_legend() {
    let m = bender();
    // A phase gradient along x, in periods (the paper profile's unit).
    let offsets: Vec<f64> = (0..m.cell_count())
        .map(|i| m.coords(i)[0] as f64 / 20.0)
        .collect();
    let figure = render(&m, &offsets, &RenderOptions::default()).unwrap();
    let image = decode_png(&figure.png().unwrap());
    assert_eq!((image.width, image.height), (1600, 900));
    // The legend's colour bar holds the cyclic map unshaded.
    for f in [0.0052, 0.2552, 0.5052, 0.7552] {
        let c = palette::cyclic(f);
        assert!(
            image.count(c, 0, image.width) > 20,
            "phase {f} in the legend: {c:?}"
        );
    }
    // The passive shell's top faces (the brightest of the passive colours) are drawn.
    assert!(image.rgb.iter().filter(|p| bluish(**p)).count() > 50_000);
    let svg = parse_svg(&figure.svg().unwrap());
    assert!(
        svg.elements > 500,
        "faces as SVG elements: {}",
        svg.elements
    );
    assert!(svg.texts.iter().any(|t| t.contains("builtin:bender")));
    assert!(
        svg.texts
            .iter()
            .any(|t| t == "contractile voxel: phase offset"),
        "{:?}",
        svg.texts
    );
    assert!(svg.texts.iter().any(|t| t == "fixed end (x = 0)"));
    let cut_open = offsets.iter().enumerate().any(|(i, _)| m.cells[i] == 3);
    assert!(cut_open);
}

#[test]
fn the_animation_has_a_frame_per_step_and_a_rest_frame() {
    let m = bender();
    let settings = SimSettings::paper();
    let steps = World::new(&m, &settings).unwrap().steps();
    let options = AnimateOptions {
        render: RenderOptions {
            width_px: 400,
            height_px: 240,
            font_px: 10.0,
            view: View::Side,
            exaggeration: 20.0,
            ..AnimateOptions::default().render
        },
        ..AnimateOptions::default()
    };
    let gif = animate(&m, &vec![0.0; 1280], &options).unwrap();
    let mut decoder = gif::DecodeOptions::new();
    decoder.set_color_output(gif::ColorOutput::RGBA);
    let mut reader = decoder.read_info(std::io::Cursor::new(&gif)).unwrap();
    assert_eq!((reader.width(), reader.height()), (400, 240));
    let mut frames = 0u64;
    let mut first_and_last = Vec::new();
    while let Some(frame) = reader.read_next_frame().unwrap() {
        assert_eq!(frame.delay, 10);
        frames += 1;
        first_and_last.push(frame.buffer.to_vec());
        if first_and_last.len() > 2 {
            first_and_last.remove(1);
        }
    }
    assert_eq!(frames, steps + 1);
    assert_ne!(first_and_last[0], first_and_last[1], "the beam moves");
}

#[test]
fn bad_input_is_refused() {
    let m = bender();
    let short = render(&m, &[0.0; 10], &RenderOptions::default()).unwrap_err();
    assert!(short.to_string().contains("10 phase offsets"), "{short}");
    let mut nan = vec![0.0; 1280];
    nan[5] = f64::NAN;
    let err = render(&m, &nan, &RenderOptions::default()).unwrap_err();
    assert!(err.to_string().contains("phase offset 5"), "{err}");
    for step in [0, 23] {
        let options = RenderOptions {
            pose: Pose::Step(step),
            ..RenderOptions::default()
        };
        let err = render(&m, &vec![0.0; 1280], &options).unwrap_err();
        assert!(matches!(err, FigureError::Invalid(_)), "step {step}: {err}");
    }
    let options = RenderOptions {
        exaggeration: 0.0,
        ..RenderOptions::default()
    };
    assert!(render(&m, &vec![0.0; 1280], &options).is_err());
    let mut broken = m.clone();
    broken.cells.truncate(100);
    assert!(matches!(
        render(&broken, &vec![0.0; 1280], &RenderOptions::default()),
        Err(FigureError::Sim(_))
    ));
    assert!("front".parse::<View>().is_err());
}

/// Issue 28: the final step's annotation states the fitness every table reports (the run's
/// `tip_dz_m` in voxel lengths, not the drawn tip's displacement from rest), and names the
/// other number it shows; the title names the morphology by the label it was given.
#[test]
fn the_final_annotation_states_the_reported_fitness() {
    let m = bender();
    let offsets = vec![0.185; m.cell_count()];
    let settings = SimSettings::paper();
    let world = World::new(&m, &settings).unwrap();
    let fitness = world.run(&offsets).unwrap().tip_dz_m / m.voxel_size_m;
    let options = RenderOptions {
        view: View::Side,
        pose: Pose::Final,
        settings: settings.clone(),
        label: Some("my_file.json".into()),
        ..RenderOptions::default()
    };
    let svg = render(&m, &offsets, &options).unwrap().svg().unwrap();
    assert!(
        svg.contains(&format!("fitness {fitness:+.5} voxel lengths")),
        "no fitness {fitness:+.5} in the annotation"
    );
    assert!(svg.contains("last voxel \u{394}z from rest"));
    assert!(svg.contains("my_file.json (20\u{d7}8\u{d7}8)"));
    assert!(!svg.contains("builtin:bender (20"));
    // An intermediate step has no fitness: only the named displacement.
    let step = RenderOptions {
        pose: Pose::Step(3),
        ..options
    };
    let svg = render(&m, &offsets, &step).unwrap().svg().unwrap();
    assert!(!svg.contains("fitness"));
    assert!(svg.contains("last voxel \u{394}z from rest"));
}

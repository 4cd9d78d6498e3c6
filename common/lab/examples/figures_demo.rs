//! Writes the example figures of `docs/figures/`: Figures 3 and 4 on synthetic study data (not
//! results: smooth curves and spread samples made up to show the layout), the fitness figure of
//! a synthetic run, and `builtin:bender` drawn at rest, deformed and as an animation.
//!
//! `cargo run --release -p bha-lab --example figures_demo -- docs/figures`

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use bha_lab::experiment::CellId;
use bha_lab::figures::actuator::{self, AnimateOptions, Colouring, Pose, RenderOptions, View};
use bha_lab::figures::{self, CurvePoint, FitnessPoint, RobustnessRow, Style};
use bha_lab::run::designer::AlgorithmKind;
use bha_sim::{builtin::builtin, SimSettings};

fn main() -> ExitCode {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "docs/figures".into()),
    );
    match run(&out) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("figures_demo: {e}");
            ExitCode::FAILURE
        }
    }
}

const ALGORITHMS: [AlgorithmKind; 3] = [
    AlgorithmKind::Ga,
    AlgorithmKind::Neat,
    AlgorithmKind::HyperNeat,
];
const SCENARIOS: [&str; 4] = ["bha1", "bha2", "bha3", "set9"];
/// The paper's Table 2 means, used as the plateaus of the synthetic curves.
const PLATEAU: [[f64; 3]; 4] = [
    [0.0896, 0.0999, 0.0996],
    [0.1188, 0.1485, 0.1480],
    [0.1202, 0.1485, 0.1479],
    [0.0957, 0.1186, 0.1182],
];

/// A deterministic value in [−0.5, 0.5] from integers (a tiny hash, no RNG needed).
fn jitter(a: u64, b: u64, c: u64) -> f64 {
    let mut h = a.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ b.wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    h ^= c.wrapping_mul(0x1656_67B1_9E37_79F9);
    h ^= h >> 29;
    h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    h ^= h >> 32;
    (h % 10_000) as f64 / 10_000.0 - 0.5
}

fn curves() -> Vec<CurvePoint> {
    let mut rows = Vec::new();
    for (s, scenario) in SCENARIOS.iter().enumerate() {
        for (a, algorithm) in ALGORITHMS.iter().enumerate() {
            for g in 0..50u32 {
                let rate = [10.0, 5.0, 6.0][a];
                let mean = PLATEAU[s][a] * (1.0 - 0.6 * (-f64::from(g) / rate).exp());
                let half = 0.002 + 0.006 * (-f64::from(g) / 15.0).exp();
                rows.push(CurvePoint {
                    cell: CellId::new(*algorithm, *scenario),
                    generation: g,
                    n: 20,
                    mean,
                    ci_low: mean - half,
                    ci_high: mean + half,
                });
            }
        }
    }
    rows
}

fn robustness() -> Vec<RobustnessRow> {
    let mut rows = Vec::new();
    for (a, algorithm) in ALGORITHMS.iter().enumerate() {
        for trial in 0..20u32 {
            let values: Vec<f64> = (0..9u64)
                .map(|m| {
                    let spread = if a == 0 { 0.05 } else { 0.012 };
                    PLATEAU[3][a] + spread * jitter(a as u64, u64::from(trial), m)
                })
                .collect();
            let aptitude = values.iter().sum::<f64>() / 9.0;
            for (m, v) in values.iter().enumerate() {
                rows.push(RobustnessRow {
                    trial: CellId::new(*algorithm, "set9").trial(trial),
                    seed: u64::from(trial),
                    morphology: format!("catheter_{}", m + 1),
                    tip_dz_voxels: *v,
                    aptitude,
                });
            }
        }
    }
    rows
}

fn run_points() -> Vec<FitnessPoint> {
    let mut best_so_far: f64 = 0.0;
    (0..50u32)
        .map(|g| {
            let best = 0.1 * (1.0 - (-f64::from(g) / 8.0).exp()) + 0.01 * jitter(1, 2, g.into());
            best_so_far = best_so_far.max(best);
            FitnessPoint {
                generation: g,
                best: Some(best),
                mean: Some(best * 0.45 + 0.004 * jitter(3, 4, g.into())),
                best_so_far: Some(best_so_far),
            }
        })
        .collect()
}

fn run(out: &Path) -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(out)?;
    let style = Style::default();
    figures::figure3(&curves(), &style)?.write(&out.join("figure3-synthetic.png"))?;
    figures::figure4(&robustness(), &style)?.write(&out.join("figure4-synthetic.png"))?;
    figures::fitness(&run_points(), "synthetic run", &style)?
        .write(&out.join("fitness-synthetic.png"))?;

    let bender = builtin("bender")?;
    // A phase gradient along the beam, in periods, to show the colour map.
    let gradient: Vec<f64> = (0..bender.cell_count())
        .map(|i| bender.coords(i)[0] as f64 / 20.0)
        .collect();
    let section = RenderOptions {
        cut_front_layers: 1,
        ..RenderOptions::default()
    };
    actuator::render(&bender, &gradient, &section)?.write(&out.join("bender-iso-phase.png"))?;
    let zero = vec![0.0; bender.cell_count()];
    let deformed = RenderOptions {
        view: View::Side,
        pose: Pose::Final,
        colouring: Colouring::Material,
        cut_front_layers: 1,
        exaggeration: 10.0,
        settings: SimSettings::paper(),
        ..RenderOptions::default()
    };
    actuator::render(&bender, &zero, &deformed)?.write(&out.join("bender-side-final.png"))?;
    let animation = AnimateOptions {
        render: RenderOptions {
            width_px: 560,
            height_px: 315,
            font_px: 10.0,
            view: View::Side,
            colouring: Colouring::Material,
            cut_front_layers: 1,
            exaggeration: 10.0,
            ..AnimateOptions::default().render
        },
        ..AnimateOptions::default()
    };
    figures::write_atomically(
        &out.join("bender-side.gif"),
        &actuator::animate(&bender, &zero, &animation)?,
    )?;
    Ok(())
}

//! Draws the set of nine side by side: the paper's BHA 1–3 and the project's BHA 4–9, each at
//! rest in a section through its middle (the front half cut away, so the designed interior
//! shows behind the passive shell), passive voxels blue and contractile red. Writes one PNG per
//! morphology and a 3 × 3 composite `set-of-nine.png`.
//!
//! `cargo run --release -p bha-lab --example set_of_nine -- docs/figures/set-of-nine \
//!     ../shared/morphologies/catheter_{1,2,3}.json data/morphologies/bha_{4,5,6,7,8,9}.json`

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use bha_lab::figures::actuator::{self, Colouring, Pose, RenderOptions, View};
use bha_lab::figures::write_atomically;
use bha_lab::input::load_morphology;

/// Pixels of one tile.
const TILE: (u32, u32) = (800, 450);
/// Tiles per row of the composite.
const COLUMNS: usize = 3;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((out, files)) = args.split_first() else {
        eprintln!("usage: set_of_nine OUT_DIR MORPHOLOGY...");
        return ExitCode::FAILURE;
    };
    match run(Path::new(out), files) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("set_of_nine: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(out: &Path, files: &[String]) -> anyhow::Result<()> {
    if files.is_empty() {
        anyhow::bail!("no morphology given");
    }
    std::fs::create_dir_all(out)?;
    let options = RenderOptions {
        view: View::Iso,
        pose: Pose::Rest,
        colouring: Colouring::Material,
        cut_front_layers: 4,
        width_px: TILE.0,
        height_px: TILE.1,
        font_px: 14.0,
        ..RenderOptions::default()
    };
    let mut tiles = Vec::new();
    for file in files {
        let m = load_morphology(file)?.morphology;
        let figure = actuator::render(&m, &vec![0.0; m.cell_count()], &options)
            .map_err(|e| anyhow::anyhow!("{file}: {e}"))?;
        let stem = PathBuf::from(file)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| m.name.clone());
        figure
            .write(&out.join(format!("{stem}.png")))
            .map_err(|e| anyhow::anyhow!("{stem}.png: {e}"))?;
        tiles.push(figure.rgb().map_err(|e| anyhow::anyhow!("{file}: {e}"))?);
    }
    let rows = tiles.len().div_ceil(COLUMNS);
    let (w, h) = (TILE.0 as usize, TILE.1 as usize);
    let width = w * COLUMNS.min(tiles.len());
    let mut composite = vec![255u8; 3 * width * h * rows];
    for (i, tile) in tiles.iter().enumerate() {
        let (r, c) = (i / COLUMNS, i % COLUMNS);
        for y in 0..h {
            let src = &tile[3 * w * y..3 * w * (y + 1)];
            let at = 3 * ((r * h + y) * width + c * w);
            composite[at..at + 3 * w].copy_from_slice(src);
        }
    }
    let mut png_bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut png_bytes, width as u32, (h * rows) as u32);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(&composite)?;
    }
    write_atomically(&out.join("set-of-nine.png"), &png_bytes)
        .map_err(|e| anyhow::anyhow!("set-of-nine.png: {e}"))?;
    Ok(())
}

//! `bha-server render`: a morphology drawn with `bha_lab::figures::actuator` — its voxels and
//! phase field, at rest or deformed at a step of its simulation (PNG or SVG), or the whole
//! simulation as an animated GIF.
//!
//! Arguments are first resolved into a [`RenderJob`] (morphology, phase field, settings, pose,
//! output), so every input error — an unknown morphology or view, a wrong number of offsets, a
//! step outside the run, an output that cannot be written — is reported before anything is
//! simulated or written; the output is written atomically.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{anyhow, bail, Context};
use bha_lab::figures::actuator::{
    self, AnimateOptions, Colouring, Pose, RenderOptions, View, MAX_FRAMES,
};
use bha_lab::figures::write_atomically;
use bha_lab::input::{load_morphology, spec_label};
use bha_lab::run::config::RunFlags;
use bha_lab::run::dir::RunDir;
use bha_lab::run::pictures::best_offsets;
use bha_lab::run::session::Session;
use bha_sim::{Morphology, SimSettings, World};

use super::simulate::{check_output_dir, phases_of, settings_of};
use crate::cli::{ColourArg, RenderArgs};

/// What to write.
enum Output {
    /// One picture, `.png` or `.svg`.
    Picture(PathBuf),
    /// The animated GIF, a frame every `every` steps.
    Animation { path: PathBuf, every: u64 },
}

/// A validated render request.
struct RenderJob {
    /// What is drawn, for the report line.
    label: String,
    morphology: Morphology,
    offsets: Vec<f64>,
    options: RenderOptions,
    output: Output,
}

pub fn run(args: RenderArgs) -> anyhow::Result<ExitCode> {
    let job = RenderJob::resolve(args)?;
    match &job.output {
        Output::Picture(path) => {
            let figure = actuator::render(&job.morphology, &job.offsets, &job.options)
                .with_context(|| job.label.clone())?;
            figure
                .write(path)
                .with_context(|| format!("--out {}", path.display()))?;
            let (w, h) = figure.size();
            println!("wrote {} ({w} × {h} px): {}", path.display(), job.label);
        }
        Output::Animation { path, every } => {
            let options = AnimateOptions {
                render: job.options.clone(),
                every_steps: *every,
                ..AnimateOptions::default()
            };
            let gif = actuator::animate(&job.morphology, &job.offsets, &options)
                .with_context(|| job.label.clone())?;
            write_atomically(path, &gif)
                .with_context(|| format!("--animate {}", path.display()))?;
            println!(
                "wrote {} ({} × {} px, a frame every {every} step(s)): {}",
                path.display(),
                options.render.width_px,
                options.render.height_px,
                job.label
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

impl RenderJob {
    fn resolve(args: RenderArgs) -> anyhow::Result<Self> {
        let view: View = args
            .view
            .parse()
            .map_err(|e: String| anyhow!("--view {}: {e}", args.view))?;
        let output = match (&args.animate, &args.out) {
            (Some(path), _) => {
                check_writable("--animate", path, &["gif"])?;
                if args.every == 0 {
                    bail!("--every 0: a frame needs at least one step");
                }
                Output::Animation {
                    path: path.clone(),
                    every: args.every,
                }
            }
            (None, Some(path)) => {
                check_writable("--out", path, &["png", "svg"])?;
                Output::Picture(path.clone())
            }
            (None, None) => {
                bail!("nothing to write: give --out FILE.png|svg or --animate FILE.gif")
            }
        };
        if !(args.exaggerate.is_finite() && args.exaggerate > 0.0) {
            bail!(
                "--exaggerate {}: the factor must be a positive number",
                args.exaggerate
            );
        }

        let run = match &args.run {
            Some(dir) => Some(
                Session::open(RunDir::open(dir)?, &RunFlags::default())
                    .with_context(|| format!("--run {}", dir.display()))?,
            ),
            None => None,
        };
        let (spec, morphology, vxa_phases, vxa_settings) = match (&args.morphology, &run) {
            (Some(spec), _) => {
                let loaded = load_morphology(spec)?;
                (
                    spec.clone(),
                    loaded.morphology,
                    loaded.phase_offsets,
                    loaded.vxa_settings,
                )
            }
            (None, Some(session)) => match session.morphologies.as_slice() {
                [only] => (
                    session.config.morphologies[0].spec.clone(),
                    only.clone(),
                    None,
                    None,
                ),
                several => bail!(
                    "--run {}: the run has {} morphologies ({}); choose one with --morphology",
                    session.dir.root().display(),
                    several.len(),
                    several
                        .iter()
                        .map(|m| m.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            },
            (None, None) => bail!("--morphology is required without --run"),
        };

        let (offsets, settings, source) = match &run {
            Some(session) => {
                let dir = session.dir.root().display();
                let Some((genome, fitness)) = session.checkpoint.designer.best() else {
                    bail!("--run {dir}: every evaluation of the run failed; it has no best controller");
                };
                let stored = session.config.run.profile;
                if let Some(given) = args.profile {
                    if given != stored {
                        bail!(
                            "--profile {}: the run {dir} used the {} profile; its controller is \
                             drawn with the run's settings (drop --profile)",
                            given.name(),
                            stored.name()
                        );
                    }
                }
                let offsets = best_offsets(session, &genome, &morphology)
                    .with_context(|| format!("--run {dir}"))?;
                (
                    offsets,
                    session.config.simulation.clone(),
                    format!("the best controller of {dir} (fitness {fitness:.6} voxel lengths)"),
                )
            }
            None => {
                let (offsets, source) = phases_of(
                    &spec,
                    &morphology,
                    vxa_phases,
                    args.offsets.as_deref(),
                    args.phase,
                )?;
                let settings = settings_of(
                    &spec,
                    args.profile.unwrap_or(bha_sim::Profile::Paper),
                    None,
                    vxa_settings.as_ref(),
                )?;
                (offsets, settings, format!("phases from {source}"))
            }
        };
        let steps = World::new(&morphology, &settings)
            .with_context(|| spec.clone())?
            .steps();
        let pose = match &args.step {
            None => Pose::Rest,
            Some(step) => parse_step(step, steps)?,
        };
        if let Output::Animation { every, .. } = &output {
            let frames = steps.div_ceil(*every) as usize + 1;
            if frames > MAX_FRAMES {
                bail!(
                    "--animate: {steps} steps make {frames} frames, more than {MAX_FRAMES}; \
                     raise --every to at least {}",
                    steps.div_ceil(MAX_FRAMES as u64 - 1)
                );
            }
        }
        let mut options = render_options(&args, view, pose, settings, &output);
        options.label = Some(spec_label(&spec));
        let label = if spec == morphology.name {
            format!("{spec}, {source}")
        } else {
            format!("{} ({spec}), {source}", morphology.name)
        };
        Ok(RenderJob {
            label,
            morphology,
            offsets,
            options,
            output,
        })
    }
}

/// The library's options from the flags: the defaults of a picture or of an animation, with
/// the text scaled to a given width.
fn render_options(
    args: &RenderArgs,
    view: View,
    pose: Pose,
    settings: SimSettings,
    output: &Output,
) -> RenderOptions {
    let base = match output {
        Output::Picture(_) => RenderOptions::default(),
        Output::Animation { .. } => AnimateOptions::default().render,
    };
    let width_px = args.width.unwrap_or(base.width_px);
    let height_px = args.height.unwrap_or(base.height_px);
    let scale = (f64::from(width_px) / f64::from(base.width_px))
        .min(f64::from(height_px) / f64::from(base.height_px));
    RenderOptions {
        view,
        pose,
        colouring: match args.colour {
            ColourArg::Phase => Colouring::Phase,
            ColourArg::Material => Colouring::Material,
        },
        show_rest: true,
        cut_front_layers: args.cut,
        exaggeration: args.exaggerate,
        settings,
        width_px,
        height_px,
        font_px: (base.font_px * scale).max(8.0),
        label: None,
    }
}

/// `--step N` (1-based, at most the simulation's `steps`) or `--step final`.
fn parse_step(text: &str, steps: u64) -> anyhow::Result<Pose> {
    if text == "final" {
        return Ok(Pose::Final);
    }
    let n: u64 = text
        .parse()
        .map_err(|_| anyhow!("--step {text}: expected a step number or `final`"))?;
    if n == 0 || n > steps {
        bail!("--step {n}: the simulation has steps 1..={steps} (or give `final`)");
    }
    Ok(Pose::Step(n))
}

/// Fails (before anything is drawn) unless `path` ends in one of `extensions` and a file can
/// be created in its directory: the directory exists, is writable, and `path` is not a
/// directory. The probe file is removed at once.
fn check_writable(flag: &str, path: &Path, extensions: &[&str]) -> anyhow::Result<()> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !ext.is_some_and(|e| extensions.contains(&e.as_str())) {
        let wanted: Vec<String> = extensions.iter().map(|e| format!(".{e}")).collect();
        bail!(
            "{flag} {}: the file must end in {}",
            path.display(),
            wanted.join(" or ")
        );
    }
    if path.is_dir() {
        bail!("{flag} {}: is a directory", path.display());
    }
    check_output_dir(flag, path)?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let probe = dir.join(format!(".bha-render-probe-{}", std::process::id()));
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .map_err(|e| {
            anyhow!(
                "{flag} {}: cannot write in {}: {e}",
                path.display(),
                dir.display()
            )
        })?;
    std::fs::remove_file(&probe)
        .with_context(|| format!("{flag}: remove the probe file {}", probe.display()))?;
    Ok(())
}

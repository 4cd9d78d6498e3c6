//! `bha-server simulate`: one morphology, one phase-offset field, one simulation.
//!
//! Arguments are first resolved into a [`SimulateJob`] (morphology, phases, settings, outputs),
//! so every input error is reported before anything runs or any file is written; outputs are
//! written atomically after the simulation succeeded.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context};
use bha_sim::formats::vxa::{export_vxa, VxaSettings};
use bha_sim::{Environment, Morphology, PhaseUnit, Profile, SimOutcome, SimSettings, World};
use serde_json::json;

use crate::cli::{Format, SimulateArgs};
use bha_lab::files::write_atomic;
use bha_lab::input::{load_morphology, load_offsets};

/// Where the phase offsets of a run came from (reported with the result).
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum PhaseSource {
    File(PathBuf),
    Uniform(f64),
    Vxa,
}

impl std::fmt::Display for PhaseSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PhaseSource::File(path) => write!(f, "file {}", path.display()),
            PhaseSource::Uniform(value) => write!(f, "uniform {value}"),
            PhaseSource::Vxa => f.write_str("the .vxa's PhaseOffset"),
        }
    }
}

/// A validated simulate request.
struct SimulateJob {
    spec: String,
    morphology: Morphology,
    phases: Vec<f64>,
    phase_source: PhaseSource,
    settings: SimSettings,
    trace: Option<PathBuf>,
    export_vxa: Option<PathBuf>,
    format: Format,
}

impl SimulateJob {
    fn resolve(args: SimulateArgs) -> anyhow::Result<Self> {
        let loaded = load_morphology(&args.morphology)?;
        let (phases, phase_source) = phases_of(
            &args.morphology,
            &loaded.morphology,
            loaded.phase_offsets,
            args.offsets.as_deref(),
            args.phase,
        )?;
        let settings = settings_of(
            &args.morphology,
            args.profile,
            args.environment,
            loaded.vxa_settings.as_ref(),
        )?;
        for (flag, path) in [("--trace", &args.trace), ("--export-vxa", &args.export_vxa)] {
            if let Some(path) = path {
                check_output_dir(flag, path)?;
            }
        }
        Ok(SimulateJob {
            spec: args.morphology,
            morphology: loaded.morphology,
            phases,
            phase_source,
            settings,
            trace: args.trace,
            export_vxa: args.export_vxa,
            format: args.format,
        })
    }
}

/// The phase offsets of `--offsets FILE`, else `--phase VALUE`, else the .vxa's own
/// (`vxa_phases`) for the morphology `spec`; none of the three is an error.
pub(crate) fn phases_of(
    spec: &str,
    morphology: &Morphology,
    vxa_phases: Option<Vec<f64>>,
    offsets: Option<&Path>,
    phase: Option<f64>,
) -> anyhow::Result<(Vec<f64>, PhaseSource)> {
    Ok(match (offsets, phase, vxa_phases) {
        (Some(path), _, _) => (
            load_offsets(path, morphology)?,
            PhaseSource::File(path.to_path_buf()),
        ),
        (None, Some(value), _) => {
            if !value.is_finite() {
                bail!("--phase {value}: the phase offset must be a finite number");
            }
            (
                vec![value; morphology.cell_count()],
                PhaseSource::Uniform(value),
            )
        }
        (None, None, Some(phases)) => (phases, PhaseSource::Vxa),
        (None, None, None) => bail!(
            "no phase offsets: {spec} carries none (only a .vxa with a PhaseOffset section does); \
             give --offsets FILE or --phase VALUE"
        ),
    })
}

/// The settings of `profile`'s preset with a .vxa's own settings (`vxa`) applied and
/// `--environment`'s (none if not given), validated.
pub(crate) fn settings_of(
    spec: &str,
    profile: Profile,
    environment: Option<Environment>,
    vxa: Option<&VxaSettings>,
) -> anyhow::Result<SimSettings> {
    if let Some(environment) = &environment {
        environment
            .validate(profile)
            .with_context(|| format!("--environment {environment}"))?;
    }
    let preset = SimSettings::for_profile(profile);
    let mut settings = match vxa {
        Some(file_settings) => file_settings.apply_to(&preset),
        None => preset,
    };
    settings.environment = environment.unwrap_or_default();
    settings
        .validate()
        .with_context(|| format!("simulation settings of {spec}"))?;
    Ok(settings)
}

/// Fails early (before simulating) when an output file's directory does not exist.
pub(crate) fn check_output_dir(flag: &str, path: &std::path::Path) -> anyhow::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        if !dir.is_dir() {
            bail!(
                "{flag} {}: the directory {} does not exist",
                path.display(),
                dir.display()
            );
        }
    }
    Ok(())
}

/// The tip trace as CSV: one row per trace entry.
fn trace_csv(outcome: &SimOutcome) -> String {
    let mut csv = String::from("step,t_s,x_m,y_m,z_m\n");
    for entry in &outcome.trace {
        let [x, y, z] = entry.position_m;
        writeln!(csv, "{},{:?},{x:?},{y:?},{z:?}", entry.step, entry.t_s)
            .expect("writing to a String");
    }
    csv
}

pub fn run(args: SimulateArgs) -> anyhow::Result<ExitCode> {
    let job = SimulateJob::resolve(args)?;
    let started = Instant::now();
    let world = World::new(&job.morphology, &job.settings).with_context(|| job.spec.clone())?;
    let outcome = world
        .run(&job.phases)
        .with_context(|| format!("{} with phases from {}", job.spec, job.phase_source))?;
    let seconds = started.elapsed().as_secs_f64();

    if let Some(path) = &job.trace {
        write_atomic(path, trace_csv(&outcome).as_bytes())?;
    }
    if let Some(path) = &job.export_vxa {
        if job.settings.phase_unit == PhaseUnit::Radians {
            eprintln!(
                "note: {}: this run read phase offsets in radians; VoxCAD reads PhaseOffset in periods",
                path.display()
            );
        }
        let text = export_vxa(
            &job.morphology,
            Some(&job.phases),
            &VxaSettings::from_sim(&job.settings),
        )
        .with_context(|| format!("--export-vxa {}", path.display()))?;
        write_atomic(path, text.as_bytes())?;
    }
    if outcome.diverged {
        eprintln!("warning: the simulation diverged (a bond strain exceeded {}); its displacement is not a fitness", job.settings.max_strain);
    }
    match job.format {
        Format::Json => {
            let report = json!({
                "morphology": job.morphology.name,
                "spec": job.spec,
                "phase_source": job.phase_source.to_string(),
                "profile": outcome.profile.name(),
                "environment": job.settings.environment.to_string(),
                "tip_dz_m": outcome.tip_dz_m,
                "tip_dz_voxels": outcome.tip_dz_voxels,
                "tip_start": outcome.tip_start,
                "tip_final": outcome.tip_final,
                "free_end_face_mean_dz_m": outcome.free_end_face_mean_dz_m,
                "steps": outcome.steps,
                "dt_s": outcome.dt_s,
                "t_end_s": outcome.t_end_s,
                "voxels": outcome.voxels,
                "bonds": outcome.bonds,
                "diverged": outcome.diverged,
                "trace_entries": outcome.trace.len(),
                "seconds": seconds,
            });
            println!("{report}");
        }
        Format::Text => {
            let [x, y, z] = outcome.tip_final;
            if job.morphology.name == job.spec {
                println!("morphology   {}", job.spec);
            } else {
                println!("morphology   {} ({})", job.morphology.name, job.spec);
            }
            println!("phases       {}", job.phase_source);
            println!("profile      {}", outcome.profile);
            if !job.settings.environment.is_none() {
                println!("environment  {}", job.settings.environment);
            }
            println!(
                "tip dz       {:.9} m = {:.6} voxel lengths",
                outcome.tip_dz_m, outcome.tip_dz_voxels
            );
            println!("tip final    ({x:.6}, {y:.6}, {z:.6}) m");
            println!(
                "steps        {} × dt {:.6e} s = {:.6} s",
                outcome.steps, outcome.dt_s, outcome.t_end_s
            );
            println!("voxels       {} ({} bonds)", outcome.voxels, outcome.bonds);
            println!("diverged     {}", outcome.diverged);
            println!("time         {:.3} ms", seconds * 1e3);
        }
    }
    Ok(ExitCode::SUCCESS)
}

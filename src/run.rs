//! Running a case: the time loop with frames, diagnostics and a progress bar.

use crate::Vector;
use crate::case::{self, Case, CaseError, CaseFile};
use crate::checkpoint::{self, CheckpointError, RunState};
use crate::neighbors::Domain;
use crate::output::{Cell, CsvWriter, FrameSeries};
use crate::solver::{SimError, Simulation, StepInfo};
use crate::surface_mesh::SurfaceMesh;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// How to run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Where frames and diagnostics go (created if missing).
    pub out_dir: PathBuf,
    /// No progress bar.
    pub quiet: bool,
    /// Write `.vtu` frames (the case's `output.vtk` must also allow it).
    pub frames: bool,
    /// Write checkpoints on the case's `output.checkpoint_every` schedule, and one when `stop`
    /// is raised.
    pub checkpoints: bool,
    /// Continue from the checkpoint in `out_dir` rather than from the start.
    pub resume: bool,
    /// Raised (by a Ctrl-C handler, say) to end the run after the step under way, with a
    /// checkpoint when `checkpoints` is set.
    pub stop: Option<Arc<AtomicBool>>,
}

/// What a finished run did.
#[derive(Clone, Debug)]
pub struct RunSummary {
    /// Steps taken.
    pub steps: usize,
    /// Evaluations of the surface force (fewer than the steps with `time.force_interval`).
    pub force_evaluations: usize,
    /// Simulated time reached.
    pub time: f64,
    /// Wall-clock seconds.
    pub wall_seconds: f64,
    /// Frames written.
    pub frames: usize,
    /// The diagnostics file.
    pub diagnostics: PathBuf,
    /// The `.pvd` series, if frames were written.
    pub series: Option<PathBuf>,
    /// The `.pvd` series of the reconstructed interface, if it was written
    /// ([`crate::surface_mesh`]).
    pub surfaces: Option<PathBuf>,
    /// Kinetic energy at the end.
    pub kinetic_energy: f64,
    /// Mean pressure near the centroid at the end.
    pub center_pressure: f64,
}

/// A run that could not finish.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{0}")]
    Io(#[from] std::io::Error),
    #[error("{error}; {frames} frames kept in {dir}")]
    Sim {
        error: SimError,
        frames: usize,
        dir: String,
    },
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// `stop` was raised: the run ended after step `step`.
    #[error("stopped at step {step}, t = {time:e} s{}", if *.checkpoint { "; checkpoint written" } else { "" })]
    Stopped {
        step: usize,
        time: f64,
        checkpoint: bool,
    },
}

/// A case that could not be run: a bad case, or a run that could not finish.
#[derive(Debug, thiserror::Error)]
pub enum CaseRunError {
    #[error("{0}")]
    Case(#[from] CaseError),
    #[error("{0}")]
    Run(#[from] RunError),
}

/// Runs a case given as TOML text (the case-file format of `docs/case-files.md`) to its end
/// time, in the dimension the text names. `name` names the frames unless the text does.
///
/// A drop of 700 particles for a few steps, without frames:
///
/// ```
/// use meniscus::{RunOptions, run_case_text};
///
/// let case = r#"
/// dimension = 2
/// [fluid]
/// density = 1000.0
/// viscosity = 0.1
/// surface_tension = 0.05
/// [particles]
/// spacing = 1e-4
/// shape = { kind = "circle", center = [0.0, 0.0], radius = 1.5e-3 }
/// [surface_tension]
/// model = "rbf"
/// [time]
/// end = 2e-5
/// "#;
/// let out = std::env::temp_dir().join("meniscus_doc_run");
/// let opts = RunOptions { out_dir: out, quiet: true, ..Default::default() };
/// let summary = run_case_text(case, "drop", &opts)?;
/// assert!(summary.steps > 0 && (summary.time - 2e-5).abs() < 1e-12);
/// assert!(summary.diagnostics.exists());
/// // a bad case is one line naming the field
/// let bad = case.replace("density = 1000.0", "density = -1.0");
/// let e = run_case_text(&bad, "drop", &opts).unwrap_err();
/// assert_eq!(e.to_string(), "fluid.density = -1: must be a finite number > 0");
/// # Ok::<(), meniscus::run::CaseRunError>(())
/// ```
pub fn run_case_text(
    text: &str,
    name: &str,
    opts: &RunOptions,
) -> Result<RunSummary, CaseRunError> {
    run_case_file(&case::parse(text)?, name, opts)
}

/// Validates a parsed case file in its own dimension and runs it; unless `opts.quiet`, says on
/// standard error what it runs.
pub fn run_case_file(
    file: &CaseFile,
    name: &str,
    opts: &RunOptions,
) -> Result<RunSummary, CaseRunError> {
    fn go<const D: usize>(
        file: &CaseFile,
        name: &str,
        opts: &RunOptions,
    ) -> Result<RunSummary, CaseRunError> {
        let c = file.validate::<D>(name)?;
        let mut sim = c.build();
        if !opts.quiet {
            eprintln!(
                "{}: {} particles, {D}D, to t = {:e} s",
                c.name,
                sim.particles.len(),
                c.end_time
            );
        }
        Ok(run_simulation(&mut sim, &c, opts, &mut |_, _| {})?)
    }
    match file.dimension {
        2 => go::<2>(file, name, opts),
        3 => go::<3>(file, name, opts),
        d => Err(CaseError(format!("dimension = {d}: must be 2 or 3")).into()),
    }
}

/// The columns of `diagnostics.csv`.
pub const DIAGNOSTICS: [&str; 12] = [
    "step",
    "time",
    "dt",
    "kinetic_energy",
    "max_speed",
    "center_pressure",
    "ppe_iterations",
    "ppe_residual",
    "free_surface_particles",
    "max_surface_accel",
    "viscous_iterations",
    "in_walls",
];

/// One row of `diagnostics.csv` (the columns of [`DIAGNOSTICS`]) after a step that returned
/// `info`; `r_center` is the radius of the centre-pressure average (half of
/// [`equivalent_radius`] in a run).
pub fn diagnostics_row<const D: usize>(
    sim: &Simulation<D>,
    info: &StepInfo,
    r_center: f64,
) -> [Cell; DIAGNOSTICS.len()] {
    let p = &sim.particles;
    let max_st = p.surface_accel.iter().map(|a| a.norm()).fold(0.0, f64::max);
    [
        sim.step_count.into(),
        sim.time.into(),
        info.dt.into(),
        p.kinetic_energy().into(),
        p.max_speed().into(),
        sim.center_pressure(r_center).into(),
        info.poisson.iterations.into(),
        info.poisson.relative_residual.into(),
        info.n_free_surface.into(),
        max_st.into(),
        info.viscous.iterations.into(),
        info.in_walls.into(),
    ]
}

/// The reconstructed interface of the simulation's particles; beside walls, with the fluid's
/// images in the walls as the surface-tension model sees it, cut back to the fluid's side.
fn interface_mesh<const D: usize>(
    sim: &Simulation<D>,
    params: &crate::interface::ReconstructionParams,
) -> Result<Option<SurfaceMesh>, String> {
    let Some(walls) = &sim.walls else {
        let Domain::Periodic { min, max } = &sim.domain else {
            return SurfaceMesh::of_particles(&sim.particles.pos, params);
        };
        let margin =
            crate::periodic_images::MARGIN_SUPPORTS * crate::kernel::Kernel::support(&sim.kernel);
        let images =
            crate::periodic_images::periodic_images(&sim.particles.pos, &sim.domain, margin);
        if images.is_empty() {
            return SurfaceMesh::of_particles(&sim.particles.pos, params);
        }
        // Across the faces of a periodic box the interface is reconstructed with the images and
        // cut back to the box, with half a spacing to spare so that no gap opens at a face.
        let mut all = sim.particles.pos.clone();
        all.extend(images);
        let slack = 0.5 * params.spacing;
        let mesh = SurfaceMesh::of_particles(&all, params)?;
        return Ok(mesh.map(|m| {
            m.clipped(|p| (0..D).all(|a| p[a] >= min[a] - slack && p[a] <= max[a] + slack))
        }));
    };
    let mut all = sim.particles.pos.clone();
    all.extend(crate::walls::wetting::wetting_images(
        walls,
        &sim.particles.pos,
        &sim.kernel,
        sim.particles.volume(),
        crate::kernel::Kernel::support(&sim.kernel),
    ));
    let mesh = SurfaceMesh::of_particles(&all, params)?;
    Ok(mesh.map(|m| {
        m.clipped(|p| {
            let mut x = Vector::<D>::zeros();
            for (k, c) in x.iter_mut().enumerate() {
                *c = p[k];
            }
            walls.signed_distance(&x) >= 0.0
        })
    }))
}

/// Radius of the disc (ball) with the particles' total volume.
pub fn equivalent_radius<const D: usize>(sim: &Simulation<D>) -> f64 {
    let v = sim.particles.len() as f64 * sim.particles.volume();
    match D {
        2 => (v / std::f64::consts::PI).sqrt(),
        3 => (3.0 * v / (4.0 * std::f64::consts::PI)).cbrt(),
        _ => v,
    }
}

/// Runs `case` to its end time. `observe` sees the simulation after every step (and once at
/// `t = 0` with a default [`StepInfo`]); it is how the validation studies sample a run.
pub fn run<const D: usize>(
    case: &Case<D>,
    opts: &RunOptions,
    mut observe: impl FnMut(&Simulation<D>, &StepInfo),
) -> Result<RunSummary, RunError> {
    let mut sim = case.build();
    run_simulation(&mut sim, case, opts, &mut observe)
}

/// Runs an already built simulation to the case's end time.
pub fn run_simulation<const D: usize>(
    sim: &mut Simulation<D>,
    case: &Case<D>,
    opts: &RunOptions,
    observe: &mut impl FnMut(&Simulation<D>, &StepInfo),
) -> Result<RunSummary, RunError> {
    std::fs::create_dir_all(&opts.out_dir)?;
    let start = Instant::now();
    let diagnostics = opts.out_dir.join("diagnostics.csv");
    let checkpoint_path = opts.out_dir.join(checkpoint::FILE);
    let write_frames = opts.frames && case.vtk;
    let r_center = 0.5 * equivalent_radius(sim);
    // The interface beside each frame: runs with surface tension (in a periodic box through
    // the particles' images, as the force sees it).
    let write_surfaces = write_frames && case.surface && case.model != case::ModelSpec::None;
    let surface_name = format!("{}_surface", case.name);
    let frame = |sim: &mut Simulation<D>,
                 series: &mut FrameSeries,
                 surfaces: &mut FrameSeries|
     -> std::io::Result<()> {
        sim.update_density();
        let index = series.len();
        series.write(sim.time, &sim.particles, &case.fields, sim.walls.as_ref())?;
        if write_surfaces {
            // A frame whose particles cannot be fitted (too few left, say) has no surface;
            // the particle frame is what the run must keep.
            if let Ok(Some(mesh)) = interface_mesh(sim, &case.reconstruction) {
                surfaces.write_with(index, sim.time, |path| mesh.write_vtp(path))?;
            }
        }
        Ok(())
    };
    // The frame schedule runs whether or not frames are written: checkpoints follow it.
    let (mut csv, mut series, mut surfaces, mut next_frame, mut frame_count) = if opts.resume {
        let saved = checkpoint::read(&checkpoint_path, case)?;
        let run = saved.run.clone();
        saved.restore(sim);
        if !opts.quiet {
            eprintln!(
                "resuming from the checkpoint at step {}, t = {:e} s",
                sim.step_count, sim.time
            );
        }
        // The surfaces are numbered after the particle frames they belong to.
        let surface_frames: Vec<(f64, String)> = run
            .frames
            .iter()
            .enumerate()
            .map(|(k, (t, _))| (*t, format!("{surface_name}_{k:05}.vtp")))
            .filter(|(_, f)| opts.out_dir.join(f).exists())
            .collect();
        let next = run.frames.len();
        (
            CsvWriter::resume(&diagnostics, run.diagnostics_bytes)?,
            FrameSeries::resume(&opts.out_dir, &case.name, run.frames)?,
            FrameSeries::resume_files(&opts.out_dir, &surface_name, "vtp", surface_frames, next)?,
            run.next_frame,
            run.frame_count,
        )
    } else {
        let mut series = FrameSeries::new(&opts.out_dir, &case.name);
        let mut surfaces = FrameSeries::of_files(&opts.out_dir, &surface_name, "vtp");
        if write_frames {
            frame(sim, &mut series, &mut surfaces)?;
        }
        (
            CsvWriter::create(&diagnostics, &DIAGNOSTICS)?,
            series,
            surfaces,
            case.output_every,
            1,
        )
    };
    let bar = progress_bar(opts.quiet);
    // A checkpoint drops the step's workspace (see `checkpoint`), so that a run resumed from
    // it takes the same steps as this one.
    let save = |sim: &mut Simulation<D>,
                csv: &mut CsvWriter,
                series: &FrameSeries,
                next_frame: f64,
                frame_count: usize|
     -> Result<(), RunError> {
        let run = RunState {
            next_frame,
            frame_count,
            frames: series.frames().to_vec(),
            diagnostics_bytes: csv.sync()?,
        };
        checkpoint::write(&checkpoint_path, sim, case, &run)?;
        sim.workspace = Default::default();
        Ok(())
    };
    let mut saved_at = opts.resume.then_some(sim.step_count);
    observe(sim, &StepInfo::default());
    let t_end = case.end_time;
    let eps = 1e-9 * t_end;
    while sim.time < t_end - eps {
        let result = sim.step();
        let info = match result {
            Ok(info) => info,
            Err(error) => {
                csv.flush()?;
                bar.abandon();
                return Err(RunError::Sim {
                    error,
                    frames: series.len(),
                    dir: opts.out_dir.display().to_string(),
                });
            }
        };
        csv.row(&diagnostics_row(sim, &info, r_center))?;
        observe(sim, &info);
        if sim.time >= next_frame - eps {
            if write_frames {
                frame(sim, &mut series, &mut surfaces)?;
            }
            next_frame += case.output_every;
            frame_count += 1;
            let every = case.checkpoint_every;
            if opts.checkpoints && every > 0 && (frame_count - 1).is_multiple_of(every) {
                save(sim, &mut csv, &series, next_frame, frame_count)?;
                saved_at = Some(sim.step_count);
            }
        }
        bar.set_position((1000.0 * sim.time / t_end).min(1000.0) as u64);
        bar.set_message(format!(
            "t = {:.3e} / {:.3e} s, step {}, dt {:.2e}",
            sim.time, t_end, sim.step_count, info.dt
        ));
        if opts.stop.as_ref().is_some_and(|s| s.load(Ordering::SeqCst)) {
            if opts.checkpoints {
                save(sim, &mut csv, &series, next_frame, frame_count)?;
            }
            csv.flush()?;
            bar.abandon();
            return Err(RunError::Stopped {
                step: sim.step_count,
                time: sim.time,
                checkpoint: opts.checkpoints,
            });
        }
    }
    // A last checkpoint, from which the run can be continued to a later end.
    if opts.checkpoints && case.checkpoint_every > 0 && saved_at != Some(sim.step_count) {
        save(sim, &mut csv, &series, next_frame, frame_count)?;
    }
    csv.flush()?;
    bar.finish_and_clear();
    Ok(RunSummary {
        steps: sim.step_count,
        force_evaluations: sim.force_evaluations,
        time: sim.time,
        wall_seconds: start.elapsed().as_secs_f64(),
        frames: series.len(),
        diagnostics,
        series: write_frames.then(|| series.pvd_path()),
        surfaces: (!surfaces.is_empty()).then(|| surfaces.pvd_path()),
        kinetic_energy: sim.particles.kinetic_energy(),
        center_pressure: sim.center_pressure(r_center),
    })
}

fn progress_bar(quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(1000);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {percent:>3}%  {msg}  [{elapsed_precise} < {eta}]")
            .expect("static template")
            .progress_chars("=> "),
    );
    bar
}

/// Default output folder for a case file: `out/<file stem>`.
pub fn default_out_dir(case_path: &Path) -> PathBuf {
    let stem = case_path
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "case".into());
    PathBuf::from("out").join(stem)
}

//! The `meniscus` command line.

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use meniscus::Vector;
use meniscus::case;
use meniscus::interface::{
    EvalAt, ReconstructOptions, ReconstructionParams, SolverChoice, reconstruct,
};
use meniscus::run::{CaseRunError, RunError, RunOptions, default_out_dir, run_case_file};
use meniscus::surface_mesh::SurfaceMesh;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// mimalloc keeps freed pages for reuse: with the system allocator the step's large buffers are
/// handed back to the kernel and faulted in again every step, about a tenth of a step at 40k
/// particles (`cargo bench --bench step`: 99 ms against 82 ms with the allocator's trim tuned).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Parser)]
#[command(
    name = "meniscus",
    version,
    about = "SPH with surface tension from an RBF-reconstructed interface"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case file.
    Run {
        /// The case file (TOML).
        case: PathBuf,
        /// Output folder (default: out/<case name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Continue the run whose output folder is DIR from its last checkpoint (the case may
        /// differ only in time.end, time.max_dt and [output]).
        #[arg(long, value_name = "DIR", conflicts_with = "out")]
        resume: Option<PathBuf>,
        /// No progress bar or summary.
        #[arg(long)]
        quiet: bool,
    },
    /// Reproduce the paper's test cases: figures, report.md and summary.csv.
    Validate {
        /// Which study.
        #[arg(value_enum)]
        study: StudyArg,
        /// Output folder.
        #[arg(long, default_value = "out/validate")]
        out: PathBuf,
        /// Reduced resolution (minutes instead of tens of minutes).
        #[arg(long)]
        quick: bool,
    },
    /// Reconstruct the interface of a particle set and report normals and curvature.
    Reconstruct {
        /// Particles: a CSV with a header naming columns x,y (2D) or x,y,z (3D), a VTK XML
        /// file (.vtu, .vtp: TrixiParticles.jl, meniscus frames, ParaView), a legacy VTK file
        /// (.vtk: DualSPHysics, SPlisHSPlasH) or a PySPH .npz. The format is told from the
        /// contents, else from the extension; VTK and npz points whose z is all 0 are 2D.
        #[arg(long)]
        particles: PathBuf,
        /// Keep only the particles whose point-data field FIELD (a CSV column) equals the
        /// number VALUE, e.g. wall=0 or Type=3; repeat to combine. In a PySPH file,
        /// array=NAME picks the particle array (default: the only one, else fluid).
        #[arg(long, value_name = "FIELD=VALUE")]
        select: Vec<meniscus::particle_files::Select>,
        /// Particle spacing dx (the nominal volume is dx^D).
        #[arg(long)]
        spacing: f64,
        /// h / dx.
        #[arg(long, default_value_t = 1.0)]
        h_ratio: f64,
        /// Smoothing eta in dx-scaled coordinates, in [0, 1) (default: the calibrated default).
        #[arg(long)]
        eta: Option<f64>,
        /// Choose the smoothing of each fit (global, local) by the discrepancy principle: the fit's
        /// residual equal to the data's own scatter, estimated from the interface points.
        #[arg(long, conflicts_with = "eta")]
        discrepancy: bool,
        /// Fit solver: adaptive (the default: least-squares conics over patches that follow the
        /// shape, linear cost), global (one dense RBF fit, the one scipy reproduces) or local (a
        /// partition of unity of RBF fits, linear cost).
        #[arg(long, value_enum, default_value_t = SolverArg::Adaptive)]
        solver: SolverArg,
        /// Where the curvature is evaluated.
        #[arg(long, value_enum, default_value_t = AtArg::Interface)]
        at: AtArg,
        /// Output CSV, one row per particle.
        #[arg(long)]
        out: PathBuf,
        /// Write the fit's data points here (CSV).
        #[arg(long)]
        data_points: Option<PathBuf>,
        /// Write the fit's summary here (JSON).
        #[arg(long)]
        fit_info: Option<PathBuf>,
        /// Draw particles, data points, interface and curvature-scaled normals (2D).
        #[arg(long)]
        png: Option<PathBuf>,
        /// Write the reconstructed interface here as VTK PolyData: the `C_rbf = 0.5` polylines
        /// (2D) or triangles (3D) with the fit's normal and curvature at each vertex.
        #[arg(long)]
        surface: Option<PathBuf>,
    },
}

#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
enum StudyArg {
    Square,
    Laplace,
    Currents,
    Oscillation,
    Timestep,
    Smoothing,
    Coalescence,
    Walls,
    Sessile,
    /// A drop on a plane in 3D: its contact angle.
    #[value(name = "sessile-3d")]
    Sessile3d,
    Capillary,
    /// A water column released in a tank: its surge front.
    #[value(name = "dam-break")]
    DamBreak,
    /// The 3D sphere's Laplace jump.
    #[value(name = "laplace-3d")]
    Laplace3d,
    /// The 3D sphere's l = 2 oscillation.
    #[value(name = "oscillation-3d")]
    Oscillation3d,
    /// A 3D cube relaxing to a sphere.
    #[value(name = "cube-3d")]
    Cube3d,
    /// Rayleigh–Plateau: a periodic liquid column's growth rate.
    Jet,
    All,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum SolverArg {
    Adaptive,
    Global,
    Local,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum AtArg {
    Particle,
    Interface,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match execute(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn execute(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Run {
            case,
            out,
            resume,
            quiet,
        } => run_case(&case, out, resume, quiet),
        Command::Validate { study, out, quick } => validate_cmd(study, &out, quick),
        Command::Reconstruct {
            particles,
            select,
            spacing,
            h_ratio,
            eta,
            discrepancy,
            solver,
            at,
            out,
            data_points,
            fit_info,
            png,
            surface,
        } => {
            let set = meniscus::particle_files::read(&particles, &select)?;
            let (dim, pts) = (set.dim, set.points);
            let params = ReconstructOptions {
                spacing,
                h_ratio,
                eta,
                discrepancy,
                solver: match solver {
                    SolverArg::Adaptive => SolverChoice::Adaptive,
                    SolverArg::Global => SolverChoice::Global,
                    SolverArg::Local => SolverChoice::Local,
                },
                at: match at {
                    AtArg::Particle => EvalAt::Particle,
                    AtArg::Interface => EvalAt::Interface,
                },
            }
            .params()
            .map_err(|e| anyhow::anyhow!(e.flag_message()))?;
            let files = ReconstructFiles {
                out: &out,
                data_points: data_points.as_deref(),
                fit_info: fit_info.as_deref(),
                png: png.as_deref(),
                surface: surface.as_deref(),
            };
            match dim {
                2 => reconstruct_cmd::<2>(&pts, &params, &files),
                _ => reconstruct_cmd::<3>(&pts, &params, &files),
            }
        }
    }
}

fn run_case(path: &Path, out: Option<PathBuf>, resume: Option<PathBuf>, quiet: bool) -> Result<()> {
    let file = case::read(path)?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "case".into());
    let out = resume
        .clone()
        .or(out)
        .unwrap_or_else(|| default_out_dir(path));
    // The first Ctrl-C ends the run after the step under way, with a checkpoint; a second one
    // ends it at once.
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    })
    .context("cannot install the Ctrl-C handler")?;
    let opts = RunOptions {
        out_dir: out.clone(),
        quiet,
        frames: true,
        checkpoints: true,
        resume: resume.is_some(),
        stop: Some(stop),
    };
    let summary = match run_case_file(&file, &name, &opts) {
        Ok(s) => s,
        Err(CaseRunError::Case(e)) => bail!("{e}"),
        Err(CaseRunError::Run(e @ RunError::Stopped { checkpoint, .. })) => {
            eprintln!("{e}");
            if checkpoint {
                eprintln!(
                    "resume with: meniscus run {} --resume {}",
                    path.display(),
                    out.display()
                );
            }
            std::process::exit(130);
        }
        Err(CaseRunError::Run(e)) => {
            return Err(e).with_context(|| format!("running {}", path.display()));
        }
    };
    if !quiet {
        let forces = if summary.force_evaluations < summary.steps {
            format!(
                " (the surface force evaluated {} times)",
                summary.force_evaluations
            )
        } else {
            String::new()
        };
        println!(
            "done: {} steps{forces} to t = {:.4e} s in {:.1} s ({:.3e} s of wall time per simulated second); {} frames",
            summary.steps,
            summary.time,
            summary.wall_seconds,
            summary.wall_seconds / summary.time,
            summary.frames
        );
        if let Some(s) = &summary.series {
            println!("frames: {} (open in ParaView)", s.display());
        }
        if let Some(s) = &summary.surfaces {
            println!("interface: {} (open beside the frames)", s.display());
        }
        println!("diagnostics: {}", summary.diagnostics.display());
    }
    Ok(())
}

struct ReconstructFiles<'a> {
    out: &'a Path,
    data_points: Option<&'a Path>,
    fit_info: Option<&'a Path>,
    png: Option<&'a Path>,
    surface: Option<&'a Path>,
}

fn reconstruct_cmd<const D: usize>(
    raw: &[Vec<f64>],
    params: &ReconstructionParams,
    files: &ReconstructFiles,
) -> Result<()> {
    use std::fmt::Write as _;
    let pts: Vec<Vector<D>> = raw
        .iter()
        .map(|p| Vector::<D>::from_column_slice(p))
        .collect();
    let start = std::time::Instant::now();
    let rec = reconstruct(&pts, params).context("reconstruction failed")?;
    let seconds = start.elapsed().as_secs_f64();
    let axes = ["x", "y", "z"];
    let mut header: Vec<String> = axes[..D].iter().map(|s| s.to_string()).collect();
    header.extend(["c_sph".into(), "c_rbf".into()]);
    header.extend(axes[..D].iter().map(|a| format!("n{a}")));
    header.extend(["kappa".into(), "band".into(), "unresolved".into()]);
    let mut s = header.join(",") + "\n";
    let c_rbf = rec.c_rbf_at_particles(&pts);
    for (i, x) in pts.iter().enumerate() {
        let band = rec.in_band[i];
        let c_rbf = c_rbf[i];
        let mut row: Vec<String> = (0..D).map(|a| format!("{:e}", x[a])).collect();
        row.push(format!("{:e}", rec.c_sph[i]));
        row.push(format!("{c_rbf:e}"));
        row.extend((0..D).map(|a| format!("{:e}", rec.normal[i][a])));
        row.push(format!("{:e}", rec.kappa[i]));
        row.push(if band { "1".into() } else { "0".into() });
        row.push(if rec.unresolved[i] {
            "1".into()
        } else {
            "0".into()
        });
        let _ = writeln!(s, "{}", row.join(","));
    }
    std::fs::write(files.out, s)
        .with_context(|| format!("cannot write {}", files.out.display()))?;
    if let Some(path) = files.data_points {
        let mut s = axes[..D].join(",") + ",c\n";
        for (p, v) in rec.data_points.iter().zip(&rec.data_values) {
            let row: Vec<String> = (0..D).map(|a| format!("{:e}", p[a])).collect();
            let _ = writeln!(s, "{},{v:e}", row.join(","));
        }
        std::fs::write(path, s).with_context(|| format!("cannot write {}", path.display()))?;
    }
    let (band, mean_kappa) = rec.band_curvature();
    if let Some(path) = files.fit_info {
        std::fs::write(path, serde_json::to_string_pretty(&rec.fit_info(seconds))?)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    if let Some(path) = files.png {
        draw_reconstruction(&rec, &pts, path)?;
    }
    if let Some(path) = files.surface
        && let Some(mesh) = SurfaceMesh::of(&rec)
    {
        mesh.write_vtp(path)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    println!(
        "{} particles, {} in the band, {} data points, {} interface{}, mean curvature {:.4e}, {:.1} ms",
        pts.len(),
        band,
        rec.data_points.len(),
        rec.interfaces,
        if rec.interfaces == 1 { "" } else { "s" },
        mean_kappa,
        1e3 * seconds
    );
    let unresolved = rec.unresolved.iter().filter(|&&u| u).count();
    if unresolved > 0 {
        eprintln!(
            "warning: {unresolved} particles lie where two interfaces are closer than the kernel support, or in a piece with no interior (column `unresolved`): their curvature is not that of one interface alone"
        );
    }
    Ok(())
}

fn draw_reconstruction<const D: usize>(
    rec: &meniscus::interface::Reconstruction<D>,
    pts: &[Vector<D>],
    path: &Path,
) -> Result<()> {
    use std::any::Any;
    let Some(rec2) = (rec as &dyn Any).downcast_ref::<meniscus::interface::Reconstruction<2>>()
    else {
        bail!("--png: pictures are 2D only");
    };
    let p2: Vec<Vector<2>> = pts.iter().map(|p| Vector::<2>::new(p[0], p[1])).collect();
    let contour = rec2.contour(rec2.params.spacing / 4.0);
    let kmax = rec2
        .kappa
        .iter()
        .fold(0.0f64, |m, k| m.max(k.abs()))
        .max(1e-30);
    let arrow = 3.0 * rec2.params.spacing / kmax;
    let arrows = p2
        .iter()
        .zip(&rec2.normal)
        .zip(&rec2.kappa)
        .zip(&rec2.in_band)
        .filter(|(_, b)| **b)
        .map(|(((x, n), k), _)| (*x, -n * (k * arrow)))
        .collect();
    let scene = meniscus::plot::Scene {
        particles: &p2,
        data_points: &rec2.data_points,
        curves: contour
            .polylines
            .iter()
            .map(|pl| (pl.drawn_points(), 0))
            .collect(),
        arrows,
        labels: vec!["C_rbf = 0.5".into()],
    };
    meniscus::plot::scene(path, "particles, data points, interface, kappa n", &scene)
        .map_err(|e| anyhow::anyhow!("--png: {e}"))
}

fn validate_cmd(study: StudyArg, out: &Path, quick: bool) -> Result<()> {
    use meniscus::validate::{self, ValidateOptions};
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let opts = ValidateOptions {
        out_dir: out.to_path_buf(),
        quick,
    };
    let start = std::time::Instant::now();
    let mut rows = Vec::new();
    let mut report = format!(
        "# meniscus validation\n\nCommand: `meniscus validate {}{}`\n\n",
        match study {
            StudyArg::Square => "square",
            StudyArg::Laplace => "laplace",
            StudyArg::Currents => "currents",
            StudyArg::Oscillation => "oscillation",
            StudyArg::Timestep => "timestep",
            StudyArg::Smoothing => "smoothing",
            StudyArg::Coalescence => "coalescence",
            StudyArg::Walls => "walls",
            StudyArg::Sessile => "sessile",
            StudyArg::Sessile3d => "sessile-3d",
            StudyArg::Capillary => "capillary",
            StudyArg::DamBreak => "dam-break",
            StudyArg::Laplace3d => "laplace-3d",
            StudyArg::Oscillation3d => "oscillation-3d",
            StudyArg::Cube3d => "cube-3d",
            StudyArg::Jet => "jet",
            StudyArg::All => "all",
        },
        if quick { " --quick" } else { "" }
    );
    type Study = fn(&validate::ValidateOptions) -> std::io::Result<validate::StudyOutput>;
    let studies: [(StudyArg, &str, Study); 16] = [
        (StudyArg::Square, "square", validate::square),
        (StudyArg::Laplace, "laplace", validate::laplace),
        (StudyArg::Currents, "currents", validate::currents),
        (StudyArg::Oscillation, "oscillation", validate::oscillation),
        (StudyArg::Timestep, "timestep", validate::timestep),
        (StudyArg::Smoothing, "smoothing", validate::smoothing),
        (StudyArg::Coalescence, "coalescence", validate::coalescence),
        (StudyArg::Walls, "walls", validate::walls),
        (StudyArg::Sessile, "sessile", validate::sessile),
        (StudyArg::Capillary, "capillary", validate::capillary),
        (StudyArg::DamBreak, "dam-break", validate::dam_break),
        (StudyArg::Laplace3d, "laplace-3d", validate::laplace_3d),
        (
            StudyArg::Oscillation3d,
            "oscillation-3d",
            validate::oscillation_3d,
        ),
        (StudyArg::Cube3d, "cube-3d", validate::cube_3d),
        (StudyArg::Sessile3d, "sessile-3d", validate::sessile_3d),
        (StudyArg::Jet, "jet", validate::jet::jet),
    ];
    for (kind, name, f) in studies {
        if study != StudyArg::All && study != kind {
            continue;
        }
        eprintln!("validate: {name} ...");
        let t = std::time::Instant::now();
        let o = f(&opts).with_context(|| format!("study {name}"))?;
        report.push_str(&o.report);
        if let Some(line) = o.cost.line() {
            let _ = writeln!(report, "{line}\n");
        }
        let _ = writeln!(
            report,
            "Run time of `{name}`: {:.0} s. Figures: {}\n",
            t.elapsed().as_secs_f64(),
            o.figures
                .iter()
                .map(|p| format!("`{}`", p.file_name().unwrap_or_default().to_string_lossy()))
                .collect::<Vec<_>>()
                .join(", ")
        );
        rows.extend(o.rows);
    }
    let _ = writeln!(
        report,
        "Total run time: {:.0} s.",
        start.elapsed().as_secs_f64()
    );
    validate::write_summary(&out.join("summary.csv"), &rows)?;
    std::fs::write(out.join("report.md"), &report)?;
    println!("{report}");
    println!(
        "report: {}, summary: {}",
        out.join("report.md").display(),
        out.join("summary.csv").display()
    );
    Ok(())
}

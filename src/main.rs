//! The `meniscus` command line.

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use meniscus::case;
use meniscus::run::{RunOptions, default_out_dir, run};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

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
        /// No progress bar or summary.
        #[arg(long)]
        quiet: bool,
    },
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
        Command::Run { case, out, quiet } => run_case(&case, out, quiet),
    }
}

fn run_case(path: &Path, out: Option<PathBuf>, quiet: bool) -> Result<()> {
    let file = case::read(path)?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "case".into());
    let out = out.unwrap_or_else(|| default_out_dir(path));
    let opts = RunOptions {
        out_dir: out.clone(),
        quiet,
        frames: true,
    };
    let summary = match file.dimension {
        2 => {
            let c = file.validate::<2>(&name)?;
            if !quiet {
                eprintln!(
                    "{}: {} particles, 2D, to t = {:e} s",
                    c.name,
                    c.particles().len(),
                    c.end_time
                );
            }
            run(&c, &opts, |_, _| {})
        }
        3 => {
            let c = file.validate::<3>(&name)?;
            if !quiet {
                eprintln!(
                    "{}: {} particles, 3D, to t = {:e} s",
                    c.name,
                    c.particles().len(),
                    c.end_time
                );
            }
            run(&c, &opts, |_, _| {})
        }
        d => bail!("{}: dimension = {d}: must be 2 or 3", path.display()),
    }
    .with_context(|| format!("running {}", path.display()))?;
    if !quiet {
        println!(
            "done: {} steps to t = {:.4e} s in {:.1} s; {} frames",
            summary.steps, summary.time, summary.wall_seconds, summary.frames
        );
        if let Some(s) = &summary.series {
            println!("frames: {} (open in ParaView)", s.display());
        }
        println!("diagnostics: {}", summary.diagnostics.display());
    }
    Ok(())
}

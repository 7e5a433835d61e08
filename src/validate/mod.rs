//! The paper's test cases as functions that run the solver and return compared numbers, figures
//! and a report (`meniscus validate`).
//!
//! Each study sets what the solver gives beside the analytic value it should approach (the
//! Laplace jump `sigma / R`, the damped mode-2 period, zero spurious velocity, ...), one [`Row`] of
//! `summary.csv` per number, so that one command says how far the method is from theory and a
//! change that moves a number shows in the file. A study has its own file; what several share
//! stays here (the rows, the options, the fluid of the static drops) or in [`fit`] and [`report`].

pub mod capillary;
pub mod coalescence;
pub mod currents;
pub mod dam_break;
pub mod fit;
pub mod jet;
pub mod laplace;
pub mod mode2;
pub mod modes;
pub mod oscillation;
pub mod report;
pub mod sessile;
pub mod smoothing;
pub mod sphere;
pub mod square;
pub mod theory;
pub mod timestep;
pub mod walls;

pub use capillary::capillary;
pub use coalescence::{Merger, coalescence, coalescence_case, merge};
pub use currents::currents;
pub use dam_break::dam_break;
pub use fit::{PeriodFit, fit_damped_sine, log_log_slope};
pub use laplace::laplace;
pub use mode2::{mode2_stiffness, mode2_stiffness_along};
pub use modes::{ReleasedDrop, released_drop, released_mode, released_run};
pub use oscillation::{
    MAX_FIT_RESIDUAL, MAX_LINEAR_AMPLITUDE, OSC_DENSITY, OSC_R0, OSC_RADIUS, OSC_SIGMAS,
    OSC_U0_REF, OSC_VISCOSITY, OscillationSpec, OscillationTrace, oscillation, run_oscillation,
};
pub use report::write_summary;
pub use sessile::{sessile, sessile_3d};
pub use smoothing::smoothing;
pub use sphere::{
    SphereRun, cube_3d, laplace_3d, oscillation_3d, released_sphere, released_sphere_along,
};
pub use square::square;
pub use theory::{
    damped_period, mode_damped_period, mode_gamma, mode_omega, oscillation_gamma,
    oscillation_omega, sphere_mode_damped_period, sphere_mode_gamma, sphere_mode_omega,
};
pub use timestep::{TIMESTEP_MULTIPLES, TIMESTEP_SIGMA, TIMESTEP_U0, capillary_time, timestep};
pub use walls::walls;

use crate::case::{self, Case};
use crate::run::RunOptions;
use crate::surface_tension::ForceDirection;
use std::path::{Path, PathBuf};

/// One compared number of `summary.csv`.
#[derive(Clone, Debug)]
pub struct Row {
    pub study: String,
    pub model: String,
    pub case: String,
    /// `R / dx`.
    pub resolution: f64,
    pub quantity: String,
    pub simulated: f64,
    /// The analytic value (NaN where there is none, e.g. spurious currents, ideally zero).
    pub analytic: f64,
}

impl Row {
    /// `|simulated - analytic| / |analytic|` (NaN without an analytic value).
    pub fn rel_error(&self) -> f64 {
        if self.analytic == 0.0 {
            return f64::NAN;
        }
        (self.simulated - self.analytic).abs() / self.analytic.abs()
    }
}

/// What a study produced.
#[derive(Default)]
pub struct StudyOutput {
    pub rows: Vec<Row>,
    /// Markdown for the report.
    pub report: String,
    /// Figures written.
    pub figures: Vec<PathBuf>,
    /// What the study's runs cost.
    pub cost: RunCost,
}

/// The runs of a study: how many, their steps, simulated time and wall time, for the report's
/// time-to-solution line.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunCost {
    pub runs: usize,
    pub steps: usize,
    pub simulated: f64,
    pub wall_seconds: f64,
}

impl RunCost {
    /// Adds one run.
    pub fn add(&mut self, steps: usize, simulated: f64, wall_seconds: f64) {
        self.runs += 1;
        self.steps += steps;
        self.simulated += simulated;
        self.wall_seconds += wall_seconds;
    }

    /// Adds a finished run.
    pub fn add_run(&mut self, s: &crate::run::RunSummary) {
        self.add(s.steps, s.time, s.wall_seconds);
    }

    /// One line for the report, or `None` when the study ran no simulation.
    pub fn line(&self) -> Option<String> {
        (self.runs > 0 && self.simulated > 0.0).then(|| {
            format!(
                "Time to solution: {} runs, {} steps, {:.4e} s simulated in {:.1} s of wall time ({:.3e} s of wall time per simulated second, {:.2} ms a step).",
                self.runs,
                self.steps,
                self.simulated,
                self.wall_seconds,
                self.wall_seconds / self.simulated,
                1e3 * self.wall_seconds / self.steps.max(1) as f64
            )
        })
    }
}

/// Options of the studies.
#[derive(Clone, Debug)]
pub struct ValidateOptions {
    pub out_dir: PathBuf,
    /// Reduced resolution, for a run of minutes.
    pub quick: bool,
}

const MODELS: [&str; 2] = ["rbf", "morris"];

/// The studies of a drop at rest: each model, and `rbf` also with its force along the colour's
/// gradient, as `(label, model, direction)`.
const AT_REST: [(&str, &str, ForceDirection); 3] = [
    ("rbf", "rbf", ForceDirection::Fit),
    ("rbf_colour", "rbf", ForceDirection::Colour),
    ("morris", "morris", ForceDirection::Fit),
];

/// The paper's surface-tension fluid (rho = 1000, sigma = 0.05) with `viscosity` and `model`,
/// particles `dx` apart filling `shape` (a case file's inline table), run to `end`: the case of
/// the square-droplet, Laplace and currents studies, and of the tests and benches.
pub fn drop_case(model: &str, shape: &str, dx: f64, end: f64, viscosity: f64) -> Case<2> {
    drops_case(model, &[shape], dx, end, viscosity)
}

/// [`drop_case`] with several drops: `shapes[0]` is `particles.shape`, the rest
/// `particles.also`.
pub fn drops_case(model: &str, shapes: &[&str], dx: f64, end: f64, viscosity: f64) -> Case<2> {
    let (shape, also) = shapes.split_first().expect("at least one shape");
    let text = format!(
        r#"
dimension = 2
[fluid]
density = 1000.0
viscosity = {viscosity:e}
surface_tension = 0.05
[particles]
spacing = {dx:e}
shape = {shape}
also = [{also}]
[surface_tension]
model = "{model}"
[time]
end = {end:e}
"#,
        also = also.join(", ")
    );
    case::parse(&text)
        .and_then(|c| c.validate::<2>("validate"))
        .expect("the validation cases are valid")
}

fn quiet(dir: &Path) -> RunOptions {
    RunOptions {
        out_dir: dir.to_path_buf(),
        quiet: true,
        frames: false,
        ..Default::default()
    }
}

#[cfg(test)]
mod cost_tests {
    use super::RunCost;

    #[test]
    fn the_cost_line_gives_wall_time_per_simulated_second() {
        assert_eq!(RunCost::default().line(), None);
        let mut c = RunCost::default();
        c.add(10, 0.25, 1.0);
        c.add(30, 0.25, 1.0);
        let line = c.line().unwrap();
        assert!(line.contains("2 runs, 40 steps"), "{line}");
        assert!(
            line.contains("4.000e0 s of wall time per simulated second"),
            "{line}"
        );
        assert!(line.contains("50.00 ms a step"), "{line}");
    }
}

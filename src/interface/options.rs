//! The options and the report of `meniscus reconstruct`, for every front end that offers it (the
//! command line, the Python package): the options become [`ReconstructionParams`] with the same
//! checks, and the per-particle `c_rbf` column and the fit's summary (`--fit-info`) are computed
//! once, so that every front end gives the same numbers.

use super::{EvalAt, Reconstruction, ReconstructionParams, SmoothingRule, SolverKind};
use crate::Vector;
use thiserror::Error;

/// The fewest particles a reconstruction is asked for: fewer hold no interface worth fitting.
pub const MIN_PARTICLES: usize = 8;

/// The fit solver, by the name the front ends use (`adaptive`, `global`, `local`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SolverChoice {
    /// [`SolverKind::Adaptive`] with its default parameters.
    #[default]
    Adaptive,
    /// [`SolverKind::Global`].
    Global,
    /// [`SolverKind::Local`] with the default patch layout.
    Local,
}

impl SolverChoice {
    /// The choices with their names.
    pub const ALL: [(SolverChoice, &'static str); 3] = [
        (SolverChoice::Adaptive, "adaptive"),
        (SolverChoice::Global, "global"),
        (SolverChoice::Local, "local"),
    ];

    /// The choice named `name`, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().find(|(_, n)| *n == name).map(|(c, _)| *c)
    }

    /// The solver with its default parameters.
    pub fn kind(self) -> SolverKind {
        match self {
            SolverChoice::Adaptive => SolverKind::default(),
            SolverChoice::Global => SolverKind::Global,
            SolverChoice::Local => SolverKind::default_local(),
        }
    }
}

/// The name of a solver (`adaptive`, `global`, `local`).
pub fn solver_name(s: &SolverKind) -> &'static str {
    match s {
        SolverKind::Adaptive(_) => "adaptive",
        SolverKind::Global => "global",
        SolverKind::Local(_) => "local",
    }
}

/// An option out of its range: `{name} = {value}: {must}`.
#[derive(Clone, Debug, Error, PartialEq)]
#[error("{name} = {value}: {must}")]
pub struct OptionError {
    /// The option, as a Python keyword (`h_ratio`).
    pub name: &'static str,
    /// The value given.
    pub value: f64,
    /// What it must be.
    pub must: &'static str,
}

impl OptionError {
    /// The message with the option as a command-line flag (`--h-ratio = ...`).
    pub fn flag_message(&self) -> String {
        format!(
            "--{} = {}: {}",
            self.name.replace('_', "-"),
            self.value,
            self.must
        )
    }
}

/// The options of `meniscus reconstruct` that set the reconstruction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReconstructOptions {
    /// Particle spacing `dx`.
    pub spacing: f64,
    /// `h / dx`, in `(0.5, 4]`.
    pub h_ratio: f64,
    /// Smoothing `eta` in `dx`-scaled coordinates, in `[0, 1)`; `None`: the default.
    pub eta: Option<f64>,
    /// Smoothing per fit by the discrepancy principle (excludes `eta`).
    pub discrepancy: bool,
    /// The fit solver.
    pub solver: SolverChoice,
    /// Where the curvature is evaluated.
    pub at: EvalAt,
}

impl ReconstructOptions {
    /// The command's defaults for spacing `dx`.
    pub fn new(spacing: f64) -> Self {
        Self {
            spacing,
            h_ratio: 1.0,
            eta: None,
            discrepancy: false,
            solver: SolverChoice::default(),
            at: EvalAt::Interface,
        }
    }

    /// The reconstruction's parameters, or the first option out of its range.
    pub fn params(&self) -> Result<ReconstructionParams, OptionError> {
        let bad = |name, value, must| OptionError { name, value, must };
        let (spacing, h_ratio) = (self.spacing, self.h_ratio);
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(bad("spacing", spacing, "must be a number > 0"));
        }
        if !(h_ratio.is_finite() && h_ratio > 0.5 && h_ratio <= 4.0) {
            return Err(bad("h_ratio", h_ratio, "must be in (0.5, 4]"));
        }
        let mut params = ReconstructionParams::new(spacing);
        params.h = h_ratio * spacing;
        if let Some(e) = self.eta {
            if !(e.is_finite() && (0.0..1.0).contains(&e)) {
                return Err(bad("eta", e, "must be in [0, 1)"));
            }
            if self.discrepancy {
                return Err(bad("eta", e, "cannot be given with discrepancy"));
            }
            params.eta = e;
        }
        if self.discrepancy {
            params.smoothing = SmoothingRule::Discrepancy { noise: 0.0 };
        }
        params.solver = self.solver.kind();
        params.eval_at = self.at;
        Ok(params)
    }
}

/// A particle set that cannot be reconstructed as given.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum PointsError {
    /// Fewer than [`MIN_PARTICLES`].
    #[error("{got} particles: need at least {MIN_PARTICLES}")]
    TooFew { got: usize },
    /// A coordinate is NaN or infinite.
    #[error("particle {index} is not finite: {point:?}")]
    NotFinite { index: usize, point: Vec<f64> },
    /// Two particles at one point.
    #[error("particles {first} and {second} hold the same point {point:?}: coincident particles")]
    Coincident {
        first: usize,
        second: usize,
        point: Vec<f64>,
    },
}

/// Checks a particle set as `meniscus reconstruct` checks its file: at least [`MIN_PARTICLES`],
/// finite, no two at one point (indices count from 0).
pub fn check_points<const D: usize>(pts: &[Vector<D>]) -> Result<(), PointsError> {
    if pts.len() < MIN_PARTICLES {
        return Err(PointsError::TooFew { got: pts.len() });
    }
    if let Some(index) = pts.iter().position(|p| p.iter().any(|v| !v.is_finite())) {
        return Err(PointsError::NotFinite {
            index,
            point: pts[index].iter().copied().collect(),
        });
    }
    // Two particles at one point make the colour count it twice and say nothing of an
    // interface: most often a set holding two copies of the same points.
    let mut order: Vec<usize> = (0..pts.len()).collect();
    order.sort_by(|a, b| super::data_points::lexicographic(&pts[*a], &pts[*b]));
    if let Some(w) = order.windows(2).find(|w| pts[w[0]] == pts[w[1]]) {
        let (first, second) = (w[0].min(w[1]), w[0].max(w[1]));
        return Err(PointsError::Coincident {
            first,
            second,
            point: pts[first].iter().copied().collect(),
        });
    }
    Ok(())
}

impl<const D: usize> Reconstruction<D> {
    /// `C_rbf` at every particle of `positions` (the set reconstructed): the band's values, and
    /// the fit evaluated at the others (the `c_rbf` column of `meniscus reconstruct`).
    pub fn c_rbf_at_particles(&self, positions: &[Vector<D>]) -> Vec<f64> {
        positions
            .iter()
            .enumerate()
            .map(|(i, x)| {
                if self.in_band[i] {
                    self.c_rbf[i]
                } else {
                    self.fit.value(x)
                }
            })
            .collect()
    }

    /// The number of band particles and their mean curvature (0 for an empty band).
    pub fn band_curvature(&self) -> (usize, f64) {
        let band = || self.kappa.iter().zip(&self.in_band).filter(|x| *x.1);
        let n = band().count();
        (n, band().map(|x| *x.0).sum::<f64>() / n.max(1) as f64)
    }

    /// The fit's summary, as `meniscus reconstruct --fit-info` writes it; `seconds` is the
    /// reconstruction's wall time.
    pub fn fit_info(&self, seconds: f64) -> serde_json::Value {
        let params = &self.params;
        let (band_particles, mean_kappa) = self.band_curvature();
        serde_json::json!({
            "points": self.data_points.len(),
            "eta": params.eta,
            "rho": self.rho_input(),
            "rho_scaled": self.rho_scaled,
            "kernel": "cubic",
            "degree": params.poly_degree,
            "solver": solver_name(&params.solver),
            "spacing": params.spacing,
            "h": params.h,
            "band_particles": band_particles,
            "interfaces": self.interfaces,
            "unresolved_particles": self.unresolved.iter().filter(|&&u| u).count(),
            "mean_kappa": mean_kappa,
            "seconds": seconds,
            "scipy": format!("RBFInterpolator(points, c, kernel='cubic', degree={}, smoothing=rho) reproduces c_rbf of the global solver (rho is null for the adaptive solver, whose fits are least-squares conics)", params.poly_degree),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_give_the_commands_parameters_and_messages() {
        let mut o = ReconstructOptions::new(0.1);
        o.h_ratio = 1.5;
        o.solver = SolverChoice::Global;
        o.at = EvalAt::Particle;
        let p = o.params().unwrap();
        assert_eq!(
            (p.h, p.solver, p.eval_at),
            (1.5 * 0.1, SolverKind::Global, EvalAt::Particle)
        );
        assert_eq!(p.eta, super::super::DEFAULT_ETA);
        o.h_ratio = 0.5;
        let e = o.params().unwrap_err();
        assert_eq!(e.to_string(), "h_ratio = 0.5: must be in (0.5, 4]");
        assert_eq!(e.flag_message(), "--h-ratio = 0.5: must be in (0.5, 4]");
        o.h_ratio = 1.0;
        o.eta = Some(0.5);
        o.discrepancy = true;
        assert_eq!(o.params().unwrap_err().name, "eta");
        assert_eq!(SolverChoice::from_name("local"), Some(SolverChoice::Local));
        assert_eq!(SolverChoice::from_name("Local"), None);
    }

    #[test]
    fn points_are_checked_like_the_commands_file() {
        let mut pts: Vec<Vector<2>> = (0..9).map(|i| Vector::<2>::new(i as f64, 0.0)).collect();
        assert_eq!(check_points(&pts), Ok(()));
        assert_eq!(check_points(&pts[..7]), Err(PointsError::TooFew { got: 7 }));
        pts[6] = pts[2];
        assert_eq!(
            check_points(&pts).unwrap_err().to_string(),
            "particles 2 and 6 hold the same point [2.0, 0.0]: coincident particles"
        );
        pts[3][1] = f64::NAN;
        assert!(matches!(
            check_points(&pts),
            Err(PointsError::NotFinite { index: 3, .. })
        ));
    }
}

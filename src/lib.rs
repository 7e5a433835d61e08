//! meniscus: incompressible SPH with surface tension from an RBF-reconstructed interface.
//!
//! The method is Andersson et al., "Modeling surface tension in SPH by interface reconstruction
//! using radial basis functions"; the solver is the projection method of Cummins & Rudman (1999).
//! Everything is generic over the spatial dimension `D`.
//!
//! The two entry points most programs need:
//! - [`run_case_text`] runs a case given as TOML text (the format of `docs/case-files.md`), as
//!   `meniscus run CASE.toml` does;
//! - [`reconstruct`] reconstructs the interface of any point set: colour field, normal and
//!   curvature per particle, as `meniscus reconstruct` does.
//!
//! Below them: [`case`] parses and checks case files, [`solver::Simulation`] is one time step
//! at a time, [`interface`] is the reconstruction, [`surface_tension`] the force models, and
//! [`validate`] the paper's studies, each against its analytic value; [`particle_files`] reads
//! the particle files of other SPH codes for `reconstruct`.

pub mod case;
pub mod checkpoint;
pub mod interface;
pub mod kernel;
pub mod layout;
pub mod multigrid;
pub mod neighbors;
pub mod output;
pub mod particle_files;
pub mod particles;
pub mod periodic_images;
pub mod plot;
pub mod projection;
pub mod run;
pub mod shifting;
pub mod solver;
pub mod sph;
pub mod surface_mesh;
pub mod surface_tension;
pub mod validate;
pub mod viscosity;
pub mod voids;
pub mod walls;

pub use interface::{ReconstructionParams, reconstruct};
pub use run::{RunOptions, run_case_text};

/// A small fixed-size vector of `D` components.
pub type Vector<const D: usize> = nalgebra::SVector<f64, D>;
/// A `D x D` matrix.
pub type Matrix<const D: usize> = nalgebra::SMatrix<f64, D, D>;

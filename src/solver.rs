//! The time step: the Cummins & Rudman (1999) projection, read top to bottom in [`Simulation::step`].

use crate::Vector;
use crate::kernel::{AnyKernel, Kernel};
use crate::neighbors::{CellGrid, Domain, NeighborList};
use crate::particles::Particles;
use crate::periodic_images;
use crate::projection::{
    CgBuffers, MultigridCache, PoissonMatrix, Preconditioner, SolveInfo, detect_free_surface,
    solve, surface_pressure, surface_pressure_mean,
};
use crate::shifting::{ShiftingParams, shift_vectors, velocity_correction};
use crate::sph::{self, GradientForm};
use crate::surface_tension::{SurfaceForce, SurfaceTension};
use crate::viscosity::{
    MAX_ITERATIONS, TOLERANCE, ViscositySolver, ViscousBuffers, ViscousOperator,
    solve_backward_euler,
};
use crate::voids::{hole_rims, outer_surface};
use crate::walls::{WallPairs, Walls, sums as wall_sums, wetting};
use std::f64::consts::PI;

/// Coefficients of the time-step limits, or a fixed step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeStepping {
    /// `dt <= cfl h / |v|max` (and `cfl sqrt(h / |g|)`).
    pub cfl: f64,
    /// `dt <= viscous rho h^2 / mu`.
    pub viscous: f64,
    /// `dt <= capillary sqrt(rho h^3 / (2 pi sigma))`.
    pub capillary: f64,
    /// The surface force is evaluated again once its age would pass
    /// `force_interval sqrt(rho h^3 / (2 pi sigma))`; the steps in between reuse it, each
    /// particle keeping its acceleration and its pressure jump. `None`: every step.
    ///
    /// Where the viscous or advective limit sets a step below the capillary one, the force need
    /// not follow the particles at that rate: on the square droplet (viscous step 1.63e-6 s,
    /// `0.25` capillary limits 7.0e-6 s) the force held for `0.25` (every fourth step) keeps
    /// the kinetic energy within 0.32% of the force of every step, held for `1` (every
    /// seventeenth) within 1.02% (`docs/method.md`). And what the step's size does to a released
    /// drop's damping is the projection's, not the force's: at `capillary = 0.0625` with the
    /// force held for `0.25` the amplitude after half a period is that of the force evaluated
    /// every step to 0.2%.
    pub force_interval: Option<f64>,
    /// A fixed step, overriding the limits.
    pub fixed: Option<f64>,
    /// An upper bound on the step.
    pub max: f64,
}

/// Everything the step needs besides the particles.
#[derive(Clone, Debug)]
pub struct SolverParams<const D: usize> {
    /// Particle spacing `dx`.
    pub spacing: f64,
    /// Dynamic viscosity `mu`.
    pub viscosity: f64,
    /// The discrete viscous term.
    pub viscous_form: sph::ViscousForm,
    /// How the predictor integrates it (see [`crate::viscosity`]).
    pub viscosity_solver: ViscositySolver,
    /// Gravity.
    pub gravity: Vector<D>,
    /// Time-step limits.
    pub time_stepping: TimeStepping,
    /// Relative residual at which the pressure solve stops.
    pub poisson_tolerance: f64,
    /// Iteration cap of the pressure solve.
    pub poisson_max_iterations: usize,
    /// Preconditioner of the pressure solve.
    pub preconditioner: Preconditioner,
    /// Free surface where `div r` is below this; `None` when the case has no free surface
    /// (a periodic box filled with fluid), so that no void is ever mistaken for one.
    pub free_surface_threshold: Option<f64>,
    /// `zeta` in the `zeta^2 h^2` regularisation of the viscous and pressure Laplacians.
    pub zeta: f64,
    /// Particle shifting, if enabled.
    pub shifting: Option<ShiftingParams>,
    /// A speed beyond this stops the run as unstable.
    pub max_speed: f64,
    /// Reorder particles by cell every this many steps (0: never).
    pub sort_every: usize,
    /// Split the pressure into the surface pressure of the surface-tension force and a part
    /// that is zero on the free surface (see [`surface_pressure`]); without it, `p = 0` there.
    pub surface_pressure: bool,
    /// The reference point of the hydrostatic pressure `rho g . (x - x0)` (see
    /// [`Simulation::hydrostatic`]): the fluid's highest particle at the start, so that `p' = 0`
    /// on a level surface at rest.
    pub hydrostatic_origin: Vector<D>,
}

/// What one step did.
#[derive(Clone, Copy, Debug, Default)]
pub struct StepInfo {
    /// The step taken.
    pub dt: f64,
    /// The pressure solve.
    pub poisson: SolveInfo,
    /// The implicit viscous solve (zero iterations with the explicit term).
    pub viscous: SolveInfo,
    /// Particles held at `p = 0`.
    pub n_free_surface: usize,
    /// Fluid particles inside a wall's solid after the step (particles that crossed a wall).
    pub in_walls: usize,
    /// Whether the step evaluated the surface force (rather than reusing the last one,
    /// [`TimeStepping::force_interval`]).
    pub force_evaluated: bool,
}

/// Why a run stopped early.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A quantity became non-finite or exceeded its bound.
    #[error("unstable at step {step}, t = {time:.6e} s: {quantity} = {value:.3e} ({why})")]
    Unstable {
        quantity: &'static str,
        value: f64,
        why: String,
        step: usize,
        time: f64,
    },
    /// The surface-tension model failed.
    #[error("surface tension failed at step {step}, t = {time:.6e} s: {message}")]
    SurfaceTension {
        message: String,
        step: usize,
        time: f64,
    },
}

/// A running simulation.
pub struct Simulation<const D: usize> {
    /// The particles.
    pub particles: Particles<D>,
    /// The kernel.
    pub kernel: AnyKernel,
    /// Free space or a periodic box.
    pub domain: Domain<D>,
    /// Solver parameters.
    pub params: SolverParams<D>,
    /// The surface-tension model.
    pub surface_tension: Box<dyn SurfaceTension<D>>,
    /// Solid walls, if the case has any.
    pub walls: Option<Walls<D>>,
    /// Simulated time.
    pub time: f64,
    /// Steps taken.
    pub step_count: usize,
    /// When the surface force the particles carry was evaluated (`None` before the first step).
    pub force_time: Option<f64>,
    /// Evaluations of the surface force so far.
    pub force_evaluations: usize,
    /// Buffers kept between steps.
    pub workspace: Workspace<D>,
}

/// What a step keeps for the next: the neighbour lists at `r^n`, at `r*` and at the corrected
/// positions (their buffers and Verlet candidates), the multigrid hierarchy of the pressure
/// solve, and the buffers of every per-particle vector the step computes.
#[derive(Clone, Debug, Default)]
pub struct Workspace<const D: usize> {
    nl: NeighborList<D>,
    nl_star: NeighborList<D>,
    /// The list at the corrected positions, for shifting.
    nl_shift: NeighborList<D>,
    /// The pressure solve's multigrid hierarchy.
    pub multigrid: MultigridCache,
    /// The pressure matrix's buffers.
    matrix: PoissonMatrix,
    /// The fluid–wall pairs at `r^n`, at `r*` and at the shifted positions.
    wall_pairs: WallPairs<D>,
    wall_pairs_star: WallPairs<D>,
    wall_pairs_shift: WallPairs<D>,
    buffers: StepBuffers<D>,
}

/// The step's per-particle vectors, kept so that a step allocates none of them (each is
/// 0.3-0.6 MB at 40k particles). Page faults over 33 steps of the 40k-particle free drop fell
/// from 1461 to 749; the wall time did not measurably change, since a time-resolved profile
/// showed the kernel's page clearing in the setup, the first steps and the multigrid rebuilds,
/// not in the steady-state steps.
#[derive(Clone, Debug, Default)]
struct StepBuffers<const D: usize> {
    /// The surface-tension force; after the step it holds the particles' previous fields.
    force: SurfaceForce<D>,
    visc: Vec<Vector<D>>,
    /// The Newtonian form's transposed part of `visc` (empty for the other forms).
    visc_transposed: Vec<Vector<D>>,
    /// The implicit viscous solve's right-hand side `v^n + dt (a_st + g)`.
    visc_rhs: Vec<Vector<D>>,
    visc_cg: ViscousBuffers<D>,
    /// The estimate of the new pressure, and its gradient at `r^n`, for the implicit solve.
    p_old: Vec<f64>,
    grad_p_old: Vec<Vector<D>>,
    v_star: Vec<Vector<D>>,
    r_star: Vec<Vector<D>>,
    /// `v* - dt grad p_s / rho`, then the pressure gradient of the corrector.
    v_tmp: Vec<Vector<D>>,
    div_r: Vec<f64>,
    div_v: Vec<f64>,
    /// The surface pressure, then the whole new pressure.
    pressure: Vec<f64>,
    rhs: Vec<f64>,
    p_unknown: Vec<f64>,
    cg: CgBuffers,
    shift: Vec<Vector<D>>,
    /// The shift's velocity change (see [`velocity_correction`]).
    shift_dv: Vec<Vector<D>>,
    grad_v: Vec<crate::Matrix<D>>,
    /// The walls' part of the viscous operator per fluid particle (block and source).
    wall_visc_diag: Vec<crate::Matrix<D>>,
    wall_visc_source: Vec<Vector<D>>,
    /// `v*` (or `v**`) extended into the walls, for the divergence.
    wall_v_star: Vec<Vector<D>>,
    /// Per boundary particle: the known part of the pressure, the pressure rows' right-hand
    /// side, the new pressure.
    wall_known: Vec<f64>,
    wall_rhs: Vec<f64>,
    /// Per fluid particle: nothing inside the fluid holds it up ([`wall_sums::unsupported`]).
    unsupported: Vec<bool>,
    wall_pressure: Vec<f64>,
    /// The fluid at `r*` followed by the boundary particles, for the multigrid's aggregation.
    all_positions: Vec<Vector<D>>,
    wall_shift_gradient: Vec<Vector<D>>,
    /// The solved pressure's values on the free surface (empty: zero).
    dirichlet: Vec<f64>,
    /// With the hydrostatic pressure: `v**` and the surface pressure of the split.
    v_split: Vec<Vector<D>>,
    p_split: Vec<f64>,
}

impl<const D: usize> Simulation<D> {
    /// `eps^2 = zeta^2 h^2` of the Laplacians.
    fn eps2(&self) -> f64 {
        (self.params.zeta * self.kernel.h()).powi(2)
    }

    /// The step from the limits of [`TimeStepping`] at the current state.
    pub fn time_step(&self) -> f64 {
        let ts = &self.params.time_stepping;
        if let Some(dt) = ts.fixed {
            return dt;
        }
        let h = self.kernel.h();
        let rho = self.particles.rho0;
        let mut dt = ts.max;
        let vmax = self.particles.max_speed();
        if vmax > 0.0 {
            dt = dt.min(ts.cfl * h / vmax);
        }
        let g = self.params.gravity.norm();
        if g > 0.0 {
            dt = dt.min(ts.cfl * (h / g).sqrt());
        }
        if self.params.viscosity > 0.0 && self.params.viscosity_solver == ViscositySolver::Explicit
        {
            dt = dt.min(ts.viscous * rho * h * h / self.params.viscosity);
        }
        if let Some(t_cap) = self.capillary_limit() {
            dt = dt.min(ts.capillary * t_cap);
        }
        dt
    }

    /// [`Self::capillary_time`], `None` without surface tension.
    fn capillary_limit(&self) -> Option<f64> {
        (self.surface_tension.sigma() > 0.0).then(|| self.capillary_time())
    }

    /// Whether the step from `self.time` to `self.time + dt` reuses the surface force the
    /// particles carry ([`TimeStepping::force_interval`]).
    fn reuses_force(&self, dt: f64) -> bool {
        let (Some(c), Some(t_cap), Some(t_force)) = (
            self.params.time_stepping.force_interval,
            self.capillary_limit(),
            self.force_time,
        ) else {
            return false;
        };
        // The relative slack keeps a step that ends the interval exactly (the interval a
        // whole number of steps) from refreshing one step early on rounding.
        self.time + dt - t_force <= c * t_cap * (1.0 + 1e-9)
    }

    /// The surface-tension model's force on the particles at `r^n` (with the walls' images, or
    /// a periodic box's), from the step's neighbour list `nl`.
    fn surface_force(
        &mut self,
        nl: &NeighborList<D>,
        out: &mut SurfaceForce<D>,
    ) -> Result<(), String> {
        match &self.walls {
            Some(walls) => wetting::surface_force_with_walls(
                self.surface_tension.as_mut(),
                &self.particles,
                nl,
                walls,
                &self.kernel,
                self.kernel.support(),
                out,
            ),
            None => periodic_images::surface_force_periodic(
                self.surface_tension.as_mut(),
                &self.particles,
                nl,
                &self.domain,
                periodic_images::MARGIN_SUPPORTS * self.kernel.support(),
                out,
            ),
        }
    }

    /// The reference point `x0` of the hydrostatic pressure `p_h = rho g . (x - x0)`, when gravity
    /// acts on a fluid with a free surface that walls hold.
    ///
    /// Without walls gravity stays a body force of the predictor: a fluid in free fall then has
    /// `div v* = 0`, no pressure, and falls at exactly `g`. With the hydrostatic pressure it would
    /// not: a drop of R/dx = 15 falls 6% slow after 5 ms and deforms (velocity spread 1.3e-3 m/s),
    /// since the solved part's gradient is short of `rho g` where the free surface cuts the
    /// kernel.
    ///
    /// There the pressure is solved as `p = p_h + p'`: gravity is balanced by the exact gradient
    /// of `p_h` rather than by the SPH gradient of the solved pressure, and the solve finds `p'`,
    /// with `p' = -p_h` on the free surface (`p = 0`) and the wall's Neumann condition on `v*`
    /// without gravity. A column at rest then has `p' = 0` to rounding. Solved whole, the SPH
    /// gradient of the hydrostatic pressure is not `rho g` where the free surface cuts the
    /// kernel (the symmetric gradient's push `2 p grad C` of [`surface_pressure`]): a column
    /// 0.4 m deep (dx = 0.01 m) then has a pressure gradient 6% above `rho g` after one step,
    /// rises at 5e-3 m/s, and its top rows reach 0.1-0.3 m/s within 400 steps at any step.
    pub fn hydrostatic(&self) -> Option<Vector<D>> {
        (self.walls.is_some()
            && self.params.gravity.norm() > 0.0
            && self.params.free_surface_threshold.is_some())
        .then_some(self.params.hydrostatic_origin)
    }

    /// The capillary time-step limit with coefficient 1, `sqrt(rho h^3 / (2 pi sigma))`.
    pub fn capillary_time(&self) -> f64 {
        let h = self.kernel.h();
        (self.particles.rho0 * h.powi(3) / (2.0 * PI * self.surface_tension.sigma())).sqrt()
    }

    /// One projection step: predictor, pressure solve at `r*`, corrector, optional shifting,
    /// run on a thread of rayon's pool.
    ///
    /// A parallel loop started from a thread outside the pool hands its work to the pool and
    /// sleeps until it is done. A step holds about 190 such loops (the solves' iterations, the
    /// reconstruction's stages), and on the square droplet (1,225 particles) those hand-offs
    /// took a fifth to a third of the run in the kernel's scheduler: `cases/square_droplet.toml`
    /// ran in 10.5 s on 2 cores with each loop handed over and 8.6-8.8 s with the step on a
    /// worker (18.7 s and 14.1 s on one thread), the same output to the bit.
    pub fn step(&mut self) -> Result<StepInfo, SimError> {
        rayon::scope(|_| self.advance())
    }

    /// The step itself: predictor, pressure solve at `r*`, corrector, optional shifting.
    fn advance(&mut self) -> Result<StepInfo, SimError> {
        if self.params.sort_every > 0 && self.step_count.is_multiple_of(self.params.sort_every) {
            self.sort_by_cell();
        }
        let dt = self.time_step();
        let mass = self.particles.mass;
        let rho = self.particles.rho0;
        let volume = self.particles.volume();
        let eps2 = self.eps2();

        let n = self.particles.len();
        let mut buf = std::mem::take(&mut self.workspace.buffers);
        let hydrostatic = self.hydrostatic();
        let gravity = self.params.gravity;
        let p_h = |x: &Vector<D>| hydrostatic.map_or(0.0, |x0| rho * gravity.dot(&(x - x0)));
        // The body force the predictor applies: none where the hydrostatic pressure carries it.
        let body = if hydrostatic.is_some() {
            Vector::<D>::zeros()
        } else {
            gravity
        };

        // Forces at r^n.
        let mut nl = std::mem::take(&mut self.workspace.nl);
        nl.rebuild(&self.particles.pos, &self.kernel, &self.domain);
        let mut wp = std::mem::take(&mut self.workspace.wall_pairs);
        if let Some(walls) = self.walls.as_mut() {
            wp.rebuild(&self.particles.pos, walls, &self.kernel, &self.domain);
        }
        let force_evaluated = !self.reuses_force(dt);
        let force = if !force_evaluated {
            // The particles hand their force to the step; the swap at its end hands it back.
            let p = &mut self.particles;
            std::mem::swap(&mut buf.force.accel, &mut p.surface_accel);
            std::mem::swap(&mut buf.force.curvature, &mut p.curvature);
            std::mem::swap(&mut buf.force.normal, &mut p.normal);
            std::mem::swap(&mut buf.force.jump, &mut p.surface_jump);
            Ok(())
        } else {
            self.force_time = Some(self.time);
            self.force_evaluations += 1;
            self.surface_force(&nl, &mut buf.force)
        };
        force.map_err(|message| SimError::SurfaceTension {
            message,
            step: self.step_count,
            time: self.time,
        })?;
        let op = ViscousOperator::new(
            self.params.viscous_form,
            self.params.viscosity,
            mass,
            rho,
            eps2,
            D,
        );
        let implicit = self.params.viscosity_solver == ViscositySolver::Implicit
            && self.params.viscosity > 0.0;
        buf.wall_visc_diag.clear();
        buf.wall_visc_source.clear();
        if let Some(walls) = self.walls.as_mut()
            && self.params.viscosity > 0.0
        {
            wall_sums::viscous_terms(
                &wp,
                walls,
                &op,
                &self.particles.pos,
                self.params.spacing,
                &mut buf.wall_visc_diag,
                &mut buf.wall_visc_source,
            );
        }
        // The Newtonian form is Morris's pair sum plus the transposed part, kept apart for the
        // implicit predictor, whose solve takes the pair sum only.
        let newtonian = self.params.viscous_form == sph::ViscousForm::Newtonian;
        sph::viscous_acceleration(
            &nl,
            &self.particles.vel,
            if newtonian {
                sph::ViscousForm::Morris
            } else {
                self.params.viscous_form
            },
            self.params.viscosity,
            mass,
            rho,
            eps2,
            &mut buf.visc,
        );
        buf.visc_transposed.clear();
        if newtonian {
            buf.visc_transposed.resize(n, Vector::<D>::zeros());
            sph::add_transposed_stress(
                &nl,
                &self.particles.vel,
                self.params.viscosity,
                volume,
                rho,
                &mut buf.visc_transposed,
            );
            for (a, t) in buf.visc.iter_mut().zip(&buf.visc_transposed) {
                *a += t;
            }
        }
        if !implicit && !buf.wall_visc_diag.is_empty() {
            wall_sums::add_viscous(
                &self.particles.vel,
                &buf.wall_visc_diag,
                &buf.wall_visc_source,
                &mut buf.visc,
            );
        }

        // Predictor: v* = v + dt (nu lap v + a_st + g), the viscous term explicit or implicit
        // (backward Euler, `crate::viscosity`); r* = r + dt v*.
        buf.v_star.clear();
        buf.v_star.extend(
            (0..n).map(|i| self.particles.vel[i] + (buf.visc[i] + buf.force.accel[i] + body) * dt),
        );
        let viscous = if implicit {
            // Incremental pressure correction (Goda 1979): the gradient of an estimate of the
            // new pressure, the last one carried forward at its last rate, is taken out of the
            // right-hand side and added back after the solve, so that the implicit operator acts
            // on the velocity with the pressure applied, as the explicit term does. Without it
            // the square droplet's kinetic-energy peak is 5.8% low at the capillary limit
            // (2.4% with it).
            buf.p_old.clear();
            buf.p_old.extend(
                self.particles
                    .pressure
                    .iter()
                    .zip(&self.particles.pressure_rate)
                    .zip(&self.particles.pos)
                    .map(|((p, r), x)| p + dt * r - p_h(x)),
            );
            buf.wall_known.clear();
            if let Some(walls) = &self.walls {
                buf.wall_known.extend(
                    walls
                        .pressure
                        .iter()
                        .zip(&walls.pos)
                        .map(|(p, x)| p - p_h(x)),
                );
            }
            wall_sums::pressure_gradient(
                GradientForm::Symmetric,
                &nl,
                self.walls.as_ref().map(|_| &wp),
                &buf.p_old,
                &buf.wall_known,
                mass,
                rho,
                &mut buf.grad_p_old,
            );
            buf.visc_rhs.clear();
            buf.visc_rhs.extend((0..n).map(|i| {
                self.particles.vel[i] + (buf.force.accel[i] + body - buf.grad_p_old[i]) * dt
            }));
            // The Newtonian form's transposed part stays explicit (at `v^n`): it is two passes
            // (a gradient, then its divergence), not a pair sum the solve can apply.
            for (b, t) in buf.visc_rhs.iter_mut().zip(&buf.visc_transposed) {
                *b += t * dt;
            }
            // The walls' known part of `L v`, `-s_i`, moves to the right-hand side.
            for (b, s) in buf.visc_rhs.iter_mut().zip(&buf.wall_visc_source) {
                *b -= s * dt;
            }
            for (v, g) in buf.v_star.iter_mut().zip(&buf.grad_p_old) {
                *v -= g * dt;
            }
            // Warm start: the explicit predictor's v*.
            let info = solve_backward_euler(
                &nl,
                &op,
                &buf.wall_visc_diag,
                dt,
                &buf.visc_rhs,
                &mut buf.v_star,
                TOLERANCE,
                MAX_ITERATIONS,
                &mut buf.visc_cg,
            );
            for (v, g) in buf.v_star.iter_mut().zip(&buf.grad_p_old) {
                *v += g * dt;
            }
            info
        } else {
            SolveInfo::default()
        };
        buf.r_star.clear();
        buf.r_star.extend((0..n).map(|i| {
            self.domain
                .wrap_position(self.particles.pos[i] + buf.v_star[i] * dt)
        }));

        // Pressure Poisson equation at r*.
        let mut nl_star = std::mem::take(&mut self.workspace.nl_star);
        nl_star.rebuild(&buf.r_star, &self.kernel, &self.domain);
        let mut wp_star = std::mem::take(&mut self.workspace.wall_pairs_star);
        let n_walls = self.walls.as_ref().map_or(0, |w| w.len());
        if let Some(walls) = self.walls.as_mut() {
            wp_star.rebuild(&buf.r_star, walls, &self.kernel, &self.domain);
        }
        let walls_star = self.walls.as_ref().map(|_| &wp_star);
        let free_surface = match self.params.free_surface_threshold {
            Some(threshold) => {
                sph::position_divergence(&nl_star, volume, &mut buf.div_r);
                if let Some(wp) = walls_star {
                    wall_sums::add_position_divergence(wp, volume, &mut buf.div_r);
                }
                detect_free_surface(&buf.div_r, threshold)
            }
            None => vec![false; n],
        };
        // The pressure is split as p = p_s + q: the surface pressure p_s, known from the force,
        // and q, solved with q = 0 on the free surface (see `projection::surface_pressure`).
        let split = self.params.surface_pressure
            && free_surface.contains(&true)
            && surface_pressure(&buf.force.jump, &mut buf.pressure);
        // The boundary particles' share of the known surface pressure: the fluid's mean away
        // from the band, so that it is smooth across a wall.
        let known_wall = if split {
            surface_pressure_mean(&buf.force.jump).unwrap_or(0.0)
        } else {
            0.0
        };
        buf.wall_known.clear();
        buf.wall_known.resize(n_walls, known_wall);
        if split {
            wall_sums::pressure_gradient(
                GradientForm::Symmetric,
                &nl_star,
                walls_star,
                &buf.pressure,
                &buf.wall_known,
                mass,
                rho,
                &mut buf.v_tmp,
            );
            for (g, v) in buf.v_tmp.iter_mut().zip(&buf.v_star) {
                *g = v - *g * dt;
            }
            if hydrostatic.is_some() {
                buf.v_split.clone_from(&buf.v_tmp);
                buf.p_split.clone_from(&buf.pressure);
            }
            sph::divergence(&nl_star, &buf.v_tmp, volume, &mut buf.div_v);
            if let Some(wp) = walls_star {
                wall_sums::extended_velocity(wp, &buf.v_tmp, &self.kernel, &mut buf.wall_v_star);
                wall_sums::add_divergence(wp, &buf.v_tmp, &buf.wall_v_star, volume, &mut buf.div_v);
            }
        } else {
            buf.pressure.clear();
            buf.pressure.resize(n, 0.0);
            sph::divergence(&nl_star, &buf.v_star, volume, &mut buf.div_v);
            if let Some(wp) = walls_star {
                wall_sums::extended_velocity(wp, &buf.v_star, &self.kernel, &mut buf.wall_v_star);
                wall_sums::add_divergence(
                    wp,
                    &buf.v_star,
                    &buf.wall_v_star,
                    volume,
                    &mut buf.div_v,
                );
            }
        }
        let mut matrix = std::mem::take(&mut self.workspace.matrix);
        matrix.assemble_with_walls(&nl_star, walls_star, &free_surface, mass, rho, eps2);
        buf.wall_rhs.clear();
        if let (Some(wp), Some(walls)) = (walls_star, &self.walls) {
            let known: &[f64] = if split { &buf.pressure } else { &[] };
            // With the hydrostatic split, the particles whose walls take only the normal part of
            // gravity.
            let unsupported = match hydrostatic {
                Some(_) => {
                    wall_sums::unsupported(&nl_star, &free_surface, &mut buf.unsupported);
                    Some((buf.unsupported.as_slice(), gravity))
                }
                None => None,
            };
            wall_sums::pressure_rows(
                wp,
                walls,
                &self.particles.vel,
                &buf.v_star,
                dt,
                known,
                known_wall,
                unsupported,
                mass,
                rho,
                eps2,
                &mut buf.wall_rhs,
            );
        }
        buf.rhs.clear();
        buf.rhs.extend(matrix.particle_of.iter().map(|&i| {
            let i = i as usize;
            if i < n {
                -buf.div_v[i] / dt
            } else {
                buf.wall_rhs[i - n]
            }
        }));
        // The free surface's value of the solved part: `p' = -p_h` there, so that `p = 0`.
        buf.dirichlet.clear();
        if hydrostatic.is_some() {
            buf.dirichlet.extend(
                buf.r_star
                    .iter()
                    .zip(&free_surface)
                    .map(|(x, &fs)| if fs { -p_h(x) } else { 0.0 }),
            );
            matrix.add_dirichlet(
                &nl_star,
                walls_star,
                &buf.dirichlet,
                mass,
                rho,
                eps2,
                &mut buf.rhs,
            );
        }
        // The warm start is the last pressure carried forward at its last rate: 8.8 CG iterations
        // a step instead of 11.3 on the 40k-particle free drop.
        buf.p_unknown.clear();
        buf.p_unknown.extend(matrix.particle_of.iter().map(|&i| {
            let i = i as usize;
            if i < n {
                self.particles.pressure[i] + dt * self.particles.pressure_rate[i]
                    - p_h(&buf.r_star[i])
                    - buf.pressure[i]
            } else {
                let walls = self.walls.as_ref().expect("wall unknowns come from walls");
                walls.pressure[i - n] - p_h(&walls.pos[i - n]) - known_wall
            }
        }));
        let positions: &[Vector<D>] = match &self.walls {
            Some(walls) => {
                buf.all_positions.clear();
                buf.all_positions.extend_from_slice(&buf.r_star);
                buf.all_positions.extend_from_slice(&walls.pos);
                &buf.all_positions
            }
            None => &buf.r_star,
        };
        let poisson = solve(
            &matrix,
            self.params.preconditioner,
            positions,
            self.params.spacing,
            &buf.rhs,
            &mut buf.p_unknown,
            self.params.poisson_tolerance,
            self.params.poisson_max_iterations,
            &mut self.workspace.multigrid,
            &mut buf.cg,
        );
        if matrix.singular {
            // No free surface fixes the pressure level; the symmetric pressure gradient is not
            // blind to that level on a disordered set, and negative pressure clumps particles
            // (the tensile instability), so the level is set to make the smallest pressure zero.
            let p_min = buf.p_unknown.iter().cloned().fold(f64::INFINITY, f64::min);
            buf.p_unknown.iter_mut().for_each(|p| *p -= p_min);
        }
        // A boundary particle without fluid neighbours has no row; its pressure acts on nothing.
        buf.wall_pressure.clear();
        buf.wall_pressure.resize(n_walls, 0.0);
        for (k, &i) in matrix.particle_of.iter().enumerate() {
            let i = i as usize;
            if i < n {
                buf.pressure[i] += buf.p_unknown[k];
            } else {
                buf.wall_pressure[i - n] = known_wall + buf.p_unknown[k];
            }
        }
        for (p, d) in buf.pressure.iter_mut().zip(&buf.dirichlet) {
            *p += d;
        }

        // Corrector: v = v* - dt grad p / rho, r = r^n + dt (v^n + v) / 2 (`vel[i]` still holds
        // v^n until its own update).
        if hydrostatic.is_some() {
            // The solved part `q` in the difference form, added to `v*` or, with the surface
            // pressure, to `v** = v* - dt grad p_s / rho` (see `Simulation::hydrostatic`).
            let base = if split { &buf.v_split } else { &buf.v_star };
            buf.p_unknown.clear();
            buf.p_unknown.extend(
                buf.pressure
                    .iter()
                    .enumerate()
                    .map(|(i, p)| if split { p - buf.p_split[i] } else { *p }),
            );
            buf.wall_known.clear();
            buf.wall_known
                .extend(buf.wall_pressure.iter().map(|p| p - known_wall));
            wall_sums::pressure_gradient(
                GradientForm::Difference,
                &nl_star,
                walls_star,
                &buf.p_unknown,
                &buf.wall_known,
                mass,
                rho,
                &mut buf.v_tmp,
            );
            wall_sums::renormalise_gradient(&nl_star, walls_star, volume, gravity, &mut buf.v_tmp);
            // As a gradient of v*: `v = v* - dt g_eff`.
            for ((g, b), v) in buf.v_tmp.iter_mut().zip(base).zip(&buf.v_star) {
                *g += (v - b) / dt;
            }
        } else {
            wall_sums::pressure_gradient(
                GradientForm::Symmetric,
                &nl_star,
                walls_star,
                &buf.pressure,
                &buf.wall_pressure,
                mass,
                rho,
                &mut buf.v_tmp,
            );
        }
        for i in 0..n {
            let v_new = buf.v_star[i] - buf.v_tmp[i] * dt;
            self.particles.pos[i] = self.domain.wrap_position(
                self.particles.pos[i] + (self.particles.vel[i] + v_new) * (0.5 * dt),
            );
            self.particles.vel[i] = v_new;
        }
        // Back to the whole pressure, `p = p' + p_h`, where it was solved.
        if hydrostatic.is_some() {
            for (p, x) in buf.pressure.iter_mut().zip(&buf.r_star) {
                *p += p_h(x);
            }
            if let Some(walls) = &self.walls {
                for (w, (p, x)) in buf.wall_pressure.iter_mut().zip(&walls.pos).enumerate() {
                    if matrix.unknown_of[n + w].is_some() {
                        *p += p_h(x);
                    }
                }
            }
        }
        let particles = &mut self.particles;
        particles.pressure_rate.resize(n, 0.0);
        for ((rate, new), old) in particles
            .pressure_rate
            .iter_mut()
            .zip(&buf.pressure)
            .zip(&particles.pressure)
        {
            *rate = (new - old) / dt;
        }
        // The particles' previous fields go back to the buffers, to be overwritten next step.
        std::mem::swap(&mut particles.pressure, &mut buf.pressure);
        std::mem::swap(&mut particles.curvature, &mut buf.force.curvature);
        std::mem::swap(&mut particles.normal, &mut buf.force.normal);
        std::mem::swap(&mut particles.surface_accel, &mut buf.force.accel);
        std::mem::swap(&mut particles.surface_jump, &mut buf.force.jump);
        let n_free_surface = free_surface.iter().filter(|&&f| f).count();
        if let Some(walls) = self.walls.as_mut() {
            std::mem::swap(&mut walls.pressure, &mut buf.wall_pressure);
        }
        self.workspace.nl = nl;
        self.workspace.nl_star = nl_star;
        self.workspace.wall_pairs = wp;
        self.workspace.wall_pairs_star = wp_star;
        self.workspace.matrix = matrix;
        self.particles.free_surface = free_surface;

        if let Some(shift) = self.params.shifting {
            self.shift(&shift, dt, &mut buf);
        }
        self.workspace.buffers = buf;
        let in_walls = self
            .walls
            .as_ref()
            .map_or(0, |w| w.count_inside(&self.particles.pos));

        self.time += dt;
        self.step_count += 1;
        self.check_stability(&poisson)
            .map_err(|e| self.with_hole_hint(e))?;
        Ok(StepInfo {
            dt,
            poisson,
            viscous,
            n_free_surface,
            in_walls,
            force_evaluated,
        })
    }

    fn shift(&mut self, params: &ShiftingParams, dt: f64, buf: &mut StepBuffers<D>) {
        let mut nl = std::mem::take(&mut self.workspace.nl_shift);
        nl.rebuild(&self.particles.pos, &self.kernel, &self.domain);
        let mut wp = std::mem::take(&mut self.workspace.wall_pairs_shift);
        buf.wall_shift_gradient.clear();
        if let Some(walls) = self.walls.as_mut() {
            wp.rebuild(&self.particles.pos, walls, &self.kernel, &self.domain);
            wall_sums::shifting_gradient(
                &wp,
                &self.kernel,
                self.params.spacing,
                &mut buf.wall_shift_gradient,
            );
        }
        shift_vectors(
            &nl,
            &self.kernel,
            &self.particles.vel,
            &outer_surface(
                &self.particles.pos,
                &self.particles.free_surface,
                self.params.spacing,
                &self.domain,
            ),
            self.particles.volume(),
            self.params.spacing,
            dt,
            params,
            &buf.wall_shift_gradient,
            &mut buf.shift,
        );
        // The velocity field stays put while the particles move through it, within limits.
        sph::velocity_gradient(
            &nl,
            &self.particles.vel,
            self.particles.volume(),
            &mut buf.grad_v,
        );
        velocity_correction(
            &nl,
            &self.particles.vel,
            &buf.grad_v,
            &buf.shift,
            &self.particles.free_surface,
            &mut buf.shift_dv,
        );
        for i in 0..self.particles.len() {
            self.particles.vel[i] += buf.shift_dv[i];
            self.particles.pos[i] = self
                .domain
                .wrap_position(self.particles.pos[i] + buf.shift[i]);
        }
        self.workspace.nl_shift = nl;
        self.workspace.wall_pairs_shift = wp;
    }

    /// `e` with a hint where the run has no particle shifting and holes have opened inside the
    /// fluid: a strong strain clumps an unshifted lattice into lines along its outflow axis, with
    /// holes beside them, and the surface force at those holes, or the pressure's free surface
    /// at their rims, is what blows such a run up (the benches' free drop at 10k particles with
    /// `rbf`, `docs/performance.md`).
    fn with_hole_hint(&self, mut e: SimError) -> SimError {
        if let SimError::Unstable { why, .. } = &mut e
            && self.params.shifting.is_none()
        {
            let rims = hole_rims(
                &self.particles.pos,
                &self.particles.free_surface,
                self.params.spacing,
                &self.domain,
            );
            if rims > 0 {
                why.push_str(&format!(
                    "; {rims} free-surface particles rim holes inside the fluid, where the flow \
                     has clumped the particles: `numerics.shifting = true` closes such holes"
                ));
            }
        }
        e
    }

    fn check_stability(&self, poisson: &SolveInfo) -> Result<(), SimError> {
        let unstable = |quantity, value: f64, why: String| SimError::Unstable {
            quantity,
            value,
            why,
            step: self.step_count,
            time: self.time,
        };
        if !poisson.relative_residual.is_finite() {
            return Err(unstable(
                "pressure residual",
                poisson.relative_residual,
                "the pressure solve diverged".into(),
            ));
        }
        if let Some(p) = self.particles.pressure.iter().find(|p| !p.is_finite()) {
            return Err(unstable("pressure", *p, "not finite".into()));
        }
        let vmax = self
            .particles
            .vel
            .iter()
            .map(|v| v.norm())
            .fold(
                0.0,
                |a: f64, b| if b.is_nan() { f64::NAN } else { a.max(b) },
            );
        if !vmax.is_finite() {
            return Err(unstable("max speed", vmax, "not finite".into()));
        }
        if vmax > self.params.max_speed {
            return Err(unstable(
                "max speed",
                vmax,
                format!("above the bound {:.3e} m/s", self.params.max_speed),
            ));
        }
        Ok(())
    }

    /// Reorders the particles by cell of the neighbour grid, for memory locality.
    pub fn sort_by_cell(&mut self) {
        let grid = CellGrid::with_domain(&self.particles.pos, self.kernel.support(), &self.domain);
        let order = grid.cell_order().to_vec();
        self.particles.reorder(&order);
    }

    /// The summation density at the current positions (written to the frames).
    pub fn update_density(&mut self) {
        let nl = NeighborList::build(&self.particles.pos, &self.kernel, &self.domain);
        self.particles.density = sph::summation_density(&nl, &self.kernel, self.particles.mass);
    }

    /// Mean pressure over particles within `radius` of the centroid.
    pub fn center_pressure(&self, radius: f64) -> f64 {
        let c = self.particles.centroid();
        let (mut s, mut n) = (0.0, 0usize);
        for (x, p) in self.particles.pos.iter().zip(&self.particles.pressure) {
            if self.domain.wrap_delta(x - c).norm() <= radius {
                s += p;
                n += 1;
            }
        }
        if n == 0 { 0.0 } else { s / n as f64 }
    }
}

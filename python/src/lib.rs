//! The `meniscus` Python module: the interface reconstruction of `meniscus reconstruct` and the
//! time loop of `meniscus run`, with numpy arrays in and out. Glue only: every number comes from
//! the `meniscus` crate, through the same functions as the command line's.

use meniscus::Vector;
use meniscus::case::{self, Case, CaseFile};
use meniscus::interface::options::{PointsError, check_points};
use meniscus::interface::{EvalAt, ReconstructOptions, SolverChoice, reconstruct};
use meniscus::output::Cell;
use meniscus::run::{DIAGNOSTICS, diagnostics_row, equivalent_radius};
use meniscus::solver::Simulation as Sim;
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLikeDyn, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::MutexExt;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Mutex;

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// `v` as an `(N, D)` array.
fn vectors<'py, const D: usize>(
    py: Python<'py>,
    v: &[Vector<D>],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = v.iter().flat_map(|x| x.iter().copied()).collect();
    PyArray1::from_vec(py, flat).reshape([v.len(), D])
}

/// A JSON value as Python objects, through the `json` module (the summary is small).
fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (v.to_string(),))
}

/// The interface of a particle set: per-particle arrays indexed like the input points, and the
/// fit's summary.
#[pyclass(module = "meniscus", frozen, get_all)]
struct Reconstruction {
    /// SPH colour `C_sph` at every particle, shape `(N,)`.
    c_sph: Py<PyArray1<f64>>,
    /// The fitted colour `C_rbf` at every particle, shape `(N,)`.
    c_rbf: Py<PyArray1<f64>>,
    /// Unit outward normal, shape `(N, D)` (zero outside the band).
    normal: Py<PyArray2<f64>>,
    /// Total curvature (`1/R` on a circle, `2/R` on a sphere), shape `(N,)` (zero outside the
    /// band).
    curvature: Py<PyArray1<f64>>,
    /// Whether the particle is in the interface band, shape `(N,)`, bool.
    band: Py<PyArray1<bool>>,
    /// Particles whose curvature is not that of one interface alone, shape `(N,)`, bool.
    unresolved: Py<PyArray1<bool>>,
    /// The fit's data points, shape `(M, D)`.
    data_points: Py<PyArray2<f64>>,
    /// The colour the fit is given at its data points, shape `(M,)`.
    data_values: Py<PyArray1<f64>>,
    /// Number of interfaces fitted.
    interfaces: usize,
    /// The fit's summary: the JSON of `meniscus reconstruct --fit-info`, as a dict.
    fit_info: Py<PyDict>,
}

#[pymethods]
impl Reconstruction {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let info = self.fit_info.bind(py);
        let get = |k: &str| -> PyResult<String> {
            Ok(match info.get_item(k)? {
                Some(v) => v.repr()?.to_string(),
                None => "None".into(),
            })
        };
        Ok(format!(
            "Reconstruction(particles={}, band_particles={}, interfaces={}, mean_kappa={})",
            self.c_sph.bind(py).len()?,
            get("band_particles")?,
            self.interfaces,
            get("mean_kappa")?
        ))
    }
}

fn reconstruct_in<const D: usize>(
    py: Python<'_>,
    pts: Vec<Vector<D>>,
    opts: &ReconstructOptions,
) -> PyResult<Reconstruction> {
    check_points(&pts).map_err(|e| {
        value_error(match e {
            PointsError::TooFew { .. } => format!("points: {e}"),
            _ => e.to_string(),
        })
    })?;
    let params = opts.params().map_err(value_error)?;
    let (rec, seconds) = py.detach(|| {
        let start = std::time::Instant::now();
        let rec = reconstruct(&pts, &params);
        (rec, start.elapsed().as_secs_f64())
    });
    let rec = rec.map_err(|e| value_error(format!("reconstruction failed: {e}")))?;
    let fit_info = json_to_py(py, &rec.fit_info(seconds))?.cast_into::<PyDict>()?;
    Ok(Reconstruction {
        c_sph: PyArray1::from_slice(py, &rec.c_sph).unbind(),
        c_rbf: PyArray1::from_vec(py, rec.c_rbf_at_particles(&pts)).unbind(),
        normal: vectors(py, &rec.normal)?.unbind(),
        curvature: PyArray1::from_slice(py, &rec.kappa).unbind(),
        band: PyArray1::from_slice(py, &rec.in_band).unbind(),
        unresolved: PyArray1::from_slice(py, &rec.unresolved).unbind(),
        data_points: vectors(py, &rec.data_points)?.unbind(),
        data_values: PyArray1::from_slice(py, &rec.data_values).unbind(),
        interfaces: rec.interfaces,
        fit_info: fit_info.unbind(),
    })
}

/// Reconstructs the interface of a particle set, as `meniscus reconstruct` does, with the same
/// numbers.
///
/// Args:
///     points: particle positions, shape (N, 2) or (N, 3), at least 8, finite, no two equal.
///     spacing: particle spacing dx (the nominal volume is dx**D).
///     h_ratio: h / dx, in (0.5, 4].
///     solver: "adaptive" (least-squares conics over patches, the default), "global" (one dense
///         RBF fit) or "local" (a partition of unity of RBF fits).
///     at: where the curvature is evaluated: "interface" (the closest point of the interface)
///         or "particle".
///     eta: smoothing in dx-scaled coordinates, in [0, 1) (None: the calibrated default).
///     discrepancy: choose each fit's smoothing by the discrepancy principle (excludes eta).
///
/// Returns:
///     A Reconstruction: c_sph, c_rbf, normal, curvature, band, unresolved (per particle),
///     data_points, data_values, interfaces and fit_info (the summary of --fit-info).
///
/// Raises:
///     ValueError: bad points or options, or a set with no interface to reconstruct.
#[pyfunction]
#[pyo3(name = "reconstruct", signature = (points, spacing, h_ratio=1.0, solver="adaptive", at="interface", eta=None, discrepancy=false))]
#[allow(clippy::too_many_arguments)]
fn reconstruct_points<'py>(
    py: Python<'py>,
    points: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    spacing: f64,
    h_ratio: f64,
    solver: &str,
    at: &str,
    eta: Option<f64>,
    discrepancy: bool,
) -> PyResult<Reconstruction> {
    let solver = SolverChoice::from_name(solver).ok_or_else(|| {
        value_error(format!(
            "solver = {solver:?}: must be \"adaptive\", \"global\" or \"local\""
        ))
    })?;
    let at = match at {
        "interface" => EvalAt::Interface,
        "particle" => EvalAt::Particle,
        _ => {
            return Err(value_error(format!(
                "at = {at:?}: must be \"interface\" or \"particle\""
            )));
        }
    };
    let opts = ReconstructOptions {
        spacing,
        h_ratio,
        eta,
        discrepancy,
        solver,
        at,
    };
    let view = points.as_array();
    let shape = view.shape().to_vec();
    let flat: Vec<f64> = view.iter().copied().collect();
    match shape[..] {
        [_, 2] => reconstruct_in::<2>(py, to_vectors(&flat), &opts),
        [_, 3] => reconstruct_in::<3>(py, to_vectors(&flat), &opts),
        _ => Err(value_error(format!(
            "points has shape {shape:?}: must be (N, 2) or (N, 3)"
        ))),
    }
}

fn to_vectors<const D: usize>(flat: &[f64]) -> Vec<Vector<D>> {
    flat.chunks_exact(D)
        .map(Vector::<D>::from_column_slice)
        .collect()
}

/// A simulation in 2 or 3 dimensions.
enum AnySim {
    D2(Sim<2>),
    D3(Sim<3>),
}

/// Runs `$body` with `$s` bound to the simulation of either dimension.
macro_rules! with_sim {
    ($sim:expr, $s:ident => $body:expr) => {
        match $sim {
            AnySim::D2($s) => $body,
            AnySim::D3($s) => $body,
        }
    };
}

/// What a `Simulation` keeps between calls.
struct State {
    sim: AnySim,
    name: String,
    end_time: f64,
    /// The centre-pressure radius, from the particles at the start (as `meniscus run`).
    r_center: f64,
    last: Option<[Cell; DIAGNOSTICS.len()]>,
}

impl State {
    fn new<const D: usize>(c: Case<D>, wrap: fn(Sim<D>) -> AnySim) -> Self {
        let sim = c.build();
        let r_center = 0.5 * equivalent_radius(&sim);
        Self {
            sim: wrap(sim),
            name: c.name,
            end_time: c.end_time,
            r_center,
            last: None,
        }
    }

    fn from_case_file(file: &CaseFile, name: &str) -> PyResult<Self> {
        match file.dimension {
            2 => Ok(Self::new(
                file.validate::<2>(name).map_err(value_error)?,
                AnySim::D2,
            )),
            3 => Ok(Self::new(
                file.validate::<3>(name).map_err(value_error)?,
                AnySim::D3,
            )),
            d => Err(value_error(format!("dimension = {d}: must be 2 or 3"))),
        }
    }

    /// One step with the interpreter free for other threads.
    fn step(&mut self, py: Python<'_>) -> PyResult<()> {
        let r_center = self.r_center;
        let row = py.detach(|| {
            with_sim!(&mut self.sim, s => s.step().map(|info| diagnostics_row(s, &info, r_center)))
        });
        self.last = Some(row.map_err(|e| PyRuntimeError::new_err(e.to_string()))?);
        Ok(())
    }

    fn time(&self) -> f64 {
        with_sim!(&self.sim, s => s.time)
    }
}

fn row_dict<'py>(py: Python<'py>, row: &[Cell]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, cell) in DIAGNOSTICS.iter().zip(row) {
        match *cell {
            Cell::Int(v) => d.set_item(name, v)?,
            Cell::Float(v) => d.set_item(name, v)?,
        }
    }
    Ok(d)
}

/// A case being run, one step at a time: `meniscus run` without files.
///
/// Build one with `Simulation.from_file(path)` or `Simulation.from_text(text)`; the case file
/// names the dimension (2 or 3). `step()` and `run()` give the diagnostics of
/// `diagnostics.csv`; the particle fields are numpy arrays (copies).
#[pyclass(module = "meniscus", frozen)]
struct Simulation {
    state: Mutex<State>,
}

impl Simulation {
    fn lock<'a>(&'a self, py: Python<'_>) -> std::sync::MutexGuard<'a, State> {
        // A panic inside a step leaves the state as it was then; reading it is still sound.
        self.state
            .lock_py_attached(py)
            .unwrap_or_else(|e| e.into_inner())
    }

    fn of(state: State) -> Self {
        Self {
            state: Mutex::new(state),
        }
    }
}

#[pymethods]
impl Simulation {
    /// A simulation of the case file at `path`, named after the file unless the case names
    /// itself.
    ///
    /// Raises:
    ///     OSError: the file cannot be read (FileNotFoundError if it does not exist), with the
    ///         command line's message.
    ///     ValueError: a bad case, with the command line's message.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        let file = case::read(&path).map_err(|e| match std::fs::read(&path) {
            // An unreadable file is an OSError (FileNotFoundError, PermissionError, ...) in
            // Python, not a bad case; either way the message is the command line's.
            Err(io) => PyErr::from(std::io::Error::new(io.kind(), e.to_string())),
            Ok(_) => value_error(e),
        })?;
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| "case".into());
        Ok(Self::of(State::from_case_file(&file, &name)?))
    }

    /// A simulation of the case given as TOML text; `name` names it unless the text does.
    ///
    /// Raises:
    ///     ValueError: a bad case, with the command line's message.
    #[staticmethod]
    #[pyo3(signature = (text, name="case"))]
    fn from_text(text: &str, name: &str) -> PyResult<Self> {
        let file = case::parse(text).map_err(value_error)?;
        Ok(Self::of(State::from_case_file(&file, name)?))
    }

    /// Takes one time step and returns its diagnostics: a dict with the columns of
    /// `diagnostics.csv` (step, time, dt, kinetic_energy, ...).
    ///
    /// Raises:
    ///     RuntimeError: the step failed (the solver's message, e.g. an unstable run).
    fn step<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let mut st = self.lock(py);
        st.step(py)?;
        row_dict(py, st.last.as_ref().map_or(&[][..], |r| &r[..]))
    }

    /// Steps until the time `until` (default: the case's end time), as `meniscus run` does;
    /// returns the number of steps taken. Ctrl-C stops it between steps.
    ///
    /// Raises:
    ///     ValueError: `until` is not finite.
    ///     RuntimeError: a step failed (the solver's message).
    #[pyo3(signature = (until=None))]
    fn run(&self, py: Python<'_>, until: Option<f64>) -> PyResult<usize> {
        let mut st = self.lock(py);
        let t_end = until.unwrap_or(st.end_time);
        if !t_end.is_finite() {
            return Err(value_error(format!("until = {t_end}: must be finite")));
        }
        // The end test of `meniscus run`, so that both take the same steps.
        let eps = 1e-9 * t_end;
        let mut steps = 0;
        while st.time() < t_end - eps {
            st.step(py)?;
            steps += 1;
            py.check_signals()?;
        }
        Ok(steps)
    }

    /// The diagnostics of the last step (a dict like `step()`'s), or None before the first.
    #[getter]
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let st = self.lock(py);
        st.last.as_ref().map(|r| row_dict(py, r)).transpose()
    }

    /// Simulated time (s).
    #[getter]
    fn time(&self, py: Python<'_>) -> f64 {
        self.lock(py).time()
    }

    /// Steps taken.
    #[getter]
    fn step_count(&self, py: Python<'_>) -> usize {
        with_sim!(&self.lock(py).sim, s => s.step_count)
    }

    /// Evaluations of the surface force so far: the steps taken, unless the case's
    /// `time.force_interval` holds the force over several of them.
    #[getter]
    fn force_evaluations(&self, py: Python<'_>) -> usize {
        with_sim!(&self.lock(py).sim, s => s.force_evaluations)
    }

    /// The spatial dimension, 2 or 3.
    #[getter]
    fn dimension(&self, py: Python<'_>) -> usize {
        match self.lock(py).sim {
            AnySim::D2(_) => 2,
            AnySim::D3(_) => 3,
        }
    }

    /// The case's name.
    #[getter]
    fn name(&self, py: Python<'_>) -> String {
        self.lock(py).name.clone()
    }

    /// The case's end time (s).
    #[getter]
    fn end_time(&self, py: Python<'_>) -> f64 {
        self.lock(py).end_time
    }

    /// Number of fluid particles.
    fn __len__(&self, py: Python<'_>) -> usize {
        with_sim!(&self.lock(py).sim, s => s.particles.len())
    }

    /// Positions, shape (N, D).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        with_sim!(&self.lock(py).sim, s => vectors(py, &s.particles.pos))
    }

    /// Velocities, shape (N, D).
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        with_sim!(&self.lock(py).sim, s => vectors(py, &s.particles.vel))
    }

    /// Pressure of the last projection, shape (N,).
    #[getter]
    fn pressure<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        with_sim!(&self.lock(py).sim, s => PyArray1::from_slice(py, &s.particles.pressure))
    }

    /// Summation density at the present positions, shape (N,), computed on each access as
    /// `meniscus run` does before a frame (the solver itself does not need it).
    #[getter]
    fn density<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let mut st = self.lock(py);
        with_sim!(&mut st.sim, s => {
            py.detach(|| s.update_density());
            PyArray1::from_slice(py, &s.particles.density)
        })
    }

    /// Curvature used by the surface-tension model, shape (N,) (zero where none).
    #[getter]
    fn curvature<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        with_sim!(&self.lock(py).sim, s => PyArray1::from_slice(py, &s.particles.curvature))
    }

    /// Interface normal used by the surface-tension model, shape (N, D) (zero where none).
    #[getter]
    fn normal<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        with_sim!(&self.lock(py).sim, s => vectors(py, &s.particles.normal))
    }

    /// Free-surface flag of the last projection, shape (N,), bool.
    #[getter]
    fn free_surface<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        with_sim!(&self.lock(py).sim, s => PyArray1::from_slice(py, &s.particles.free_surface))
    }

    /// Permanent particle numbers, shape (N,), uint32: the particles are reordered in memory
    /// from time to time, and `id` follows each one.
    #[getter]
    fn id<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        with_sim!(&self.lock(py).sim, s => PyArray1::from_slice(py, &s.particles.id))
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let st = self.lock(py);
        let (n, steps) = with_sim!(&st.sim, s => (s.particles.len(), s.step_count));
        let d = match st.sim {
            AnySim::D2(_) => 2,
            AnySim::D3(_) => 3,
        };
        format!(
            "Simulation(name={:?}, dimension={d}, particles={n}, step_count={steps}, time={:e})",
            st.name,
            st.time()
        )
    }
}

/// meniscus: SPH with surface tension from an RBF-reconstructed interface.
///
/// `reconstruct(points, spacing)` gives a particle set's interface (normals and curvature);
/// `Simulation` runs a case file one step at a time. Both give the numbers of the command line.
#[pymodule]
#[pyo3(name = "meniscus")]
fn meniscus_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(reconstruct_points, m)?)?;
    m.add_class::<Reconstruction>()?;
    m.add_class::<Simulation>()?;
    m.add("DIAGNOSTICS", DIAGNOSTICS.to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

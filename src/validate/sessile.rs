//! The sessile-drop studies: a drop without gravity on a no-slip plane, 2D or 3D, relaxes to the
//! circular or spherical cap of the wall's contact angle; its angle is measured from the cap's
//! height and base and from a circle or sphere fitted to its interface, and its pressure against
//! `(D - 1) sigma / R` with `R` the radius of the cap of that angle and the drop's area or volume.

use super::{Row, StudyOutput, ValidateOptions, quiet};
use crate::Vector;
use crate::case::{self, Case};
use crate::interface::{self, Reconstruction, ReconstructionParams};
use crate::kernel::{AnyKernel, Kernel};
use crate::plot::{self, Series};
use crate::run::run;
use crate::walls::{Slip, Walls, wetting};
use std::fmt::Write as _;

/// One sessile-drop run.
#[derive(Clone, Copy, Debug)]
pub struct SessileSpec {
    /// The wall's contact angle, degrees.
    pub angle: f64,
    /// `rbf` or `morris`.
    pub model: &'static str,
    /// Particle spacing, m.
    pub dx: f64,
    /// The drop's area or volume in particles (`A / dx^2`, `V / dx^3`).
    pub cells: f64,
    /// Viscosity, Pa s.
    pub viscosity: f64,
    /// Simulated time, s.
    pub end: f64,
    /// The angle, degrees, of the cap whose base the released rectangle has: `angle` for a drop
    /// released near its equilibrium, another to see the contact line move.
    pub released_as: f64,
    /// The plane's tangential condition.
    pub slip: Slip,
}

/// `sigma` and `rho` of the study.
pub const SIGMA: f64 = 0.05;
const RHO: f64 = 1000.0;

/// The radius of the circular cap of contact angle `theta` (radians) and area `area`:
/// `A = R^2 (theta - sin theta cos theta)`.
pub fn cap_radius(theta: f64, area: f64) -> f64 {
    cap_radius_in::<2>(theta, area)
}

/// The contact angle (radians) of the cap of size `size` (area in 2D, volume in 3D) on a base of
/// half-width or radius `a`: the size over `a^D` grows with the angle, solved by bisection.
pub fn cap_angle_on_base<const D: usize>(size: f64, a: f64) -> f64 {
    let ratio = |theta: f64| {
        let r = a / theta.sin();
        size_of_cap::<D>(theta, r) / a.powi(D as i32)
    };
    let target = size / a.powi(D as i32);
    let (mut lo, mut hi) = (1e-6, std::f64::consts::PI - 1e-6);
    if !(target > ratio(lo) && target < ratio(hi)) {
        return f64::NAN;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if ratio(mid) < target {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

/// The area (2D) or volume (3D) of the cap of contact angle `theta` and radius `r`:
/// `r^2 (theta - sin theta cos theta)`, `pi r^3 (2 - 3 cos theta + cos^3 theta) / 3`.
pub fn size_of_cap<const D: usize>(theta: f64, r: f64) -> f64 {
    if D == 2 {
        r * r * (theta - theta.sin() * theta.cos())
    } else {
        let c = theta.cos();
        std::f64::consts::PI * r.powi(3) * (2.0 - 3.0 * c + c * c * c) / 3.0
    }
}

/// The radius of the cap of `theta` and size `size` (area in 2D, volume in 3D), from
/// [`size_of_cap`] of the unit radius.
pub fn cap_radius_in<const D: usize>(theta: f64, size: f64) -> f64 {
    let ratio = size / size_of_cap::<D>(theta, 1.0);
    if D == 2 { ratio.sqrt() } else { ratio.cbrt() }
}

impl SessileSpec {
    /// The spec of a drop released near its equilibrium (as the cap of `angle`) on a no-slip
    /// plane.
    pub fn new(angle: f64, model: &'static str, dx: f64, cells: f64, end: f64) -> Self {
        Self {
            angle,
            model,
            dx,
            cells,
            viscosity: 0.1,
            end,
            released_as: angle,
            slip: Slip::NoSlip,
        }
    }

    /// The case: a rectangle (2D) or a square box (3D) of the base of the cap of `released_as`
    /// and the drop's area or volume on the plane through the origin normal to the last axis,
    /// with the contact angle `angle`, implicit viscosity.
    pub fn case<const D: usize>(&self) -> Case<D> {
        let theta = self.released_as.to_radians();
        let size = self.cells * self.dx.powi(D as i32);
        let r = cap_radius_in::<D>(theta, size);
        let base = 2.0 * r * theta.sin();
        // In 3D the square's side gives the base's area.
        let side = if D == 2 {
            base
        } else {
            0.5 * base * std::f64::consts::PI.sqrt()
        };
        let across = (side / self.dx).round().max(4.0);
        let up = (self.cells / across.powi(D as i32 - 1)).round().max(4.0);
        let (w, h) = (across * self.dx, up * self.dx);
        let half = 0.5 * w.max(2.0 * r) + 40.0 * self.dx;
        let vector = |across: f64, up: f64| {
            let mut v = vec![across; D - 1];
            v.push(up);
            format!("{v:?}")
        };
        let text = format!(
            r#"
dimension = {D}
[fluid]
density = {RHO:e}
viscosity = {mu:e}
surface_tension = {SIGMA:e}
[particles]
spacing = {dx:e}
shape = {{ kind = "rectangle", center = {centre}, size = {size} }}
[[walls]]
kind = "plane"
point = {origin}
normal = {normal}
min = {lo}
max = {hi}
slip = "{slip}"
contact_angle = {angle:e}
[surface_tension]
model = "{model}"
[numerics]
viscosity_solver = "implicit"
[time]
end = {end:e}
max_dt = {max_dt:e}
"#,
            mu = self.viscosity,
            dx = self.dx,
            centre = vector(0.0, 0.5 * h),
            size = vector(w, h),
            origin = vector(0.0, 0.0),
            normal = vector(0.0, 1.0),
            lo = vector(-half, -10.0 * self.dx),
            hi = vector(half, 0.0),
            angle = self.angle,
            model = self.model,
            slip = self.slip.case_name(),
            end = self.end,
            max_dt = self.end / 100.0,
        );
        case::parse(&text)
            .and_then(|c| c.validate::<D>("validate"))
            .expect("the sessile-drop cases are valid")
    }
}

/// What is measured of a drop on the plane through the origin normal to the last axis (`y = 0`
/// in 2D, `z = 0` in 3D).
#[derive(Clone, Copy, Debug)]
pub struct CapShape<const D: usize> {
    /// Height of the `C_rbf = C_I` interface above the wall, m.
    pub height: f64,
    /// Its base: the distance between its crossings of the wall (2D), or twice the mean distance
    /// of its contact line from the line's centroid (3D), m.
    pub base: f64,
    /// The angle of the cap through that height and base, `2 atan(2 H / B)`, degrees.
    pub angle_shape: f64,
    /// The angle of the cap of the drop's area or volume (its particles' `N dx^D`) on that base,
    /// degrees.
    pub angle_volume: f64,
    /// The angle of the circle or sphere fitted to the interface more than a kernel support above
    /// the wall (`cos theta = -z_c / R`), degrees; NaN, with the radius and centre, where the
    /// cap is lower than that.
    pub angle_fit: f64,
    /// That circle's or sphere's radius, m.
    pub radius_fit: f64,
    /// Its centre, m.
    pub centre_fit: Vector<D>,
}

/// The points of a reconstructed interface that the cap's measure reads.
pub trait CapInterface<const D: usize> {
    /// The interface's vertices on a grid of `grid_spacing` (the contour's in 2D, the
    /// triangulated level set's in 3D), and the points where it crosses the plane through the
    /// origin normal to the last axis.
    fn cap_points(&self, grid_spacing: f64) -> (Vec<Vector<D>>, Vec<Vector<D>>);
}

/// Where the segment `a`-`b` crosses the plane normal to the last axis through the origin.
fn crossing<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> Option<Vector<D>> {
    let up = D - 1;
    ((a[up] >= 0.0) != (b[up] >= 0.0)).then(|| a + (b - a) * (a[up] / (a[up] - b[up])))
}

impl CapInterface<2> for Reconstruction<2> {
    fn cap_points(&self, grid_spacing: f64) -> (Vec<Vector<2>>, Vec<Vector<2>>) {
        let contour = self.contour(grid_spacing);
        let (mut vertices, mut crossings) = (Vec::new(), Vec::new());
        for line in &contour.polylines {
            let pts = &line.points;
            let n = pts.len();
            let segments = if line.closed { n } else { n.saturating_sub(1) };
            crossings.extend((0..segments).filter_map(|k| crossing(&pts[k], &pts[(k + 1) % n])));
            vertices.extend_from_slice(pts);
        }
        (vertices, crossings)
    }
}

impl CapInterface<3> for Reconstruction<3> {
    fn cap_points(&self, grid_spacing: f64) -> (Vec<Vector<3>>, Vec<Vector<3>>) {
        let surface = self.surface(grid_spacing);
        let v = &surface.vertices;
        // Each edge is met from both of its triangles, which weighs the contact line evenly.
        let crossings = surface
            .triangles
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
            .filter_map(|(a, b)| crossing(&v[a], &v[b]))
            .collect();
        (surface.vertices, crossings)
    }
}

/// The cap of the particles `pos` on the plane of `walls` through the origin normal to the last
/// axis: the interface is reconstructed with the fluid's mirror particles, a measure that does
/// not know the wall's angle.
pub fn measure_cap<const D: usize>(
    pos: &[Vector<D>],
    walls: &Walls<D>,
    params: &ReconstructionParams,
) -> Option<CapShape<D>>
where
    Reconstruction<D>: CapInterface<D>,
{
    let support = AnyKernel::new(params.kernel, params.h, D).support();
    let mut all = pos.to_vec();
    all.extend(wetting::mirror_particles(walls, pos, support));
    let rec = interface::reconstruct(&all, params).ok()?;
    let (vertices, crossings) = rec.cap_points(params.spacing / 4.0);
    let up = D - 1;
    let height = vertices.iter().map(|p| p[up]).fold(0.0f64, f64::max);
    let arc: Vec<Vector<D>> = vertices.into_iter().filter(|p| p[up] > support).collect();
    if crossings.len() < 2 {
        return None;
    }
    let base = if D == 2 {
        let lo = crossings.iter().map(|c| c[0]).fold(f64::INFINITY, f64::min);
        let hi = crossings
            .iter()
            .map(|c| c[0])
            .fold(f64::NEG_INFINITY, f64::max);
        hi - lo
    } else {
        let centroid = crossings.iter().sum::<Vector<D>>() / crossings.len() as f64;
        2.0 * crossings.iter().map(|c| (c - centroid).norm()).sum::<f64>() / crossings.len() as f64
    };
    // A cap lower than a support above the wall has no arc to fit.
    let (centre, radius) = if arc.len() > D {
        fit_sphere(&arc)
    } else {
        None
    }
    .unwrap_or((Vector::<D>::repeat(f64::NAN), f64::NAN));
    let size = pos.len() as f64 * params.spacing.powi(D as i32);
    Some(CapShape {
        height,
        base,
        angle_shape: (2.0 * (2.0 * height / base).atan()).to_degrees(),
        angle_volume: cap_angle_on_base::<D>(size, 0.5 * base).to_degrees(),
        angle_fit: (-centre[up] / radius).clamp(-1.0, 1.0).acos().to_degrees(),
        radius_fit: radius,
        centre_fit: centre,
    })
}

/// The least-squares circle or sphere through `pts` (Kasa: `|x|^2 + a . x + c = 0` by linear
/// least squares): centre and radius.
fn fit_sphere<const D: usize>(pts: &[Vector<D>]) -> Option<(Vector<D>, f64)> {
    let mut m = nalgebra::DMatrix::<f64>::zeros(D + 1, D + 1);
    let mut r = nalgebra::DVector::<f64>::zeros(D + 1);
    for p in pts {
        let row = nalgebra::DVector::from_iterator(D + 1, p.iter().copied().chain([1.0]));
        m += &row * row.transpose();
        r += &row * -p.norm_squared();
    }
    let s = m.lu().solve(&r)?;
    let centre = Vector::<D>::from_fn(|i, _| -0.5 * s[i]);
    let r2 = centre.norm_squared() - s[D];
    (r2 > 0.0).then(|| (centre, r2.sqrt()))
}

/// The outcome of one sessile-drop run.
#[derive(Clone, Debug)]
pub struct SessileResult<const D: usize> {
    pub spec: SessileSpec,
    /// The final shape (`None` if its interface could not be reconstructed).
    pub shape: Option<CapShape<D>>,
    /// The radius of the cap of the wall's angle and the drop's area or volume, m.
    pub radius: f64,
    /// The mean pressure of the particles more than a kernel support inside the fitted circle
    /// or sphere and more than a support above the wall (at any height where none is), Pa.
    pub pressure: f64,
    /// Largest number of particles inside the wall in any step.
    pub in_walls: usize,
    /// Largest speed at the end, m/s.
    pub final_speed: f64,
    pub steps: usize,
    pub summary: crate::run::RunSummary,
}

/// Runs `spec` and measures its final cap.
pub fn run_sessile<const D: usize>(
    spec: &SessileSpec,
    dir: &std::path::Path,
) -> std::io::Result<SessileResult<D>>
where
    Reconstruction<D>: CapInterface<D>,
{
    let case = spec.case::<D>();
    let walls = case.walls.clone().expect("the case has its floor");
    let params = case.reconstruction;
    let mut last: Vec<Vector<D>> = Vec::new();
    let mut pressure: Vec<f64> = Vec::new();
    let (mut in_walls, mut final_speed) = (0usize, 0.0);
    let summary = run(&case, &quiet(dir), |sim, info| {
        in_walls = in_walls.max(info.in_walls);
        last.clone_from(&sim.particles.pos);
        pressure.clone_from(&sim.particles.pressure);
        final_speed = sim.particles.max_speed();
    })
    .map_err(std::io::Error::other)?;
    let shape = measure_cap(&last, &walls, &params);
    let support = AnyKernel::new(params.kernel, params.h, D).support();
    let theta = spec.angle.to_radians();
    let size = last.len() as f64 * spec.dx.powi(D as i32);
    let radius = cap_radius_in::<D>(theta, size);
    let inner: Vec<f64> = match shape {
        Some(s) => {
            let (centre, r) = (s.centre_fit, s.radius_fit);
            let inside = |floor: f64| -> Vec<f64> {
                last.iter()
                    .zip(&pressure)
                    .filter(|(x, _)| (*x - centre).norm() < r - support && x[D - 1] > floor)
                    .map(|(_, p)| *p)
                    .collect()
            };
            // A small drop (a 3D cap of R/dx 6) has no particle a support inside its interface
            // and a support above the wall; the pressure at rest is uniform down to the wall.
            let away = inside(support);
            if away.is_empty() { inside(0.0) } else { away }
        }
        None => Vec::new(),
    };
    let mean = if inner.is_empty() {
        f64::NAN
    } else {
        inner.iter().sum::<f64>() / inner.len() as f64
    };
    Ok(SessileResult {
        spec: *spec,
        shape,
        radius,
        pressure: mean,
        in_walls,
        final_speed,
        steps: summary.steps,
        summary,
    })
}

/// The study's angles, degrees.
pub const ANGLES: [f64; 5] = [30.0, 60.0, 90.0, 120.0, 150.0];

/// The 2D study: every angle of [`ANGLES`] with both models.
pub fn sessile(opts: &ValidateOptions) -> std::io::Result<StudyOutput> {
    let (dx, cells) = if opts.quick {
        (2.0e-4, 240.0)
    } else {
        (1.0e-4, 800.0)
    };
    sessile_in::<2>(opts, "sessile", dx, cells, 0.1)
}

/// The 3D study: every angle of [`ANGLES`] with both models (R/dx 6 at 90 degrees quick, 10
/// without `--quick`).
pub fn sessile_3d(opts: &ValidateOptions) -> std::io::Result<StudyOutput> {
    let (dx, cells) = if opts.quick {
        (3.0e-4, 450.0)
    } else {
        (1.8e-4, 2100.0)
    };
    sessile_in::<3>(opts, "sessile_3d", dx, cells, 0.1)
}

fn sessile_in<const D: usize>(
    opts: &ValidateOptions,
    study: &str,
    dx: f64,
    cells: f64,
    end: f64,
) -> std::io::Result<StudyOutput>
where
    Reconstruction<D>: CapInterface<D>,
{
    let mut out = StudyOutput::default();
    let runs = opts.out_dir.join("runs");
    let viscosity = 0.1;
    let (shape, fitted, jump, size) = if D == 2 {
        ("a rectangle", "circle", "sigma / R", "area")
    } else {
        ("a square box", "sphere", "2 sigma / R", "volume")
    };
    let _ = writeln!(
        out.report,
        "## Sessile drop ({D}D)\n\nA {D}D drop of {cells:.0} particles (dx = {dx:e} m, rho = {RHO}, sigma = {SIGMA}, mu = {viscosity}), no gravity, released as {shape} of the cap's base and {size} on a no-slip plane, to t = {end} s. Angles from the final `C_rbf = 0.5` interface (reconstructed with the mirror particles): from the cap through its height and base, `2 atan(2H/B)`, and from the {fitted} fitted to it above one kernel support; pressure inside against `{jump}`, `R` the cap of the wall's angle with the drop's {size}.\n\n| contact angle | model | angle from H, B | angle from the {size} on the base | angle of the fitted {fitted} | fitted R / R | pressure / ({jump}) | particles in the wall | final largest speed (m/s) |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    let mut series: Vec<Series> = Vec::new();
    for model in super::MODELS {
        let mut points = Vec::new();
        for angle in ANGLES {
            let spec = SessileSpec {
                viscosity,
                ..SessileSpec::new(angle, model, dx, cells, end)
            };
            let r = match run_sessile::<D>(&spec, &runs) {
                Ok(r) => r,
                Err(e) => {
                    // A run that blows up is a result of the study, not the end of it.
                    let _ = writeln!(out.report, "| {angle:.0} | {model} | {e} | | | | | | |");
                    continue;
                }
            };
            out.cost.add_run(&r.summary);
            let laplace = (D - 1) as f64 * SIGMA / r.radius;
            let nan = f64::NAN;
            let (a_shape, a_volume, a_fit, rr) = r.shape.map_or((nan, nan, nan, nan), |s| {
                (
                    s.angle_shape,
                    s.angle_volume,
                    s.angle_fit,
                    s.radius_fit / r.radius,
                )
            });
            let _ = writeln!(
                out.report,
                "| {angle:.0} | {model} | {a_shape:.1} | {a_volume:.1} | {a_fit:.1} | {rr:.3} | {:.3} | {} | {:.2e} |",
                r.pressure / laplace,
                r.in_walls,
                r.final_speed
            );
            points.push((angle, a_shape));
            for (quantity, simulated, analytic) in [
                ("contact_angle_shape", a_shape, angle),
                ("contact_angle_volume", a_volume, angle),
                ("contact_angle_fit", a_fit, angle),
                ("pressure", r.pressure, laplace),
            ] {
                out.rows.push(Row {
                    study: study.into(),
                    model: model.into(),
                    case: format!("theta{angle:.0}"),
                    resolution: r.radius / dx,
                    quantity: quantity.into(),
                    simulated,
                    analytic,
                });
            }
        }
        series.push(Series {
            name: model.into(),
            points,
            markers: true,
        });
    }
    series.push(Series {
        name: "wall's contact angle".into(),
        points: vec![(0.0, 0.0), (180.0, 180.0)],
        markers: false,
    });
    let fig = opts.out_dir.join(format!("{study}_angles.png"));
    plot::lines(
        &fig,
        &format!("Sessile drop ({D}D): equilibrium contact angle"),
        "contact angle of the wall (degrees)",
        "angle of the drop, from H and B (degrees)",
        &series,
        false,
        false,
    )
    .map_err(std::io::Error::other)?;
    out.figures.push(fig);
    let _ = writeln!(out.report);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn the_cap_radius_gives_the_half_disc_and_the_circle() {
        let a = PI * 0.5;
        assert!((cap_radius(PI / 2.0, a) - 1.0).abs() < 1e-12);
        assert!((cap_radius(PI, PI) - 1.0).abs() < 1e-12);
        assert!((cap_radius_in::<3>(PI / 2.0, 2.0 * PI / 3.0) - 1.0).abs() < 1e-12);
        assert!((cap_radius_in::<3>(PI, 4.0 * PI / 3.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_angle_on_a_base_inverts_the_cap() {
        for angle in [20.0f64, 60.0, 90.0, 120.0, 160.0] {
            let theta = angle.to_radians();
            let r = 1.3;
            let a = r * theta.sin();
            let area = size_of_cap::<2>(theta, r);
            let volume = size_of_cap::<3>(theta, r);
            assert!((cap_radius(theta, area) - r).abs() < 1e-12);
            assert!((cap_radius_in::<3>(theta, volume) - r).abs() < 1e-12);
            assert!(
                (cap_angle_on_base::<2>(area, a) - theta).abs() < 1e-9,
                "{angle}"
            );
            assert!(
                (cap_angle_on_base::<3>(volume, a) - theta).abs() < 1e-9,
                "{angle}"
            );
        }
        assert!(
            cap_angle_on_base::<3>(1.0, 10.0).is_nan() || cap_angle_on_base::<3>(1.0, 10.0) < 0.01
        );
    }
}

//! The sessile-drop study: a 2D drop without gravity on a no-slip plane relaxes to the circular
//! cap of the wall's contact angle; its angle is measured from the cap's height and base and from
//! a circle fitted to its interface, and its pressure against `sigma / R` with `R` the radius of
//! the cap of that angle and the drop's area.

use super::{Row, StudyOutput, ValidateOptions, quiet};
use crate::Vector;
use crate::case::{self, Case};
use crate::interface::{self, ReconstructionParams};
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
    /// The drop's area in particles (`A / dx^2`).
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
    (area / (theta - theta.sin() * theta.cos())).sqrt()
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

    /// The case: a rectangle of the base of the cap of `released_as` and the drop's area on the
    /// plane `y = 0`, with the contact angle `angle`, implicit viscosity.
    pub fn case(&self) -> Case<2> {
        let theta = self.released_as.to_radians();
        let area = self.cells * self.dx * self.dx;
        let r = cap_radius(theta, area);
        let base = 2.0 * r * theta.sin();
        let across = (base / self.dx).round().max(4.0);
        let up = (self.cells / across).round().max(4.0);
        let (w, h) = (across * self.dx, up * self.dx);
        let half = 0.5 * w.max(2.0 * r) + 40.0 * self.dx;
        let text = format!(
            r#"
dimension = 2
[fluid]
density = {RHO:e}
viscosity = {mu:e}
surface_tension = {SIGMA:e}
[particles]
spacing = {dx:e}
shape = {{ kind = "rectangle", center = [0.0, {cy:e}], size = [{w:e}, {h:e}] }}
[[walls]]
kind = "plane"
point = [0.0, 0.0]
normal = [0.0, 1.0]
min = [{lo:e}, {bottom:e}]
max = [{half:e}, 0.0]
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
            cy = 0.5 * h,
            lo = -half,
            bottom = -10.0 * self.dx,
            angle = self.angle,
            model = self.model,
            slip = self.slip.case_name(),
            end = self.end,
            max_dt = self.end / 100.0,
        );
        case::parse(&text)
            .and_then(|c| c.validate::<2>("validate"))
            .expect("the sessile-drop cases are valid")
    }
}

/// What is measured of a drop on the plane `y = 0`.
#[derive(Clone, Copy, Debug, Default)]
pub struct CapShape {
    /// Height of the `C_rbf = C_I` interface above the wall, m.
    pub height: f64,
    /// Its base: the distance between its crossings of the wall, m.
    pub base: f64,
    /// The angle of the circular cap through that height and base, `2 atan(2 H / B)`, degrees.
    pub angle_shape: f64,
    /// The angle of the circle fitted to the interface more than a kernel support above the
    /// wall (`cos theta = -y_c / R`), degrees.
    pub angle_fit: f64,
    /// That circle's radius, m.
    pub radius_fit: f64,
    /// That circle's centre, m.
    pub centre_fit: Vector<2>,
}

/// The cap of the particles `pos` on the plane `y = 0` of `walls`: the interface is
/// reconstructed with the fluid's mirror particles, a measure that does not know the wall's angle.
pub fn measure_cap(
    pos: &[Vector<2>],
    walls: &Walls<2>,
    params: &ReconstructionParams,
) -> Option<CapShape> {
    let support = AnyKernel::new(params.kernel, params.h, 2).support();
    let mut all = pos.to_vec();
    all.extend(wetting::mirror_particles(walls, pos, support));
    let rec = interface::reconstruct(&all, params).ok()?;
    let contour = rec.contour(params.spacing / 4.0);
    let (mut height, mut crossings, mut arc) = (0.0f64, Vec::new(), Vec::new());
    for line in &contour.polylines {
        let pts = &line.points;
        let n = pts.len();
        let segments = if line.closed { n } else { n.saturating_sub(1) };
        for k in 0..segments {
            let (a, b) = (pts[k], pts[(k + 1) % n]);
            if (a[1] >= 0.0) != (b[1] >= 0.0) {
                let s = a[1] / (a[1] - b[1]);
                crossings.push(a[0] + s * (b[0] - a[0]));
            }
        }
        for p in pts {
            height = height.max(p[1]);
            if p[1] > support {
                arc.push(*p);
            }
        }
    }
    let lo = crossings.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = crossings.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if crossings.len() < 2 || arc.len() < 3 {
        return None;
    }
    let base = hi - lo;
    let (centre, radius) = fit_circle(&arc)?;
    Some(CapShape {
        height,
        base,
        angle_shape: (2.0 * (2.0 * height / base).atan()).to_degrees(),
        angle_fit: (-centre[1] / radius).clamp(-1.0, 1.0).acos().to_degrees(),
        radius_fit: radius,
        centre_fit: centre,
    })
}

/// The least-squares circle through `pts` (Kasa: `x^2 + y^2 + a x + b y + c = 0` by linear least
/// squares): centre and radius.
fn fit_circle(pts: &[Vector<2>]) -> Option<(Vector<2>, f64)> {
    let mut m = nalgebra::Matrix3::<f64>::zeros();
    let mut r = nalgebra::Vector3::<f64>::zeros();
    for p in pts {
        let row = nalgebra::Vector3::new(p[0], p[1], 1.0);
        let rhs = -(p[0] * p[0] + p[1] * p[1]);
        m += row * row.transpose();
        r += row * rhs;
    }
    let s = m.lu().solve(&r)?;
    let centre = Vector::<2>::new(-0.5 * s[0], -0.5 * s[1]);
    let r2 = centre.norm_squared() - s[2];
    (r2 > 0.0).then(|| (centre, r2.sqrt()))
}

/// The outcome of one sessile-drop run.
#[derive(Clone, Debug)]
pub struct SessileResult {
    pub spec: SessileSpec,
    /// The final shape (`None` if its interface could not be reconstructed).
    pub shape: Option<CapShape>,
    /// The radius of the cap of the wall's angle and the drop's area, m.
    pub radius: f64,
    /// The mean pressure of the particles more than a kernel support inside the fitted circle
    /// and above the wall, Pa.
    pub pressure: f64,
    /// Largest number of particles inside the wall in any step.
    pub in_walls: usize,
    /// Largest speed at the end, m/s.
    pub final_speed: f64,
    pub steps: usize,
    pub summary: crate::run::RunSummary,
}

/// Runs `spec` and measures its final cap.
pub fn run_sessile(spec: &SessileSpec, dir: &std::path::Path) -> std::io::Result<SessileResult> {
    let case = spec.case();
    let walls = case.walls.clone().expect("the case has its floor");
    let params = case.reconstruction;
    let mut last: Vec<Vector<2>> = Vec::new();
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
    let support = AnyKernel::new(params.kernel, params.h, 2).support();
    let theta = spec.angle.to_radians();
    let area = last.len() as f64 * spec.dx * spec.dx;
    let radius = cap_radius(theta, area);
    let inner: Vec<f64> = match shape {
        Some(s) => {
            let (centre, r) = (s.centre_fit, s.radius_fit);
            last.iter()
                .zip(&pressure)
                .filter(|(x, _)| (*x - centre).norm() < r - support && x[1] > support)
                .map(|(_, p)| *p)
                .collect()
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

/// The study: every angle of [`ANGLES`] with both models.
pub fn sessile(opts: &ValidateOptions) -> std::io::Result<StudyOutput> {
    let mut out = StudyOutput::default();
    let runs = opts.out_dir.join("runs");
    let (dx, cells, end) = if opts.quick {
        (2.0e-4, 240.0, 0.1)
    } else {
        (1.0e-4, 800.0, 0.1)
    };
    let viscosity = 0.1;
    let _ = writeln!(
        out.report,
        "## Sessile drop\n\nA 2D drop of {cells:.0} particles (dx = {dx:e} m, rho = {RHO}, sigma = {SIGMA}, mu = {viscosity}), no gravity, released as a rectangle of the cap's base and area on a no-slip plane, to t = {end} s. Angles from the final `C_rbf = 0.5` interface (reconstructed with the mirror particles): from the cap through its height and base, `2 atan(2H/B)`, and from the circle fitted to it above one kernel support; pressure inside against `sigma / R`, `R` the cap of the wall's angle with the drop's area.\n\n| contact angle | model | angle from H, B | angle of the fitted circle | fitted R / R | pressure / (sigma / R) | particles in the wall | final largest speed (m/s) |\n| --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    let mut series: Vec<Series> = Vec::new();
    for model in super::MODELS {
        let mut points = Vec::new();
        for angle in ANGLES {
            let spec = SessileSpec {
                viscosity,
                ..SessileSpec::new(angle, model, dx, cells, end)
            };
            let r = match run_sessile(&spec, &runs) {
                Ok(r) => r,
                Err(e) => {
                    // A run that blows up is a result of the study, not the end of it.
                    let _ = writeln!(out.report, "| {angle:.0} | {model} | {e} | | | | | |");
                    continue;
                }
            };
            out.cost.add_run(&r.summary);
            let laplace = SIGMA / r.radius;
            let (a_shape, a_fit, rr) = r.shape.map_or((f64::NAN, f64::NAN, f64::NAN), |s| {
                (s.angle_shape, s.angle_fit, s.radius_fit / r.radius)
            });
            let _ = writeln!(
                out.report,
                "| {angle:.0} | {model} | {a_shape:.1} | {a_fit:.1} | {rr:.3} | {:.3} | {} | {:.2e} |",
                r.pressure / laplace,
                r.in_walls,
                r.final_speed
            );
            points.push((angle, a_shape));
            for (quantity, simulated, analytic) in [
                ("contact_angle_shape", a_shape, angle),
                ("contact_angle_fit", a_fit, angle),
                ("pressure", r.pressure, laplace),
            ] {
                out.rows.push(Row {
                    study: "sessile".into(),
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
    let fig = opts.out_dir.join("sessile_angles.png");
    plot::lines(
        &fig,
        "Sessile drop: equilibrium contact angle",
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
    }
}

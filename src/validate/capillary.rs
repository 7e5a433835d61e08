//! The capillary-rise study: in a 2D tank under gravity, two vertical plates of contact angle
//! `theta` dip into a wide reservoir, and the liquid between them rises until its weight above the
//! reservoir's level balances the pull of the two contact lines. Per unit depth the lifted area is
//! exactly `A = 2 sigma cos(theta) / (rho g)` (Jurin's law in 2D: the vertical force balance on the
//! liquid between the plates, whatever the gap and the meniscus's shape).

use super::{Row, StudyOutput, ValidateOptions, quiet};
use crate::Vector;
use crate::case::{self, Case};
use crate::plot::{self, Series};
use crate::run::run;
use crate::walls::Slip;
use std::fmt::Write as _;

/// `sigma` and `rho` of the study.
pub const SIGMA: f64 = 0.05;
const RHO: f64 = 1000.0;
/// Plate thickness in spacings. The images of a plate's two faces (each a support deep) must not
/// meet: in a plate of two supports (6 spacings) they fill it, the rbf model's fit then joins the
/// menisci on its two faces over it, and a run blows up in 0.02 s where one of 10 spacings runs on.
const PLATE: f64 = 10.0;
/// Fluid below the plates' lower ends, spacings.
const UNDER: f64 = 12.0;
/// Depth of the reservoir's liquid above the plates' lower ends, spacings.
const DIPPED: f64 = 24.0;
/// The reservoir on each side of the plates, in capillary lengths: the meniscus on a plate's
/// outer face decays as `exp(-x / l_c)`, so the level is read between 4.5 and 5.5 lengths from it,
/// where it is `e^-4.5 = 1%` of its height at the plate, and more than one length from the tank.
const RESERVOIR: f64 = 7.0;
const LEVEL_FROM: f64 = 4.5;
const LEVEL_TO: f64 = 5.5;

/// One capillary-rise run.
#[derive(Clone, Copy, Debug)]
pub struct CapillarySpec {
    /// The plates' contact angle, degrees.
    pub angle: f64,
    /// `rbf` or `morris`.
    pub model: &'static str,
    /// Particle spacing, m.
    pub dx: f64,
    /// Gap between the plates, spacings.
    pub gap: f64,
    /// The capillary length `sqrt(sigma / (rho g))`, spacings; it sets `g`.
    pub capillary_length: f64,
    /// Viscosity, Pa s.
    pub viscosity: f64,
    /// Simulated time, s.
    pub end: f64,
    /// The liquid between the plates at release, above the reservoir's level, as a multiple of
    /// the area of Jurin's law: 0 released level, 1 near its equilibrium, 2 falling to it.
    pub released_at: f64,
    /// The plates' tangential condition (the tank's is free-slip).
    pub slip: Slip,
}

/// Where the parts of the tank lie, m; `x = 0` midway between the plates, `y = 0` the tank's
/// floor.
#[derive(Clone, Copy, Debug)]
pub struct Tank {
    /// Half the gap: the plates' inner faces are `x = +-inner`.
    pub inner: f64,
    /// The plates' outer faces.
    pub outer: f64,
    /// The tank's side walls.
    pub side: f64,
    /// The plates' lower ends.
    pub plate_bottom: f64,
    /// The reservoir's level at release.
    pub level: f64,
    /// The tank's (and the plates') top.
    pub top: f64,
    /// The line below which all is liquid at all times, above the plates' lower ends: the lifted
    /// area is counted above it.
    pub count_from: f64,
    /// The level is read over `level_from < |x| < level_to`.
    pub level_from: f64,
    pub level_to: f64,
}

impl CapillarySpec {
    /// A run of `angle` released level, with the gap 16 and the capillary length 12 spacings,
    /// viscosity 0.1 Pa s, free-slip plates.
    pub fn new(angle: f64, model: &'static str, dx: f64, end: f64) -> Self {
        Self {
            angle,
            model,
            dx,
            gap: 16.0,
            capillary_length: 12.0,
            viscosity: 0.1,
            end,
            released_at: 0.0,
            slip: Slip::FreeSlip,
        }
    }

    /// Gravity, m/s^2, from the capillary length.
    pub fn gravity(&self) -> f64 {
        let lc = self.capillary_length * self.dx;
        SIGMA / (RHO * lc * lc)
    }

    /// The lifted area of Jurin's law, `2 sigma cos(theta) / (rho g)`, m^2.
    pub fn jurin_area(&self) -> f64 {
        2.0 * SIGMA * self.angle.to_radians().cos() / (RHO * self.gravity())
    }

    /// The tank's geometry.
    pub fn tank(&self) -> Tank {
        let dx = self.dx;
        let lc = self.capillary_length;
        let inner = 0.5 * self.gap;
        let outer = inner + PLATE;
        let side = outer + (RESERVOIR * lc).ceil();
        let level = UNDER + DIPPED;
        let rise = self.jurin_area().abs() / (dx * dx) / self.gap;
        let top = level + (3.0 * rise + 0.5 * self.gap + 10.0).ceil();
        Tank {
            inner: inner * dx,
            outer: outer * dx,
            side: side * dx,
            plate_bottom: UNDER * dx,
            level: level * dx,
            top: top * dx,
            count_from: (UNDER + 6.0) * dx,
            level_from: (outer + LEVEL_FROM * lc) * dx,
            level_to: (outer + LEVEL_TO * lc) * dx,
        }
    }

    /// The case: the tank (free-slip, 90 degrees) with its two plates, filled to `level` outside
    /// and to `level + released_at A / gap` between the plates.
    pub fn case(&self) -> Case<2> {
        case::parse(&self.case_text())
            .and_then(|c| c.validate::<2>("capillary_rise"))
            .expect("the capillary-rise cases are valid")
    }

    /// The case file of [`CapillarySpec::case`].
    pub fn case_text(&self) -> String {
        let t = self.tank();
        let dx = self.dx;
        let column = (self.released_at * self.jurin_area() / (dx * dx) / self.gap).round() * dx;
        let gap_top = t.level + column;
        let rect = |x0: f64, x1: f64, y0: f64, y1: f64| {
            format!(
                "{{ kind = \"rectangle\", center = [{:e}, {:e}], size = [{:e}, {:e}] }}",
                0.5 * (x0 + x1),
                0.5 * (y0 + y1),
                x1 - x0,
                y1 - y0
            )
        };
        let also = [
            rect(-t.side, -t.outer, t.plate_bottom, t.level),
            rect(t.outer, t.side, t.plate_bottom, t.level),
            rect(-t.inner, t.inner, t.plate_bottom, gap_top),
        ];
        let plate = |x0: f64, x1: f64| {
            format!(
                "[[walls]]\nkind = \"box_outside\"\nmin = [{x0:e}, {:e}]\nmax = [{x1:e}, {:e}]\nslip = \"{}\"\ncontact_angle = {:e}\n",
                t.plate_bottom,
                t.top,
                self.slip.case_name(),
                self.angle
            )
        };
        format!(
            r#"
dimension = 2
gravity = [0.0, {g:e}]
[fluid]
density = {RHO:e}
viscosity = {mu:e}
surface_tension = {SIGMA:e}
[particles]
spacing = {dx:e}
shape = {bottom}
also = [{also}]
[[walls]]
kind = "box_inside"
min = [{lo:e}, 0.0]
max = [{hi:e}, {top:e}]
slip = "free_slip"
{left}{right}
[surface_tension]
model = "{model}"
[numerics]
viscosity_solver = "implicit"
[time]
end = {end:e}
max_dt = {max_dt:e}
"#,
            g = -self.gravity(),
            mu = self.viscosity,
            bottom = rect(-t.side, t.side, 0.0, t.plate_bottom),
            also = also.join(", "),
            lo = -t.side,
            hi = t.side,
            top = t.top,
            left = plate(-t.outer, -t.inner),
            right = plate(t.inner, t.outer),
            model = self.model,
            end = self.end,
            max_dt = self.end / 100.0,
        )
    }
}

/// The liquid's reservoir level and the area lifted between the plates above it.
#[derive(Clone, Copy, Debug)]
pub struct Lift {
    /// The reservoir's level, m: the liquid's area per unit width over `level_from < |x| <
    /// level_to`, above `count_from`.
    pub level: f64,
    /// The liquid between the plates above that level, m^2 (per unit depth).
    pub area: f64,
}

/// The length of `[c - dx/2, c + dx/2]` within `[lo, hi]`, over `dx`.
fn overlap(c: f64, dx: f64, lo: f64, hi: f64) -> f64 {
    ((c + 0.5 * dx).min(hi) - (c - 0.5 * dx).max(lo)).max(0.0) / dx
}

/// The lift of the particles `pos`, each the square of side `dx` about it: the liquid's own
/// area, with no contour near the plates to get right, counted as the part of each square inside
/// the region so that the count moves smoothly as rows cross the region's edges (a whole row of
/// the gap is 11% of Jurin's area at the quick resolution). Between the plates the count's side
/// edges are the plates themselves.
pub fn lift(pos: &[Vector<2>], tank: &Tank, dx: f64) -> Lift {
    let cell = dx * dx;
    let (mut far, mut between) = (0.0, 0.0);
    for x in pos {
        let up = overlap(x[1], dx, tank.count_from, f64::INFINITY);
        if up == 0.0 {
            continue;
        }
        let a = x[0].abs();
        far += up * overlap(a, dx, tank.level_from, tank.level_to);
        if a < tank.inner {
            between += up;
        }
    }
    let level = tank.count_from + far * cell / (2.0 * (tank.level_to - tank.level_from));
    Lift {
        level,
        area: between * cell - 2.0 * tank.inner * (level - tank.count_from),
    }
}

/// The outcome of one capillary-rise run.
#[derive(Clone, Debug)]
pub struct CapillaryResult {
    pub spec: CapillarySpec,
    /// `(t, lifted area / Jurin's)` at every hundredth of the run.
    pub history: Vec<(f64, f64)>,
    /// The lifted area over Jurin's, averaged over the last fifth of the run (of the part run,
    /// if it stopped early).
    pub ratio: f64,
    /// Its spread (largest minus smallest) over that fifth.
    pub spread: f64,
    /// Largest number of particles inside a wall in any step.
    pub in_walls: usize,
    /// Largest speed at the end, m/s.
    pub final_speed: f64,
    /// Why and when the run stopped early, if it did (the history is kept up to then).
    pub failure: Option<String>,
    /// The run's cost (`None` if it stopped early).
    pub summary: Option<crate::run::RunSummary>,
}

/// Runs `spec` and measures its lift through the run, every hundredth of it.
pub fn run_capillary(spec: &CapillarySpec, dir: &std::path::Path) -> CapillaryResult {
    let case = spec.case();
    let tank = spec.tank();
    let jurin = spec.jurin_area();
    let every = spec.end / 100.0;
    let mut history: Vec<(f64, f64)> = Vec::new();
    let (mut in_walls, mut final_speed, mut next) = (0usize, 0.0, 0.0);
    let outcome = run(&case, &quiet(dir), |sim, info| {
        in_walls = in_walls.max(info.in_walls);
        final_speed = sim.particles.max_speed();
        if sim.time >= next - 1e-12 {
            let l = lift(&sim.particles.pos, &tank, spec.dx);
            history.push((sim.time, l.area / jurin));
            next += every;
        }
    });
    let (summary, failure) = match outcome {
        Ok(s) => (Some(s), None),
        // A run that blows up is a result of the study: its history up to then is kept.
        Err(e) => (None, Some(e.to_string())),
    };
    let last = history.last().map_or(0.0, |h| h.0);
    let late: Vec<f64> = history
        .iter()
        .filter(|(t, _)| *t >= 0.8 * last)
        .map(|(_, r)| *r)
        .collect();
    let ratio = late.iter().sum::<f64>() / late.len().max(1) as f64;
    let spread = late.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - late.iter().cloned().fold(f64::INFINITY, f64::min);
    CapillaryResult {
        spec: *spec,
        history,
        ratio,
        spread,
        in_walls,
        final_speed,
        failure,
        summary,
    }
}

/// The study's angles, degrees.
pub const ANGLES: [f64; 2] = [30.0, 60.0];

/// The study: both angles with both models, released level; the lifted area's history beside
/// Jurin's.
pub fn capillary(opts: &ValidateOptions) -> std::io::Result<StudyOutput> {
    let mut out = StudyOutput::default();
    let runs = opts.out_dir.join("runs");
    let (dx, end) = if opts.quick {
        (2.0e-4, 0.15)
    } else {
        (1.0e-4, 0.15)
    };
    let base = CapillarySpec::new(60.0, "rbf", dx, end);
    let _ = writeln!(
        out.report,
        "## Capillary rise\n\nTwo vertical plates {gap:.0} spacings apart (dx = {dx:e} m, rho = {RHO}, sigma = {SIGMA}, mu = {mu}), {PLATE:.0} spacings thick, dip {DIPPED:.0} spacings into a reservoir {RESERVOIR:.0} capillary lengths wide on each side (capillary length {lc:.0} spacings, g = {g:.2} m/s^2), in a free-slip tank of 90 degrees; free-slip plates of the contact angle (a contact line does not climb a no-slip plate), released level, to t = {end} s. The lifted area between the plates above the reservoir's level (counted in particles, the level read 4.5 to 5.5 capillary lengths from the plates) against Jurin's `2 sigma cos(theta) / (rho g)`, averaged over the last fifth of the run (of the part run, where it stopped early).\n\n| contact angle | model | lifted area / Jurin's | spread over the last fifth | ran to | particles in the walls | final largest speed (m/s) |\n| --- | --- | --- | --- | --- | --- | --- |",
        gap = base.gap,
        mu = base.viscosity,
        lc = base.capillary_length,
        g = base.gravity(),
    );
    let mut series: Vec<Series> = Vec::new();
    for model in super::MODELS {
        for angle in ANGLES {
            let spec = CapillarySpec::new(angle, model, dx, end);
            let r = run_capillary(&spec, &runs);
            if let Some(summary) = &r.summary {
                out.cost.add_run(summary);
            }
            let ran = r.history.last().map_or(0.0, |h| h.0);
            let _ = writeln!(
                out.report,
                "| {angle:.0} | {model} | {:.3} | {:.3} | {} | {} | {:.2e} |",
                r.ratio,
                r.spread,
                match &r.failure {
                    None => format!("{ran:.3} s"),
                    Some(e) => format!("stopped at {ran:.3} s: {e}"),
                },
                r.in_walls,
                r.final_speed
            );
            out.rows.push(Row {
                study: "capillary".into(),
                model: model.into(),
                case: format!("theta{angle:.0}"),
                // The meniscus's radius at equilibrium, `gap / (2 cos theta)`, in spacings.
                resolution: spec.gap / (2.0 * angle.to_radians().cos()),
                quantity: "lifted_area".into(),
                // A run stopped early has no equilibrium to compare.
                simulated: if r.failure.is_none() {
                    r.ratio * spec.jurin_area()
                } else {
                    f64::NAN
                },
                analytic: spec.jurin_area(),
            });
            series.push(Series {
                name: format!("{model}, {angle:.0} degrees"),
                points: r.history.clone(),
                markers: false,
            });
        }
    }
    series.push(Series {
        name: "Jurin's law".into(),
        points: vec![(0.0, 1.0), (end, 1.0)],
        markers: false,
    });
    let fig = opts.out_dir.join("capillary_rise.png");
    plot::lines(
        &fig,
        "Capillary rise between two plates",
        "t (s)",
        "lifted area / (2 sigma cos(theta) / (rho g))",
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

    #[test]
    fn the_case_has_the_tank_and_two_plates_of_the_angle() {
        let spec = CapillarySpec::new(30.0, "rbf", 2e-4, 1e-3);
        let walls = spec.case().walls.expect("walls");
        assert_eq!(walls.walls.len(), 3);
        assert_eq!(walls.walls[0].slip, Slip::FreeSlip);
        for plate in &walls.walls[1..] {
            assert_eq!(plate.slip, spec.slip);
            assert!((plate.contact_angle - 30f64.to_radians()).abs() < 1e-12);
        }
    }

    #[test]
    fn the_lift_of_a_lattice_column_is_its_area_above_the_level_wherever_its_rows_lie() {
        let spec = CapillarySpec::new(60.0, "rbf", 1e-4, 1e-3);
        let t = spec.tank();
        let dx = spec.dx;
        let rows = 40usize;
        let mut pos = Vec::new();
        let level_rows = ((t.level / dx).round()) as usize;
        let columns = (t.side / dx).round() as i64;
        for i in -columns..columns {
            let x = (i as f64 + 0.5) * dx;
            let top = if x.abs() < t.inner { rows } else { level_rows };
            for j in 0..top {
                if x.abs() > t.inner && x.abs() < t.outer && (j as f64) * dx > t.plate_bottom {
                    continue;
                }
                pos.push(Vector::<2>::new(x, (j as f64 + 0.5) * dx));
            }
        }
        let expected = (rows - level_rows) as f64 * dx * 2.0 * t.inner;
        // Moved up by a fraction of a spacing, the liquid's level moves with it and its lifted
        // area stays: the count does not step as rows cross the line it counts from.
        for shift in [0.0, 0.3, 0.5, 0.8] {
            let moved: Vec<Vector<2>> = pos
                .iter()
                .map(|x| x + Vector::<2>::new(0.0, shift * dx))
                .collect();
            let l = lift(&moved, &t, dx);
            assert!(
                (l.level - t.level - shift * dx).abs() < 1e-9 * dx,
                "{shift}: {}",
                l.level
            );
            assert!(
                (l.area - expected).abs() < 1e-9 * dx * dx,
                "{shift}: {}",
                l.area
            );
        }
    }
}

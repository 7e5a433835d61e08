//! The walls study: the two flows whose answer a wall fixes exactly, the bundled
//! `cases/hydrostatic.toml` (a water column at rest in a tank: the pressure `rho g` times the
//! depth, no motion) and `cases/poiseuille.toml` (plane Poiseuille flow between no-slip plates:
//! the parabola `g (L^2/4 - y^2) / (2 nu)`).

use super::{Row, StudyOutput, ValidateOptions, quiet};
use crate::case::{self, Case};
use crate::plot::{self, Series};
use crate::run::run;
use std::fmt::Write as _;

const HYDROSTATIC: &str = include_str!("../../cases/hydrostatic.toml");
const POISEUILLE: &str = include_str!("../../cases/poiseuille.toml");

fn parse(text: &str) -> std::io::Result<Case<2>> {
    case::parse(text)
        .and_then(|c| c.validate::<2>("validate"))
        .map_err(|e| std::io::Error::other(e.0))
}

/// Walls: the column's pressure against `rho g (y_s - y)` (`y_s` its top row of particles, where
/// the free surface holds `p = 0`) and its largest speed over the run against `1e-3 sqrt(g H)`;
/// the Poiseuille profile against the parabola at 20 and 40 particles across.
pub fn walls(opts: &ValidateOptions) -> std::io::Result<StudyOutput> {
    let mut out = StudyOutput::default();
    let runs = opts.out_dir.join("runs");

    // The water column: the bundled case, run for 10,000 steps (1,000 with --quick).
    let steps = if opts.quick { 1_000 } else { 10_000 };
    let dt_gravity = 0.25 * (0.01f64 / 9.81).sqrt();
    let end = steps as f64 * dt_gravity;
    let column = parse(
        &HYDROSTATIC
            .replace("end = 10.0", &format!("end = {end:e}"))
            .replace("every = 0.5", &format!("every = {end:e}")),
    )?;
    let (rho, g, depth) = (column.density, column.gravity.norm(), 0.4);
    let y_top = 0.4 - 0.5 * column.spacing;
    let (mut max_speed, mut in_walls, mut worst) = (0.0f64, 0usize, 0.0f64);
    let mut profile = Vec::new();
    let summary = run(&column, &quiet(&runs), |sim, info| {
        max_speed = max_speed.max(sim.particles.max_speed());
        in_walls = in_walls.max(info.in_walls);
        if sim.step_count == 0 {
            return;
        }
        profile.clear();
        for (x, p) in sim.particles.pos.iter().zip(&sim.particles.pressure) {
            let d = y_top - x[1];
            profile.push((d, *p));
            if d > 1.5 * column.spacing {
                worst = worst.max((p - rho * g * d).abs() / (rho * g * d));
            }
        }
    })
    .map_err(std::io::Error::other)?;
    out.cost.add_run(&summary);
    let bound = 1e-3 * (g * depth).sqrt();
    let bottom = profile
        .iter()
        .cloned()
        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
    let _ = writeln!(
        out.report,
        "## Walls\n\n### Water column at rest\n\n`cases/hydrostatic.toml`: 0.2 x 0.4 m of water, dx = 0.01 m, in a tank of three layers of boundary particles, {} steps at the gravity limit ({dt_gravity:.3e} s), to t = {end:.1} s.\n\n| quantity | simulated | reference | |\n| --- | --- | --- | --- |\n| pressure at the bottom row (Pa) | {:.2} | {:.2} (`rho g (y_s - y)`) | {:.2e} relative |\n| worst pressure error below the two surface rows, over the run | {:.2e} | 0 | bound 1e-2 |\n| largest speed over the run (m/s) | {max_speed:.3e} | 0 | bound {bound:.3e} |\n| particles inside a wall, most in one step | {in_walls} | 0 | |\n\nAgainst the depth below the column's edge (half a spacing above its top row) the pressure is low by `dx / (2 depth)`, 1.3% at the bottom.\n",
        summary.steps,
        bottom.1,
        rho * g * bottom.0,
        (bottom.1 - rho * g * bottom.0).abs() / (rho * g * bottom.0),
        worst
    );
    out.rows.push(Row {
        study: "walls".into(),
        model: "none".into(),
        case: "hydrostatic".into(),
        resolution: depth / column.spacing,
        quantity: "bottom_pressure".into(),
        simulated: bottom.1,
        analytic: rho * g * bottom.0,
    });
    out.rows.push(Row {
        study: "walls".into(),
        model: "none".into(),
        case: "hydrostatic".into(),
        resolution: depth / column.spacing,
        quantity: "max_speed".into(),
        simulated: max_speed,
        analytic: f64::NAN,
    });
    profile.sort_by(|a, b| a.0.total_cmp(&b.0));
    let fig = opts.out_dir.join("walls_hydrostatic.png");
    plot::lines(
        &fig,
        "Water column at rest: pressure against depth",
        "depth below the top row (m)",
        "pressure (Pa)",
        &[
            Series {
                name: "meniscus".into(),
                points: profile.iter().step_by(7).cloned().collect(),
                markers: true,
            },
            Series {
                name: "rho g depth".into(),
                points: vec![(0.0, 0.0), (y_top, rho * g * y_top)],
                markers: false,
            },
        ],
        false,
        false,
    )
    .map_err(std::io::Error::other)?;
    out.figures.push(fig);

    // Poiseuille flow at 20 and 40 particles across.
    let _ = writeln!(
        out.report,
        "### Poiseuille flow\n\n`cases/poiseuille.toml`: no-slip plates 1 mm apart, periodic along x, g = 1e-4 m/s^2, nu = 1e-6 m^2/s, implicit viscosity at 1e-2 s, to t = 2 s (twenty viscous times).\n\n| particles across | axis speed (m/s) | `g L^2 / (8 nu)` | worst error over the profile, of the axis speed |\n| --- | --- | --- | --- |"
    );
    let (g, nu, l) = (1e-4, 1e-6, 1e-3);
    let exact = |y: f64| g * (l * l / 4.0 - y * y) / (2.0 * nu);
    let mut series = Vec::new();
    for across in [20usize, 40] {
        let dx = l / across as f64;
        let c = parse(&POISEUILLE.replace("spacing = 5.0e-5", &format!("spacing = {dx:e}")))?;
        let mut last = Vec::new();
        let summary = run(&c, &quiet(&runs), |sim, _| {
            last.clear();
            last.extend(
                sim.particles
                    .pos
                    .iter()
                    .zip(&sim.particles.vel)
                    .map(|(x, v)| (x[1], v[0])),
            );
        })
        .map_err(std::io::Error::other)?;
        out.cost.add_run(&summary);
        let worst = last
            .iter()
            .map(|(y, u)| (u - exact(*y)).abs() / exact(0.0))
            .fold(0.0, f64::max);
        let axis = last
            .iter()
            .filter(|(y, _)| y.abs() < 0.51 * dx)
            .map(|p| p.1)
            .sum::<f64>()
            / last
                .iter()
                .filter(|(y, _)| y.abs() < 0.51 * dx)
                .count()
                .max(1) as f64;
        let axis_exact = exact(0.5 * dx);
        let _ = writeln!(
            out.report,
            "| {across} | {axis:.4e} | {axis_exact:.4e} (at y = dx/2) | {:.2}% |",
            100.0 * worst
        );
        out.rows.push(Row {
            study: "walls".into(),
            model: "none".into(),
            case: "poiseuille".into(),
            resolution: across as f64,
            quantity: "axis_speed".into(),
            simulated: axis,
            analytic: axis_exact,
        });
        out.rows.push(Row {
            study: "walls".into(),
            model: "none".into(),
            case: "poiseuille".into(),
            resolution: across as f64,
            quantity: "profile_error_max".into(),
            simulated: worst,
            analytic: f64::NAN,
        });
        last.sort_by(|a, b| a.0.total_cmp(&b.0));
        last.dedup_by(|a, b| (a.0 - b.0).abs() < 0.25 * dx);
        series.push(Series {
            name: format!("{across} across"),
            points: last,
            markers: true,
        });
    }
    series.push(Series {
        name: "g (L^2/4 - y^2) / (2 nu)".into(),
        points: (0..=50)
            .map(|k| {
                let y = -0.5 * l + l * k as f64 / 50.0;
                (y, exact(y))
            })
            .collect(),
        markers: false,
    });
    let fig = opts.out_dir.join("walls_poiseuille.png");
    plot::lines(
        &fig,
        "Poiseuille flow between no-slip plates",
        "y (m)",
        "u (m/s)",
        &series,
        false,
        false,
    )
    .map_err(std::io::Error::other)?;
    out.figures.push(fig);
    out.report.push('\n');
    Ok(out)
}

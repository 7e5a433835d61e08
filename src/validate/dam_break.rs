//! The dam-break study: a column of water released in a tank, its surge front along the floor
//! against the measurements of Martin & Moyce (1952) and against a peer SPH code's published
//! front on the same tank (TrixiParticles.jl's dam-break validation, after Marrone et al. 2011).

use super::{Row, StudyOutput, ValidateOptions, quiet};
use crate::Vector;
use crate::case::{self, Case};
use crate::kernel::Kernel;
use crate::neighbors::CellGrid;
use crate::plot::{self, Series};
use crate::run::{RunError, RunSummary, run};
use crate::solver::Simulation;
use std::fmt::Write as _;
use std::path::Path;

/// `g`, m/s^2.
pub const G: f64 = 9.81;

/// Martin & Moyce (1952), Fig. 3: the surge front of a column twice as high as wide (`n^2 = 2`),
/// `a` = 2.25 in, as `(T, Z)` with `T = t sqrt(2 g / a)` and `Z = z / a` (`z` the front's distance
/// from the back wall), to the points past three column widths. Digitised values as tabulated
/// with PySPH's dam-break example (`db_exp_data.py`).
pub const MARTIN_MOYCE: [(f64, f64); 5] = [
    (0.832, 1.217),
    (1.219, 1.474),
    (1.997, 2.292),
    (2.547, 2.995),
    (3.345, 4.134),
];

/// The same figure's column of `a` = 1.125 in.
pub const MARTIN_MOYCE_SMALL: [(f64, f64); 5] = [
    (0.849, 1.245),
    (1.212, 1.443),
    (1.602, 1.884),
    (2.283, 2.689),
    (2.950, 3.728),
];

/// Koshizuka & Oka (1996), the MPS particle method on the `n^2 = 2` column: `(T, Z)` as above,
/// from the same table.
pub const KOSHIZUKA_OKA: [(f64, f64); 6] = [
    (1.153, 1.505),
    (1.537, 1.892),
    (1.935, 2.241),
    (2.323, 2.615),
    (2.719, 3.003),
    (3.096, 3.624),
];

/// The peer's sampling of its front: `t sqrt(g / H)` = 0, 0.1, ..., 2.4.
pub const PEER_DT: f64 = 0.1;

/// TrixiParticles.jl's published front on Marrone et al.'s tank (a column `2 H` wide and `H` high,
/// `H` = 0.6 m, in a tank `5.366 H` long): the largest `x` of a fluid particle's centre over `H`,
/// at `t sqrt(g / H) = k PEER_DT`, from its reference files `validation_reference_edac_40.json`
/// (EDAC, `H / dx` = 40) and `validation_reference_edac_400.json` (`H / dx` = 400), interpolated
/// linearly to these times. The front reaches the far wall at `t sqrt(g / H)` = 2.4.
pub const PEER_EDAC_40: [f64; 25] = [
    1.9875, 1.9994, 2.0337, 2.0898, 2.1663, 2.2601, 2.3674, 2.4852, 2.6117, 2.7458, 2.8869, 3.0342,
    3.1873, 3.3457, 3.5089, 3.6764, 3.8477, 4.0224, 4.2001, 4.3805, 4.5629, 4.7466, 4.9314, 5.1168,
    5.3028,
];

/// As [`PEER_EDAC_40`], at `H / dx` = 400.
pub const PEER_EDAC_400: [f64; 25] = [
    1.9988, 2.0164, 2.0635, 2.1305, 2.2132, 2.3096, 2.4180, 2.5370, 2.6652, 2.8018, 2.9457, 3.0964,
    3.2531, 3.4153, 3.5823, 3.7537, 3.9288, 4.1073, 4.2888, 4.4731, 4.6601, 4.8497, 5.0419, 5.2364,
    5.3654,
];

/// The bundled case: Marrone et al.'s tank at `H / dx` = 40.
const MARRONE: &str = include_str!("../../cases/dam_break.toml");

/// Martin & Moyce's column: `a` = 2.25 in, twice as high, in a tank six widths long.
pub const MM_WIDTH: f64 = 0.05715;

/// A column `width` x `height` at the back of a tank `length` long and `top` high, `dx` apart,
/// run to `end`: the bundled case with its sizes replaced.
pub fn dam_case(width: f64, height: f64, length: f64, top: f64, dx: f64, end: f64) -> Case<2> {
    let text = MARRONE
        .replace("spacing = 0.015", &format!("spacing = {dx:e}"))
        .replace(
            "center = [0.6, 0.3], size = [1.2, 0.6]",
            &format!(
                "center = [{:e}, {:e}], size = [{width:e}, {height:e}]",
                0.5 * width,
                0.5 * height
            ),
        )
        .replace("max = [3.21, 2.4]", &format!("max = [{length:e}, {top:e}]"))
        .replace("end = 2.0", &format!("end = {end:e}"))
        .replace("every = 0.02", &format!("every = {end:e}"));
    case::parse(&text)
        .and_then(|c| c.validate::<2>("dam_break"))
        .expect("the dam-break cases are valid")
}

/// The height `H` of Marrone et al.'s column, m.
pub const MARRONE_H: f64 = 0.6;

/// Marrone et al.'s tank with `per_height` particles over [`MARRONE_H`], to `t sqrt(g / H)` =
/// `scaled_end`. The tank's length is a whole number of spacings, as the peer's.
pub fn marrone_case(per_height: usize, scaled_end: f64) -> Case<2> {
    let h = MARRONE_H;
    let dx = h / per_height as f64;
    let length = (5.366 * h / dx).floor() * dx;
    dam_case(2.0 * h, h, length, 4.0 * h, dx, scaled_end / (G / h).sqrt())
}

/// Martin & Moyce's column with `per_width` particles over `a`, to `T = t sqrt(2 g / a)` =
/// `scaled_end`.
pub fn martin_moyce_case(per_width: usize, scaled_end: f64) -> Case<2> {
    let a = MM_WIDTH;
    dam_case(
        a,
        2.0 * a,
        6.0 * a,
        5.0 * a,
        a / per_width as f64,
        scaled_end / (2.0 * G / a).sqrt(),
    )
}

/// The fewest other particles within the kernel support of a particle that counts for the front
/// ([`front`]). A droplet shed from the tongue's tip has fewer, and slides on at the speed it
/// left with: counted, it set the front alone, 6% ahead of the peer's at H / dx = 40 in one run
/// and not in another. The tip of the tongue, a sheet one or two particles thick, has three to
/// five: with a bound of 6 its last particles were left out and the front fell 4.5% behind (no-slip
/// walls, before the renormalised gradient of `walls::sums::renormalise_gradient`).
pub const FRONT_NEIGHBOURS: usize = 3;

/// The surge front: the largest `x` of a particle with at least [`FRONT_NEIGHBOURS`] others
/// within `support`.
pub fn front(positions: &[Vector<2>], support: f64) -> f64 {
    let grid = CellGrid::new(positions, support);
    positions
        .iter()
        .enumerate()
        .filter(|&(i, x)| {
            let mut n = 0usize;
            grid.for_each_near(positions, x, support, |j, _, _| n += usize::from(j != i));
            n >= FRONT_NEIGHBOURS
        })
        .map(|(_, x)| x[0])
        .fold(f64::NEG_INFINITY, f64::max)
}

/// What a dam-break run gives: the front after every step.
#[derive(Clone, Debug)]
pub struct FrontRun {
    /// `(t, x)`: the time and the front ([`front`]).
    pub front: Vec<(f64, f64)>,
    /// The most fluid particles inside a wall after one step.
    pub in_walls: usize,
    /// The largest speed of the run, m/s.
    pub max_speed: f64,
    pub summary: RunSummary,
}

/// Runs `case`, recording the front at the start and after every step.
pub fn front_run(case: &Case<2>, runs: &Path) -> Result<FrontRun, RunError> {
    let mut fronts = Vec::new();
    let (mut in_walls, mut max_speed) = (0, 0.0f64);
    let summary = run(case, &quiet(runs), |sim, info| {
        fronts.push((sim.time, front(&sim.particles.pos, sim.kernel.support())));
        in_walls = in_walls.max(info.in_walls);
        max_speed = max_speed.max(sim.particles.max_speed());
    })?;
    Ok(FrontRun {
        front: fronts,
        in_walls,
        max_speed,
        summary,
    })
}

/// The mechanical energy of the fluid, kinetic plus `-sum m g . x` (per unit depth).
pub fn mechanical_energy(sim: &Simulation<2>) -> f64 {
    let m = sim.particles.mass;
    let g = sim.params.gravity;
    sim.particles.kinetic_energy() - sim.particles.pos.iter().map(|x| m * g.dot(x)).sum::<f64>()
}

/// The end of the run past the impact, in `t sqrt(g / H)`: the run-up jet's climb, fall and
/// plunge, and the sloshing that follows.
pub const PAST_IMPACT_END: f64 = 12.0;

/// The mechanical energy of Marrone et al.'s column ([`MARRONE_H`] high, `2 H` wide, in a tank
/// 5.366 H long) once level and at rest, over its initial value: the fluid's height over its
/// depth then, `2 H / L`.
pub const LEVEL_ENERGY_RATIO: f64 = 2.0 / 5.366;

/// What a run past the impact gives: the mechanical energy after every step.
#[derive(Clone, Debug)]
pub struct EnergyRun {
    /// `(t, E / E_0)`: the [`mechanical_energy`] over its initial value.
    pub energy: Vec<(f64, f64)>,
    /// The most fluid particles inside a wall after one step.
    pub in_walls: usize,
    /// The largest speed of the run, m/s.
    pub max_speed: f64,
    /// Why the run stopped before its end, if it did.
    pub stopped: Option<String>,
    /// The run's summary, when it reached its end.
    pub summary: Option<RunSummary>,
}

/// Runs `case`, recording its mechanical energy at the start and after every step; a run that
/// becomes unstable is recorded with the reason rather than returned as an error.
pub fn energy_run(case: &Case<2>, runs: &Path) -> Result<EnergyRun, RunError> {
    let mut energy = Vec::new();
    let (mut in_walls, mut max_speed, mut e0) = (0, 0.0f64, None);
    let result = run(case, &quiet(runs), |sim, info| {
        let e = mechanical_energy(sim);
        let e0 = *e0.get_or_insert(e);
        energy.push((sim.time, e / e0));
        in_walls = in_walls.max(info.in_walls);
        max_speed = max_speed.max(sim.particles.max_speed());
    });
    let (stopped, summary) = match result {
        Ok(s) => (None, Some(s)),
        Err(RunError::Sim { error, .. }) => (Some(error.to_string()), None),
        Err(e) => return Err(e),
    };
    Ok(EnergyRun {
        energy,
        in_walls,
        max_speed,
        stopped,
        summary,
    })
}

/// `y` at `x` on a polyline sorted by `x`, linear between its points; `None` outside it.
pub fn interpolate(points: &[(f64, f64)], x: f64) -> Option<f64> {
    let k = points.partition_point(|p| p.0 < x);
    if k == 0 {
        return (points.first()?.0 == x).then(|| points[0].1);
    }
    let (a, b) = (points[k - 1], *points.get(k)?);
    Some(a.1 + (x - a.0) / (b.0 - a.0) * (b.1 - a.1))
}

/// The first `x` at which a rising polyline reaches `y`; `None` if it never does.
pub fn first_reaching(points: &[(f64, f64)], y: f64) -> Option<f64> {
    points
        .windows(2)
        .find(|w| w[0].1 < y && w[1].1 >= y)
        .map(|w| w[0].0 + (y - w[0].1) / (w[1].1 - w[0].1) * (w[1].0 - w[0].0))
}

/// The front of a run in Martin & Moyce's variables, `(T, Z)`, with the front at the edge of
/// the leading particle's square (half a spacing ahead of its centre), so that `Z(0) = 1`.
pub fn martin_moyce_front(run: &FrontRun, dx: f64) -> Vec<(f64, f64)> {
    let a = MM_WIDTH;
    let s = (2.0 * G / a).sqrt();
    run.front
        .iter()
        .map(|&(t, x)| (t * s, (x + 0.5 * dx) / a))
        .collect()
}

/// The front of a run in the peer's variables, `(t sqrt(g / H), x / H)`.
pub fn peer_front(run: &FrontRun) -> Vec<(f64, f64)> {
    let s = (G / MARRONE_H).sqrt();
    run.front
        .iter()
        .map(|&(t, x)| (t * s, x / MARRONE_H))
        .collect()
}

/// The relative error `x_sim / x_peer - 1` at each of the peer's times `k PEER_DT` that the run
/// reached, for a front from [`peer_front`] and a peer curve ([`PEER_EDAC_40`], [`PEER_EDAC_400`]).
pub fn peer_errors(sim: &[(f64, f64)], peer: &[f64]) -> Vec<f64> {
    peer.iter()
        .enumerate()
        .filter_map(|(k, &x)| interpolate(sim, k as f64 * PEER_DT).map(|xs| xs / x - 1.0))
        .collect()
}

/// Each reference point's relative error `Z_sim(T) / Z - 1` for the points with `Z <= z_max`,
/// with the simulated times shifted by `lag` (`Z_sim(T - lag)`).
pub fn errors(sim: &[(f64, f64)], reference: &[(f64, f64)], z_max: f64, lag: f64) -> Vec<f64> {
    reference
        .iter()
        .filter(|p| p.1 <= z_max)
        .filter_map(|&(t, z)| interpolate(sim, t - lag).map(|zs| zs / z - 1.0))
        .collect()
}

/// The mean delay of the reference behind the run: over its points with `Z <= z_max`, the time
/// at which the reference reaches `Z` less that at which the run does.
pub fn mean_lag(sim: &[(f64, f64)], reference: &[(f64, f64)], z_max: f64) -> f64 {
    let lags: Vec<f64> = reference
        .iter()
        .filter(|p| p.1 <= z_max)
        .filter_map(|&(t, z)| first_reaching(sim, z).map(|ts| t - ts))
        .collect();
    lags.iter().sum::<f64>() / lags.len().max(1) as f64
}

/// One row of the study: no surface tension.
fn row(
    case: impl Into<String>,
    resolution: f64,
    quantity: &str,
    simulated: f64,
    analytic: f64,
) -> Row {
    Row {
        study: "dam_break".into(),
        model: "none".into(),
        case: case.into(),
        resolution,
        quantity: quantity.into(),
        simulated,
        analytic,
    }
}

/// The error of largest magnitude, with its sign (0 for none).
pub fn worst(e: &[f64]) -> f64 {
    e.iter()
        .cloned()
        .fold(0.0, |a, b| if b.abs() > a.abs() { b } else { a })
}

/// Dam break: Martin & Moyce's `n^2 = 2` column (`a / dx` = 20, and 40 without `--quick`) against
/// their measurements until the front passes three widths, and Marrone et al.'s tank (`H / dx` =
/// 40, and 80 without `--quick`) against TrixiParticles.jl's front at `H / dx` = 40 and 400, until
/// it reaches the far wall. No surface tension: at these sizes the Weber number is above 1e4.
pub fn dam_break(opts: &ValidateOptions) -> std::io::Result<StudyOutput> {
    let mut out = StudyOutput::default();
    let runs = opts.out_dir.join("runs");
    let z_max = 3.0;
    let _ = writeln!(
        out.report,
        "## Dam break\n\n### Martin & Moyce's column\n\nA water column `a` = {MM_WIDTH} m wide and `2a` high (Martin & Moyce's `n^2 = 2`, `a` = 2.25 in) at the back of a tank `6a` long, free-slip walls, rho = 1000, mu = 1e-3 Pa s, g = {G}, shifting with `surface_factor = 1`, released at rest. The front `Z = z / a` (the edge of the square of the leading particle with at least {FRONT_NEIGHBOURS} others within the kernel support) against `T = t sqrt(2 g / a)`; the errors are at the measured points with `Z <= {z_max}` (three widths). The lag is the mean of the measured time less the simulated time at which the front reaches each measured `Z`.\n\n| a / dx | particles | worst error against Martin & Moyce (a = 2.25 in) | (a = 1.125 in) | against Koshizuka & Oka's MPS | lag of the measurements (T) | worst error with the run delayed by that lag | particles in a wall | largest speed / sqrt(2 g a) |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    let per_widths: &[usize] = if opts.quick { &[20] } else { &[20, 40] };
    let mut mm_series = Vec::new();
    for &per in per_widths {
        let c = martin_moyce_case(per, 3.0);
        let r = front_run(&c, &runs).map_err(std::io::Error::other)?;
        out.cost.add_run(&r.summary);
        let sim = martin_moyce_front(&r, c.spacing);
        let e_mm = errors(&sim, &MARTIN_MOYCE, z_max, 0.0);
        let e_small = errors(&sim, &MARTIN_MOYCE_SMALL, z_max, 0.0);
        let e_ko = errors(&sim, &KOSHIZUKA_OKA, z_max, 0.0);
        let lag = mean_lag(&sim, &MARTIN_MOYCE, z_max);
        let e_lag = errors(&sim, &MARTIN_MOYCE, z_max, lag);
        let _ = writeln!(
            out.report,
            "| {per} | {} | {:+.1}% | {:+.1}% | {:+.1}% | {lag:.3} | {:+.1}% | {} | {:.2} |",
            c.particles().len(),
            100.0 * worst(&e_mm),
            100.0 * worst(&e_small),
            100.0 * worst(&e_ko),
            100.0 * worst(&e_lag),
            r.in_walls,
            r.max_speed / (2.0 * G * MM_WIDTH).sqrt(),
        );
        for &(t, z) in MARTIN_MOYCE.iter().filter(|p| p.1 <= z_max) {
            out.rows.push(row(
                format!("martin_moyce_T{t}"),
                per as f64,
                "front_Z",
                interpolate(&sim, t).unwrap_or(f64::NAN),
                z,
            ));
        }
        out.rows.push(row(
            "martin_moyce",
            per as f64,
            "particles_in_walls",
            r.in_walls as f64,
            0.0,
        ));
        mm_series.push(Series {
            name: format!("meniscus, a/dx = {per}"),
            points: sim.iter().step_by(4).cloned().collect(),
            markers: false,
        });
    }
    mm_series.push(Series {
        name: "Martin & Moyce, a = 2.25 in".into(),
        points: MARTIN_MOYCE.to_vec(),
        markers: true,
    });
    mm_series.push(Series {
        name: "Martin & Moyce, a = 1.125 in".into(),
        points: MARTIN_MOYCE_SMALL.to_vec(),
        markers: true,
    });
    mm_series.push(Series {
        name: "Koshizuka & Oka (MPS)".into(),
        points: KOSHIZUKA_OKA.to_vec(),
        markers: true,
    });
    let fig = opts.out_dir.join("dam_break_martin_moyce.png");
    plot::lines(
        &fig,
        "Dam break: surge front, n^2 = 2",
        "T = t sqrt(2 g / a)",
        "Z = z / a",
        &mm_series,
        false,
        false,
    )
    .map_err(std::io::Error::other)?;
    out.figures.push(fig);

    let _ = writeln!(
        out.report,
        "\n### The peer's tank\n\n`cases/dam_break.toml`: Marrone et al.'s column, `2H` wide and `H` = 0.6 m high, in a tank `5.366 H` long, as above. The front is the largest `x` of a particle's centre with at least {FRONT_NEIGHBOURS} others within the kernel support (a droplet shed from the tip is not counted), over `H`, against `t sqrt(g / H)` = 0.1 ... 2.4, where it reaches the far wall; the peer is TrixiParticles.jl (EDAC, Wendland C2 kernel at `h = 2 dx`, Adami walls), from its published reference files.\n\n| H / dx | particles | worst error against the peer at H / dx = 40 | at H / dx = 400 | particles in a wall | largest speed / sqrt(g H) |\n| --- | --- | --- | --- | --- | --- |"
    );
    let per_heights: &[usize] = if opts.quick { &[40] } else { &[40, 80] };
    let peer_times: Vec<f64> = (0..PEER_EDAC_40.len())
        .map(|k| k as f64 * PEER_DT)
        .collect();
    let mut peer_series = Vec::new();
    for &per in per_heights {
        let c = marrone_case(per, 2.45);
        let r = front_run(&c, &runs).map_err(std::io::Error::other)?;
        out.cost.add_run(&r.summary);
        let sim = peer_front(&r);
        let (e40, e400) = (
            peer_errors(&sim, &PEER_EDAC_40),
            peer_errors(&sim, &PEER_EDAC_400),
        );
        let _ = writeln!(
            out.report,
            "| {per} | {} | {:+.1}% | {:+.1}% | {} | {:.2} |",
            c.particles().len(),
            100.0 * worst(&e40),
            100.0 * worst(&e400),
            r.in_walls,
            r.max_speed / (G * MARRONE_H).sqrt(),
        );
        for (k, (&t, &x)) in peer_times.iter().zip(&PEER_EDAC_400).enumerate() {
            if k % 4 == 0 {
                out.rows.push(row(
                    format!("peer_tank_t{t:.1}"),
                    per as f64,
                    "front_x_over_H",
                    interpolate(&sim, t).unwrap_or(f64::NAN),
                    x,
                ));
            }
        }
        peer_series.push(Series {
            name: format!("meniscus, H/dx = {per}"),
            points: sim.iter().step_by(4).cloned().collect(),
            markers: false,
        });
    }
    for (name, peer) in [
        ("TrixiParticles.jl, H/dx = 40", &PEER_EDAC_40),
        ("TrixiParticles.jl, H/dx = 400", &PEER_EDAC_400),
    ] {
        peer_series.push(Series {
            name: name.into(),
            points: peer_times
                .iter()
                .cloned()
                .zip(peer.iter().cloned())
                .collect(),
            markers: true,
        });
    }
    let fig = opts.out_dir.join("dam_break_peer.png");
    plot::lines(
        &fig,
        "Dam break: surge front in the peer's tank",
        "t sqrt(g / H)",
        "x / H",
        &peer_series,
        false,
        false,
    )
    .map_err(std::io::Error::other)?;
    out.figures.push(fig);

    let _ = writeln!(
        out.report,
        "\n### Past the impact\n\nThe peer's tank run on to `t sqrt(g / H)` = {PAST_IMPACT_END} ({:.2} s): the run-up jet climbs the far wall, falls back and plunges, and the fluid sloshes. The mechanical energy (kinetic plus potential above the floor) can only fall; level and at rest it would be {LEVEL_ENERGY_RATIO:.3} of its initial value.\n\n| H / dx | particles | reached the end | largest E / E_0 | E / E_0 at the end | largest speed / sqrt(g H) | particles in a wall |\n| --- | --- | --- | --- | --- | --- | --- |",
        PAST_IMPACT_END / (G / MARRONE_H).sqrt()
    );
    let per_heights: &[usize] = if opts.quick { &[20] } else { &[20, 40] };
    let scale = (G / MARRONE_H).sqrt();
    let mut energy_series = Vec::new();
    for &per in per_heights {
        let c = marrone_case(per, PAST_IMPACT_END);
        let r = energy_run(&c, &runs).map_err(std::io::Error::other)?;
        if let Some(s) = &r.summary {
            out.cost.add_run(s);
        }
        let largest = r
            .energy
            .iter()
            .map(|e| e.1)
            .fold(f64::NEG_INFINITY, f64::max);
        let (t_last, e_last) = r.energy.last().copied().unwrap_or((0.0, f64::NAN));
        let reached = match &r.stopped {
            None => "yes".to_string(),
            Some(why) => format!("no: {why}"),
        };
        let _ = writeln!(
            out.report,
            "| {per} | {} | {reached} | {largest:.4} | {e_last:.3} | {:.2} | {} |",
            c.particles().len(),
            r.max_speed / (G * MARRONE_H).sqrt(),
            r.in_walls,
        );
        out.rows.push(row(
            "past_impact",
            per as f64,
            "end_time_scaled",
            t_last * scale,
            PAST_IMPACT_END,
        ));
        out.rows.push(row(
            "past_impact",
            per as f64,
            "largest_energy_ratio",
            largest,
            1.0,
        ));
        out.rows.push(row(
            "past_impact",
            per as f64,
            "particles_in_walls",
            r.in_walls as f64,
            0.0,
        ));
        energy_series.push(Series {
            name: format!("meniscus, H/dx = {per}"),
            points: r
                .energy
                .iter()
                .step_by(4)
                .map(|&(t, e)| (t * scale, e))
                .collect(),
            markers: false,
        });
    }
    energy_series.push(Series {
        name: "level and at rest".into(),
        points: vec![
            (0.0, LEVEL_ENERGY_RATIO),
            (PAST_IMPACT_END, LEVEL_ENERGY_RATIO),
        ],
        markers: false,
    });
    let fig = opts.out_dir.join("dam_break_energy.png");
    plot::lines(
        &fig,
        "Dam break: mechanical energy past the impact",
        "t sqrt(g / H)",
        "E / E_0",
        &energy_series,
        false,
        false,
    )
    .map_err(std::io::Error::other)?;
    out.figures.push(fig);
    out.report.push('\n');
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cases_have_the_columns_and_tanks_asked_for() {
        let m = marrone_case(40, 2.4);
        assert_eq!(m.particles().len(), 80 * 40);
        assert!((m.end_time - 2.4 / (G / MARRONE_H).sqrt()).abs() < 1e-12);
        let c = martin_moyce_case(20, 3.0);
        assert_eq!(c.particles().len(), 20 * 40);
        assert!((c.spacing - MM_WIDTH / 20.0).abs() < 1e-15);
        let x_max = c
            .build()
            .particles
            .pos
            .iter()
            .map(|x| x[0])
            .fold(0.0, f64::max);
        assert!((x_max - (MM_WIDTH - 0.5 * c.spacing)).abs() < 1e-12);
    }

    #[test]
    fn interpolation_and_first_crossing_invert_each_other() {
        let line = [(0.0, 1.0), (1.0, 2.0), (3.0, 6.0)];
        assert_eq!(interpolate(&line, 2.0), Some(4.0));
        assert_eq!(interpolate(&line, 0.0), Some(1.0));
        assert_eq!(interpolate(&line, 3.5), None);
        assert_eq!(first_reaching(&line, 4.0), Some(2.0));
        assert_eq!(first_reaching(&line, 7.0), None);
    }

    #[test]
    fn a_run_ahead_by_a_constant_time_has_that_lag_and_no_error_once_delayed() {
        // The measurements, a straight line, and a run 0.25 ahead of them.
        let reference: Vec<(f64, f64)> = (1..6).map(|k| (k as f64, 0.5 * k as f64 + 1.0)).collect();
        let sim: Vec<(f64, f64)> = (0..80)
            .map(|k| {
                let t = 0.1 * k as f64;
                (t, 0.5 * (t + 0.25) + 1.0)
            })
            .collect();
        assert!((mean_lag(&sim, &reference, 10.0) - 0.25).abs() < 1e-9);
        assert!(worst(&errors(&sim, &reference, 10.0, 0.25)).abs() < 1e-9);
        assert!(worst(&errors(&sim, &reference, 10.0, 0.0)) > 0.03);
    }
}

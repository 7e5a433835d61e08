//! Solid walls (`[[walls]]`, `meniscus::walls`): a water column at rest in a tank, Poiseuille
//! flow between plates, and the one-line refusals of bad wall input.

#[allow(dead_code)]
mod support;

use meniscus::case;
use meniscus::run::run;
use support::{parse, quiet, refused};

/// A water column 0.2 m wide and 0.4 m deep at rest in a tank, dx = 0.01 m (20 x 40 particles).
const COLUMN: &str = r#"
dimension = 2
gravity = [0.0, -9.81]
[fluid]
density = 1000.0
viscosity = 1.0e-3
[particles]
spacing = 0.01
shape = { kind = "rectangle", center = [0.1, 0.2], size = [0.2, 0.4] }
[[walls]]
kind = "box_inside"
min = [0.0, 0.0]
max = [0.2, 0.6]
[time]
end = END
[output]
vtk = false
"#;

/// The column's pressure below the two surface rows is hydrostatic, `rho g (y_s - y)` with
/// `y_s` the top row of particles (where the free surface holds `p = 0`; the column's edge is
/// half a spacing above it), the fluid stays at rest, and no particle enters a wall.
#[test]
fn a_column_at_rest_is_hydrostatic() {
    let c = parse(&COLUMN.replace("END", "4.0"));
    let (rho, g, h) = (1000.0, 9.81, 0.395);
    let speed_bound = 1e-3 * (g * 0.4f64).sqrt();
    let (mut steps, mut max_speed, mut in_walls) = (0, 0.0f64, 0);
    let mut worst = 0.0f64;
    run(&c, &quiet("column"), |sim, info| {
        steps += 1;
        max_speed = max_speed.max(sim.particles.max_speed());
        in_walls = in_walls.max(info.in_walls);
        if steps % 50 == 0 {
            for (x, p) in sim.particles.pos.iter().zip(&sim.particles.pressure) {
                let depth = h - x[1];
                if depth > 2.0 * 0.01 {
                    let exact = rho * g * depth;
                    worst = worst.max((p - exact).abs() / exact);
                }
            }
        }
    })
    .unwrap();
    println!(
        "column: {steps} steps, largest speed {max_speed:.3e} m/s (bound {speed_bound:.3e}), worst pressure error {:.3}%",
        100.0 * worst
    );
    assert_eq!(in_walls, 0, "no particle inside a wall");
    assert!(max_speed < speed_bound, "speed {max_speed:e} m/s");
    assert!(
        worst < 0.01,
        "pressure {:.3}% off rho g depth",
        100.0 * worst
    );
}

/// Plane Poiseuille flow: plates at y = +-L/2, L = 1 mm, periodic along x, body force
/// g = 1e-4 m/s^2, nu = 1e-6 m^2/s, 20 particles across. The steady profile is
/// `g (L^2/4 - y^2) / (2 nu)`, 1.25e-5 m/s on the axis (Morris, Fox & Zhu 1997).
const CHANNEL: &str = r#"
dimension = 2
gravity = [1.0e-4, 0.0]
[fluid]
density = 1000.0
viscosity = 1.0e-3
[particles]
spacing = 5.0e-5
shape = { kind = "rectangle", center = [3.0e-4, 0.0], size = [6.0e-4, 1.0e-3] }
[domain]
kind = "periodic"
min = [0.0, -1.0e-3]
max = [6.0e-4, 1.0e-3]
[[walls]]
kind = "plane"
point = [0.0, -5.0e-4]
normal = [0.0, 1.0]
slip = "SLIP"
[[walls]]
kind = "plane"
point = [0.0, 5.0e-4]
normal = [0.0, -1.0]
slip = "SLIP"
[time]
end = 2.0
max_dt = 1.0e-2
[numerics]
viscosity_solver = "implicit"
free_surface = false
[output]
vtk = false
"#;

/// The steady Poiseuille profile within 1% of the axis speed, with the implicit viscous term
/// at 128 times the explicit limit; no particle enters a plate.
#[test]
fn poiseuille_flow_between_plates() {
    let c = parse(&CHANNEL.replace("SLIP", "no_slip"));
    let (g, nu, l) = (1e-4, 1e-6, 1e-3);
    let exact = |y: f64| g * (l * l / 4.0 - y * y) / (2.0 * nu);
    let mut in_walls = 0;
    let mut worst = 0.0f64;
    let mut last_time = 0.0;
    run(&c, &quiet("poiseuille"), |sim, info| {
        in_walls = in_walls.max(info.in_walls);
        last_time = sim.time;
        if sim.time > 1.9 {
            worst = sim
                .particles
                .pos
                .iter()
                .zip(&sim.particles.vel)
                .map(|(x, v)| (v[0] - exact(x[1])).abs() / exact(0.0))
                .fold(0.0, f64::max);
        }
    })
    .unwrap();
    println!(
        "poiseuille: worst error {:.3}% of the axis speed at t = {last_time}",
        100.0 * worst
    );
    assert_eq!(in_walls, 0);
    assert!(worst < 0.01, "profile {:.3}% off", 100.0 * worst);
}

/// Bad wall input is one line naming the field.
#[test]
fn bad_walls_are_refused_with_one_line() {
    let base = COLUMN.replace("END", "1.0");
    let overlap = base.replace("max = [0.2, 0.6]", "max = [0.15, 0.6]");
    assert_eq!(
        refused::<2>(&overlap),
        "particles.shape overlaps walls[0]: 200 particles lie inside it or within a quarter spacing of it"
    );
    let angle = base.replace(
        "max = [0.2, 0.6]",
        "max = [0.2, 0.6]\ncontact_angle = 180.0",
    );
    assert_eq!(
        refused::<2>(&angle),
        "walls[0].contact_angle = 180: must be in (0, 180) degrees"
    );
    let thin = base.replace(
        "[[walls]]",
        "[[walls]]\nkind = \"box_outside\"\nmin = [0.3, 0.0]\nmax = [0.31, 0.5]\n[[walls]]",
    );
    assert!(
        refused::<2>(&thin).starts_with("walls[0] is 1.000e-2 thick"),
        "{}",
        refused::<2>(&thin)
    );
    let plane = base.replace(
        "[[walls]]",
        "[[walls]]\nkind = \"plane\"\npoint = [0.0, -0.1]\nnormal = [0.0, 1.0]\n[[walls]]",
    );
    assert!(
        refused::<2>(&plane).starts_with("walls[0]: a plane needs min and max"),
        "{}",
        refused::<2>(&plane)
    );
    let unknown = base.replace("kind = \"box_inside\"", "kind = \"sphere\"");
    assert!(
        refused::<2>(&unknown).contains("sphere"),
        "{}",
        refused::<2>(&unknown)
    );
}

/// The same column in 3D (8 x 8 x 16 particles): at rest, hydrostatic, and the frames hold the
/// boundary particles after the fluid with the field `wall`.
#[test]
fn a_3d_column_at_rest_is_hydrostatic_and_its_frames_show_the_walls() {
    let text = r#"
dimension = 3
gravity = [0.0, 0.0, -9.81]
[fluid]
density = 1000.0
viscosity = 1.0e-3
[particles]
spacing = 0.01
shape = { kind = "rectangle", center = [0.04, 0.04, 0.08], size = [0.08, 0.08, 0.16] }
[[walls]]
kind = "box_inside"
min = [0.0, 0.0, 0.0]
max = [0.08, 0.08, 0.25]
[time]
end = 0.4
[output]
every = 0.4
"#;
    let c = case::parse(text)
        .unwrap()
        .validate::<3>("column3d")
        .unwrap();
    let n_fluid = 8 * 8 * 16;
    let n_walls = c.walls.as_ref().unwrap().len();
    let mut opts = quiet("column3d");
    opts.frames = true;
    let (mut max_speed, mut worst) = (0.0f64, 0.0f64);
    let summary = run(&c, &opts, |sim, _| {
        max_speed = max_speed.max(sim.particles.max_speed());
        if sim.step_count > 0 {
            for (x, p) in sim.particles.pos.iter().zip(&sim.particles.pressure) {
                let depth = 0.155 - x[2];
                if depth > 0.015 {
                    worst = worst.max((p - 1000.0 * 9.81 * depth).abs() / (1000.0 * 9.81 * depth));
                }
            }
        }
    })
    .unwrap();
    assert!(max_speed < 1e-3 * (9.81f64 * 0.16).sqrt(), "{max_speed}");
    assert!(worst < 0.01, "pressure {:.3}% off", 100.0 * worst);
    let frame = std::fs::read_to_string(opts.out_dir.join("column3d_00000.vtu")).unwrap();
    assert!(
        frame.contains(&format!("NumberOfPoints=\"{}\"", n_fluid + n_walls)),
        "fluid and walls in the frame"
    );
    let wall_field = frame.split("Name=\"wall\"").nth(1).expect("a wall field");
    let flags: Vec<&str> = wall_field.lines().skip(1).take(n_fluid + n_walls).collect();
    assert_eq!(flags.iter().filter(|f| **f == "1").count(), n_walls);
    assert_eq!(flags.iter().filter(|f| **f == "0").count(), n_fluid);
    assert!(summary.frames >= 2);
}

/// Without walls gravity is a body force: a drop in free fall (R/dx = 15) falls at `g` exactly
/// and does not deform. (The hydrostatic pressure, which walls switch on, gives 6% slow here.)
#[test]
fn a_drop_without_walls_falls_at_g() {
    let c = parse(
        r#"
dimension = 2
gravity = [0.0, -9.81]
[fluid]
density = 1000.0
viscosity = 0.1
[particles]
spacing = 1.0e-4
shape = { kind = "circle", center = [0.0, 0.0], radius = 1.5e-3 }
[time]
end = 2.0e-3
[output]
vtk = false
"#,
    );
    let mut sim = c.build();
    while sim.time < c.end_time - 1e-12 {
        sim.step().unwrap();
    }
    let p = &sim.particles;
    for v in &p.vel {
        assert!(
            (v[1] + 9.81 * sim.time).abs() < 1e-9 && v[0].abs() < 1e-9,
            "{v:?}"
        );
    }
}

/// Free-slip plates hold no shear: the channel's fluid accelerates as a plug, `u = g t` at every
/// particle, with nothing through the plates. Measured: 8e-7 of `max(g t, 1e-4 m/s)` at worst over
/// 0.2 s (the pressure solve's tolerance); no-slip plates depart from the plug by order one.
#[test]
fn free_slip_plates_let_the_channel_accelerate_as_a_plug() {
    let c = parse(
        &CHANNEL
            .replace("SLIP", "free_slip")
            .replace("end = 2.0", "end = 0.2"),
    );
    let mut in_walls = 0;
    let mut worst = 0.0f64;
    run(&c, &quiet("free-slip"), |sim, info| {
        in_walls = in_walls.max(info.in_walls);
        let plug = 1e-4 * sim.time;
        for v in &sim.particles.vel {
            worst = worst
                .max((v[0] - plug).abs() / 1e-4f64.max(plug))
                .max(v[1].abs() / 1e-4f64.max(plug));
        }
    })
    .unwrap();
    println!(
        "free slip: worst departure from the plug {:.3e} of g t",
        worst
    );
    assert_eq!(in_walls, 0);
    assert!(worst < 1e-5, "{worst:e}");
}

/// The dam break in the peer's tank (`cases/dam_break.toml`, Marrone et al.'s column, H / dx = 40,
/// 3,200 particles): the surge front follows TrixiParticles.jl's published front at the same
/// resolution within 5% until it reaches the far wall, and no particle enters a wall. At
/// H / dx = 20 the front is 8% behind the peer's at 40: its tongue is one or two particles thick.
#[test]
fn the_dam_break_front_follows_the_peer_and_no_particle_enters_a_wall() {
    use meniscus::validate::dam_break::{
        G, MARRONE_H, PEER_EDAC_40, front_run, marrone_case, peer_errors, peer_front, worst,
    };
    let case = marrone_case(40, 2.4);
    let dir = std::env::temp_dir().join("meniscus_test_dam_break");
    let r = front_run(&case, &dir).expect("the dam break runs");
    let errors = peer_errors(&peer_front(&r), &PEER_EDAC_40);
    eprintln!("errors against the peer: {errors:.4?}");
    let worst = worst(&errors).abs();
    eprintln!(
        "worst {:.2}%, in walls {}, max speed {:.3} m/s",
        100.0 * worst,
        r.in_walls,
        r.max_speed
    );
    assert!(worst < 0.05, "front {:.2}% from the peer's", 100.0 * worst);
    assert_eq!(r.in_walls, 0, "particles entered a wall");
    // The fastest particle is not faster than the shallow-water front, 2 sqrt(g H), by more
    // than a tenth: nothing is shot out of the tongue.
    assert!(
        r.max_speed < 1.1 * 2.0 * (G * MARRONE_H).sqrt(),
        "max speed {}",
        r.max_speed
    );
}

/// The peer's tank at H / dx = 20 (800 particles) run on past the impact to
/// `t sqrt(g / H)` = 12 (3 s): the run-up jet's climb, fall and plunge, and the sloshing after.
/// The run reaches its end; its mechanical energy rises above its initial value by at most 1%
/// (0.52% measured, at t = 0.24 s as the tongue forms) and ends between that of the level fluid
/// at rest and its start; no particle enters a wall. With the shift's velocity change unlimited
/// (`shifting::velocity_correction`) this run blew up at t = 1.48 s, its energy 0.78% above
/// its start at t = 0.24 s.
#[test]
fn the_dam_break_runs_on_past_the_impact_without_gaining_energy() {
    use meniscus::validate::dam_break::{
        LEVEL_ENERGY_RATIO, PAST_IMPACT_END, energy_run, marrone_case,
    };
    let case = marrone_case(20, PAST_IMPACT_END);
    let dir = std::env::temp_dir().join("meniscus_test_dam_break_past_impact");
    let r = energy_run(&case, &dir).expect("the dam break runs");
    let (t_max, largest) =
        r.energy.iter().copied().fold(
            (0.0, f64::NEG_INFINITY),
            |a, e| if e.1 > a.1 { e } else { a },
        );
    let (t_end, e_end) = *r.energy.last().unwrap();
    eprintln!(
        "reached t = {t_end:.3} s, largest E/E0 {largest:.4} at t = {t_max:.3} s, at the end {e_end:.3}, max speed {:.2} m/s, in walls {}",
        r.max_speed, r.in_walls
    );
    assert!(r.stopped.is_none(), "the run stopped: {:?}", r.stopped);
    assert!(largest < 1.01, "the energy rose to {largest} of its start");
    assert!(
        e_end > LEVEL_ENERGY_RATIO && e_end < 0.95,
        "energy at the end {e_end}"
    );
    assert_eq!(r.in_walls, 0, "particles entered a wall");
}

/// A drop falling inside a tank, before it reaches the floor: the hydrostatic split is in use
/// (walls, gravity, a free surface), and with the renormalised gradient of its solved part the
/// drop falls at `g` (within 0.01% measured; 6% slow without the renormalisation).
#[test]
fn a_drop_in_a_tank_falls_at_g() {
    let text = r#"
dimension = 2
gravity = [0.0, -9.81]
[fluid]
density = 1000.0
viscosity = 1.0e-3
[particles]
spacing = 1.0e-4
shape = { kind = "circle", center = [0.005, 0.008], radius = 1.5e-3 }
[[walls]]
kind = "box_inside"
min = [0.0, 0.0]
max = [0.01, 0.012]
[time]
end = 5.0e-3
[output]
vtk = false
"#;
    let case = parse(text);
    let mut vy = Vec::new();
    let summary = run(&case, &quiet("meniscus_test_drop_in_tank"), |sim, _| {
        vy = sim.particles.vel.iter().map(|v| v[1]).collect();
    })
    .expect("the drop falls");
    let mean = vy.iter().sum::<f64>() / vy.len() as f64;
    let expected = -9.81 * summary.time;
    eprintln!("mean vy {mean:.6e}, g t {expected:.6e}");
    assert!(
        (mean / expected - 1.0).abs() < 0.01,
        "{mean} against {expected}"
    );
}

//! The smoothing study (paper Fig. 3): the interface reconstruction alone, on a shape with known
//! curvature, to show what the RBF fit's smoothing trades between noise and the true shape.

use super::{Row, StudyOutput, ValidateOptions};
use crate::Vector;
use crate::interface::{ReconstructionParams, reconstruct};
use crate::plot::{self, Scene};
use std::fmt::Write as _;

/// The smoothing study (paper Fig. 3): the three-lobed drop `r = R (1 + 0.12 cos 3 theta)`, R/dx = 25,
/// reconstructed by the global RBF fit at three smoothings (interpolation, a trade-off, too smooth)
/// and by the default adaptive fit; curvature error and contour distance from the true shape.
pub fn smoothing(opts: &ValidateOptions) -> std::io::Result<StudyOutput> {
    use crate::interface::shapes::{
        contour_max_distance, curvature_error, lobed_drop, mean_abs_curvature,
    };
    use crate::interface::{SolverKind, rho_from_eta};
    let ratio = 25.0;
    let (particles, curve) = lobed_drop(ratio, 1.0);
    let mean_k = mean_abs_curvature(&curve);
    let mut out = StudyOutput::default();
    let _ = writeln!(
        out.report,
        "## Smoothing (paper Fig. 3)\n\nThree-lobed drop r = R (1 + 0.12 cos 3 theta), R/dx = {ratio}, lattice particles, h = dx. Curvature error: RMS over band particles against the curvature at the nearest point of the true curve, relative to the mean |kappa|.\n\n| fit | eta | rho (dx-scaled) | curvature RMS error | contour max distance (dx) |\n| --- | --- | --- | --- | --- |"
    );
    let eta_of = |rho: f64| rho / (1.0 + rho);
    let cases: [(&str, Option<f64>); 4] = [
        ("global, interpolation", Some(0.0)),
        ("global, trade-off", Some(eta_of(1e4))),
        ("global, too smooth", Some(eta_of(1e10))),
        ("adaptive (default)", None),
    ];
    let mut scene = Scene {
        particles: &particles,
        ..Default::default()
    };
    let truth: Vec<Vector<2>> = (0..=720)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / 720.0;
            let r = ratio * (1.0 + 0.12 * (3.0 * t).cos());
            Vector::<2>::new(r * t.cos(), r * t.sin())
        })
        .collect();
    scene.curves.push((truth, 4));
    for (k, (label, eta)) in cases.iter().enumerate() {
        let mut params = ReconstructionParams::new(1.0);
        if let Some(e) = eta {
            params.solver = SolverKind::Global;
            params.eta = *e;
        }
        let rec = reconstruct(&particles, &params).map_err(std::io::Error::other)?;
        let (rms, _) = curvature_error(&rec.eval_points, &rec.kappa, &rec.in_band, &curve);
        let contour = rec.contour(0.25);
        let dist = contour_max_distance(&contour, &curve);
        let _ = writeln!(
            out.report,
            "| {label} | {} | {} | {:.1}% | {dist:.2} |",
            eta.map(|e| format!("{e}")).unwrap_or_else(|| "-".into()),
            eta.map(|e| format!("{:.0e}", rho_from_eta(e)))
                .unwrap_or_else(|| "-".into()),
            100.0 * rms / mean_k
        );
        out.rows.push(Row {
            study: "smoothing".into(),
            model: (*label).into(),
            case: "lobed_drop".into(),
            resolution: ratio,
            quantity: "curvature_rms_over_mean".into(),
            simulated: rms / mean_k,
            analytic: 0.0,
        });
        if k != 3 {
            for pl in contour.polylines {
                scene.curves.push((pl.drawn_points(), k));
            }
        }
    }
    scene.labels = vec![
        "interpolation".into(),
        "trade-off".into(),
        "too smooth".into(),
        String::new(),
        "true shape".into(),
    ];
    let fig = opts.out_dir.join("smoothing.png");
    plot::scene(
        &fig,
        "three-lobed drop: C_rbf = 0.5 at three smoothings (Fig. 3)",
        &scene,
    )
    .map_err(std::io::Error::other)?;
    out.figures.push(fig);
    out.report.push('\n');
    let along = curvature_along_shapes(opts)?;
    out.report.push_str(&along.report);
    out.rows.extend(along.rows);
    out.figures.extend(along.figures);
    Ok(out)
}

/// The curvature along the arc length of every test shape ([`crate::interface::shapes::test_shapes`]),
/// exact, from the default fit and from the smoothing RBF with the discrepancy principle, like
/// the paper's Fig. 3 for the other shapes; one figure each and a table of the errors.
pub fn curvature_along_shapes(opts: &ValidateOptions) -> std::io::Result<StudyOutput> {
    use crate::interface::shapes::{
        arc_lengths, curvature_error, curve_particles, mean_abs_curvature, test_shapes,
    };
    use crate::interface::{SmoothingRule, SolverKind};
    use crate::plot::Series;
    let mut out = StudyOutput::default();
    let _ = writeln!(
        out.report,
        "## Curvature along the interface\n\nLattice particles (dx = 1, h = dx) filling each shape; curvature of the band particles at their foot on the interface against the arc length of the nearest point of the true curve. RMS (largest) error over band particles relative to the shape's mean |kappa|.\n\n| shape | adaptive (default) | global, eta = \"discrepancy\" | rho chosen |\n| --- | --- | --- | --- |"
    );
    let discrepancy = ReconstructionParams {
        solver: SolverKind::Global,
        smoothing: SmoothingRule::Discrepancy { noise: 0.0 },
        ..ReconstructionParams::new(1.0)
    };
    for (name, curve) in test_shapes() {
        let curve = curve.as_ref();
        let particles = curve_particles(curve, 1.0);
        let mean = mean_abs_curvature(curve);
        let n = 720;
        let ts: Vec<f64> = (0..n)
            .map(|k| std::f64::consts::TAU * k as f64 / n as f64)
            .collect();
        let (s_exact, _) = arc_lengths(curve, &ts);
        let mut series = vec![Series {
            name: "exact".into(),
            points: s_exact
                .iter()
                .zip(&ts)
                .map(|(s, t)| (*s, curve.curvature(*t)))
                .collect(),
            markers: false,
        }];
        let mut cells = Vec::new();
        let mut rho_chosen = f64::NAN;
        for (label, params) in [
            ("adaptive", ReconstructionParams::new(1.0)),
            ("discrepancy", discrepancy),
        ] {
            let rec = reconstruct(&particles, &params).map_err(std::io::Error::other)?;
            let (rms, max) = curvature_error(&rec.eval_points, &rec.kappa, &rec.in_band, curve);
            cells.push(format!(
                "{:.1}% ({:.0}%)",
                100.0 * rms / mean,
                100.0 * max / mean
            ));
            if label == "discrepancy" {
                rho_chosen = rec.rho_scaled;
            }
            out.rows.push(Row {
                study: "smoothing".into(),
                model: label.into(),
                case: name.replace([' ', ',', '/', ':'], "_"),
                resolution: 1.0,
                quantity: "curvature_rms_over_mean".into(),
                simulated: rms / mean,
                analytic: 0.0,
            });
            let band: Vec<usize> = (0..particles.len()).filter(|&i| rec.in_band[i]).collect();
            let t_near: Vec<f64> = band
                .iter()
                .map(|&i| curve.nearest(&rec.eval_points[i]).0)
                .collect();
            let (s, _) = arc_lengths(curve, &t_near);
            let mut points: Vec<(f64, f64)> = s
                .into_iter()
                .zip(band.iter().map(|&i| rec.kappa[i]))
                .collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            series.push(Series {
                name: label.into(),
                points,
                markers: true,
            });
        }
        let _ = writeln!(
            out.report,
            "| {name} | {} | {} | {rho_chosen:.1e} |",
            cells[0], cells[1]
        );
        let slug: String = name
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect();
        let fig = opts.out_dir.join(format!("curvature_{slug}.png"));
        plot::lines(
            &fig,
            &format!("{name}: curvature along the interface"),
            "arc length (dx)",
            "kappa (1/dx)",
            &series,
            false,
            false,
        )
        .map_err(std::io::Error::other)?;
        out.figures.push(fig);
    }
    out.report.push('\n');
    Ok(out)
}

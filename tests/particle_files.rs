//! `reconstruct --particles` on the particle files of other SPH codes: the files of
//! tests/data/particle_files/ (written by scripts/make_particle_files.py in each code's layout;
//! the README there says which) hold the points of `disc2d.csv` and `ball3d.csv`, and a reader
//! that drops, reorders, rounds or invents a point, or mistakes the dimension, fails here.

use meniscus::particle_files::{Format, ParticleSet, Select, read};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/particle_files");
/// The lattice spacing of both sets (1/16).
const DX: &str = "0.0625";

fn data(name: &str) -> PathBuf {
    Path::new(DATA).join(name)
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "meniscus-particle-files-{name}-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn selects(select: &[&str]) -> Vec<Select> {
    select.iter().map(|s| s.parse().unwrap()).collect()
}

fn read_ok(path: &Path, select: &[&str]) -> ParticleSet {
    read(path, &selects(select)).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The reference sets, read from the CSV files (the format `reconstruct` read first).
struct Reference {
    /// The disc's fluid, in file order.
    fluid: Vec<Vec<f64>>,
    /// The row of wall particles below it, in file order.
    walls: Vec<Vec<f64>>,
    /// The ball, in file order.
    ball: Vec<Vec<f64>>,
}

fn reference() -> Reference {
    let fluid = read_ok(&data("disc2d.csv"), &["wall=0"]);
    let walls = read_ok(&data("disc2d.csv"), &["wall=1"]);
    let ball = read_ok(&data("ball3d.csv"), &[]);
    assert_eq!((fluid.dim, fluid.points.len()), (2, 316));
    assert_eq!((walls.dim, walls.points.len()), (2, 12));
    assert_eq!((ball.dim, ball.points.len()), (3, 280));
    Reference {
        fluid: fluid.points,
        walls: walls.points,
        ball: ball.points,
    }
}

fn sorted(mut pts: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
    pts.sort_by(|a, b| {
        a.iter()
            .zip(b)
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    pts
}

#[test]
fn every_file_holds_the_points_of_its_csv() {
    let r = reference();
    let disc_all = sorted([r.fluid.clone(), r.walls.clone()].concat());
    // Every coordinate is a multiple of 1/32 below 1, exact in float32, float64 and the
    // decimals the files print: the points must agree to the last bit, not to a tolerance.
    let fluid_only = [
        ("disc2d_trixi.vtu", Format::VtkXml),
        ("disc2d_appended64.vtp", Format::VtkXml),
        ("disc2d_splishsplash.vtk", Format::VtkLegacy),
        ("disc2d_pysph_v1.npz", Format::Npz),
    ];
    for (name, format) in fluid_only {
        let set = read_ok(&data(name), &[]);
        assert_eq!((set.format, set.dim), (format, 2), "{name}");
        assert_eq!(set.points, r.fluid, "{name}");
    }
    for name in [
        "ball3d_trixi.vtu",
        "ball3d_dsph.vtk",
        "ball3d_pysph.npz",
        "ball3d_flat.npz",
    ] {
        let set = read_ok(&data(name), &[]);
        assert_eq!(set.dim, 3, "{name}");
        assert_eq!(set.points, r.ball, "{name}");
    }
    // Fluid and walls together: every point once, whatever order the code writes them in
    // (DualSPHysics puts the boundary first).
    for name in [
        "disc2d.csv",
        "disc2d_meniscus.vtu",
        "disc2d_binary.vtu",
        "disc2d_dsph.vtp",
        "disc2d_dsph.vtk",
        "disc2d_dsph_ascii.vtk",
    ] {
        let set = read_ok(&data(name), &[]);
        assert_eq!(set.dim, 2, "{name}");
        assert_eq!(sorted(set.points), disc_all, "{name}");
    }
}

#[test]
fn select_keeps_the_fluid_of_files_that_hold_walls_too() {
    let r = reference();
    // Each code's own marker: meniscus' `wall` flag, DualSPHysics' `Type` (3 fluid, 0 fixed
    // boundary; a FIELD array in the ASCII file), PySPH's particle arrays.
    let cases: [(&str, &str, &str); 6] = [
        ("disc2d_meniscus.vtu", "wall=0", "wall=1"),
        ("disc2d_binary.vtu", "wall=0", "wall=1"),
        ("disc2d_dsph.vtp", "Type=3", "Type=0"),
        ("disc2d_dsph.vtk", "Type=3", "Type=0"),
        ("disc2d_dsph_ascii.vtk", "Type=3", "Type=0"),
        ("disc2d_pysph.npz", "array=fluid", "array=boundary"),
    ];
    for (name, fluid, walls) in cases {
        let set = read_ok(&data(name), &[fluid]);
        assert_eq!(set.points, r.fluid, "{name} --select {fluid}");
        let set = read_ok(&data(name), &[walls]);
        assert_eq!(set.points, r.walls, "{name} --select {walls}");
    }
    // A PySPH file with a fluid and a boundary array gives the fluid unless told otherwise.
    assert_eq!(read_ok(&data("disc2d_pysph.npz"), &[]).points, r.fluid);
    // Selections combine, all of them holding: the fluid's density is 1000 everywhere, and
    // the pressure 1000 (x + 2y) picks one wall particle, (-5.5 dx, -12.5 dx), of the twelve.
    let set = read_ok(&data("disc2d_dsph.vtp"), &["Type=3", "Rhop=1000"]);
    assert_eq!(set.points, r.fluid);
    let err = read(
        &data("disc2d_dsph.vtp"),
        &selects(&["Type=0", "Press=-1906.25"]),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.ends_with("1 particles with --select Type=0 Press=-1906.25: need at least 8"),
        "{err}"
    );
}

#[test]
fn z_zero_everywhere_is_2d_and_one_nonzero_z_makes_the_set_3d() {
    let text = std::fs::read_to_string(data("disc2d_dsph_ascii.vtk")).unwrap();
    let first = "-0.34375 -0.78125 0\n";
    assert!(text.contains(first), "the first wall particle moved");
    let dir = tmp("z");
    let path = dir.join("lifted.vtk");
    std::fs::write(&path, text.replacen(first, "-0.34375 -0.78125 0.5\n", 1)).unwrap();
    let set = read_ok(&path, &[]);
    assert_eq!((set.dim, set.points.len()), (3, 328));
    assert_eq!(set.points[0], vec![-0.34375, -0.78125, 0.5]);
    // The lifted point is a wall: the fluid alone is flat again.
    let fluid = read_ok(&path, &["Type=3"]);
    assert_eq!((fluid.dim, fluid.points.len()), (2, 316));
}

fn meniscus(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_meniscus"))
        .args(args)
        .output()
        .unwrap()
}

/// `reconstruct` on `file` with `select`, its output CSV.
fn reconstruct(dir: &Path, file: &str, select: &[&str]) -> String {
    let input = data(file);
    let out = dir.join(format!("{file}.csv"));
    let mut args = vec!["reconstruct", "--particles", input.to_str().unwrap()];
    args.extend(["--spacing", DX, "--out", out.to_str().unwrap()]);
    for s in select {
        args.extend(["--select", s]);
    }
    let o = meniscus(&args);
    assert!(
        o.status.success(),
        "{file}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    std::fs::read_to_string(&out).unwrap()
}

/// The band's mean of the `kappa` column.
fn band_mean_kappa(csv: &str) -> f64 {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (kappa, band) = (col("kappa"), col("band"));
    let (mut n, mut sum) = (0, 0.0);
    for l in lines {
        let f: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
        if f[band] == 1.0 {
            n += 1;
            sum += f[kappa];
        }
    }
    assert!(n > 50, "{n} band particles");
    sum / n as f64
}

#[test]
fn reconstruct_gives_the_csvs_curvature_from_every_format() {
    let dir = tmp("reconstruct");
    let disc = reconstruct(&dir, "disc2d.csv", &["wall=0"]);
    let ball = reconstruct(&dir, "ball3d.csv", &[]);
    // The disc's radius is 10 dx, the ball's 4 dx: curvature 1/R in 2D and 2/R in 3D, within
    // the few per cent a lattice this coarse allows.
    let (r_disc, r_ball) = (10.0 / 16.0, 4.0 / 16.0);
    let k = band_mean_kappa(&disc);
    assert!((k * r_disc - 1.0).abs() < 0.02, "disc: mean kappa {k}");
    let k = band_mean_kappa(&ball);
    assert!(
        (k * r_ball / 2.0 - 1.0).abs() < 0.03,
        "ball: mean kappa {k}"
    );
    // The same points in the same order give the same output, column for column.
    for (file, select, want) in [
        ("disc2d_trixi.vtu", &[][..], &disc),
        ("disc2d_dsph.vtk", &["Type=3"][..], &disc),
        ("disc2d_meniscus.vtu", &["wall=0"][..], &disc),
        ("disc2d_pysph.npz", &[][..], &disc),
        ("ball3d_trixi.vtu", &[][..], &ball),
        ("ball3d_pysph.npz", &[][..], &ball),
    ] {
        let got = reconstruct(&dir, file, select);
        assert_eq!(got.lines().count(), want.lines().count(), "{file}");
        for (n, (g, w)) in got.lines().zip(want.lines()).enumerate() {
            assert_eq!(g, w, "{file}: line {}", n + 1);
        }
    }
}

/// Runs `reconstruct` on `path`, expects it to fail with one line naming the file, and
/// returns that line.
fn fails(path: &Path, select: &[&str]) -> String {
    let mut args = vec!["reconstruct", "--particles", path.to_str().unwrap()];
    args.extend(["--spacing", DX]);
    let name = path.file_name().unwrap().to_string_lossy();
    let out = tmp("out").join(format!("{name}.out.csv"));
    args.extend(["--out", out.to_str().unwrap()]);
    for s in select {
        args.extend(["--select", s]);
    }
    let o = meniscus(&args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{}: {err}", path.display());
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with(&format!("error: {}: ", path.display())),
        "{err}"
    );
    assert!(!out.exists(), "{} written after an error", out.display());
    err.trim_end().to_string()
}

fn write(dir: &Path, name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// The byte range of the text of the `<DataArray ... Name="{name}" ...>` element.
fn array_text(xml: &str, name: &str) -> std::ops::Range<usize> {
    let tag = xml.find(&format!("Name=\"{name}\"")).unwrap();
    let start = tag + xml[tag..].find('>').unwrap() + 1;
    let end = start + xml[start..].find("</DataArray>").unwrap();
    start..end
}

#[test]
fn a_file_of_no_known_format_is_named_with_the_formats_accepted() {
    let dir = tmp("unknown");
    // Bytes from a fixed linear congruential generator: no header any reader knows, and an
    // extension that says nothing.
    let mut s = 0x2545_f491_4f6c_dd1du64;
    let noise: Vec<u8> = (0..4096)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 56) as u8
        })
        .collect();
    let err = fails(&write(&dir, "noise.dat", noise), &[]);
    assert!(err.contains("cannot tell the file's format"), "{err}");
    for accepted in ["CSV", "VTK XML (.vtu, .vtp)", "legacy VTK (.vtk)", ".npz"] {
        assert!(err.contains(accepted), "{err}");
    }
    // The contents decide before the extension: a VTK file named .csv is read as VTK.
    let vtk = std::fs::read(data("disc2d_dsph.vtk")).unwrap();
    let renamed = write(&dir, "dsph.csv", vtk);
    let set = read_ok(&renamed, &["Type=3"]);
    assert_eq!((set.format, set.points.len()), (Format::VtkLegacy, 316));
}

#[test]
fn vtk_files_without_points_say_so() {
    let dir = tmp("nopoints");
    let legacy = "# vtk DataFile Version 3.0\nPartVTK\nASCII\nDATASET POLYDATA\n";
    let err = fails(&write(&dir, "empty.vtk", legacy), &[]);
    assert!(err.ends_with("no points"), "{err}");
    let zero = format!("{legacy}POINTS 0 float\n");
    let err = fails(&write(&dir, "zero.vtk", zero), &[]);
    assert!(err.ends_with("POINTS 0: no points"), "{err}");

    let xml = std::fs::read_to_string(data("disc2d_meniscus.vtu")).unwrap();
    let (a, b) = (
        xml.find("<Points>").unwrap(),
        xml.find("</Points>").unwrap(),
    );
    let cut = format!("{}{}", &xml[..a], &xml[b + "</Points>".len()..]);
    let err = fails(&write(&dir, "nopoints.vtu", cut), &[]);
    assert!(
        err.ends_with("Piece 1: NumberOfPoints = 328 but no <Points> array"),
        "{err}"
    );
    let none = xml.replace("NumberOfPoints=\"328\"", "NumberOfPoints=\"0\"");
    let err = fails(&write(&dir, "zero.vtu", none), &[]);
    assert!(err.ends_with("NumberOfPoints = 0: no points"), "{err}");
}

#[test]
fn truncated_and_corrupt_data_is_named_not_decoded() {
    let dir = tmp("corrupt");
    // Legacy binary cut off inside POINTS: 328 points of 3 big-endian floats.
    let vtk = std::fs::read(data("disc2d_dsph.vtk")).unwrap();
    let err = fails(&write(&dir, "cut.vtk", &vtk[..1000]), &[]);
    assert!(
        err.contains("POINTS: truncated binary data: 3936 bytes needed"),
        "{err}"
    );

    // Inline base64 of the points cut to a quarter: 7872 bytes of Float64 wanted.
    let xml = std::fs::read_to_string(data("disc2d_binary.vtu")).unwrap();
    let r = array_text(&xml, "Points");
    let text = xml[r.clone()].trim();
    let short = format!(
        "{}{}{}",
        &xml[..r.start],
        &text[..text.len() / 16 * 4],
        &xml[r.end..]
    );
    let err = fails(&write(&dir, "cut.vtu", short), &[]);
    assert!(err.contains("DataArray Points: truncated data"), "{err}");
    assert!(err.contains("of 7872 bytes"), "{err}");

    // Base64 with characters outside its alphabet.
    let mut bad = xml.clone();
    bad.replace_range(r.start + 40..r.start + 44, "*!$%");
    let err = fails(&write(&dir, "bad64.vtu", bad), &[]);
    assert!(
        err.contains("DataArray Points: corrupt base64 data"),
        "{err}"
    );

    // TrixiParticles' appended raw zlib: a damaged stretch inside the first compressed block
    // of the points (after the UInt64 header of 3 + 8 sizes: 7584 bytes in blocks of 1 KiB).
    let raw = std::fs::read(data("disc2d_trixi.vtu")).unwrap();
    let appended = raw.windows(13).position(|w| w == b"<AppendedData").unwrap();
    let underscore = appended + raw[appended..].iter().position(|&b| b == b'_').unwrap();
    let head = String::from_utf8_lossy(&raw[..underscore]);
    let tag = head.find("Name=\"Points\"").unwrap();
    let off: usize = head[tag..]
        .split("offset=\"")
        .nth(1)
        .and_then(|s| s.split('"').next())
        .unwrap()
        .parse()
        .unwrap();
    let data_start = underscore + 1 + off;
    let mut damaged = raw.clone();
    for b in &mut damaged[data_start + 88 + 10..data_start + 88 + 30] {
        *b ^= 0x5a;
    }
    let err = fails(&write(&dir, "damaged.vtu", damaged), &[]);
    assert!(
        err.contains("DataArray Points: corrupt zlib block 1 of 8"),
        "{err}"
    );
    // The same file cut off inside the points' blocks.
    let err = fails(&write(&dir, "cut_zlib.vtu", &raw[..data_start + 400]), &[]);
    assert!(err.contains("DataArray Points: truncated data"), "{err}");
}

#[test]
fn selections_that_name_no_field_or_match_nothing_are_refused() {
    let dir = tmp("select");
    let err = fails(&data("disc2d_trixi.vtu"), &["Type=3"]);
    assert!(
        err.ends_with(
            "--select Type=...: no field Type (the file has: index, velocity, density, pressure)"
        ),
        "{err}"
    );
    let err = fails(&data("disc2d_dsph.vtk"), &["Type=7"]);
    assert!(
        err.ends_with("0 particles with --select Type=7: need at least 8"),
        "{err}"
    );
    let err = fails(&data("disc2d.csv"), &["wall=fluid"]);
    assert!(err.contains("fluid is not a number"), "{err}");
    let err = fails(&data("disc2d_pysph.npz"), &["array=solid"]);
    assert!(
        err.ends_with("no particle array solid (the file has: fluid, boundary)"),
        "{err}"
    );
    // A vector field cannot be compared with one number.
    let err = fails(&data("disc2d_trixi.vtu"), &["velocity=0"]);
    assert!(err.contains("field velocity has 3 components"), "{err}");
    let o = meniscus(&[
        "reconstruct",
        "--particles",
        data("disc2d.csv").to_str().unwrap(),
        "--spacing",
        DX,
        "--select",
        "wall",
        "--out",
        dir.join("x.csv").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("expected FIELD=VALUE"), "{err}");
}

/// A `.npy` file of float64 values, as numpy.save writes it (format 1.0).
fn npy(values: &[f64]) -> Vec<u8> {
    let mut header = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({},), }}",
        values.len()
    );
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut b = b"\x93NUMPY\x01\x00".to_vec();
    b.extend((header.len() as u16).to_le_bytes());
    b.extend(header.bytes());
    for v in values {
        b.extend(v.to_le_bytes());
    }
    b
}

fn npz(members: &[(&str, Vec<u8>)]) -> Vec<u8> {
    use std::io::Write as _;
    let mut z = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for (name, bytes) in members {
        z.start_file(*name, opts).unwrap();
        z.write_all(bytes).unwrap();
    }
    z.finish().unwrap().into_inner()
}

#[test]
fn an_npz_without_coordinates_says_what_it_holds() {
    let dir = tmp("npz");
    let r = reference();
    let col = |a: usize| -> Vec<f64> { r.ball.iter().map(|p| p[a]).collect() };
    // The same writer with x, y and z reads back as the ball: the archive itself is sound.
    let good = npz(&[
        ("x.npy", npy(&col(0))),
        ("y.npy", npy(&col(1))),
        ("z.npy", npy(&col(2))),
    ]);
    assert_eq!(read_ok(&write(&dir, "good.npz", good), &[]).points, r.ball);
    let bad = npz(&[
        ("u.npy", npy(&col(0))),
        ("v.npy", npy(&col(1))),
        ("rho.npy", npy(&[1000.0; 280])),
    ]);
    let err = fails(&write(&dir, "uv.npz", bad), &[]);
    assert!(
        err.ends_with("no particle arrays with x and y: no points"),
        "{err}"
    );
    // x without y in a PySPH-style group names what the array has.
    let half = npz(&[
        ("fluid/x.npy", npy(&col(0))),
        ("fluid/rho.npy", npy(&[1000.0; 280])),
    ]);
    let err = fails(&write(&dir, "xonly.npz", half), &[]);
    assert!(
        err.ends_with("particle array fluid has no x and y (it has: x, rho)"),
        "{err}"
    );
    // A zip cut short is no archive.
    let pysph = std::fs::read(data("disc2d_pysph.npz")).unwrap();
    let err = fails(&write(&dir, "cut.npz", &pysph[..pysph.len() / 2]), &[]);
    assert!(err.contains("not a readable zip archive"), "{err}");
}

#[test]
fn coincident_particles_are_named_by_their_place_in_the_file() {
    let dir = tmp("coincident");
    // A DualSPHysics ASCII file whose second fluid particle is moved onto the first.
    let text = std::fs::read_to_string(data("disc2d_dsph_ascii.vtk")).unwrap();
    let (p13, p14) = ("-0.59375 -0.15625 0\n", "-0.59375 -0.09375 0\n");
    assert!(text.contains(&format!("{p13}{p14}")));
    let twice = text.replacen(&format!("{p13}{p14}"), &format!("{p13}{p13}"), 1);
    let err = fails(&write(&dir, "twice.vtk", twice), &[]);
    assert!(
        err.ends_with(
            "points 13 and 14 hold the same point [-0.59375, -0.15625]: coincident particles"
        ),
        "{err}"
    );
    // In a CSV, by their lines.
    let csv = std::fs::read_to_string(data("disc2d.csv")).unwrap();
    let line2 = csv.lines().nth(1).unwrap();
    let err = fails(&write(&dir, "twice.csv", format!("{csv}{line2}\n")), &[]);
    assert!(err.contains("lines 2 and 330 hold the same point"), "{err}");
}

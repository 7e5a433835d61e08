"""The Python package against the command line: the same numbers from the same input.

Run with `pytest tests/python` after `pip install .`. The command line is `target/release/meniscus`
when it is built (or $MENISCUS_BIN), else `cargo run --release --`.
"""

import ast
import csv
import json
import math
import os
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

import meniscus

ROOT = Path(__file__).resolve().parents[2]

# The square droplet cut to a few dozen steps (dt is about 3.3e-6 s at the start).
SQUARE_END = 8.0e-5


def cli(*args, check=True):
    """Runs the command line; returns the finished process."""
    exe = os.environ.get("MENISCUS_BIN") or ROOT / "target" / "release" / "meniscus"
    cmd = [str(exe)] if Path(exe).is_file() else ["cargo", "run", "--release", "--quiet", "--"]
    done = subprocess.run(cmd + [str(a) for a in args], cwd=ROOT, capture_output=True, text=True)
    if check and done.returncode != 0:
        raise AssertionError(f"{cmd + list(args)} failed: {done.stderr}")
    return done


def lattice_disc(dx, radius):
    """Lattice points (cell centres) inside a circle at the origin."""
    n = int(radius / dx) + 1
    ij = np.arange(-n, n) + 0.5
    x, y = np.meshgrid(ij * dx, ij * dx, indexing="ij")
    pts = np.column_stack([x.ravel(), y.ravel()])
    return pts[np.hypot(pts[:, 0], pts[:, 1]) < radius]


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def square_text(end=SQUARE_END):
    """The README's case ending at `end`, with the full run's bound on the step (end / 100), so
    that it takes the full run's first steps."""
    text = (ROOT / "cases" / "square_droplet.toml").read_text()
    full = float(re.search(r"(?m)^end = ([^#\s]+)", text).group(1))
    cut, n = re.subn(r"(?m)^end = .*$", f"end = {end!r}\nmax_dt = {full / 100!r}", text)
    assert n == 1
    return cut


def test_circle_curvature_is_one_over_r():
    dx, radius = 1e-4, 2e-3
    pts = lattice_disc(dx, radius)
    rec = meniscus.reconstruct(pts, dx)
    n = len(pts)
    assert rec.c_sph.shape == rec.c_rbf.shape == rec.curvature.shape == (n,)
    assert rec.normal.shape == (n, 2) and rec.data_points.shape[1] == 2
    for a in (rec.c_sph, rec.c_rbf, rec.normal, rec.curvature, rec.data_points):
        assert a.dtype == np.float64
    assert rec.band.dtype == rec.unresolved.dtype == np.bool_
    assert rec.interfaces == 1 and not rec.unresolved.any()
    band = rec.band
    assert 0 < band.sum() < n and band.sum() == rec.fit_info["band_particles"]
    kappa = rec.curvature[band]
    assert abs(kappa.mean() * radius - 1.0) < 0.01, kappa.mean() * radius
    # numpy sums pairwise, the crate in order
    assert rec.fit_info["mean_kappa"] == pytest.approx(kappa.mean(), rel=1e-12)
    # the normals point outward, along the radius
    radial = pts[band] / np.linalg.norm(pts[band], axis=1)[:, None]
    assert np.allclose(np.linalg.norm(rec.normal[band], axis=1), 1.0)
    assert (np.einsum("ij,ij->i", rec.normal[band], radial) > 0.99).all()
    assert (rec.curvature[~band] == 0).all() and (rec.normal[~band] == 0).all()
    # full away from the surface, and every particle inside the interface C_rbf = 1/2
    deep = np.hypot(pts[:, 0], pts[:, 1]) < radius / 2
    assert np.abs(rec.c_sph[deep] - 1).max() < 0.02 and rec.c_rbf.min() > 0.5


@pytest.mark.parametrize("solver,at", [("adaptive", "interface"), ("global", "particle")])
def test_reconstruct_equals_the_command(tmp_path, solver, at):
    dx, radius = 1e-4, 1.2e-3
    pts = lattice_disc(dx, radius)
    # shifted off the lattice's symmetry, so that every column has digits to compare
    pts = pts + np.array([3.1e-6, -1.7e-6])
    rec = meniscus.reconstruct(pts, dx, h_ratio=1.2, solver=solver, at=at)

    particles = tmp_path / "disc.csv"
    particles.write_text("x,y\n" + "".join(f"{x!r},{y!r}\n" for x, y in pts.tolist()))
    out, info, data = tmp_path / "out.csv", tmp_path / "fit.json", tmp_path / "data.csv"
    cli(
        "reconstruct", "--particles", particles, "--spacing", dx, "--h-ratio", 1.2,
        "--solver", solver, "--at", at,
        "--out", out, "--fit-info", info, "--data-points", data,
    )  # fmt: skip
    col = read_csv(out)
    # the CSV holds the shortest text that reads back as the same double: the numbers are equal
    np.testing.assert_array_equal(np.column_stack([col["x"], col["y"]]), pts)
    np.testing.assert_array_equal(rec.c_sph, col["c_sph"])
    np.testing.assert_array_equal(rec.c_rbf, col["c_rbf"])
    np.testing.assert_array_equal(rec.normal, np.column_stack([col["nx"], col["ny"]]))
    np.testing.assert_array_equal(rec.curvature, col["kappa"])
    np.testing.assert_array_equal(rec.band, col["band"] == 1)
    np.testing.assert_array_equal(rec.unresolved, col["unresolved"] == 1)
    dp = read_csv(data)
    np.testing.assert_array_equal(rec.data_points, np.column_stack([dp["x"], dp["y"]]))
    np.testing.assert_array_equal(rec.data_values, dp["c"])
    want = json.loads(info.read_text())
    assert rec.fit_info.keys() == want.keys()
    for key in want.keys() - {"seconds"}:
        assert rec.fit_info[key] == want[key], key
    assert rec.fit_info["solver"] == solver and rec.fit_info["h"] == pytest.approx(1.2 * dx)


def test_sphere_in_3d():
    dx, radius = 1e-4, 6e-4
    n = int(radius / dx) + 1
    g = (np.arange(-n, n) + 0.5) * dx
    pts = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    pts = pts[np.linalg.norm(pts, axis=1) < radius]
    rec = meniscus.reconstruct(pts, dx, solver="global")
    assert rec.normal.shape == (len(pts), 3) and rec.data_points.shape[1] == 3
    assert rec.fit_info["solver"] == "global"
    # total curvature 2/R on a sphere, at the interface; R/dx = 6 is coarse
    assert abs(rec.curvature[rec.band].mean() * radius / 2 - 1) < 0.02
    # at the particles, most of which lie inside the interface, where the level sets curve more
    inside = meniscus.reconstruct(pts, dx, solver="global", at="particle")
    assert inside.curvature[inside.band].mean() * radius / 2 > 1.05


def test_square_droplet_diagnostics_equal_the_commands(tmp_path):
    text = square_text()
    case = tmp_path / "square_droplet.toml"
    case.write_text(text)
    cli("run", case, "--out", tmp_path / "out", "--quiet")
    with open(tmp_path / "out" / "diagnostics.csv") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = list(reader)
    assert header == meniscus.DIAGNOSTICS
    assert 10 <= len(rows) <= 60, len(rows)

    sim = meniscus.Simulation.from_text(text, name="square_droplet")
    assert sim.dimension == 2 and sim.step_count == 0 and sim.time == 0.0
    assert sim.diagnostics is None and sim.end_time == SQUARE_END
    first = sim.step()
    assert list(first) == meniscus.DIAGNOSTICS and sim.diagnostics == first
    steps = [first]
    while sim.time < sim.end_time * (1 - 1e-9):
        steps.append(sim.step())
    assert len(steps) == len(rows)
    for got, row in zip(steps, rows):
        for name, text_value in zip(header, row):
            value = got[name]
            if isinstance(value, int):
                assert value == int(text_value), (got["step"], name)
            else:
                # the file holds the shortest text that reads back as the same double
                assert value == float(text_value), (got["step"], name, value, text_value)

    # the cut case starts as the README's does
    full = meniscus.Simulation.from_file(ROOT / "cases" / "square_droplet.toml")
    assert [full.step() for _ in range(5)] == steps[:5]

    again = meniscus.Simulation.from_text(text)
    assert again.run() == len(rows) and again.diagnostics == steps[-1]
    assert again.run() == 0
    np.testing.assert_array_equal(again.positions, sim.positions)


def test_fields_shapes_and_dtypes():
    sim = meniscus.Simulation.from_file(ROOT / "cases" / "square_droplet.toml")
    assert sim.name == "square_droplet"
    n = len(sim)
    assert n == 35 * 35
    assert sim.run(until=3e-6) >= 1 and sim.step_count >= 1 and sim.time >= 3e-6 * (1 - 1e-9)
    # the bundled case holds its surface force over the viscous steps (time.force_interval)
    assert sim.force_evaluations == 1
    sim.run(until=3e-5)
    assert 1 < sim.force_evaluations < sim.step_count
    for name, shape, dtype in [
        ("positions", (n, 2), np.float64),
        ("velocity", (n, 2), np.float64),
        ("pressure", (n,), np.float64),
        ("density", (n,), np.float64),
        ("curvature", (n,), np.float64),
        ("normal", (n, 2), np.float64),
        ("free_surface", (n,), np.bool_),
        ("id", (n,), np.uint32),
    ]:
        a = getattr(sim, name)
        assert isinstance(a, np.ndarray) and a.shape == shape and a.dtype == dtype, name
    np.testing.assert_array_equal(np.sort(sim.id), np.arange(n))
    assert sim.free_surface.any() and not sim.free_surface.all()
    rho = sim.density
    # summation density: rho_0 inside, less where the kernel leaves the fluid
    assert abs(np.median(rho) - 1000.0) < 10.0 and rho.min() < 900.0
    assert np.abs(sim.velocity).max() > 0.0 and (sim.curvature != 0).any()


def test_run_until_stops_at_the_first_step_past_the_time():
    sim = meniscus.Simulation.from_text(square_text())
    until = 5e-6
    steps = sim.run(until=until)
    assert steps == sim.step_count >= 2
    d = sim.diagnostics
    assert d["step"] == steps and d["time"] == sim.time
    assert sim.time >= until * (1 - 1e-9) and sim.time - d["dt"] < until
    assert sim.run(until=until) == 0 and sim.run(until=0.0) == 0 and sim.diagnostics == d
    more = sim.run(until=1e-5)
    assert more >= 1 and sim.step_count == steps + more and sim.time >= 1e-5 * (1 - 1e-9)
    # without `until`, to the case's end time
    sim.run()
    assert sim.time >= SQUARE_END * (1 - 1e-9) and sim.time - sim.diagnostics["dt"] < SQUARE_END
    with pytest.raises(ValueError, match=r"^until = NaN: must be finite$"):
        sim.run(until=float("nan"))
    with pytest.raises(ValueError, match=r"^until = inf: must be finite$"):
        sim.run(until=float("inf"))


def test_three_dimensional_case():
    text = """
dimension = 3
[fluid]
density = 1000.0
viscosity = 0.3
surface_tension = 0.05
[particles]
spacing = 1e-4
shape = { kind = "circle", center = [0.0, 0.0, 0.0], radius = 4e-4 }
[surface_tension]
model = "rbf"
[time]
end = 1e-5
"""
    sim = meniscus.Simulation.from_text(text, name="ball")
    assert sim.dimension == 3 and sim.name == "ball"
    d = sim.step()
    assert d["step"] == 1 and d["dt"] > 0 and math.isfinite(d["kinetic_energy"])
    n = len(sim)
    assert sim.positions.shape == sim.velocity.shape == sim.normal.shape == (n, 3)


def test_bad_case_raises_value_error_with_the_commands_message(tmp_path):
    bad = square_text().replace("density = 1000.0", "density = -1.0")
    message = "fluid.density = -1: must be a finite number > 0"
    with pytest.raises(ValueError) as e:
        meniscus.Simulation.from_text(bad)
    assert str(e.value) == message
    case = tmp_path / "bad.toml"
    case.write_text(bad)
    done = cli("run", case, "--out", tmp_path / "out", "--quiet", check=False)
    assert done.returncode != 0 and done.stderr.strip() == f"error: {message}"
    with pytest.raises(ValueError) as e:
        meniscus.Simulation.from_file(case)
    assert str(e.value) == message
    with pytest.raises(ValueError, match=r"^line 1: "):
        meniscus.Simulation.from_text("dimension = [")
    with pytest.raises(ValueError, match=r"^dimension = 4: must be 2 or 3$"):
        meniscus.Simulation.from_text(square_text().replace("dimension = 2", "dimension = 4"))
    missing = tmp_path / "missing.toml"
    with pytest.raises(FileNotFoundError) as e:
        meniscus.Simulation.from_file(missing)
    done = cli("run", missing, "--out", tmp_path / "out", "--quiet", check=False)
    assert done.returncode != 0 and done.stderr.strip() == f"error: {e.value}"
    assert str(e.value).startswith(f"{missing}: cannot read: ")


def test_unstable_run_raises_runtime_error_with_the_solvers_message(tmp_path):
    text = square_text() + "\n[numerics]\nmax_speed = 1e-9\n"
    sim = meniscus.Simulation.from_text(text)
    with pytest.raises(RuntimeError, match=r"^unstable at step 1, ") as e:
        sim.run()
    case = tmp_path / "unstable.toml"
    case.write_text(text)
    done = cli("run", case, "--out", tmp_path / "out", "--quiet", check=False)
    assert done.returncode != 0 and str(e.value) in done.stderr


def test_bad_reconstruct_input_raises_value_error():
    pts = lattice_disc(1e-4, 2e-3)
    with pytest.raises(ValueError, match=r"^points: 5 particles: need at least 8$"):
        meniscus.reconstruct(pts[:5], 1e-4)
    with pytest.raises(ValueError, match=r"must be \(N, 2\) or \(N, 3\)"):
        meniscus.reconstruct(np.zeros((20, 4)), 1e-4)
    with pytest.raises(ValueError, match=r"must be \(N, 2\) or \(N, 3\)"):
        meniscus.reconstruct(pts[:, 0], 1e-4)
    nan = pts.copy()
    nan[7, 1] = np.nan
    with pytest.raises(ValueError, match=r"^particle 7 is not finite"):
        meniscus.reconstruct(nan, 1e-4)
    twice = np.vstack([pts, pts[3:4]])
    with pytest.raises(ValueError, match=rf"^particles 3 and {len(pts)} hold the same point"):
        meniscus.reconstruct(twice, 1e-4)
    with pytest.raises(ValueError, match=r"^spacing = -1: must be a number > 0$"):
        meniscus.reconstruct(pts, -1.0)
    with pytest.raises(ValueError, match=r"^h_ratio = 5: must be in \(0.5, 4\]$"):
        meniscus.reconstruct(pts, 1e-4, h_ratio=5.0)
    with pytest.raises(ValueError, match=r"^eta = 1: must be in \[0, 1\)$"):
        meniscus.reconstruct(pts, 1e-4, eta=1.0)
    with pytest.raises(ValueError, match=r"^eta = 0.5: cannot be given with discrepancy$"):
        meniscus.reconstruct(pts, 1e-4, eta=0.5, discrepancy=True)
    with pytest.raises(ValueError, match=r'^solver = "fast"'):
        meniscus.reconstruct(pts, 1e-4, solver="fast")
    with pytest.raises(ValueError, match=r'^at = "centre"'):
        meniscus.reconstruct(pts, 1e-4, at="centre")
    # a line of particles has no interior, hence no interface
    line = np.column_stack([np.arange(20) * 1e-4, np.zeros(20)])
    with pytest.raises(ValueError, match=r"^reconstruction failed: "):
        meniscus.reconstruct(line, 1e-4)
    inf = np.zeros((10, 3))
    inf[2, 0] = np.inf
    with pytest.raises(ValueError, match=r"^particle 2 is not finite: \[inf, 0.0, 0.0\]$"):
        meniscus.reconstruct(inf, 1e-4)
    with pytest.raises(ValueError, match=r"^could not convert string to float"):
        meniscus.reconstruct(np.full((10, 2), "a"), 1e-4)


def test_reconstruct_takes_any_array_like():
    pts = lattice_disc(1e-4, 1e-3)
    want = meniscus.reconstruct(pts, 1e-4)
    # lists, Fortran order and strided views are read in their logical order
    for like in (pts.tolist(), np.asfortranarray(pts), np.repeat(pts, 2, axis=1)[:, ::2]):
        got = meniscus.reconstruct(like, 1e-4)
        np.testing.assert_array_equal(got.curvature, want.curvature)
        np.testing.assert_array_equal(got.normal, want.normal)
    # integers are converted, not refused
    lattice = meniscus.reconstruct((pts / 1e-4 * 2).round().astype(int), 2.0)
    assert lattice.band.sum() == want.band.sum()


def test_type_stubs_are_installed_and_match_the_module():
    pkg = Path(meniscus.__file__).parent
    assert (pkg / "py.typed").is_file()
    stub = ast.parse((pkg / "__init__.pyi").read_text())

    def names(body):
        out = set()
        for node in body:
            if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
                out.add(node.name)
            elif isinstance(node, ast.AnnAssign):
                out.add(node.target.id)
        return out

    def public(obj):
        return {n for n in dir(obj) if not n.startswith("_")}

    # `meniscus.meniscus` is the extension module the package re-exports
    assert names(stub.body) - {"__version__"} == public(meniscus) - {"meniscus"}
    for cls in (n for n in stub.body if isinstance(n, ast.ClassDef)):
        real = getattr(meniscus, cls.name)
        stubbed = names(cls.body)
        assert {n for n in stubbed if not n.startswith("_")} == public(real), cls.name
        assert all(hasattr(real, n) for n in stubbed), cls.name

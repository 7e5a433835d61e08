#!/usr/bin/env python3
"""Writes the particle files of tests/data/particle_files/ that `tests/particle_files.rs` reads.

Python 3 standard library only (no numpy): every format is written byte by byte here, so the
files do not depend on the versions of the codes they imitate.

Two particle sets, both on a lattice of spacing DX = 1/16 with every coordinate a small dyadic
fraction, so that float32, float64 and the printed decimals all hold the same numbers:
- `disc2d`: a disc of radius 10 DX (316 particles) and a row of 12 wall particles below it;
- `ball3d`: a ball of radius 4 DX (280 particles).

Which code writes which layout, and where the convention comes from:
- `disc2d.csv`, `ball3d.csv`: the CSV that `meniscus reconstruct` read first (`x,y` or
  `x,y,z` header); `disc2d.csv` adds a `wall` column (0 fluid, 1 wall).
- `disc2d_meniscus.vtu`: meniscus' own frames (`src/output.rs::write_vtu`) of a case with
  `output.fields = ["id"]`: UnstructuredGrid, ascii Float64 as Rust's `{:e}` prints, fields
  `id` and `wall` (UInt8, 1 on the boundary particles that follow the fluid).
- `disc2d_trixi.vtu`, `ball3d_trixi.vtu`: TrixiParticles.jl writes one file per system through
  WriteVTK.jl, whose defaults are appended raw data, zlib compression and UInt64 headers
  (`header_type="UInt64" compressor="vtkZLibDataCompressor"`); fields `index`, `velocity`,
  `density`, `pressure`; 2D points are padded with z = 0. Fluid only.
- `disc2d_binary.vtu`: inline `format="binary"` (base64) without compression and without a
  `header_type` attribute, which means UInt32 headers, and Int32 cell arrays (VTK XML files of
  VTK 5); meniscus' field names.
- `disc2d_dsph.vtp`: PolyData as VTK's vtkXMLPolyDataWriter writes in binary mode with zlib
  compression (ParaView's Save Data of a DualSPHysics set), inline base64, UInt64 headers,
  Float32 points and DualSPHysics' PartVTK variable names `Idp`, `Vel`, `Rhop`, `Press`, `Type`
  (PartVTK's particle types: 0 fixed boundary, 3 fluid).
- `disc2d_appended64.vtp`: PolyData with `<AppendedData encoding="base64">`, UInt32 headers,
  uncompressed, no Verts; field `id` as SPlisHSPlasH names it. Fluid only.
- `disc2d_dsph.vtk`, `ball3d_dsph.vtk`: DualSPHysics' PartVTK: legacy VTK 3.0, BINARY
  (big-endian), DATASET POLYDATA, POINTS float, VERTICES, the boundary particles first,
  POINT_DATA with `SCALARS Idp unsigned_int`, `VECTORS Vel float` (2D file only) and `SCALARS
  Type unsigned_char`.
- `disc2d_dsph_ascii.vtk`: the same in ASCII, with `Press` and `Type` in a `FIELD FieldData`
  block instead of SCALARS and without `Vel`.
- `disc2d_splishsplash.vtk`: SPlisHSPlasH's ParticleExporter_VTK
  (Simulator/Exporter/ParticleExporter_VTK.cpp): legacy VTK 4.1, BINARY, UNSTRUCTURED_GRID,
  POINTS float, CELLS and CELL_TYPES of one vertex per particle, `SCALARS id unsigned_int 1`
  with `LOOKUP_TABLE id_table`, then `FIELD FieldData 1` with `velocity 3 N float`. Fluid only.
- `disc2d_pysph.npz`, `ball3d_pysph.npz`: PySPH's NumpyOutput (pysph/solver/output.py), output
  version 2: `numpy.savez(fname, version=2, particles=..., solver_data=...)`, where `particles`
  is a dict {array name: {'name', 'properties', 'constants', 'output_property_arrays',
  'arrays': {property: ndarray}}} that numpy stores as a pickled 0-d object array (pickle
  protocol 3, as numpy.save uses); arrays `fluid` and `boundary`, properties x, y, z (zero in
  2D), rho, m, h, tag, gid (the output arrays a case chose); the 3D file is savez_compressed.
- `disc2d_pysph_v1.npz`: PySPH's older output version 1, `numpy.savez_compressed(fname,
  version=1, arrays={name: {property: ndarray}}, solver_data=...)`; the pickle here is
  protocol 4 and names numpy 2's `numpy._core`, to cover the other pickles numpy writes.
- `ball3d_flat.npz`: a plain `numpy.savez(fname, x=..., y=..., z=...)` of numeric arrays.

Run from the repository root: `python3 scripts/make_particle_files.py`.
"""

import base64
import io
import os
import pickle
import struct
import sys
import types
import zipfile
import zlib

DX = 1.0 / 16.0
OUT = os.path.join("tests", "data", "particle_files")


def disc2d():
    fluid = []
    for i in range(-11, 11):
        for j in range(-11, 11):
            x, y = (i + 0.5) * DX, (j + 0.5) * DX
            if x * x + y * y <= (10 * DX) ** 2:
                fluid.append((x, y, 0.0))
    walls = [((k + 0.5) * DX, -12.5 * DX, 0.0) for k in range(-6, 6)]
    return fluid, walls


def ball3d():
    pts = []
    for i in range(-5, 5):
        for j in range(-5, 5):
            for k in range(-5, 5):
                p = ((i + 0.5) * DX, (j + 0.5) * DX, (k + 0.5) * DX)
                if sum(c * c for c in p) <= (4 * DX) ** 2:
                    pts.append(p)
    return pts


def rust_e(v):
    """Rust's `{:e}`: the shortest mantissa that reads back, exponent without padding."""
    for p in range(18):
        s = f"{v:.{p}e}"
        if float(s) == v:
            m, e = s.split("e")
            return f"{m}e{int(e)}"
    return repr(v)


def velocity(p):
    # A rotation: nonzero, exactly representable, different per particle.
    return (-p[1], p[0], 0.0)


def pressure(p):
    return 1000.0 * (p[0] + 2.0 * p[1])


# --- VTK XML -------------------------------------------------------------------------------

TYPES = {
    "Float32": "f", "Float64": "d", "Int32": "i", "Int64": "q",
    "UInt8": "B", "UInt32": "I", "UInt64": "Q",
}


def raw_bytes(vtype, values):
    return struct.pack("<%d%s" % (len(values), TYPES[vtype]), *values)


def block(data, header, compress):
    """One array's bytes as VTK stores them: a header of sizes, then the data."""
    h = "<I" if header == "UInt32" else "<Q"
    if not compress:
        return struct.pack(h, len(data)), data
    # Blocks of 1 KiB, so that the test files hold several zlib blocks and a short last one.
    size = 1024
    chunks = [data[i:i + size] for i in range(0, len(data), size)] or [b""]
    packed = [zlib.compress(c) for c in chunks]
    last = len(chunks[-1])
    head = struct.pack(h[0] + h[1] * (3 + len(packed)), len(chunks), size, last,
                       *[len(c) for c in packed])
    return head, b"".join(packed)


def b64_block(data, header, compress):
    head, body = block(data, header, compress)
    if compress:
        # vtkXMLWriter encodes the header and the compressed blocks as two base64 strings.
        return base64.b64encode(head) + base64.b64encode(body)
    return base64.b64encode(head + body)


class Xml:
    """Writes a VTK XML file of points and point data in one of the data formats."""

    def __init__(self, kind, fmt, header="UInt32", compress=False, header_attr=True,
                 point_type="Float64", cells=True, id_type="Int64"):
        self.kind, self.fmt, self.header, self.compress = kind, fmt, header, compress
        self.header_attr, self.point_type = header_attr, point_type
        self.cells, self.id_type = cells, id_type
        self.appended = []
        self.offset = 0

    def array(self, vtype, name, values, ncomp=1):
        attrs = f'type="{vtype}"'
        if name:
            attrs += f' Name="{name}"'
        if ncomp != 1:
            attrs += f' NumberOfComponents="{ncomp}"'
        if self.fmt == "ascii":
            if vtype.startswith("Float"):
                text = [rust_e(v) for v in values]
            else:
                text = [str(int(v)) for v in values]
            body = "\n".join(" ".join(text[i:i + ncomp]) for i in range(0, len(text), ncomp))
            return f'<DataArray {attrs} format="ascii">\n{body}\n</DataArray>\n'
        data = raw_bytes(vtype, values)
        if self.fmt == "binary":
            text = b64_block(data, self.header, self.compress).decode()
            return f'<DataArray {attrs} format="binary">\n{text}\n</DataArray>\n'
        if self.fmt == "raw":
            head, body = block(data, self.header, self.compress)
            chunk = head + body
        else:
            chunk = b64_block(data, self.header, self.compress)
        s = f'<DataArray {attrs} format="appended" offset="{self.offset}"/>\n'
        self.appended.append(chunk)
        self.offset += len(chunk)
        return s

    def write(self, path, points, fields):
        n = len(points)
        attrs = f'type="{self.kind}" version="1.0" byte_order="LittleEndian"'
        if self.header_attr:
            attrs += f' header_type="{self.header}"'
        if self.compress:
            attrs += ' compressor="vtkZLibDataCompressor"'
        s = f'<?xml version="1.0"?>\n<VTKFile {attrs}>\n<{self.kind}>\n'
        if self.kind == "PolyData":
            verts = n if self.cells else 0
            s += f'<Piece NumberOfPoints="{n}" NumberOfVerts="{verts}">\n'
        else:
            s += f'<Piece NumberOfPoints="{n}" NumberOfCells="{n}">\n'
        s += "<PointData>\n"
        for vtype, name, values, ncomp in fields:
            s += self.array(vtype, name, values, ncomp)
        s += "</PointData>\n<Points>\n"
        s += self.array(self.point_type, "Points", [c for p in points for c in p], 3)
        s += "</Points>\n"
        if self.cells:
            cells = "Verts" if self.kind == "PolyData" else "Cells"
            s += f"<{cells}>\n"
            s += self.array(self.id_type, "connectivity", list(range(n)))
            s += self.array(self.id_type, "offsets", list(range(1, n + 1)))
            if self.kind != "PolyData":
                s += self.array("UInt8", "types", [1] * n)
            s += f"</{cells}>\n"
        s += f"</Piece>\n</{self.kind}>\n"
        out = s.encode()
        if self.appended:
            enc = "raw" if self.fmt == "raw" else "base64"
            out += f'<AppendedData encoding="{enc}">\n_'.encode()
            out += b"".join(self.appended) + b"\n</AppendedData>\n"
        out += b"</VTKFile>\n"
        with open(path, "wb") as f:
            f.write(out)


def flat(vectors):
    return [c for v in vectors for c in v]


# --- legacy VTK ----------------------------------------------------------------------------

LEGACY = {"float": ">f", "double": ">d", "unsigned_int": ">I", "int": ">i",
          "unsigned_char": ">B"}


def legacy_data(binary, vtype, values, ncomp):
    if binary:
        return struct.pack(LEGACY[vtype][0] + "%d" % len(values) + LEGACY[vtype][1],
                           *values) + b"\n"
    if vtype in ("float", "double"):
        text = ["%.6g" % v for v in values]
    else:
        text = [str(int(v)) for v in values]
    rows = [" ".join(text[i:i + ncomp]) for i in range(0, len(text), ncomp)]
    return ("\n".join(rows) + "\n").encode()


def dsph_vtk(path, fluid, walls, binary, field_block, vel):
    pts = walls + fluid  # PartVTK writes the boundary particles first
    types_ = [0] * len(walls) + [3] * len(fluid)
    n = len(pts)
    out = b"# vtk DataFile Version 3.0\nPartVTK\n"
    out += b"BINARY\n" if binary else b"ASCII\n"
    out += b"DATASET POLYDATA\n"
    out += b"POINTS %d float\n" % n + legacy_data(binary, "float", flat(pts), 3)
    out += b"VERTICES %d %d\n" % (n, 2 * n)
    out += legacy_data(binary, "int", flat((1, i) for i in range(n)), 2)
    out += b"POINT_DATA %d\n" % n
    out += b"SCALARS Idp unsigned_int\nLOOKUP_TABLE default\n"
    out += legacy_data(binary, "unsigned_int", list(range(n)), 1)
    if vel:
        out += b"VECTORS Vel float\n"
        out += legacy_data(binary, "float", flat(map(velocity, pts)), 3)
    if field_block:
        out += b"FIELD FieldData 2\n"
        out += b"Press 1 %d float\n" % n
        out += legacy_data(binary, "float", [pressure(p) for p in pts], 1)
        out += b"Type 1 %d unsigned_char\n" % n
        out += legacy_data(binary, "unsigned_char", types_, 1)
    else:
        out += b"SCALARS Type unsigned_char\nLOOKUP_TABLE default\n"
        out += legacy_data(binary, "unsigned_char", types_, 1)
    with open(path, "wb") as f:
        f.write(out)


def splishsplash_vtk(path, fluid):
    n = len(fluid)
    out = b"# vtk DataFile Version 4.1\nSPlisHSPlasH particle data\nBINARY\n"
    out += b"DATASET UNSTRUCTURED_GRID\n"
    # The exporter writes each block's data and then "\n".
    out += b"POINTS %d float\n" % n + legacy_data(True, "float", flat(fluid), 3)
    out += b"CELLS %d %d\n" % (n, 2 * n)
    out += legacy_data(True, "unsigned_int", flat((1, i) for i in range(n)), 2)
    out += b"CELL_TYPES %d\n" % n + legacy_data(True, "int", [1] * n, 1)
    out += b"POINT_DATA %d\n" % n
    out += b"SCALARS id unsigned_int 1\nLOOKUP_TABLE id_table\n"
    out += legacy_data(True, "unsigned_int", list(range(n)), 1)
    out += b"FIELD FieldData 1\n"
    out += b"velocity 3 %d float\n" % n + legacy_data(True, "float", flat(map(velocity, fluid)), 3)
    with open(path, "wb") as f:
        f.write(out)


# --- numpy .npy / .npz, and the pickles numpy writes for object arrays ---------------------

def npy_header(descr, shape):
    shape_s = "(%s)" % "".join("%d," % s for s in shape) if shape else "()"
    if len(shape) > 1:
        shape_s = "(%s)" % ", ".join(str(s) for s in shape)
    d = "{'descr': '%s', 'fortran_order': False, 'shape': %s, }" % (descr, shape_s)
    total = 10 + len(d) + 1
    d += " " * ((64 - total % 64) % 64) + "\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(d)) + d.encode()


NPY_CODES = {"<f8": "d", "<i8": "q", "<i4": "i", "<u4": "I"}


def npy_numeric(descr, values):
    return npy_header(descr, (len(values),)) + struct.pack(
        "<%d%s" % (len(values), NPY_CODES[descr]), *values)


def fake_numpy(core):
    """Modules named like numpy's, so that pickle writes the stream numpy.save writes."""
    np = types.ModuleType("numpy")
    c = types.ModuleType(f"numpy.{core}")
    ma = types.ModuleType(f"numpy.{core}.multiarray")

    def _reconstruct(*args):
        raise NotImplementedError

    _reconstruct.__module__ = ma.__name__
    _reconstruct.__qualname__ = "_reconstruct"
    ndarray = type("ndarray", (), {"__module__": "numpy"})
    dtype = type("dtype", (), {"__module__": "numpy"})
    ma._reconstruct = _reconstruct
    np.ndarray, np.dtype = ndarray, dtype
    for m in (np, c, ma):
        sys.modules[m.__name__] = m
    return _reconstruct, ndarray, dtype


class Dtype:
    def __init__(self, ns, code, order):
        self.ns, self.code, self.order = ns, code, order

    def __reduce__(self):
        flags = 63 if self.code == "O8" else 0
        return (self.ns[2], (self.code, False, True),
                (3, self.order, None, None, None, -1, -1, flags))


class Array:
    """Pickles as numpy.ndarray.__reduce__ does."""

    def __init__(self, ns, dtype, shape, data):
        self.ns, self.dtype, self.shape, self.data = ns, dtype, shape, data

    def __reduce__(self):
        return (self.ns[0], (self.ns[1], (0,), b"b"),
                (1, self.shape, self.dtype, False, self.data))


def nd(ns, dtypes, descr, values):
    code = {"<f8": "d", "<i4": "i", "<u4": "I"}[descr]
    return Array(ns, dtypes[descr], (len(values),), struct.pack("<%d%s" % (len(values), code),
                                                               *values))


def object_npy(ns, obj, protocol):
    arr = Array(ns, Dtype(ns, "O8", "|"), (), [obj])
    return npy_header("|O", ()) + pickle.dumps(arr, protocol=protocol)


def pysph_props(ns, dtypes, pts):
    n = len(pts)
    doubles = {
        "x": [p[0] for p in pts], "y": [p[1] for p in pts], "z": [p[2] for p in pts],
        "rho": [1000.0] * n, "m": [1000.0 * DX ** 2] * n, "h": [1.3 * DX] * n,
    }
    arrays = {k: nd(ns, dtypes, "<f8", v) for k, v in doubles.items()}
    arrays["tag"] = nd(ns, dtypes, "<i4", [0] * n)
    arrays["gid"] = nd(ns, dtypes, "<u4", list(range(n)))
    return arrays


def pysph_npz(path, sets, version, core, protocol, compress):
    ns = fake_numpy(core)
    dtypes = {d: Dtype(ns, d[1:], d[0]) for d in ("<f8", "<i4", "<u4")}
    solver_data = {"dt": 1.0e-4, "t": 0.0, "count": 0}
    members = {"version": npy_header("<i8", ()) + struct.pack("<q", version)}
    if version == 2:
        particles = {}
        for name, pts in sets:
            arrays = pysph_props(ns, dtypes, pts)
            types_ = {"<f8": "double", "<i4": "int", "<u4": "unsigned int"}
            props = {}
            for k, a in arrays.items():
                t = [key for key, d in dtypes.items() if d is a.dtype][0]
                props[k] = {"name": k, "type": types_[t], "default": 0.0, "stride": 1}
            particles[name] = {
                "name": name, "properties": props, "constants": {},
                "output_property_arrays": list(arrays), "arrays": arrays,
            }
        members["particles"] = object_npy(ns, particles, protocol)
    else:
        members["arrays"] = object_npy(
            ns, {name: pysph_props(ns, dtypes, pts) for name, pts in sets}, protocol)
    members["solver_data"] = object_npy(ns, solver_data, protocol)
    write_zip(path, members, compress)


def write_zip(path, members, compress):
    mode = zipfile.ZIP_DEFLATED if compress else zipfile.ZIP_STORED
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", mode) as z:
        for name, data in members.items():
            info = zipfile.ZipInfo(name + ".npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = mode
            z.writestr(info, data)
    with open(path, "wb") as f:
        f.write(buf.getvalue())


# --- the files -----------------------------------------------------------------------------

def main():
    os.makedirs(OUT, exist_ok=True)
    fluid, walls = disc2d()
    ball = ball3d()
    both = fluid + walls
    wall_flag = [0] * len(fluid) + [1] * len(walls)
    p = lambda name: os.path.join(OUT, name)

    with open(p("disc2d.csv"), "w") as f:
        f.write("x,y,wall\n")
        for (x, y, _), w in zip(both, wall_flag):
            f.write(f"{x!r},{y!r},{w}\n")
    with open(p("ball3d.csv"), "w") as f:
        f.write("x,y,z\n")
        for x, y, z in ball:
            f.write(f"{x!r},{y!r},{z!r}\n")

    # A frame with `fields = ["id"]`: the boundary particles add `wall`.
    meniscus_fields = [
        ("UInt32", "id", list(range(len(both))), 1),
        ("UInt8", "wall", wall_flag, 1),
    ]
    Xml("UnstructuredGrid", "ascii", header_attr=False).write(
        p("disc2d_meniscus.vtu"), both, meniscus_fields)
    Xml("UnstructuredGrid", "binary", header_attr=False, id_type="Int32").write(
        p("disc2d_binary.vtu"), both, meniscus_fields)

    def trixi_fields(pts):
        return [
            ("Int64", "index", list(range(1, len(pts) + 1)), 1),
            ("Float64", "velocity", flat(map(velocity, pts)), 3),
            ("Float64", "density", [1000.0] * len(pts), 1),
            ("Float64", "pressure", [pressure(q) for q in pts], 1),
        ]

    for name, pts in (("disc2d_trixi.vtu", fluid), ("ball3d_trixi.vtu", ball)):
        Xml("UnstructuredGrid", "raw", header="UInt64", compress=True).write(
            p(name), pts, trixi_fields(pts))

    dsph = walls + fluid
    Xml("PolyData", "binary", header="UInt64", compress=True, point_type="Float32").write(
        p("disc2d_dsph.vtp"), dsph, [
            ("UInt32", "Idp", list(range(len(dsph))), 1),
            ("Float32", "Vel", flat(map(velocity, dsph)), 3),
            ("Float32", "Rhop", [1000.0] * len(dsph), 1),
            ("Float32", "Press", [pressure(q) for q in dsph], 1),
            ("UInt8", "Type", [0] * len(walls) + [3] * len(fluid), 1),
        ])
    Xml("PolyData", "base64", header="UInt32", cells=False).write(
        p("disc2d_appended64.vtp"), fluid, [("UInt32", "id", list(range(len(fluid))), 1)])

    dsph_vtk(p("disc2d_dsph.vtk"), fluid, walls, binary=True, field_block=False, vel=True)
    dsph_vtk(p("disc2d_dsph_ascii.vtk"), fluid, walls, binary=False, field_block=True,
             vel=False)
    dsph_vtk(p("ball3d_dsph.vtk"), ball, [], binary=True, field_block=False, vel=False)
    splishsplash_vtk(p("disc2d_splishsplash.vtk"), fluid)

    pysph_npz(p("disc2d_pysph.npz"), [("fluid", fluid), ("boundary", walls)], 2, "core", 3,
              compress=False)
    pysph_npz(p("ball3d_pysph.npz"), [("fluid", ball)], 2, "core", 3, compress=True)
    pysph_npz(p("disc2d_pysph_v1.npz"), [("fluid", fluid)], 1, "_core", 4, compress=True)
    write_zip(p("ball3d_flat.npz"), {
        axis: npy_numeric("<f8", [q[a] for q in ball]) for a, axis in enumerate("xyz")
    }, compress=False)


if __name__ == "__main__":
    main()

//! A closed triangle mesh as a wall's surface (3D): read from STL or OBJ, checked to be closed
//! and consistently oriented, with the exact signed distance of any point by a bounding-volume
//! hierarchy over the triangles and the sign from the angle-weighted pseudo-normal of the nearest
//! feature (Bærentzen & Aanæs 2005), which is exact for a closed, consistently oriented mesh.
//!
//! The signed distance here is the mesh's own: negative inside the closed surface. Which side is
//! the fluid is the wall's choice ([`super::WallShape::Mesh`]).

use nalgebra::Vector3;
use std::collections::HashMap;
use std::path::Path;

type V3 = Vector3<f64>;

/// Triangles per leaf of the hierarchy.
const LEAF: usize = 4;

/// A closed, consistently oriented triangle mesh with outward normals.
#[derive(Clone, Debug)]
pub struct TriangleMesh {
    vertices: Vec<V3>,
    triangles: Vec<[u32; 3]>,
    /// Unit outward normal of each triangle.
    face_normal: Vec<V3>,
    /// Angle-weighted pseudo-normal of each vertex.
    vertex_normal: Vec<V3>,
    /// Pseudo-normal (sum of the two faces' normals) of each triangle's edge `k` (vertices `k`
    /// and `k + 1`).
    edge_normal: Vec<[V3; 3]>,
    nodes: Vec<Node>,
    /// Triangle indices in the hierarchy's leaf order.
    order: Vec<u32>,
    /// The file it came from (for messages).
    source: String,
}

impl PartialEq for TriangleMesh {
    fn eq(&self, other: &Self) -> bool {
        self.vertices == other.vertices && self.triangles == other.triangles
    }
}

/// A node of the hierarchy: a box and either two children or a range of `order`.
#[derive(Clone, Debug)]
struct Node {
    min: V3,
    max: V3,
    /// Leaf: `order[start..start + count]`; inner: children `start` and `start + 1`.
    start: u32,
    count: u32,
}

/// Which feature of a triangle a closest point lies on.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Feature {
    Face,
    Edge(usize),
    Vertex(usize),
}

/// The nearest point of the mesh to a query point.
#[derive(Clone, Copy, Debug)]
pub struct Nearest {
    /// The nearest surface point.
    pub point: V3,
    /// The distance to it.
    pub distance: f64,
    /// The mesh's signed distance: negative inside the closed surface.
    pub signed: f64,
    /// The pseudo-normal of the feature the point lies on (outward, unit).
    pub normal: V3,
}

impl TriangleMesh {
    /// Reads an STL (ASCII or binary) or OBJ file (by its extension), scales it by `scale` and
    /// moves it by `offset`. Errors are one line: a missing or unreadable file, an unknown
    /// extension, or a mesh that [`TriangleMesh::new`] refuses.
    pub fn read(path: &Path, scale: f64, offset: V3) -> Result<Self, String> {
        let name = path.display().to_string();
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let (vertices, triangles) = match ext.as_deref() {
            Some("stl") => {
                let mut file =
                    std::fs::File::open(path).map_err(|e| format!("{name}: cannot read: {e}"))?;
                let mesh = stl_io::read_stl(&mut file)
                    .map_err(|e| format!("{name}: not a readable STL file: {e}"))?;
                let vertices: Vec<V3> = mesh
                    .vertices
                    .iter()
                    .map(|v| V3::new(v.0[0] as f64, v.0[1] as f64, v.0[2] as f64))
                    .collect();
                let triangles = mesh
                    .faces
                    .iter()
                    .map(|f| f.vertices.map(|i| i as u32))
                    .collect();
                (vertices, triangles)
            }
            Some("obj") => {
                if !path.exists() {
                    return Err(format!("{name}: cannot read: no such file"));
                }
                let options = tobj::LoadOptions {
                    single_index: true,
                    triangulate: true,
                    ignore_points: true,
                    ignore_lines: true,
                };
                let (models, _) = tobj::load_obj(path, &options)
                    .map_err(|e| format!("{name}: not a readable OBJ file: {e}"))?;
                let (mut vertices, mut triangles) = (Vec::new(), Vec::new());
                for m in &models {
                    let base = vertices.len() as u32;
                    vertices.extend(
                        m.mesh
                            .positions
                            .chunks_exact(3)
                            .map(|p| V3::new(p[0] as f64, p[1] as f64, p[2] as f64)),
                    );
                    triangles.extend(
                        m.mesh
                            .indices
                            .chunks_exact(3)
                            .map(|t| [base + t[0], base + t[1], base + t[2]]),
                    );
                }
                // Objects of one file share vertices by position, not by index.
                weld(vertices, triangles)
            }
            _ => {
                return Err(format!("{name}: the mesh must be an .stl or .obj file"));
            }
        };
        let vertices = vertices.into_iter().map(|v| v * scale + offset).collect();
        Self::new(vertices, triangles, &name)
    }

    /// The mesh of `vertices` and `triangles` (indices into `vertices`), named `source` in
    /// messages. Triangles of zero area are dropped; what is left must be closed (every edge in
    /// exactly two triangles), consistently oriented (the two run along it in opposite
    /// directions) and enclose a volume. An inward-facing mesh is turned outward.
    pub fn new(vertices: Vec<V3>, triangles: Vec<[u32; 3]>, source: &str) -> Result<Self, String> {
        if let Some(v) = vertices.iter().find(|v| !v.iter().all(|c| c.is_finite())) {
            return Err(format!("{source}: a vertex is not finite: {v:?}"));
        }
        if let Some(t) = triangles
            .iter()
            .find(|t| t.iter().any(|&i| i as usize >= vertices.len()))
        {
            return Err(format!("{source}: triangle {t:?} names a missing vertex"));
        }
        let mut triangles: Vec<[u32; 3]> = triangles
            .into_iter()
            .filter(|t| {
                let [a, b, c] = t.map(|i| vertices[i as usize]);
                (b - a).cross(&(c - a)).norm() > 0.0
            })
            .collect();
        if triangles.is_empty() {
            return Err(format!(
                "{source}: the mesh has no triangles of non-zero area"
            ));
        }
        check_closed(&vertices, &triangles, source)?;
        let volume = signed_volume(&vertices, &triangles);
        let (lo, hi) = bounding_box(&vertices);
        if volume.abs() <= 1e-12 * (hi - lo).norm().powi(3) {
            return Err(format!("{source}: the mesh encloses no volume"));
        }
        if volume < 0.0 {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        let face_normal: Vec<V3> = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| vertices[i as usize]);
                (b - a).cross(&(c - a)).normalize()
            })
            .collect();
        let mut vertex_normal = vec![V3::zeros(); vertices.len()];
        let mut edge_sum: HashMap<(u32, u32), V3> = HashMap::new();
        for (t, n) in triangles.iter().zip(&face_normal) {
            for k in 0..3 {
                let (i, j, l) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
                let (p, q, r) = (
                    vertices[i as usize],
                    vertices[j as usize],
                    vertices[l as usize],
                );
                let angle = (q - p).angle(&(r - p));
                vertex_normal[i as usize] += n * angle;
                *edge_sum
                    .entry((i.min(j), i.max(j)))
                    .or_insert_with(V3::zeros) += n;
            }
        }
        let unit = |v: V3| {
            let len = v.norm();
            if len > 0.0 { v / len } else { v }
        };
        let vertex_normal = vertex_normal.into_iter().map(unit).collect();
        let edge_normal = triangles
            .iter()
            .map(|t| {
                [0, 1, 2].map(|k| {
                    let (i, j) = (t[k], t[(k + 1) % 3]);
                    unit(edge_sum[&(i.min(j), i.max(j))])
                })
            })
            .collect();
        let mut mesh = Self {
            vertices,
            triangles,
            face_normal,
            vertex_normal,
            edge_normal,
            nodes: Vec::new(),
            order: Vec::new(),
            source: source.to_string(),
        };
        mesh.build_hierarchy();
        Ok(mesh)
    }

    /// The number of triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// True without triangles (never, for a mesh that [`TriangleMesh::new`] accepted).
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// The file or name the mesh came from.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The mesh's axis-aligned bounding box.
    pub fn bounds(&self) -> (V3, V3) {
        (self.nodes[0].min, self.nodes[0].max)
    }

    /// The total area of the triangles.
    pub fn area(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize]);
                0.5 * (b - a).cross(&(c - a)).norm()
            })
            .sum()
    }

    /// The enclosed volume.
    pub fn volume(&self) -> f64 {
        signed_volume(&self.vertices, &self.triangles)
    }

    /// The nearest point of the surface to `x`, with the signed distance (negative inside).
    pub fn nearest(&self, x: &V3) -> Nearest {
        let mut best = (f64::INFINITY, V3::zeros(), 0usize, Feature::Face);
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            if box_distance2(&node.min, &node.max, x) >= best.0 {
                continue;
            }
            if node.count > 0 {
                let range = node.start as usize..(node.start + node.count) as usize;
                for &t in &self.order[range] {
                    let [a, b, c] = self.triangles[t as usize].map(|i| self.vertices[i as usize]);
                    let (p, feature) = closest_on_triangle(x, &a, &b, &c);
                    let d2 = (x - p).norm_squared();
                    if d2 < best.0 {
                        best = (d2, p, t as usize, feature);
                    }
                }
            } else {
                let (l, r) = (node.start, node.start + 1);
                let dl = box_distance2(&self.nodes[l as usize].min, &self.nodes[l as usize].max, x);
                let dr = box_distance2(&self.nodes[r as usize].min, &self.nodes[r as usize].max, x);
                // The nearer child is searched first, so it is pushed last.
                if dl < dr {
                    stack.extend([r, l]);
                } else {
                    stack.extend([l, r]);
                }
            }
        }
        let (d2, point, t, feature) = best;
        let tri = self.triangles[t];
        let normal = match feature {
            Feature::Face => self.face_normal[t],
            Feature::Edge(k) => self.edge_normal[t][k],
            Feature::Vertex(k) => self.vertex_normal[tri[k] as usize],
        };
        let distance = d2.sqrt();
        let signed = if (x - point).dot(&normal) < 0.0 {
            -distance
        } else {
            distance
        };
        Nearest {
            point,
            distance,
            signed,
            normal,
        }
    }

    fn build_hierarchy(&mut self) {
        let centroids: Vec<V3> = self
            .triangles
            .iter()
            .map(|t| t.iter().map(|&i| self.vertices[i as usize]).sum::<V3>() / 3.0)
            .collect();
        self.order = (0..self.triangles.len() as u32).collect();
        self.nodes = vec![Node {
            min: V3::zeros(),
            max: V3::zeros(),
            start: 0,
            count: 0,
        }];
        let mut pending = vec![(0usize, 0usize, self.triangles.len())];
        while let Some((n, start, end)) = pending.pop() {
            let (mut lo, mut hi) = (V3::repeat(f64::INFINITY), V3::repeat(f64::NEG_INFINITY));
            for &t in &self.order[start..end] {
                for &i in &self.triangles[t as usize] {
                    lo = lo.inf(&self.vertices[i as usize]);
                    hi = hi.sup(&self.vertices[i as usize]);
                }
            }
            self.nodes[n].min = lo;
            self.nodes[n].max = hi;
            if end - start <= LEAF {
                self.nodes[n].start = start as u32;
                self.nodes[n].count = (end - start) as u32;
                continue;
            }
            // Split at the median centroid along the centroids' longest extent.
            let (mut clo, mut chi) = (V3::repeat(f64::INFINITY), V3::repeat(f64::NEG_INFINITY));
            for &t in &self.order[start..end] {
                clo = clo.inf(&centroids[t as usize]);
                chi = chi.sup(&centroids[t as usize]);
            }
            let axis = (chi - clo).imax();
            let mid = (start + end) / 2;
            self.order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
                centroids[a as usize][axis].total_cmp(&centroids[b as usize][axis])
            });
            let left = self.nodes.len();
            for _ in 0..2 {
                self.nodes.push(Node {
                    min: V3::zeros(),
                    max: V3::zeros(),
                    start: 0,
                    count: 0,
                });
            }
            self.nodes[n].start = left as u32;
            self.nodes[n].count = 0;
            pending.push((left, start, mid));
            pending.push((left + 1, mid, end));
        }
    }
}

/// Merges vertices at the same position (bit for bit) and renumbers the triangles.
fn weld(vertices: Vec<V3>, triangles: Vec<[u32; 3]>) -> (Vec<V3>, Vec<[u32; 3]>) {
    let mut index: HashMap<[u64; 3], u32> = HashMap::new();
    let mut merged = Vec::new();
    let map: Vec<u32> = vertices
        .iter()
        .map(|v| {
            *index
                .entry([v.x, v.y, v.z].map(f64::to_bits))
                .or_insert_with(|| {
                    merged.push(*v);
                    (merged.len() - 1) as u32
                })
        })
        .collect();
    let triangles = triangles
        .into_iter()
        .map(|t| t.map(|i| map[i as usize]))
        .collect();
    (merged, triangles)
}

/// The volume the triangles enclose, positive for outward triangles (the divergence theorem).
fn signed_volume(vertices: &[V3], triangles: &[[u32; 3]]) -> f64 {
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum()
}

fn bounding_box(vertices: &[V3]) -> (V3, V3) {
    vertices.iter().fold(
        (V3::repeat(f64::INFINITY), V3::repeat(f64::NEG_INFINITY)),
        |(lo, hi), v| (lo.inf(v), hi.sup(v)),
    )
}

/// Refuses a mesh with an edge not shared by exactly two triangles running along it in opposite
/// directions, naming the edge by its end points.
fn check_closed(vertices: &[V3], triangles: &[[u32; 3]], source: &str) -> Result<(), String> {
    let mut directed: HashMap<(u32, u32), u32> = HashMap::new();
    for t in triangles {
        for k in 0..3 {
            *directed.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
        }
    }
    let at = |i: u32| {
        let v = vertices[i as usize];
        format!("({:.6e}, {:.6e}, {:.6e})", v.x, v.y, v.z)
    };
    let mut worst: Option<(u32, u32, &str)> = None;
    for (&(i, j), &count) in &directed {
        let back = directed.get(&(j, i)).copied().unwrap_or(0);
        let problem = if count > 1 || back > 1 {
            Some(
                "is shared by more than two triangles or twice in one direction (a mesh must be closed and consistently oriented)",
            )
        } else if back == 0 {
            Some("has one triangle only: the mesh is not closed")
        } else {
            None
        };
        // Report the same edge whatever the hash order.
        if let Some(p) = problem
            && worst.is_none_or(|(a, b, _)| (i.min(j), i.max(j)) < (a.min(b), a.max(b)))
        {
            worst = Some((i, j, p));
        }
    }
    match worst {
        Some((i, j, problem)) => Err(format!(
            "{source}: the edge from {} to {} {problem}",
            at(i),
            at(j)
        )),
        None => Ok(()),
    }
}

/// The squared distance from `x` to the box `[lo, hi]` (0 inside).
fn box_distance2(lo: &V3, hi: &V3, x: &V3) -> f64 {
    (0..3)
        .map(|i| {
            let d = (lo[i] - x[i]).max(x[i] - hi[i]).max(0.0);
            d * d
        })
        .sum()
}

/// The point of triangle `abc` nearest to `p` and the feature it lies on (Ericson, *Real-Time
/// Collision Detection*, 5.1.5). Edges are numbered by their first vertex: 0 = ab, 1 = bc, 2 = ca.
fn closest_on_triangle(p: &V3, a: &V3, b: &V3, c: &V3) -> (V3, Feature) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (*a, Feature::Vertex(0));
    }
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (*b, Feature::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + ab * v, Feature::Edge(0));
    }
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (*c, Feature::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + ac * w, Feature::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + (c - b) * w, Feature::Edge(1));
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (a + ab * v + ac * w, Feature::Face)
}

/// Writes `triangles` over `vertices` as a binary STL file (single precision, as the format
/// holds it), e.g. a shape made with [`box_mesh`] or [`sphere_mesh`] for a case's `walls`.
pub fn write_stl(path: &Path, vertices: &[V3], triangles: &[[u32; 3]]) -> std::io::Result<()> {
    let facets: Vec<stl_io::Triangle> = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            let n = (b - a).cross(&(c - a)).normalize();
            stl_io::Triangle {
                normal: stl_io::Normal::new([n.x as f32, n.y as f32, n.z as f32]),
                vertices: [a, b, c]
                    .map(|p| stl_io::Vertex::new([p.x as f32, p.y as f32, p.z as f32])),
            }
        })
        .collect();
    let mut file = std::io::BufWriter::new(std::fs::File::create(path)?);
    stl_io::write_stl(&mut file, facets.iter())
}

/// The closed surface of the box `[lo, hi]` as 12 outward triangles (for tests and examples).
pub fn box_mesh(lo: V3, hi: V3) -> (Vec<V3>, Vec<[u32; 3]>) {
    let vertices = (0..8)
        .map(|k| {
            V3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            )
        })
        .collect();
    // Two triangles per face, counter-clockwise seen from outside.
    let triangles = vec![
        [0, 2, 3],
        [0, 3, 1], // z = lo
        [4, 5, 7],
        [4, 7, 6], // z = hi
        [0, 1, 5],
        [0, 5, 4], // y = lo
        [2, 6, 7],
        [2, 7, 3], // y = hi
        [0, 4, 6],
        [0, 6, 2], // x = lo
        [1, 3, 7],
        [1, 7, 5], // x = hi
    ];
    (vertices, triangles)
}

/// An icosphere of `radius` about `center`: the icosahedron subdivided `levels` times, its
/// vertices on the sphere (for tests and examples).
pub fn sphere_mesh(center: V3, radius: f64, levels: usize) -> (Vec<V3>, Vec<[u32; 3]>) {
    let g = (1.0 + 5f64.sqrt()) / 2.0;
    let mut vertices: Vec<V3> = [
        [-1.0, g, 0.0],
        [1.0, g, 0.0],
        [-1.0, -g, 0.0],
        [1.0, -g, 0.0],
        [0.0, -1.0, g],
        [0.0, 1.0, g],
        [0.0, -1.0, -g],
        [0.0, 1.0, -g],
        [g, 0.0, -1.0],
        [g, 0.0, 1.0],
        [-g, 0.0, -1.0],
        [-g, 0.0, 1.0],
    ]
    .iter()
    .map(|v| V3::from(*v).normalize())
    .collect();
    let mut triangles: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut middle: HashMap<(u32, u32), u32> = HashMap::new();
        let mut mid = |i: u32, j: u32, vertices: &mut Vec<V3>| {
            *middle.entry((i.min(j), i.max(j))).or_insert_with(|| {
                vertices.push(((vertices[i as usize] + vertices[j as usize]) / 2.0).normalize());
                (vertices.len() - 1) as u32
            })
        };
        let mut finer = Vec::with_capacity(4 * triangles.len());
        for [a, b, c] in triangles {
            let ab = mid(a, b, &mut vertices);
            let bc = mid(b, c, &mut vertices);
            let ca = mid(c, a, &mut vertices);
            finer.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        triangles = finer;
    }
    let vertices = vertices.into_iter().map(|v| center + v * radius).collect();
    (vertices, triangles)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box() -> TriangleMesh {
        let (v, t) = box_mesh(V3::new(0.0, 0.0, 0.0), V3::new(1.0, 2.0, 3.0));
        TriangleMesh::new(v, t, "box").unwrap()
    }

    /// The exact signed distance of the box `[0,1]x[0,2]x[0,3]`, negative inside.
    fn box_sdf(x: &V3) -> f64 {
        let hi = V3::new(1.0, 2.0, 3.0);
        let q = V3::from_fn(|i, _| (-x[i]).max(x[i] - hi[i]));
        let outside = q.map(|c| c.max(0.0)).norm();
        outside + q.max().min(0.0)
    }

    #[test]
    fn the_box_mesh_has_the_box_signed_distance_everywhere() {
        let mesh = unit_box();
        assert!((mesh.volume() - 6.0).abs() < 1e-12);
        assert!((mesh.area() - 22.0).abs() < 1e-12);
        let mut worst: f64 = 0.0;
        // A lattice through the box and around it, with points on faces, edges and corners.
        for i in -4..=8 {
            for j in -4..=12 {
                for k in -4..=16 {
                    let x = V3::new(i as f64 * 0.25, j as f64 * 0.25, k as f64 * 0.25 + 0.01);
                    let n = mesh.nearest(&x);
                    worst = worst.max((n.signed - box_sdf(&x)).abs());
                }
            }
        }
        assert!(worst < 1e-12, "worst error {worst}");
    }

    #[test]
    fn an_inward_mesh_is_turned_outward() {
        let (v, t) = box_mesh(V3::zeros(), V3::repeat(1.0));
        let flipped = t.into_iter().map(|[a, b, c]| [a, c, b]).collect();
        let mesh = TriangleMesh::new(v, flipped, "box").unwrap();
        assert!(mesh.nearest(&V3::repeat(0.5)).signed < 0.0);
        assert!(mesh.nearest(&V3::repeat(1.5)).signed > 0.0);
        assert!(mesh.volume() > 0.0);
    }

    #[test]
    fn the_icosphere_approximates_the_sphere_to_its_chord_error() {
        let (v, t) = sphere_mesh(V3::new(1.0, -2.0, 0.5), 0.5, 4);
        let mesh = TriangleMesh::new(v.clone(), t.clone(), "sphere").unwrap();
        assert_eq!(mesh.len(), 20 * 256);
        // The mesh lies between the sphere and the sphere shrunk by the deepest triangle's
        // sagitta, so its signed distance is the sphere's within that.
        let center = V3::new(1.0, -2.0, 0.5);
        let sag = t
            .iter()
            .map(|tri| {
                let [a, b, c] = tri.map(|i| v[i as usize]);
                let n = (b - a).cross(&(c - a)).normalize();
                0.5 - n.dot(&(a - center)).abs()
            })
            .fold(0.0, f64::max)
            + 1e-12;
        assert!(sag < 1e-3, "sagitta {sag}");
        for k in 0..200 {
            let t = k as f64 * 0.37;
            let dir = V3::new(
                t.cos() * (0.3 * t).sin(),
                t.sin() * (0.3 * t).sin(),
                (0.3 * t).cos(),
            );
            for r in [0.0, 0.2, 0.45, 0.55, 0.9, 3.0] {
                let x = center + dir * r;
                let exact = r - 0.5;
                let got = mesh.nearest(&x).signed;
                assert!((got - exact).abs() <= sag, "r {r}: {got} vs {exact}");
            }
        }
    }

    #[test]
    fn an_open_or_inconsistent_mesh_is_refused_with_the_edge() {
        let (v, mut t) = box_mesh(V3::zeros(), V3::repeat(1.0));
        let mut open = t.clone();
        open.pop();
        let e = TriangleMesh::new(v.clone(), open, "lid.stl").unwrap_err();
        assert!(e.starts_with("lid.stl: the edge from"), "{e}");
        assert!(e.contains("not closed"), "{e}");
        t[0] = [t[0][0], t[0][2], t[0][1]];
        let e = TriangleMesh::new(v.clone(), t, "twisted.stl").unwrap_err();
        assert!(e.contains("consistently oriented"), "{e}");
        let e = TriangleMesh::new(v, vec![], "empty.stl").unwrap_err();
        assert!(e.contains("no triangles"), "{e}");
    }

    #[test]
    fn stl_and_obj_files_read_back_to_the_same_mesh() {
        let dir = std::env::temp_dir().join(format!("meniscus_mesh_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (v, t) = box_mesh(V3::zeros(), V3::new(1.0, 2.0, 3.0));
        let stl = dir.join("box.stl");
        write_stl(&stl, &v, &t).unwrap();
        let mut obj = String::new();
        for p in &v {
            obj += &format!("v {} {} {}\n", p.x, p.y, p.z);
        }
        for tri in &t {
            obj += &format!("f {} {} {}\n", tri[0] + 1, tri[1] + 1, tri[2] + 1);
        }
        std::fs::write(dir.join("box.obj"), obj).unwrap();
        let offset = V3::new(0.5, 0.0, -1.0);
        let a = TriangleMesh::read(&stl, 0.001, offset).unwrap();
        let b = TriangleMesh::read(&dir.join("box.obj"), 0.001, offset).unwrap();
        assert_eq!(a.len(), 12);
        assert_eq!(b.len(), 12);
        for m in [&a, &b] {
            assert!((m.volume() - 6e-9).abs() < 1e-15);
            let (lo, hi) = m.bounds();
            assert!((lo - offset).norm() < 1e-12);
            assert!((hi - offset - V3::new(1e-3, 2e-3, 3e-3)).norm() < 1e-9);
        }
        let missing = TriangleMesh::read(&dir.join("none.stl"), 1.0, V3::zeros()).unwrap_err();
        assert!(missing.contains("cannot read"), "{missing}");
        let wrong = TriangleMesh::read(&dir.join("box.ply"), 1.0, V3::zeros()).unwrap_err();
        assert!(wrong.contains(".stl or .obj"), "{wrong}");
        std::fs::write(dir.join("bad.stl"), "solid x\nfacet nonsense\n").unwrap();
        let bad = TriangleMesh::read(&dir.join("bad.stl"), 1.0, V3::zeros()).unwrap_err();
        assert!(bad.contains("not a readable STL"), "{bad}");
        std::fs::remove_dir_all(&dir).ok();
    }
}

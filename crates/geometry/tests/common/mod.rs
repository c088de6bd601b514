//! Helpers shared by the geometry integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use kinematics::{Chain, Data, LoadOptions, Robot, fk};
use nalgebra::{Point3, Vector3};

/// Root of the repository.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A robot from `robots/`.
pub fn robot(name: &str) -> Robot {
    Robot::from_urdf_file(repo().join("robots").join(name), &LoadOptions::default()).unwrap()
}

/// A one-link robot: `base_link` (bare) and `probe`, moved by three prismatic joints
/// (x, y, z, through two massless bare links) and carrying `collision_xml`. q = the
/// probe frame's position [m].
pub fn probe(collision_xml: &str) -> (Robot, Chain) {
    let text = format!(
        r#"<robot name="probe">
          <link name="base_link"/><link name="mx"/><link name="my"/>
          <link name="probe">{collision_xml}</link>
          <joint name="jx" type="prismatic"><parent link="base_link"/><child link="mx"/>
            <axis xyz="1 0 0"/><limit lower="-5" upper="5" effort="1" velocity="1"/></joint>
          <joint name="jy" type="prismatic"><parent link="mx"/><child link="my"/>
            <axis xyz="0 1 0"/><limit lower="-5" upper="5" effort="1" velocity="1"/></joint>
          <joint name="jz" type="prismatic"><parent link="my"/><child link="probe"/>
            <axis xyz="0 0 1"/><limit lower="-5" upper="5" effort="1" velocity="1"/></joint>
        </robot>"#
    );
    let robot = Robot::from_urdf_str(&text, &LoadOptions::default()).unwrap();
    let chain = robot.chain("base_link", "probe").unwrap();
    (robot, chain)
}

/// FK at q, returning owned data.
pub fn poses_at(chain: &Chain, q: &[f64]) -> Data {
    let mut data = Data::new(chain);
    fk(chain, &mut data, q).unwrap();
    data
}

/// Closest point of the axis-aligned box [-half, half] (centred at `centre`) to `p`.
pub fn clamp_to_box(p: &Point3<f64>, centre: &Point3<f64>, half: &Vector3<f64>) -> Point3<f64> {
    let local = p - centre;
    centre
        + Vector3::new(
            local.x.clamp(-half.x, half.x),
            local.y.clamp(-half.y, half.y),
            local.z.clamp(-half.z, half.z),
        )
}

/// Closest point of triangle (a, b, c) to `p`, computed independently of the crate's
/// region-by-region closed form: project onto the triangle's plane and keep the projection
/// if its barycentric coordinates are all non-negative; otherwise the answer lies on an
/// edge, so take the nearest of the three clamped segment projections.
pub fn closest_on_triangle(
    p: &Point3<f64>,
    a: &Point3<f64>,
    b: &Point3<f64>,
    c: &Point3<f64>,
) -> Point3<f64> {
    let n = (b - a).cross(&(c - a));
    let area2 = n.norm_squared();
    if area2 > 0.0 {
        let q = p - n * ((p - a).dot(&n) / area2);
        let u = (c - b).cross(&(q - b)).dot(&n) / area2;
        let v = (a - c).cross(&(q - c)).dot(&n) / area2;
        let w = 1.0 - u - v;
        if u >= 0.0 && v >= 0.0 && w >= 0.0 {
            return q;
        }
    }
    let on_segment = |s: &Point3<f64>, e: &Point3<f64>| {
        let d = e - s;
        let t = if d.norm_squared() > 0.0 {
            ((p - s).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        s + d * t
    };
    [on_segment(a, b), on_segment(b, c), on_segment(c, a)]
        .into_iter()
        .min_by(|x, y| (x - p).norm_squared().total_cmp(&(y - p).norm_squared()))
        .expect("three edges")
}

/// Reads a binary STL (80-byte header, u32 count, 50 bytes per triangle) into triangles.
pub fn read_binary_stl(path: &std::path::Path) -> Vec<[Point3<f64>; 3]> {
    let bytes = std::fs::read(path).unwrap();
    let n = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
    let f = |o: usize| f64::from(f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap()));
    (0..n)
        .map(|k| {
            let base = 84 + 50 * k + 12; // skip the normal
            let v = |i: usize| {
                Point3::new(f(base + 12 * i), f(base + 12 * i + 4), f(base + 12 * i + 8))
            };
            [v(0), v(1), v(2)]
        })
        .collect()
}

/// A small deterministic generator (64-bit LCG, Knuth's MMIX constants) for test inputs.
pub struct Lcg(pub u64);

impl Lcg {
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Whether `p` is inside the closed triangle surface `triangles`, by the parity of the
/// crossings of a ray from `p` (direction fixed and irrational, so it meets no edge of
/// the test meshes): independent of the crate's pseudo-normal test. Möller-Trumbore
/// ray-triangle intersection.
pub fn inside_by_ray(p: &Point3<f64>, triangles: &[[Point3<f64>; 3]]) -> bool {
    let dir = Vector3::new(0.577215, 0.318271, 0.765432).normalize();
    let mut crossings = 0;
    for t in triangles {
        let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
        let h = dir.cross(&e2);
        let a = e1.dot(&h);
        if a.abs() < 1e-15 {
            continue;
        }
        let s = p - t[0];
        let u = s.dot(&h) / a;
        let q = s.cross(&e1);
        let v = dir.dot(&q) / a;
        let along = e2.dot(&q) / a;
        if (0.0..=1.0).contains(&u) && v >= 0.0 && u + v <= 1.0 && along > 0.0 {
            crossings += 1;
        }
    }
    crossings % 2 == 1
}

/// Writes triangles as a binary STL (f32 coordinates: exact for vertices that came from
/// one) and returns its path, under the system's temporary folder.
pub fn write_binary_stl(name: &str, vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("geometry-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    let mut bytes = vec![0u8; 80];
    bytes.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
    for t in triangles {
        bytes.extend_from_slice(&[0u8; 12]);
        for &i in t {
            for x in vertices[i as usize].iter() {
                bytes.extend_from_slice(&(*x as f32).to_le_bytes());
            }
        }
        bytes.extend_from_slice(&[0u8; 2]);
    }
    std::fs::write(&path, bytes).unwrap();
    path
}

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

/// Closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision Detection,
/// section 5.1.5, by Voronoi regions), in f64.
pub fn closest_on_triangle(
    p: &Point3<f64>,
    a: &Point3<f64>,
    b: &Point3<f64>,
    c: &Point3<f64>,
) -> Point3<f64> {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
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

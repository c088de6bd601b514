//! Every conversion between the workspace's nalgebra f64 types and the types of the
//! libraries this crate calls: mesh-loader's `[f32; 3]` vertices and parry3d-f64's glam
//! `DVec3` (for convex hulls). Nothing else in the crate converts. Everything is f64
//! from the mesh file on (an STL vertex is an f32, exactly representable in f64).

use nalgebra::Vector3;
use parry3d_f64::math::Vector as GlamVector;

/// A mesh-loader vertex scaled per axis → f64 \[m\].
pub(crate) fn mesh_vertex(v: [f32; 3], scale: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        f64::from(v[0]) * scale.x,
        f64::from(v[1]) * scale.y,
        f64::from(v[2]) * scale.z,
    )
}

/// nalgebra → parry3d-f64 (glam) vector.
pub(crate) fn to_glam(v: &Vector3<f64>) -> GlamVector {
    GlamVector::new(v.x, v.y, v.z)
}

/// parry3d-f64 (glam) → nalgebra vector.
pub(crate) fn from_glam(v: GlamVector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Round trips are exact (no precision change).
    #[test]
    fn round_trip() {
        let v = Vector3::new(0.1, -2.5e-7, 3.0);
        assert_eq!(from_glam(to_glam(&v)), v);
        let m = mesh_vertex([0.1, 0.2, 0.3], &Vector3::new(1.0, 2.0, -1.0));
        assert_eq!(
            m,
            Vector3::new(
                f64::from(0.1f32),
                2.0 * f64::from(0.2f32),
                -f64::from(0.3f32)
            )
        );
    }
}

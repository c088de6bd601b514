//! Every conversion between nalgebra f64 types (the rest of the workspace) and parry's
//! glam f32 types. Nothing else in the crate converts, so precision is lost in one place:
//! f32 keeps about 7 significant digits, i.e. well under a micrometre for scenes a few
//! metres across (enough to pick points; `parry3d-f64` has the same API if it ever is not).

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use parry3d::math::{Pose, Rotation, Vector};

/// nalgebra f64 vector → glam f32 vector.
pub(crate) fn vector_to_glam(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

/// nalgebra f64 point → glam f32 vector (parry 0.31 uses vectors for points).
pub(crate) fn point_to_glam(p: &Point3<f64>) -> Vector {
    vector_to_glam(&p.coords)
}

/// glam f32 vector → nalgebra f64 vector.
pub(crate) fn vector_from_glam(v: Vector) -> Vector3<f64> {
    Vector3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z))
}

/// glam f32 vector → nalgebra f64 point.
pub(crate) fn point_from_glam(v: Vector) -> Point3<f64> {
    Point3::from(vector_from_glam(v))
}

/// nalgebra f64 isometry → parry f32 pose.
pub(crate) fn pose_to_glam(pose: &Isometry3<f64>) -> Pose {
    let q = pose.rotation.quaternion();
    // glam's `from_xyzw` takes the components as given; the f32 rounding leaves the
    // quaternion unit to about 1e-7, which glam renormalises on use where it matters.
    let rotation = Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize();
    Pose::from_parts(vector_to_glam(&pose.translation.vector), rotation)
}

/// parry f32 pose → nalgebra f64 isometry (tests and diagnostics).
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) fn pose_from_glam(pose: &Pose) -> Isometry3<f64> {
    let r = pose.rotation;
    let q = UnitQuaternion::from_quaternion(Quaternion::new(
        f64::from(r.w),
        f64::from(r.x),
        f64::from(r.y),
        f64::from(r.z),
    ));
    Isometry3::from_parts(Translation3::from(vector_from_glam(pose.translation)), q)
}

/// A mesh-loader vertex (`[f32; 3]`) scaled per axis → glam f32 vector.
pub(crate) fn mesh_vertex_to_glam(v: [f32; 3], scale: &Vector3<f64>) -> Vector {
    Vector::new(
        (f64::from(v[0]) * scale.x) as f32,
        (f64::from(v[1]) * scale.y) as f32,
        (f64::from(v[2]) * scale.z) as f32,
    )
}

/// f64 length \[m\] → f32 (sizes of primitives).
pub(crate) fn length_to_f32(x: f64) -> f32 {
    x as f32
}

/// f32 length \[m\] → f64.
pub(crate) fn length_from_f32(x: f32) -> f64 {
    f64::from(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Round trip of a pose through f32: equal to f32 precision.
    #[test]
    fn pose_round_trip() {
        let pose = Isometry3::from_parts(
            Translation3::new(0.3, -0.2, 1.1),
            UnitQuaternion::from_euler_angles(0.4, -0.7, 2.0),
        );
        let back = pose_from_glam(&pose_to_glam(&pose));
        let p = Point3::new(0.1, 0.2, -0.3);
        assert_relative_eq!(pose * p, back * p, epsilon = 1e-6);
        let g = pose_to_glam(&pose) * point_to_glam(&p);
        assert_relative_eq!(point_from_glam(g), pose * p, epsilon = 1e-6);
    }
}

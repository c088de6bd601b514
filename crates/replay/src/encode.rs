//! The page's binary arrays: little-endian numbers in base64 (standard alphabet, padded),
//! and mesh positions quantised to 16 bits per axis over their bounding box.

use base64::Engine;
use base64::engine::general_purpose::STANDARD;
use nalgebra::Vector3;
use serde::Serialize;

/// Largest quantised coordinate: positions map to `0..=QUANT_MAX` over the bounding box.
const QUANT_MAX: f64 = 65535.0;

/// `f32` values, little-endian, in base64 (the page reads them with a `Float32Array`).
/// `f32` keeps 24 bits: 0.06 µm at 1 m, finer than any mesh or pose shown.
pub fn f32s(values: impl IntoIterator<Item = f64>) -> String {
    let bytes: Vec<u8> = values
        .into_iter()
        .flat_map(|x| (x as f32).to_le_bytes())
        .collect();
    STANDARD.encode(bytes)
}

/// `u32` values, little-endian, in base64.
pub fn u32s(values: impl IntoIterator<Item = u32>) -> String {
    let bytes: Vec<u8> = values.into_iter().flat_map(u32::to_le_bytes).collect();
    STANDARD.encode(bytes)
}

/// A triangle mesh as the page stores it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QuantisedMesh {
    /// Number of vertices.
    pub vertices: usize,
    /// Number of triangles.
    pub triangles: usize,
    /// The bounding box's lower corner \[m\].
    pub min: [f64; 3],
    /// The bounding box's upper corner \[m\].
    pub max: [f64; 3],
    /// Per vertex, x y z as `u16` (base64): `p = min + (max - min) u / 65535`. The error is
    /// at most half a step, `(max - min) / 131070` per axis (8 µm on a 1 m link).
    pub positions: String,
    /// Vertex indices, three per triangle (base64), `u16` when `index_bytes` is 2 (fewer
    /// than 65536 vertices), else `u32`.
    pub indices: String,
    /// 2 or 4.
    pub index_bytes: u8,
    /// Triangles in the mesh as read, before [`crate::decimate::simplify`].
    pub source_triangles: usize,
    /// The simplification's tolerance \[m\] (0 when not simplified): every drawn vertex
    /// is within it of the plane of each triangle as read that it replaces
    /// ([`crate::decimate`]'s bound); quantisation adds at most half a step per axis
    /// ([`QuantisedMesh::positions`]).
    pub simplified_within: f64,
}

/// Quantises a mesh (see [`QuantisedMesh::positions`]). An empty vertex list gives an
/// empty mesh; an axis on which every vertex lies at one value keeps that value exactly.
pub fn quantise(vertices: &[Vector3<f64>], triangles: &[[u32; 3]]) -> QuantisedMesh {
    let mut min = [f64::INFINITY; 3];
    let mut max = [f64::NEG_INFINITY; 3];
    for v in vertices {
        for k in 0..3 {
            min[k] = min[k].min(v[k]);
            max[k] = max[k].max(v[k]);
        }
    }
    if vertices.is_empty() {
        min = [0.0; 3];
        max = [0.0; 3];
    }
    let mut positions = Vec::with_capacity(vertices.len() * 6);
    for v in vertices {
        for k in 0..3 {
            let span = max[k] - min[k];
            let u = if span > 0.0 {
                ((v[k] - min[k]) / span * QUANT_MAX).round()
            } else {
                0.0
            };
            positions.extend((u as u16).to_le_bytes());
        }
    }
    let small = vertices.len() <= usize::from(u16::MAX) + 1;
    let mut indices = Vec::with_capacity(triangles.len() * if small { 6 } else { 12 });
    for i in triangles.iter().flatten() {
        if small {
            indices.extend((*i as u16).to_le_bytes());
        } else {
            indices.extend(i.to_le_bytes());
        }
    }
    QuantisedMesh {
        vertices: vertices.len(),
        triangles: triangles.len(),
        min,
        max,
        positions: STANDARD.encode(positions),
        indices: STANDARD.encode(indices),
        index_bytes: if small { 2 } else { 4 },
        source_triangles: triangles.len(),
        simplified_within: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decode(s: &str) -> Vec<u8> {
        STANDARD.decode(s).unwrap()
    }

    #[test]
    fn quantised_positions_are_within_half_a_step() {
        let vertices: Vec<Vector3<f64>> = (0..50)
            .map(|i| {
                let t = f64::from(i);
                Vector3::new((t * 0.37).sin(), 0.2 * (t * 1.3).cos(), 0.5)
            })
            .collect();
        let tris = vec![[0, 1, 2], [3, 4, 5]];
        let m = quantise(&vertices, &tris);
        let bytes = decode(&m.positions);
        assert_eq!(bytes.len(), vertices.len() * 6);
        for (i, v) in vertices.iter().enumerate() {
            for k in 0..3 {
                let u = u16::from_le_bytes([bytes[6 * i + 2 * k], bytes[6 * i + 2 * k + 1]]);
                let span = m.max[k] - m.min[k];
                let back = m.min[k] + span * f64::from(u) / QUANT_MAX;
                // Rounding to the nearest of 65536 levels: half a step, plus f64 rounding.
                assert!((back - v[k]).abs() <= span / (2.0 * QUANT_MAX) * (1.0 + 1e-9));
            }
        }
        // z is constant: kept exactly.
        assert_eq!(m.min[2], 0.5);
        assert_eq!(m.max[2], 0.5);
        assert_eq!(m.index_bytes, 2);
        assert_eq!(decode(&m.indices), [0, 0, 1, 0, 2, 0, 3, 0, 4, 0, 5, 0]);
    }

    #[test]
    fn large_meshes_use_32_bit_indices() {
        let vertices = vec![Vector3::zeros(); 70_000];
        let m = quantise(&vertices, &[[0, 65_536, 69_999]]);
        assert_eq!(m.index_bytes, 4);
        let b = decode(&m.indices);
        assert_eq!(u32::from_le_bytes([b[4], b[5], b[6], b[7]]), 65_536);
    }

    #[test]
    fn f32_arrays_are_little_endian() {
        let b = decode(&f32s([1.0, -2.5]));
        assert_eq!(b, [1.0f32.to_le_bytes(), (-2.5f32).to_le_bytes()].concat());
    }
}

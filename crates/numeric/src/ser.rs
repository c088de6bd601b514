//! Serialisers for `#[serde(serialize_with = "...")]` (feature `serde`): a matrix as its
//! row-major rows, a vector as a list, the shape the JSON reports (`solve --json`,
//! `statics --json`, `step --json`) have always had. nalgebra's own serde support writes
//! the column-major data with the sizes, which no reader of a report expects.
//!
//! ```
//! #[derive(serde::Serialize)]
//! struct Report {
//!     #[serde(serialize_with = "numeric::ser::rows")]
//!     k: nalgebra::DMatrix<f64>,
//!     #[serde(serialize_with = "numeric::ser::option_rows")]
//!     c: Option<nalgebra::DMatrix<f64>>,
//!     #[serde(serialize_with = "numeric::ser::values")]
//!     q: nalgebra::DVector<f64>,
//! }
//! let r = Report {
//!     k: nalgebra::DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]),
//!     c: None,
//!     q: nalgebra::DVector::from_vec(vec![0.5, -1.0]),
//! };
//! assert_eq!(
//!     serde_json::to_string(&r).unwrap(),
//!     r#"{"k":[[1.0,2.0],[3.0,4.0]],"c":null,"q":[0.5,-1.0]}"#
//! );
//! ```

use nalgebra::{DMatrix, DVector};
use serde::{Serialize, Serializer};

/// A matrix serialised as its rows, each a list (`[[a00, a01], [a10, a11]]`).
#[derive(Debug, Clone, Copy)]
pub struct Rows<'a>(pub &'a DMatrix<f64>);

/// One row of a [`Rows`].
struct Row<'a> {
    m: &'a DMatrix<f64>,
    i: usize,
}

impl Serialize for Rows<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let m = self.0;
        s.collect_seq((0..m.nrows()).map(|i| Row { m, i }))
    }
}

impl Serialize for Row<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq((0..self.m.ncols()).map(|j| self.m[(self.i, j)]))
    }
}

/// A vector serialised as the list of its entries.
#[derive(Debug, Clone, Copy)]
pub struct Values<'a>(pub &'a DVector<f64>);

impl Serialize for Values<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter())
    }
}

/// `serialize_with` for a `DMatrix<f64>`: its [`Rows`].
///
/// # Errors
/// The serializer's.
pub fn rows<S: Serializer>(m: &DMatrix<f64>, s: S) -> Result<S::Ok, S::Error> {
    Rows(m).serialize(s)
}

/// `serialize_with` for an `Option<DMatrix<f64>>`: its [`Rows`], or null (`None`).
///
/// # Errors
/// The serializer's.
pub fn option_rows<S: Serializer>(m: &Option<DMatrix<f64>>, s: S) -> Result<S::Ok, S::Error> {
    m.as_ref().map(Rows).serialize(s)
}

/// `serialize_with` for a `DVector<f64>`: its [`Values`].
///
/// # Errors
/// The serializer's.
pub fn values<S: Serializer>(v: &DVector<f64>, s: S) -> Result<S::Ok, S::Error> {
    Values(v).serialize(s)
}

#![doc = include_str!("../README.md")]

pub mod error;
pub mod grid;
pub mod heatmap;
pub mod output;
pub mod page;
#[cfg(feature = "parquet")]
pub mod parquet;
pub mod run;
pub mod table;
pub mod variant;

pub use error::{Error, Result};
pub use grid::{Axis, Grid, Sample, Space, Target, Values};
pub use heatmap::Heatmap;
pub use output::{Range, Summary, write_csv, write_summary};
pub use page::write_page;
#[cfg(feature = "parquet")]
pub use parquet::write_parquet;
pub use run::{Chosen, Metrics, Options, Record, Simulated, Sweep, Worker, min_eigenvalue};
pub use table::{Column, Table};

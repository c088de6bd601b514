//! `samples.parquet` (cargo feature `parquet`): [`Table`]'s columns in one Parquet file,
//! for tools that read columns (pandas, polars, DuckDB, Spark) at a size where CSV's text
//! costs: a 10^6-sample grid is about 10^6 rows of 20 columns.
//!
//! Written with the Apache Arrow project's `parquet` crate, its low-level column writer
//! only (no Arrow arrays: `default-features = false`, plus the pure-Rust `snap` codec):
//! every column is `REQUIRED` and one row group holds the whole table, which is already in
//! memory. Types: `index` and `rank` INT64, numbers DOUBLE (NaN where CSV has an empty
//! cell), flags BOOLEAN, text BYTE_ARRAY annotated as UTF-8 STRING. Pages are
//! Snappy-compressed, the codec every Parquet reader has.

use std::path::Path;
use std::sync::Arc;

use ::parquet::basic::{Compression, LogicalType, Repetition, Type as Physical};
use ::parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use ::parquet::errors::ParquetError;
use ::parquet::file::properties::WriterProperties;
use ::parquet::file::writer::SerializedFileWriter;
use ::parquet::schema::types::Type;

use crate::error::{Error, Result};
use crate::table::{Column, Table};

/// The Parquet schema of `table`: one required field per column, in order.
fn schema(table: &Table) -> std::result::Result<Type, ParquetError> {
    let fields = table
        .names
        .iter()
        .zip(&table.columns)
        .map(|(name, column)| {
            let (physical, logical) = match column {
                Column::Int(_) => (Physical::INT64, None),
                Column::Float(_) => (Physical::DOUBLE, None),
                Column::Bool(_) => (Physical::BOOLEAN, None),
                Column::Text(_) => (Physical::BYTE_ARRAY, Some(LogicalType::String)),
            };
            Type::primitive_type_builder(name, physical)
                .with_repetition(Repetition::REQUIRED)
                .with_logical_type(logical)
                .build()
                .map(Arc::new)
        })
        .collect::<std::result::Result<Vec<_>, _>>()?;
    Type::group_type_builder("sweep")
        .with_fields(fields)
        .build()
}

/// Writes `table` to `path` as Parquet (one row group, Snappy pages).
///
/// # Errors
/// [`Error::Io`] when the file cannot be created, [`Error::Output`] when the writer
/// fails.
pub fn write_parquet(table: &Table, path: &Path) -> Result<()> {
    let file = std::fs::File::create(path).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })?;
    write(table, file).map_err(|e| Error::Output {
        path: path.to_owned(),
        message: e.to_string(),
    })
}

/// The writer's steps, any of which can fail.
fn write(table: &Table, file: std::fs::File) -> std::result::Result<(), ParquetError> {
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_created_by(format!("multipoint-sweep {}", env!("CARGO_PKG_VERSION")))
        .build();
    let mut writer = SerializedFileWriter::new(file, Arc::new(schema(table)?), Arc::new(props))?;
    let mut group = writer.next_row_group()?;
    for column in &table.columns {
        let mut out = group
            .next_column()?
            .ok_or_else(|| ParquetError::General("fewer schema fields than columns".into()))?;
        match column {
            Column::Int(v) => {
                out.typed::<Int64Type>().write_batch(v, None, None)?;
            }
            Column::Float(v) => {
                out.typed::<DoubleType>().write_batch(v, None, None)?;
            }
            Column::Bool(v) => {
                out.typed::<BoolType>().write_batch(v, None, None)?;
            }
            Column::Text(v) => {
                let bytes: Vec<ByteArray> = v.iter().map(|s| ByteArray::from(s.as_str())).collect();
                out.typed::<ByteArrayType>()
                    .write_batch(&bytes, None, None)?;
            }
        }
        out.close()?;
    }
    group.close()?;
    writer.close()?;
    Ok(())
}

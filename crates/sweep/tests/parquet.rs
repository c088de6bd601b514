//! `samples.parquet` (feature `parquet`) read back with the `parquet` crate's own reader
//! (its record API, a code path apart from the column writer): the schema's names and types,
//! the row count, and every cell bit for bit against the [`Table`] the CSV is written from.

use std::path::PathBuf;

use parquet::basic::{LogicalType, Type as Physical};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;

use multipoint::Scenario;
use sweep::{Column, Grid, Options, Space, Sweep, Table, write_parquet};

#[test]
fn samples_parquet_reads_back_to_the_table_bit_for_bit() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots/scenarios/iiwa14_obstacle.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let s = Scenario::from_toml(&text, &path).unwrap();
    // Near the post (so chosen points, with colons, fill the text column), a draw per
    // sample (numbers of every magnitude), a stiffer object.
    let grid = Grid::parse(
        "iiwa_joint_2=0.2:1.2:4 obstacle.post.y=-0.08~0.02 object_scale=1e-3,1 samples=3 seed=4",
        &Space::of(&s),
    )
    .unwrap();
    let sweep = Sweep::new(&s, &text, grid, Options::default()).unwrap();
    let mut records = sweep.run(&|_| {});
    // Two samples lost as a cluster loses a chunk: NaN metrics, a failure with a comma
    // and quotes (what CSV must quote, Parquet stores as it is).
    let lost = sweep.lost(2..4, "chunk 2..4 lost: RuntimeError: node \"b\", gone");
    records.splice(2..4, lost);
    let table = Table::new(&sweep, &records);
    let dir = std::env::temp_dir().join(format!("sweep-parquet-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("samples.parquet");
    write_parquet(&table, &file).unwrap();

    let reader = SerializedFileReader::new(std::fs::File::open(&file).unwrap()).unwrap();
    let meta = reader.metadata().file_metadata();
    assert_eq!(meta.num_rows(), table.rows() as i64);
    let fields = meta.schema_descr().columns();
    assert_eq!(fields.len(), table.names.len());
    for ((field, name), column) in fields.iter().zip(&table.names).zip(&table.columns) {
        assert_eq!(field.name(), name);
        let (physical, logical) = match column {
            Column::Int(_) => (Physical::INT64, None),
            Column::Float(_) => (Physical::DOUBLE, None),
            Column::Bool(_) => (Physical::BOOLEAN, None),
            Column::Text(_) => (Physical::BYTE_ARRAY, Some(LogicalType::String)),
        };
        assert_eq!(field.physical_type(), physical, "{name}");
        assert_eq!(field.logical_type_ref(), logical.as_ref(), "{name}");
    }

    let mut nan = 0;
    let mut chosen = 0;
    let mut rows = 0;
    for (r, row) in reader.get_row_iter(None).unwrap().enumerate() {
        let row = row.unwrap();
        rows += 1;
        for (c, (name, field)) in row.get_column_iter().enumerate() {
            assert_eq!(name, &table.names[c]);
            match (&table.columns[c], field) {
                (Column::Int(v), Field::Long(x)) => assert_eq!(*x, v[r], "{name} row {r}"),
                (Column::Float(v), Field::Double(x)) => {
                    assert_eq!(x.to_bits(), v[r].to_bits(), "{name} row {r}");
                    nan += usize::from(x.is_nan());
                }
                (Column::Bool(v), Field::Bool(x)) => assert_eq!(*x, v[r], "{name} row {r}"),
                (Column::Text(v), Field::Str(x)) => {
                    assert_eq!(x, &v[r], "{name} row {r}");
                    chosen += usize::from(name == "chosen_points" && x.contains(':'));
                }
                (column, field) => panic!("{name} row {r}: {field:?} for {column:?}"),
            }
        }
    }
    assert_eq!(rows, table.rows());
    // The table carried what the file must: NaN cells and chosen points.
    assert!(
        nan > 0 && chosen > 0,
        "{nan} NaN cells, {chosen} rows with chosen points"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

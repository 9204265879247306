//! The dataset's folder: its manifest, the shards' chunk files and the merged
//! file, all written atomically.
//!
//! ```text
//! DIR/dataset.json                         the manifest (what the dataset is)
//! DIR/shards/I-of-N/chunk-CCCCCC.parquet   shard I's chunk C: its units C·K … C·K+K−1
//! DIR/dataset.parquet                      the merged rows, by unit
//! ```

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::{Array, RecordBatch, UInt64Array};
use arrow_schema::SchemaRef;
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use serde::{Deserialize, Serialize};

use super::{DatasetError, DatasetSpec, Shard};
use crate::files::{MAX_JSON_BYTES, read_text_capped, write_atomic_with_path};

/// The `format` of a dataset manifest.
pub const DATASET_FORMAT: &str = "dexgrasp-dataset";
/// The manifest version this build writes and reads.
pub const DATASET_VERSION: u32 = 1;

/// `DIR/dataset.json`: what the folder holds, so that every shard and the
/// merge agree on it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`DATASET_FORMAT`].
    pub format: String,
    /// [`DATASET_VERSION`].
    pub version: u32,
    /// The program that made it.
    pub created_by: String,
    /// The dataset.
    pub spec: DatasetSpec,
    /// Joint names of the rows' vectors.
    pub joints: crate::record::JointNames,
}

impl Manifest {
    fn path(dir: &Path) -> PathBuf {
        dir.join("dataset.json")
    }

    /// Writes the manifest into `dir`, or, when the folder already has one,
    /// checks that it is this one: a folder of another seed, dataset or version
    /// is an error naming what differs, and nothing in it is touched.
    pub fn create_or_check(&self, dir: &Path) -> Result<(), DatasetError> {
        crate::files::create_folder(dir).map_err(|e| DatasetError::io(dir, e))?;
        let path = Self::path(dir);
        if path.exists() {
            return self.check_against(&Self::read(dir)?);
        }
        let text = serde_json::to_string_pretty(self).map_err(DatasetError::json)?;
        write_atomic_with_path(&path, |tmp| std::fs::write(tmp, &text))?;
        Ok(())
    }

    /// The manifest of the folder.
    pub fn read(dir: &Path) -> Result<Self, DatasetError> {
        let path = Self::path(dir);
        if !path.exists() {
            return Err(DatasetError::Folder(format!(
                "{}: no dataset.json, not a dataset folder",
                dir.display()
            )));
        }
        let text = read_text_capped(&path, MAX_JSON_BYTES, "JSON file")?;
        let value: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| DatasetError::Folder(format!("{}: {e}", path.display())))?;
        let (format, version) = (value.get("format"), value.get("version"));
        if format.and_then(|f| f.as_str()) != Some(DATASET_FORMAT)
            || version.and_then(|v| v.as_u64()) != Some(u64::from(DATASET_VERSION))
        {
            return Err(DatasetError::Folder(format!(
                "{}: not a `{DATASET_FORMAT}` version {DATASET_VERSION} manifest (format {format:?}, version {version:?})",
                path.display()
            )));
        }
        serde_json::from_value(value)
            .map_err(|e| DatasetError::Folder(format!("{}: {e}", path.display())))
    }

    fn check_against(&self, existing: &Manifest) -> Result<(), DatasetError> {
        match self.difference(existing) {
            Some(why) => Err(DatasetError::Folder(format!(
                "the output folder holds another dataset: {why} (use a new folder)"
            ))),
            None => Ok(()),
        }
    }

    /// Checks that the chunk file at `path` was written for this dataset (its
    /// `dexgrasp.dataset` metadata is this manifest): a chunk of another seed,
    /// object list, robot or version, or a file that is not a readable chunk,
    /// is an error naming it. The file is left open for reading its rows.
    pub fn check_chunk(&self, path: &Path) -> Result<ParquetFile, DatasetError> {
        let bad = |why: String| {
            DatasetError::Folder(format!(
                "{}: {why} (remove it and run its shard again)",
                path.display()
            ))
        };
        let file = File::open(path).map_err(|e| DatasetError::io(path, e))?;
        let reader = ParquetRecordBatchReaderBuilder::try_new(file)
            .map_err(|e| bad(format!("not a readable chunk: {e}")))?;
        let written = reader
            .metadata()
            .file_metadata()
            .key_value_metadata()
            .and_then(|kv| kv.iter().find(|k| k.key == "dexgrasp.dataset"))
            .and_then(|k| k.value.as_deref())
            .ok_or_else(|| bad("a Parquet file without dexgrasp's dataset metadata".into()))?;
        let written: Manifest = serde_json::from_str(written)
            .map_err(|e| bad(format!("its dataset metadata does not read: {e}")))?;
        match self.difference(&written) {
            Some(why) => Err(bad(format!("a chunk of another dataset: {why}"))),
            None => Ok(reader),
        }
    }

    /// What differs between `existing` and this manifest, first the settings
    /// a user sets; `None` when they are the same.
    fn difference(&self, existing: &Manifest) -> Option<String> {
        let (a, b) = (&existing.spec, &self.spec);
        if existing.created_by != self.created_by {
            Some(format!(
                "it was made by {}, this is {}",
                existing.created_by, self.created_by
            ))
        } else if a.seed != b.seed {
            Some(format!("its seed is {}, not {}", a.seed, b.seed))
        } else if a.objects != b.objects {
            Some("its objects are another list".into())
        } else if a.grasps_per_object != b.grasps_per_object {
            Some(format!(
                "it has {} grasps per object, not {}",
                a.grasps_per_object, b.grasps_per_object
            ))
        } else if a.shards != b.shards {
            Some(format!(
                "it is split into {}, not {}",
                crate::files::counted(a.shards, "shard", "shards"),
                b.shards
            ))
        } else if a.arm != b.arm {
            Some(format!(
                "its hand is carried by `{}`, not `{}`",
                a.arm, b.arm
            ))
        } else if a.hand != b.hand {
            let name = |h: &Option<crate::record::HandRecord>| {
                h.as_ref()
                    .map_or("allegro_right".to_string(), |h| h.name.clone())
            };
            Some(format!(
                "its hand is `{}` (another description than `{}`)",
                name(&a.hand),
                name(&b.hand)
            ))
        } else if existing != self {
            let setting = [
                ("chunk", a.chunk != b.chunk),
                ("draw", a.draw != b.draw),
                ("synthesis", a.synthesis != b.synthesis),
                ("validation", a.validation != b.validation),
            ]
            .iter()
            .filter(|(_, d)| *d)
            .map(|(n, _)| *n)
            .collect::<Vec<_>>()
            .join(", ");
            Some(format!("its settings differ ({setting})"))
        } else {
            None
        }
    }
}

/// `DIR/shards/I-of-N`.
pub fn shard_dir(dir: &Path, shard: Shard) -> PathBuf {
    dir.join("shards")
        .join(format!("{}-of-{}", shard.index, shard.count))
}

/// `DIR/shards/I-of-N/chunk-CCCCCC.parquet`.
pub fn chunk_path(dir: &Path, shard: Shard, chunk: usize) -> PathBuf {
    shard_dir(dir, shard).join(format!("chunk-{chunk:06}.parquet"))
}

/// Writes `batch` as a Parquet file at `path`, atomically, with the
/// key–value metadata `meta` on the file and on its Arrow schema (so pyarrow,
/// pandas and polars see it), Snappy-compressed columns.
pub fn write_parquet(
    path: &Path,
    batch: &RecordBatch,
    meta: &[(String, String)],
) -> Result<(), DatasetError> {
    if let Some(parent) = path.parent() {
        crate::files::create_folder(parent).map_err(|e| DatasetError::io(parent, e))?;
    }
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_key_value_metadata(Some(
            meta.iter()
                .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
                .collect(),
        ))
        .build();
    let schema = Arc::new(
        batch.schema().as_ref().clone().with_metadata(
            meta.iter()
                .cloned()
                .collect::<std::collections::HashMap<_, _>>(),
        ),
    );
    let batch = batch
        .clone()
        .with_schema(Arc::clone(&schema))
        .map_err(|e| DatasetError::Folder(e.to_string()))?;
    write_atomic_with_path(path, |tmp| {
        let file = File::create(tmp)?;
        let mut writer =
            ArrowWriter::try_new(file, schema, Some(props)).map_err(std::io::Error::other)?;
        writer.write(&batch).map_err(std::io::Error::other)?;
        writer
            .into_inner()
            .map_err(std::io::Error::other)?
            .sync_all()
    })?;
    Ok(())
}

/// Every row of the Parquet file at `path`, as one batch of `schema`.
pub fn read_parquet(path: &Path, schema: &SchemaRef) -> Result<RecordBatch, DatasetError> {
    let file = File::open(path).map_err(|e| DatasetError::io(path, e))?;
    let reader = ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(|e| DatasetError::Folder(format!("{}: {e}", path.display())))?;
    read_rows(reader, path, schema)
}

/// An open Parquet file, its footer read.
pub type ParquetFile = ParquetRecordBatchReaderBuilder<File>;

/// The rows of the open Parquet file at `path`, checked against `schema`.
pub fn read_rows(
    file: ParquetFile,
    path: &Path,
    schema: &SchemaRef,
) -> Result<RecordBatch, DatasetError> {
    let bad = |e: &dyn std::fmt::Display| DatasetError::Folder(format!("{}: {e}", path.display()));
    let reader = file.build().map_err(|e| bad(&e))?;
    let batches = reader.collect::<Result<Vec<_>, _>>().map_err(|e| bad(&e))?;
    let batch = arrow_select::concat::concat_batches(schema, &batches).map_err(|e| bad(&e))?;
    if batch.schema().fields() != schema.fields() {
        return Err(bad(&"its columns are not this build's dataset columns"));
    }
    Ok(batch)
}

/// The `unit` column of a batch of rows.
pub fn units(batch: &RecordBatch) -> Result<Vec<u64>, DatasetError> {
    let column = batch
        .column_by_name("unit")
        .and_then(|c| c.as_any().downcast_ref::<UInt64Array>())
        .ok_or_else(|| DatasetError::Folder("the rows have no `unit` column".into()))?;
    Ok((0..column.len()).map(|i| column.value(i)).collect())
}

/// `batches` joined and ordered by unit.
pub fn sorted_by_unit(
    schema: &SchemaRef,
    batches: &[RecordBatch],
) -> Result<RecordBatch, DatasetError> {
    let all = arrow_select::concat::concat_batches(schema, batches)
        .map_err(|e| DatasetError::Folder(e.to_string()))?;
    let units = units(&all)?;
    let mut order: Vec<u32> = (0..units.len() as u32).collect();
    order.sort_by_key(|&i| units[i as usize]);
    let indices = arrow_array::UInt32Array::from(order);
    let columns = all
        .columns()
        .iter()
        .map(|c| arrow_select::take::take(c.as_ref(), &indices, None))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| DatasetError::Folder(e.to_string()))?;
    RecordBatch::try_new(Arc::clone(schema), columns)
        .map_err(|e| DatasetError::Folder(e.to_string()))
}

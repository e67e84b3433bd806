//! CRC-32 page checksums for the Parquet files this crate writes.
//!
//! Every Parquet page header has an optional `crc` field: the CRC-32 of the page's bytes as
//! stored (after compression), which readers may verify. The parquet crate verifies it when
//! built with its `crc` feature (as here), pyarrow with `page_checksum_verification=True`,
//! parquet-java on request. The parquet crate's writer (60.x) leaves the field unset, so
//! [`add_page_crcs`] rewrites a file it has just encoded: it walks the pages of every column
//! chunk, inserts each page's CRC into its Thrift header, and writes the footer again with the
//! column chunks' new offsets and sizes. Page contents, encodings, statistics and key-value
//! metadata are unchanged. The files carry no page index (the writer is told not to write one),
//! so the footer holds the only offsets that move.

use bytes::Bytes;
use parquet::file::metadata::{ParquetMetaDataReader, ParquetMetaDataWriter};

/// Field id of `crc` in the Thrift `PageHeader`, and its type (i32) in the compact protocol.
const CRC_FIELD: i16 = 4;
const I32: u8 = 5;
/// Field id of `compressed_page_size`.
const COMPRESSED_SIZE_FIELD: i16 = 3;

/// Why a file could not be rewritten (a bug, or not a file of ours).
fn bad(what: impl std::fmt::Display) -> String {
    format!("adding page checksums: {what}")
}

/// A cursor over Thrift compact-protocol bytes.
struct Cursor<'a> {
    b: &'a [u8],
    p: usize,
}

impl Cursor<'_> {
    fn byte(&mut self) -> Result<u8, String> {
        let v = *self
            .b
            .get(self.p)
            .ok_or_else(|| bad("truncated page header"))?;
        self.p += 1;
        Ok(v)
    }
    fn skip(&mut self, n: usize) -> Result<(), String> {
        if self.b.len() - self.p < n {
            return Err(bad("truncated page header"));
        }
        self.p += n;
        Ok(())
    }
    fn varint(&mut self) -> Result<u64, String> {
        let mut v = 0u64;
        for shift in (0..64).step_by(7) {
            let b = self.byte()?;
            v |= u64::from(b & 0x7f) << shift;
            if b & 0x80 == 0 {
                return Ok(v);
            }
        }
        Err(bad("overlong varint"))
    }
    /// Skips one value of compact type `ty` (`in_struct`: booleans live in the field header).
    fn skip_value(&mut self, ty: u8, in_struct: bool, depth: usize) -> Result<(), String> {
        if depth > 32 {
            return Err(bad("page header nested too deep"));
        }
        match ty {
            1 | 2 if in_struct => Ok(()),
            1..=3 => self.skip(1),
            4..=6 => self.varint().map(|_| ()),
            7 => self.skip(8),
            8 => {
                let n = self.varint()?;
                self.skip(usize::try_from(n).map_err(|_| bad("binary too long"))?)
            }
            9 | 10 => {
                let h = self.byte()?;
                let mut n = u64::from(h >> 4);
                if n == 15 {
                    n = self.varint()?;
                }
                for _ in 0..n {
                    self.skip_value(h & 0x0f, false, depth + 1)?;
                }
                Ok(())
            }
            11 => {
                let n = self.varint()?;
                if n > 0 {
                    let kv = self.byte()?;
                    for _ in 0..n {
                        self.skip_value(kv >> 4, false, depth + 1)?;
                        self.skip_value(kv & 0x0f, false, depth + 1)?;
                    }
                }
                Ok(())
            }
            12 => self.skip_struct(depth + 1),
            other => Err(bad(format!("unknown Thrift type {other}"))),
        }
    }
    fn skip_struct(&mut self, depth: usize) -> Result<(), String> {
        loop {
            let h = self.byte()?;
            if h == 0 {
                return Ok(());
            }
            if h >> 4 == 0 {
                self.varint()?;
            }
            self.skip_value(h & 0x0f, true, depth)?;
        }
    }
}

fn zigzag32(v: i32) -> u64 {
    u64::from(((v << 1) ^ (v >> 31)) as u32)
}

fn put_varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

/// One top-level field of a page header: id, compact type, and the bytes of its value.
struct Field {
    id: i16,
    ty: u8,
    value: std::ops::Range<usize>,
}

/// A page header at the start of `b`: its fields, its length and the page's stored size.
fn parse_header(b: &[u8]) -> Result<(Vec<Field>, usize, usize), String> {
    let mut c = Cursor { b, p: 0 };
    let mut fields = Vec::new();
    let mut last = 0i16;
    loop {
        let h = c.byte()?;
        if h == 0 {
            break;
        }
        let ty = h & 0x0f;
        let id = match h >> 4 {
            0 => {
                let z = c.varint()?;
                i16::try_from((z >> 1) as i64 ^ -((z & 1) as i64)).map_err(|_| bad("field id"))?
            }
            d => last + i16::from(d),
        };
        let start = c.p;
        c.skip_value(ty, true, 0)?;
        fields.push(Field {
            id,
            ty,
            value: start..c.p,
        });
        last = id;
    }
    let size = fields
        .iter()
        .find(|f| f.id == COMPRESSED_SIZE_FIELD && f.ty == I32)
        .ok_or_else(|| bad("page header without compressed_page_size"))?;
    let z = Cursor {
        b: &b[size.value.clone()],
        p: 0,
    }
    .varint()?;
    let n = (z >> 1) as i64 ^ -((z & 1) as i64);
    let n = usize::try_from(n).map_err(|_| bad("negative page size"))?;
    Ok((fields, c.p, n))
}

/// Writes the header `fields` (parsed from `src`, which starts at the header) with a `crc`
/// field (replacing any) into `out`.
fn write_header(out: &mut Vec<u8>, src: &[u8], fields: &[Field], crc: u32) {
    let mut crc_value = Vec::new();
    put_varint(&mut crc_value, zigzag32(crc as i32));
    let mut all: Vec<(i16, u8, &[u8])> = fields
        .iter()
        .filter(|f| f.id != CRC_FIELD)
        .map(|f| (f.id, f.ty, &src[f.value.clone()]))
        .collect();
    let at = all
        .iter()
        .position(|f| f.0 > CRC_FIELD)
        .unwrap_or(all.len());
    all.insert(at, (CRC_FIELD, I32, &crc_value));
    let mut last = 0i16;
    for (id, ty, value) in all {
        let delta = id - last;
        if (1..=15).contains(&delta) {
            out.push(((delta as u8) << 4) | ty);
        } else {
            out.push(ty);
            put_varint(out, u64::from(((id << 1) ^ (id >> 15)) as u16));
        }
        out.extend_from_slice(value);
        last = id;
    }
    out.push(0);
}

/// The file `file` (as the parquet crate's writer wrote it, without a page index) with a CRC-32
/// in every page header.
pub fn add_page_crcs(file: Vec<u8>) -> Result<Vec<u8>, String> {
    let bytes = Bytes::from(file);
    let meta = ParquetMetaDataReader::new()
        .parse_and_finish(&bytes)
        .map_err(bad)?;
    let src: &[u8] = &bytes;
    let mut out = Vec::with_capacity(src.len() + 64);
    out.extend_from_slice(b"PAR1");
    let mut pos = 4usize;
    let mut row_groups = Vec::with_capacity(meta.num_row_groups());
    for rg in meta.row_groups() {
        let rg_start = out.len();
        let mut columns = Vec::with_capacity(rg.num_columns());
        for col in rg.columns() {
            if col.offset_index_offset().is_some()
                || col.column_index_offset().is_some()
                || col.bloom_filter_offset().is_some()
            {
                return Err(bad("the file has a page index or bloom filter"));
            }
            let dict = col.dictionary_page_offset().map(|o| o as usize);
            let data = col.data_page_offset() as usize;
            let start = dict.unwrap_or(data);
            let end = start + usize::try_from(col.compressed_size()).map_err(bad)?;
            if start != pos || end > src.len() {
                return Err(bad("column chunks are not contiguous"));
            }
            let chunk_start = out.len();
            let (mut new_dict, mut new_data) = (None, None);
            let mut p = start;
            while p < end {
                let (fields, header_len, size) = parse_header(&src[p..end])?;
                let body = p + header_len;
                if end - body < size {
                    return Err(bad("a page runs past its column chunk"));
                }
                if Some(p) == dict {
                    new_dict = Some(out.len() as i64);
                }
                if p == data {
                    new_data = Some(out.len() as i64);
                }
                write_header(
                    &mut out,
                    &src[p..end],
                    &fields,
                    crc32fast::hash(&src[body..body + size]),
                );
                out.extend_from_slice(&src[body..body + size]);
                p = body + size;
            }
            let new_data = new_data.ok_or_else(|| bad("no page at data_page_offset"))?;
            columns.push(
                col.clone()
                    .into_builder()
                    .set_dictionary_page_offset(new_dict)
                    .set_data_page_offset(new_data)
                    .set_total_compressed_size((out.len() - chunk_start) as i64)
                    .build()
                    .map_err(bad)?,
            );
            pos = end;
        }
        row_groups.push(
            rg.clone()
                .into_builder()
                .set_column_metadata(columns)
                .set_file_offset(rg_start as i64)
                .build()
                .map_err(bad)?,
        );
    }
    let meta = meta.into_builder().set_row_groups(row_groups).build();
    ParquetMetaDataWriter::new(&mut out, &meta)
        .with_preserve_page_index_locations(false)
        .finish()
        .map_err(bad)?;
    Ok(out)
}

/// The `crc` of every page header of `file`, in file order (None where a page has none).
pub fn page_crcs(file: &[u8]) -> Result<Vec<Option<u32>>, String> {
    let bytes = Bytes::copy_from_slice(file);
    let meta = ParquetMetaDataReader::new()
        .parse_and_finish(&bytes)
        .map_err(bad)?;
    let mut out = Vec::new();
    for rg in meta.row_groups() {
        for col in rg.columns() {
            let start = col
                .dictionary_page_offset()
                .unwrap_or(col.data_page_offset()) as usize;
            let end = start + col.compressed_size() as usize;
            let mut p = start;
            while p < end {
                let (fields, header_len, size) = parse_header(&file[p..end])?;
                out.push(fields.iter().find(|f| f.id == CRC_FIELD).map(|f| {
                    let z = Cursor {
                        b: &file[p + f.value.start..p + f.value.end],
                        p: 0,
                    }
                    .varint()
                    .unwrap_or_default();
                    ((z >> 1) as i64 ^ -((z & 1) as i64)) as i32 as u32
                }));
                p += header_len + size;
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    use crate::arrow::array::{Float64Array, RecordBatch, StringArray};
    use crate::arrow::datatypes::{DataType, Field, Schema};
    use parquet::arrow::ArrowWriter;
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    use parquet::file::properties::{EnabledStatistics, WriterProperties};

    fn sample() -> (RecordBatch, Vec<u8>) {
        let schema = Arc::new(Schema::new(vec![
            Field::new("id", DataType::Utf8, false),
            Field::new("x", DataType::Float64, true),
        ]));
        let n = 5000;
        let ids: Vec<String> = (0..n).map(|i| format!("case{}", i % 37)).collect();
        let xs: Vec<Option<f64>> = (0..n)
            .map(|i| (i % 11 != 0).then(|| (i as f64 * 0.37).sin()))
            .collect();
        let batch = RecordBatch::try_new(
            schema.clone(),
            vec![
                Arc::new(StringArray::from(ids)),
                Arc::new(Float64Array::from(xs)),
            ],
        )
        .unwrap();
        let props = WriterProperties::builder()
            .set_compression(parquet::basic::Compression::ZSTD(Default::default()))
            .set_statistics_enabled(EnabledStatistics::Chunk)
            .set_offset_index_disabled(true)
            .set_data_page_row_count_limit(700)
            .set_write_batch_size(100)
            .set_max_row_group_row_count(Some(2000))
            .build();
        let mut buf = Vec::new();
        let mut w = ArrowWriter::try_new(&mut buf, schema, Some(props)).unwrap();
        w.write(&batch).unwrap();
        w.close().unwrap();
        (batch, buf)
    }

    fn read(bytes: Vec<u8>) -> parquet::errors::Result<Vec<RecordBatch>> {
        let r = ParquetRecordBatchReaderBuilder::try_new(Bytes::from(bytes))?.build()?;
        Ok(r.collect::<Result<Vec<_>, _>>()?)
    }

    #[test]
    fn every_page_gets_its_crc_and_the_data_reads_back_the_same() {
        let (batch, plain) = sample();
        assert!(page_crcs(&plain).unwrap().iter().all(Option::is_none));
        let with = add_page_crcs(plain.clone()).unwrap();
        let crcs = page_crcs(&with).unwrap();
        assert!(
            crcs.len() > 6,
            "several pages and row groups: {}",
            crcs.len()
        );
        assert!(crcs.iter().all(Option::is_some));
        let got =
            crate::arrow::compute::concat_batches(&batch.schema(), &read(with.clone()).unwrap())
                .unwrap();
        assert_eq!(got, batch);
        assert_eq!(
            read(plain)
                .unwrap()
                .iter()
                .map(|b| b.num_rows())
                .sum::<usize>(),
            batch.num_rows()
        );
        // Idempotent: a second pass replaces the crc fields with the same values.
        assert_eq!(add_page_crcs(with.clone()).unwrap(), with);
    }

    #[test]
    fn a_flipped_bit_in_any_page_is_an_error() {
        let (_, plain) = sample();
        let with = add_page_crcs(plain).unwrap();
        let meta = ParquetMetaDataReader::new()
            .parse_and_finish(&Bytes::from(with.clone()))
            .unwrap();
        for rg in meta.row_groups() {
            for col in rg.columns() {
                let start = col
                    .dictionary_page_offset()
                    .unwrap_or(col.data_page_offset());
                let end = start + col.compressed_size();
                // The last bytes of a chunk are page data, past any header.
                for at in [end - 1, end - 3] {
                    let mut b = with.clone();
                    b[at as usize] ^= 0x04;
                    assert!(read(b).is_err(), "a flip at {at} passed");
                }
            }
        }
    }
}

//! Scanline EXR writing and reading (some tools reject tiled EXRs, so we write scanlines,
//! ZIP-compressed in blocks of 16 lines, one unnamed layer).
//!
//! Writing goes through the `exr` crate's block interface rather than its image interface:
//! the blocks are assembled and compressed (`exr_zip`) in parallel on the caller's rayon pool
//! (the image interface assembles them on one thread and starts a thread pool of its own per
//! file), straight from the caller's channels without copying them, and written in order
//! a window at a time, so memory stays bounded. Float channels are stored as float32 or, when
//! the caller asks, as half floats (`Storage::F16`); `u32` channels as `u32`.

use super::{Channel, ChannelData};
use super::{OutputError, write_atomic};
use exr::block::BlockIndex;
use exr::block::chunk::{Chunk, CompressedBlock, CompressedScanLineBlock};
use exr::block::writer::ChunksWriter;
use exr::meta::attribute::{ChannelDescription, SampleType};
use exr::meta::header::Header;
use exr::meta::{BlockDescription, Headers};
use exr::prelude::*;
use rayon::prelude::*;
use std::path::Path;

/// How a float channel is stored in the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Storage {
    /// IEEE float32 (and `u32` for integer channels).
    F32,
    /// IEEE half float: 11 significant bits (relative rounding error at most 2^-11 =
    /// 4.9e-4), normal range 6.1e-5 to 65504. Ignored for integer channels.
    F16,
}

/// Largest finite half float.
pub const HALF_MAX: f32 = 65504.0;

/// Does every value of `v` survive storage as a half float (finite, |v| <= 65504)?
pub fn fits_half(v: &[f32]) -> bool {
    v.par_iter().all(|x| x.abs() <= HALF_MAX)
}

/// Blocks compressed before a window is written (bounds the memory of compressed data).
const WINDOW_BLOCKS: usize = 256;

/// Write channels of a `width` x `height` image (row-major, row 0 at the top), every float
/// channel as float32.
pub fn write_exr(
    path: &Path,
    width: u32,
    height: u32,
    channels: &[Channel],
) -> std::result::Result<(), OutputError> {
    write_exr_as(
        path,
        width,
        height,
        channels,
        &vec![Storage::F32; channels.len()],
    )
}

/// Write channels with a storage per channel (`storage[i]` for `channels[i]`).
pub fn write_exr_as(
    path: &Path,
    width: u32,
    height: u32,
    channels: &[Channel],
    storage: &[Storage],
) -> std::result::Result<(), OutputError> {
    let err = |e: exr::error::Error| OutputError::Exr {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let (w, h) = (width as usize, height as usize);
    assert_eq!(storage.len(), channels.len(), "one storage per channel");
    for c in channels {
        let len = match &c.data {
            ChannelData::F32(v) => v.len(),
            ChannelData::U32(v) => v.len(),
        };
        assert_eq!(
            len,
            w * h,
            "channel {} has {len} samples for {w}x{h}",
            c.name
        );
    }
    // EXR lists channels sorted by name; a block holds, per line, each channel's samples.
    let mut order: Vec<usize> = (0..channels.len()).collect();
    order.sort_by(|&a, &b| channels[a].name.cmp(&channels[b].name));
    let sample_type = |i: usize| match (&channels[i].data, storage[i]) {
        (ChannelData::U32(_), _) => SampleType::U32,
        (ChannelData::F32(_), Storage::F32) => SampleType::F32,
        (ChannelData::F32(_), Storage::F16) => SampleType::F16,
    };
    let descriptions: Vec<ChannelDescription> = order
        .iter()
        .map(|&i| {
            let name =
                Text::new_or_none(channels[i].name.as_str()).ok_or_else(|| OutputError::Exr {
                    path: path.to_path_buf(),
                    message: format!("channel name `{}` is not valid", channels[i].name),
                })?;
            Ok(ChannelDescription::new(name, sample_type(i), false))
        })
        .collect::<std::result::Result<_, OutputError>>()?;
    let header = Header::new(Text::default(), (w, h), SmallVec::from_vec(descriptions))
        .with_encoding(
            Compression::ZIP16,
            BlockDescription::ScanLines,
            LineOrder::Increasing,
        )
        .with_attributes(LayerAttributes::default());
    let headers: Headers = SmallVec::from_vec(vec![header]);
    let blocks: Vec<(usize, BlockIndex)> =
        exr::block::enumerate_ordered_header_block_indices(&headers).collect();
    let bytes_per_pixel = headers[0].channels.bytes_per_pixel;

    // One block's bytes: for each line, each channel's samples, little-endian.
    let assemble = |index: BlockIndex| -> Vec<u8> {
        let (x0, y0) = (index.pixel_position.x(), index.pixel_position.y());
        let (bw, bh) = (index.pixel_size.x(), index.pixel_size.y());
        let mut data = Vec::with_capacity(bytes_per_pixel * bw * bh);
        for y in y0..y0 + bh {
            let row = y * w + x0..y * w + x0 + bw;
            for &i in &order {
                match (&channels[i].data, storage[i]) {
                    (ChannelData::U32(v), _) => {
                        v[row.clone()]
                            .iter()
                            .for_each(|s| data.extend_from_slice(&s.to_le_bytes()));
                    }
                    (ChannelData::F32(v), Storage::F32) => {
                        v[row.clone()]
                            .iter()
                            .for_each(|s| data.extend_from_slice(&s.to_le_bytes()));
                    }
                    (ChannelData::F32(v), Storage::F16) => {
                        v[row.clone()]
                            .iter()
                            .for_each(|s| data.extend_from_slice(&f16::from_f32(*s).to_le_bytes()));
                    }
                }
            }
        }
        data
    };

    write_atomic(path, |tmp| {
        let file = std::fs::File::create(tmp).map_err(|e| OutputError::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        let writer = std::io::BufWriter::with_capacity(1 << 20, file);
        exr::block::write(writer, headers.clone(), true, |_meta, chunks| {
            for window in blocks.chunks(WINDOW_BLOCKS) {
                let compressed: Vec<(usize, Chunk)> = window
                    .par_iter()
                    .map(|&(i, index)| {
                        let block = CompressedScanLineBlock {
                            y_coordinate: index.pixel_position.y() as i32,
                            compressed_pixels_le: super::exr_zip::compress(assemble(index)),
                        };
                        let chunk = Chunk {
                            layer_index: 0,
                            compressed_block: CompressedBlock::ScanLine(block),
                        };
                        (i, chunk)
                    })
                    .collect();
                for (i, chunk) in compressed {
                    chunks.write_chunk(i, chunk)?;
                }
            }
            Ok(())
        })
        .map_err(err)
    })
}

/// A float image read back: (width, height, channels by name).
pub struct ExrImage {
    pub width: usize,
    pub height: usize,
    pub channels: Vec<(String, Vec<f32>)>,
}

impl ExrImage {
    pub fn channel(&self, name: &str) -> Option<&[f32]> {
        self.channels
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }
}

/// Read every channel of the first layer as f32.
pub fn read_exr(path: &Path) -> std::result::Result<ExrImage, OutputError> {
    let img = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| OutputError::Read {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    let layer = img.layer_data;
    let size = layer.size;
    let channels = layer
        .channel_data
        .list
        .into_iter()
        .map(|c| {
            let name = c.name.to_string();
            // Float32 samples are moved, not copied (a 1080p x.exr holds 470 MB of them).
            let values = match c.sample_data {
                FlatSamples::F32(v) => v,
                other => other.values_as_f32().collect::<Vec<f32>>(),
            };
            (name, values)
        })
        .collect();
    Ok(ExrImage {
        width: size.0,
        height: size.1,
        channels,
    })
}

/// The sample type of each channel of an EXR file's first layer, by name (header only).
pub fn channel_types(path: &Path) -> std::result::Result<Vec<(String, SampleType)>, OutputError> {
    let meta = exr::meta::MetaData::read_from_file(path, false).map_err(|e| OutputError::Read {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let header = meta.headers.first().ok_or_else(|| OutputError::Read {
        path: path.to_path_buf(),
        message: "no layer".into(),
    })?;
    Ok(header
        .channels
        .list
        .iter()
        .map(|c| (c.name.to_string(), c.sample_type))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Float32, half and u32 channels survive a write and a read; half values are the
    /// float32 values rounded to half.
    #[test]
    fn round_trip_with_half_and_ids() {
        let (w, h) = (37u32, 21u32);
        let n = (w * h) as usize;
        let a: Vec<f32> = (0..n).map(|i| (i as f32 * 0.37).sin() * 100.0).collect();
        let b: Vec<f32> = (0..n).map(|i| 1.0 / (1.0 + i as f32)).collect();
        let ids: Vec<u32> = (0..n as u32).map(|i| i * 7919).collect();
        let chans = vec![
            Channel::f32("b.Y", b.clone()),
            Channel::f32("a.Y", a.clone()),
            Channel {
                name: "id.I".into(),
                data: ChannelData::U32(ids.clone()),
            },
        ];
        let dir = std::env::temp_dir().join(format!("epbr_exr_rt_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("t.exr");
        write_exr_as(
            &p,
            w,
            h,
            &chans,
            &[Storage::F16, Storage::F32, Storage::F16],
        )
        .unwrap();
        let img = read_exr(&p).unwrap();
        assert_eq!((img.width, img.height), (w as usize, h as usize));
        assert_eq!(img.channel("a.Y").unwrap(), a.as_slice());
        let half: Vec<f32> = b.iter().map(|&v| f16::from_f32(v).to_f32()).collect();
        assert_eq!(img.channel("b.Y").unwrap(), half.as_slice());
        let got: Vec<u32> = img
            .channel("id.I")
            .unwrap()
            .iter()
            .map(|&v| v as u32)
            .collect();
        // u32 read back through f32: exact below 2^24.
        for (g, i) in got.iter().zip(&ids) {
            assert!(*i >= 1 << 24 || g == i);
        }
        let types = channel_types(&p).unwrap();
        assert_eq!(
            types,
            vec![
                ("a.Y".to_string(), SampleType::F32),
                ("b.Y".to_string(), SampleType::F16),
                ("id.I".to_string(), SampleType::U32),
            ]
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn half_range() {
        assert!(fits_half(&[0.0, -65504.0, 1e-9]));
        assert!(!fits_half(&[1.0, 70000.0]));
        assert!(!fits_half(&[f32::INFINITY]));
    }
}

//! Scanline EXR writing and reading (some tools reject tiled EXRs, so we write scanlines,
//! ZIP-compressed, float32, one unnamed layer).

use super::{Channel, ChannelData};
use super::{OutputError, write_atomic};
use exr::prelude::*;
use std::path::Path;

/// Write channels of a `width` x `height` image (row-major, row 0 at the top).
pub fn write_exr(
    path: &Path,
    width: u32,
    height: u32,
    channels: &[Channel],
) -> std::result::Result<(), OutputError> {
    let list: Vec<AnyChannel<FlatSamples>> = channels
        .iter()
        .map(|c| {
            let samples = match &c.data {
                ChannelData::F32(v) => FlatSamples::F32(v.clone()),
                ChannelData::U32(v) => FlatSamples::U32(v.clone()),
            };
            AnyChannel::new(c.name.as_str(), samples)
        })
        .collect();
    let encoding = Encoding {
        compression: Compression::ZIP16,
        blocks: Blocks::ScanLines,
        line_order: LineOrder::Increasing,
    };
    let layer = Layer::new(
        (width as usize, height as usize),
        LayerAttributes::default(),
        encoding,
        AnyChannels::sort(list.into()),
    );
    let image = Image::from_layer(layer);
    write_atomic(path, |tmp| {
        image.write().to_file(tmp).map_err(|e| OutputError::Exr {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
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
        .iter()
        .map(|c| {
            (
                c.name.to_string(),
                c.sample_data.values_as_f32().collect::<Vec<f32>>(),
            )
        })
        .collect();
    Ok(ExrImage {
        width: size.0,
        height: size.1,
        channels,
    })
}

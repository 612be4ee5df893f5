//! The film turned into named float channels (what the EXRs and previews hold).

use crate::channels::{CHANNELS, IDS, LEM, MIRROR, STATS, half_allowed};
use crate::imageio::exr::{Storage, fits_half};
use crate::imageio::{Channel, ChannelData};
use crate::render::film::{Film, PixelAccum};
use rayon::prelude::*;

/// Channels of per-pixel values `f(pixel)`, one per component, filled in parallel over
/// blocks of pixels: the film is read once and no intermediate image is made.
fn per_pixel<const K: usize>(
    film: &Film,
    names: &[&str; K],
    f: impl Fn(&PixelAccum) -> [f32; K] + Sync,
) -> Vec<Channel> {
    const BLOCK: usize = 4096;
    let n = film.pixels.len();
    let mut outs: Vec<Vec<f32>> = (0..K).map(|_| vec![0.0; n]).collect();
    let mut blocks: Vec<Vec<&mut [f32]>> = (0..n.div_ceil(BLOCK)).map(|_| Vec::new()).collect();
    for v in outs.iter_mut() {
        for (j, s) in v.chunks_mut(BLOCK).enumerate() {
            blocks[j].push(s);
        }
    }
    blocks
        .into_par_iter()
        .zip(film.pixels.par_chunks(BLOCK))
        .for_each(|(mut slices, pixels)| {
            for (i, p) in pixels.iter().enumerate() {
                let r = f(p);
                for (s, v) in slices.iter_mut().zip(r) {
                    s[i] = v;
                }
            }
        });
    names
        .iter()
        .zip(outs)
        .map(|(n, v)| Channel::f32(n, v))
        .collect()
}

/// The beauty image as R, G, B channels.
pub fn beauty_channels(film: &Film) -> Vec<Channel> {
    per_pixel(film, &["R", "G", "B"], |p| p.mean())
}

/// Every intrinsic buffer (`Lm` only with `mirror`), the emission layer `Lem`, the
/// statistics channels and ids.
pub fn x_channels(film: &Film, mirror: bool) -> Vec<Channel> {
    let mut out = per_pixel(film, &CHANNELS, |p| p.x_mean());
    out.retain(|c| mirror || !MIRROR.contains(&c.name.as_str()));
    out.extend(per_pixel(film, &LEM, |p| p.lem()));
    out.extend(per_pixel(film, &STATS, |p| {
        let v = p.var_of_mean();
        [p.alpha(), v[0], v[1], v[2], p.n as f32]
    }));
    out.push(Channel {
        name: IDS[0].into(),
        data: ChannelData::U32(film.object_id.clone()),
    });
    out.push(Channel {
        name: IDS[1].into(),
        data: ChannelData::U32(film.material_id.clone()),
    });
    out
}

/// How each channel is stored: half where `half` is asked, the channel table allows it and
/// every value fits the half range (a view with a sun brighter than 65504 keeps its radiance
/// channels in float32); float32 otherwise.
pub fn storage(channels: &[Channel], half: bool) -> Vec<Storage> {
    channels
        .iter()
        .map(|c| match &c.data {
            ChannelData::F32(v) if half && half_allowed(&c.name) && fits_half(v) => Storage::F16,
            _ => Storage::F32,
        })
        .collect()
}

/// Names of the channels stored as half.
pub fn half_names(channels: &[Channel], storage: &[Storage]) -> Vec<String> {
    channels
        .iter()
        .zip(storage)
        .filter(|(_, s)| **s == Storage::F16)
        .map(|(c, _)| c.name.clone())
        .collect()
}

//! The film turned into named float channels (what the EXRs and previews hold).

use crate::channels::{CHANNELS, IDS, LEM, MIRROR, NX, STATS};
use crate::imageio::{Channel, ChannelData};
use crate::render::film::Film;

/// The beauty image as R, G, B channels.
pub fn beauty_channels(film: &Film) -> Vec<Channel> {
    let means: Vec<[f32; 3]> = film.pixels.iter().map(|p| p.mean()).collect();
    ["R", "G", "B"]
        .iter()
        .enumerate()
        .map(|(c, n)| Channel::f32(n, means.iter().map(|m| m[c]).collect()))
        .collect()
}

/// Every intrinsic buffer (`Lm` only with `mirror`), the emission layer `Lem`, the
/// statistics channels and ids.
pub fn x_channels(film: &Film, mirror: bool) -> Vec<Channel> {
    let records: Vec<[f32; NX]> = film.pixels.iter().map(|p| p.x_mean()).collect();
    let mut out: Vec<Channel> = CHANNELS
        .iter()
        .enumerate()
        .filter(|(_, n)| mirror || !MIRROR.contains(n))
        .map(|(i, n)| Channel::f32(n, records.iter().map(|r| r[i]).collect()))
        .collect();
    let lem: Vec<[f32; 3]> = film.pixels.iter().map(|p| p.lem()).collect();
    for (c, n) in LEM.iter().enumerate() {
        out.push(Channel::f32(n, lem.iter().map(|v| v[c]).collect()));
    }
    let [alpha, var_r, var_g, var_b, spp] = STATS;
    out.push(Channel::f32(
        alpha,
        film.pixels.iter().map(|p| p.alpha()).collect(),
    ));
    let vars: Vec<[f32; 3]> = film.pixels.iter().map(|p| p.var_of_mean()).collect();
    for (c, n) in [var_r, var_g, var_b].iter().enumerate() {
        out.push(Channel::f32(n, vars.iter().map(|v| v[c]).collect()));
    }
    out.push(Channel::f32(
        spp,
        film.pixels.iter().map(|p| p.n as f32).collect(),
    ));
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

//! The resumable state of a render: the film's raw accumulators and the settings that made
//! them. `--resume` continues from it; because every random number is a function of
//! (seed, pixel, sample index, dimension), a resumed render equals an uninterrupted one.

use crate::channels::NX;
use crate::imageio::{OutputError, write_atomic};
use crate::render::film::{Film, PixelAccum};
use rayon::prelude::*;
use std::io::Write;
use std::path::Path;

/// Format 2: the record gained ksm, Lm and the layer sums (47 floats).
const MAGIC: &[u8; 8] = b"EPBRCKP2";
/// Checkpoints of earlier formats start with this.
const MAGIC_PREFIX: &[u8; 7] = b"EPBRCKP";

/// Bytes per pixel of a checkpoint: counts, beauty sums, miss Le, the buffer sums (only when
/// the buffers are estimated; the fingerprint says whether they are) and the ids.
fn pixel_bytes(with_x: bool) -> usize {
    12 + 8 * (9 + if with_x { NX } else { 0 }) + 8
}

/// Serialise the film and a settings fingerprint (JSON) to `path` (atomically, synced);
/// `with_x` keeps the buffer sums. A 1080p film with the buffers is 750 MB: it is streamed
/// to the file in windows of pixels serialised in parallel, so no copy of it is made.
pub fn save(path: &Path, film: &Film, fingerprint: &str, with_x: bool) -> Result<(), OutputError> {
    const BLOCK: usize = 4096;
    const WINDOW: usize = 16 * BLOCK;
    let nx = if with_x { NX } else { 0 };
    let serialise = |pixels: &[PixelAccum]| {
        let mut b = Vec::with_capacity(pixels.len() * pixel_bytes(with_x));
        for p in pixels {
            for v in [p.n, p.hits, p.dropped] {
                b.extend_from_slice(&v.to_le_bytes());
            }
            for v in p
                .sum
                .iter()
                .chain(&p.sq)
                .chain(&p.miss_le)
                .chain(&p.x[..nx])
            {
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
        b
    };
    write_atomic(path, |tmp| {
        let io = |e| OutputError::Io {
            path: path.to_path_buf(),
            source: e,
        };
        let file = std::fs::File::create(tmp).map_err(io)?;
        let mut f = std::io::BufWriter::with_capacity(1 << 20, file);
        f.write_all(MAGIC).map_err(io)?;
        for v in [
            film.width,
            film.height,
            film.spp_done,
            fingerprint.len() as u32,
        ] {
            f.write_all(&v.to_le_bytes()).map_err(io)?;
        }
        f.write_all(fingerprint.as_bytes()).map_err(io)?;
        for window in film.pixels.chunks(WINDOW) {
            let parts: Vec<Vec<u8>> = window.par_chunks(BLOCK).map(serialise).collect();
            for part in parts {
                f.write_all(&part).map_err(io)?;
            }
        }
        for (o, m) in film.object_id.iter().zip(&film.material_id) {
            f.write_all(&o.to_le_bytes()).map_err(io)?;
            f.write_all(&m.to_le_bytes()).map_err(io)?;
        }
        let file = f.into_inner().map_err(|e| io(e.into_error()))?;
        file.sync_all().map_err(io)
    })
}

/// Load a checkpoint saved with the same `with_x`; `Ok(None)` when it was made with other
/// settings.
pub fn load(path: &Path, fingerprint: &str, with_x: bool) -> Result<Option<Film>, OutputError> {
    let nx = if with_x { NX } else { 0 };
    let bad = |m: &str| OutputError::Read {
        path: path.to_path_buf(),
        message: m.to_string(),
    };
    let bytes = std::fs::read(path).map_err(|e| OutputError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let mut r = Reader { b: &bytes, at: 0 };
    let magic = r.take(8).ok_or_else(|| bad("truncated"))?;
    if magic != MAGIC {
        return Err(bad(if magic.starts_with(MAGIC_PREFIX) {
            "a checkpoint of an older epbr (another format); remove it or render without --resume"
        } else {
            "not an epbr checkpoint"
        }));
    }
    let mut u = || r.u32().ok_or_else(|| bad("truncated"));
    let (width, height, spp_done, flen) = (u()?, u()?, u()?, u()?);
    let fp = r.take(flen as usize).ok_or_else(|| bad("truncated"))?;
    if fp != fingerprint.as_bytes() {
        return Ok(None);
    }
    let n = width as usize * height as usize;
    let expected = n * pixel_bytes(with_x);
    if bytes.len() - r.at != expected {
        return Err(bad("size does not match its header"));
    }
    let mut film = Film::new(width, height);
    film.spp_done = spp_done;
    for p in film.pixels.iter_mut() {
        *p = PixelAccum {
            n: r.u32().unwrap(),
            hits: r.u32().unwrap(),
            dropped: r.u32().unwrap(),
            ..PixelAccum::default()
        };
        for v in p
            .sum
            .iter_mut()
            .chain(p.sq.iter_mut())
            .chain(p.miss_le.iter_mut())
            .chain(p.x[..nx].iter_mut())
        {
            *v = r.f64().unwrap();
        }
    }
    for i in 0..n {
        film.object_id[i] = r.u32().unwrap();
        film.material_id[i] = r.u32().unwrap();
    }
    Ok(Some(film))
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let s = self.b.get(self.at..self.at.checked_add(n)?)?;
        self.at += n;
        Some(s)
    }
    fn u32(&mut self) -> Option<u32> {
        self.take(4)
            .map(|s| u32::from_le_bytes(s.try_into().unwrap()))
    }
    fn f64(&mut self) -> Option<f64> {
        self.take(8)
            .map(|s| f64::from_le_bytes(s.try_into().unwrap()))
    }
}

//! EXR's ZIP block compression with a fast zlib level. The format (OpenEXR's `ZIP_COMPRESSION`,
//! 16 lines a block): the block's little-endian bytes are split into the even-indexed bytes
//! followed by the odd-indexed ones, each byte is replaced by its difference to the previous
//! one plus 128, and the result is zlib-compressed; a block that would not shrink is stored
//! as it is (readers tell by its size). Any zlib level makes a valid file.
//!
//! Why not the `exr` crate's compressor: it fixes zlib level 4, which on a 1080p x.exr takes
//! three times the CPU of level 1 for files 1.7 % smaller (measured on the kitchen at 1 spp:
//! 8.5 s against 2.9 s on one core, 102.8 MB against 104.6 MB), and compression is most of
//! the cost of writing a view. The crate still writes the headers, offset tables and chunks.

/// The zlib level used (1 = fastest).
pub const LEVEL: u8 = 1;

/// Compress one block's little-endian bytes; returns the bytes to store.
pub fn compress(block_le: Vec<u8>) -> Vec<u8> {
    let n = block_le.len();
    if n == 0 {
        return block_le;
    }
    // Split into even and odd bytes, then difference each byte with its predecessor.
    let half = n.div_ceil(2);
    let mut split = vec![0u8; n];
    for (i, &b) in block_le.iter().enumerate() {
        split[if i % 2 == 0 { i / 2 } else { half + i / 2 }] = b;
    }
    let mut prev = split[0];
    for b in split.iter_mut().skip(1) {
        let cur = *b;
        *b = cur.wrapping_sub(prev).wrapping_add(128);
        prev = cur;
    }
    let packed = miniz_oxide::deflate::compress_to_vec_zlib(&split, LEVEL);
    if packed.len() < n { packed } else { block_le }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The inverse of the format, written out: inflate, undo the differences, interleave.
    fn decompress(stored: &[u8], n: usize) -> Vec<u8> {
        if stored.len() == n {
            return stored.to_vec();
        }
        let mut d = miniz_oxide::inflate::decompress_to_vec_zlib(stored).unwrap();
        for i in 1..d.len() {
            d[i] = d[i].wrapping_add(d[i - 1]).wrapping_sub(128);
        }
        let half = n.div_ceil(2);
        (0..n)
            .map(|i| d[if i % 2 == 0 { i / 2 } else { half + i / 2 }])
            .collect()
    }

    #[test]
    fn round_trip() {
        for n in [1usize, 2, 7, 64, 1001] {
            let smooth: Vec<u8> = (0..n).map(|i| (i / 7) as u8).collect();
            let noise: Vec<u8> = (0..n as u32)
                .map(|i| (i.wrapping_mul(2654435761) >> 13) as u8)
                .collect();
            for data in [smooth, noise] {
                let c = compress(data.clone());
                assert!(c.len() <= n);
                assert_eq!(decompress(&c, n), data, "n {n}");
            }
        }
    }
}

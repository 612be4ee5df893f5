//! Fuzz the glTF loader on arbitrary bytes (JSON or GLB), entirely in memory: any outcome but
//! a panic, an abort or an unbounded allocation is fine.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = epbr::loader::load_gltf_from_slice(data, None);
});

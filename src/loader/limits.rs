//! Hard limits on what a scene may claim. Each is checked against the claim (a header, an
//! accessor's count, a file's length) before memory is allocated for it, so a hostile or
//! corrupt file ends in a [`LoadError::TooLarge`](super::LoadError::TooLarge), not in an
//! out-of-memory abort. They are far above any real indoor scene.

/// Largest file the loader reads into memory (glTF, .bin, OBJ, MTL, TOML).
pub const MAX_FILE_BYTES: u64 = 4 << 30;
/// Largest image file.
pub const MAX_IMAGE_FILE_BYTES: u64 = 1 << 30;
/// Largest texture side in pixels.
pub const MAX_TEXTURE_DIM: u32 = 32768;
/// Most pixels in one texture (8192^2; a texel takes 16 bytes as linear RGBA floats).
pub const MAX_TEXTURE_PIXELS: u64 = 1 << 26;
/// Most elements in one glTF accessor.
pub const MAX_ACCESSOR_ELEMENTS: usize = 1 << 27;
/// Most triangles in the whole scene (counted over instances, before each copy is made).
pub const MAX_TRIANGLES: usize = 1 << 26;
/// Most vertices in the whole scene, counted likewise.
pub const MAX_VERTICES: usize = 1 << 26;
/// Deepest glTF node hierarchy (deeper is taken for a cycle).
pub const MAX_NODE_DEPTH: usize = 256;
/// Most node instances visited in a glTF scene (guards against exponential DAGs).
pub const MAX_NODE_INSTANCES: usize = 1 << 20;
/// Longest scene file (TOML).
pub const MAX_SCENE_FILE_BYTES: u64 = 16 << 20;

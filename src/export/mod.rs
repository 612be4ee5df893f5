//! Writing a loaded scene in other renderers' formats, so the same scene can be rendered
//! by them (the speed benchmark renders the project's interiors with Mitsuba 3 this way).
//!
//! [`mitsuba`] writes Mitsuba 3 XML with the plugin mapping of
//! `crate::loader::mitsuba::mapping`, the table the reader uses. This module reads
//! `crate::scene` and writes through `crate::imageio`; nothing below it depends on it.

pub mod mitsuba;
pub mod ply;

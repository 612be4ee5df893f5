//! The portable implementation of [`F32x8`]: eight-element arrays, lane by lane.

use super::{F32x8, U32s};

#[derive(Clone, Copy, Debug)]
pub struct Portable([f32; 8]);

#[inline(always)]
fn map(a: [f32; 8], f: impl Fn(f32) -> f32) -> Portable {
    Portable(a.map(f))
}

#[inline(always)]
fn zip(a: [f32; 8], b: [f32; 8], f: impl Fn(f32, f32) -> f32) -> Portable {
    Portable(std::array::from_fn(|i| f(a[i], b[i])))
}

#[inline(always)]
fn cmp(a: [f32; 8], b: [f32; 8], f: impl Fn(f32, f32) -> bool) -> u32 {
    (0..8).fold(0, |m, i| m | ((f(a[i], b[i]) as u32) << i))
}

// SAFETY: plain Rust, valid on every target.
unsafe impl F32x8 for Portable {
    type Mask = u32;
    #[inline(always)]
    fn splat(v: f32) -> Self {
        Portable([v; 8])
    }
    #[inline(always)]
    fn load(a: &[f32; 8]) -> Self {
        Portable(*a)
    }
    #[inline(always)]
    fn to_array(self) -> [f32; 8] {
        self.0
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        zip(self.0, o.0, |a, b| a + b)
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        zip(self.0, o.0, |a, b| a - b)
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        zip(self.0, o.0, |a, b| a * b)
    }
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        zip(self.0, o.0, |a, b| a / b)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        zip(self.0, o.0, |a, b| if a < b { a } else { b })
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        zip(self.0, o.0, |a, b| if a > b { a } else { b })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        map(self.0, f32::abs)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> u32 {
        cmp(self.0, o.0, |a, b| a < b)
    }
    #[inline(always)]
    fn le(self, o: Self) -> u32 {
        cmp(self.0, o.0, |a, b| a <= b)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> u32 {
        cmp(self.0, o.0, |a, b| a > b)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> u32 {
        cmp(self.0, o.0, |a, b| a >= b)
    }
    #[inline(always)]
    fn ne(self, o: Self) -> u32 {
        cmp(self.0, o.0, |a, b| a < b || a > b)
    }
    #[inline(always)]
    fn and(a: u32, b: u32) -> u32 {
        a & b
    }
    #[inline(always)]
    fn or(a: u32, b: u32) -> u32 {
        a | b
    }
    #[inline(always)]
    fn and_not(a: u32, b: u32) -> u32 {
        a & !b
    }
    #[inline(always)]
    fn bits(m: u32) -> u32 {
        m
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        map(self.0, f32::sqrt)
    }
    #[inline(always)]
    fn select(m: u32, a: Self, b: Self) -> Self {
        Portable(std::array::from_fn(|i| {
            if m >> i & 1 != 0 { a.0[i] } else { b.0[i] }
        }))
    }
}

/// Eight u32 lanes, portably.
#[derive(Clone, Copy, Debug)]
pub struct PortableU([u32; 8]);

#[inline(always)]
fn zip_u(a: [u32; 8], b: [u32; 8], f: impl Fn(u32, u32) -> u32) -> PortableU {
    PortableU(std::array::from_fn(|i| f(a[i], b[i])))
}

// SAFETY: plain Rust, valid on every target.
unsafe impl U32s for PortableU {
    const LANES: usize = 8;
    #[inline(always)]
    fn splat(v: u32) -> Self {
        PortableU([v; 8])
    }
    #[inline(always)]
    fn load(a: &[u32]) -> Self {
        PortableU(a[..8].try_into().unwrap())
    }
    #[inline(always)]
    fn store(self, a: &mut [u32]) {
        a[..8].copy_from_slice(&self.0);
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        zip_u(self.0, o.0, u32::wrapping_add)
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        zip_u(self.0, o.0, u32::wrapping_mul)
    }
    #[inline(always)]
    fn xor(self, o: Self) -> Self {
        zip_u(self.0, o.0, |a, b| a ^ b)
    }
    #[inline(always)]
    fn and(self, o: Self) -> Self {
        zip_u(self.0, o.0, |a, b| a & b)
    }
    #[inline(always)]
    fn shr<const N: i32>(self) -> Self {
        PortableU(self.0.map(|a| a >> N))
    }
    #[inline(always)]
    fn shl<const N: i32>(self) -> Self {
        PortableU(self.0.map(|a| a << N))
    }
    #[inline(always)]
    fn reverse_bits(self) -> Self {
        PortableU(self.0.map(u32::reverse_bits))
    }
    #[inline(always)]
    fn store_unit(self, a: &mut [f32]) {
        let v = self.0.map(|x| (x >> 8) as f32 * super::UNIT_24);
        a[..8].copy_from_slice(&v);
    }
}

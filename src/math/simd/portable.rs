//! The portable implementation of [`F32x8`]: eight-element arrays, lane by lane.

use super::F32x8;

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
    fn bits(m: u32) -> u32 {
        m
    }
}

//! Embree 4 backend (cargo feature `embree`, `--accel embree`): one triangle geometry with
//! every primitive, in build order, so Embree's primID is our primitive id and its (u, v) our
//! barycentrics (b1, b2). The caller's filter runs as Embree's argument filter function.
//! Needs the library that scripts/setup_embree.sh installs.

use super::{Hit, Ray, Triangle};
use embree4_sys as sys;
use std::ptr::null;

pub struct EmbreeBackend {
    device: sys::RTCDevice,
    scene: Option<sys::RTCScene>,
}

// Embree devices and committed scenes may be queried from any thread.
unsafe impl Send for EmbreeBackend {}
unsafe impl Sync for EmbreeBackend {}

/// The query context Embree hands to the filter: its own struct first, then our filter.
#[repr(C)]
struct Context<'a> {
    base: sys::RTCRayQueryContext,
    accept: &'a mut dyn FnMut(u32, f32, f32) -> bool,
}

/// Query arguments, with room behind them in case the library was compiled with optional
/// trailing fields (`minWidthDistanceFactor`); zeroed.
#[repr(C)]
struct Args<T> {
    args: T,
    _reserved: [u64; 4],
}

unsafe extern "C" fn filter(args: *const sys::RTCFilterFunctionNArguments) {
    // SAFETY: Embree passes valid arguments; rtcIntersect1/rtcOccluded1 call it with N = 1,
    // where the hit's SOA layout equals RTCHit; the context is the `Context` we passed.
    unsafe {
        let a = &*args;
        if a.N != 1 {
            return;
        }
        let ctx = &mut *(a.context as *mut Context);
        let hit = &*(a.hit as *const sys::RTCHit);
        if !(ctx.accept)(hit.primID, hit.u, hit.v) {
            *a.valid = 0;
        }
    }
}

fn context(accept: &mut dyn FnMut(u32, f32, f32) -> bool) -> Context<'_> {
    Context {
        base: sys::RTCRayQueryContext { instID: [u32::MAX] },
        accept,
    }
}

fn rtc_ray(ray: &Ray) -> sys::RTCRay {
    sys::RTCRay {
        org_x: ray.origin.x,
        org_y: ray.origin.y,
        org_z: ray.origin.z,
        tnear: 0.0,
        dir_x: ray.dir.x,
        dir_y: ray.dir.y,
        dir_z: ray.dir.z,
        time: 0.0,
        tfar: ray.tmax,
        mask: u32::MAX,
        id: 0,
        flags: 0,
    }
}

impl EmbreeBackend {
    pub fn build(triangles: &[Triangle]) -> Self {
        // SAFETY: plain Embree API use; buffers are filled within their allocated sizes.
        unsafe {
            let device = sys::rtcNewDevice(null());
            if triangles.is_empty() {
                return EmbreeBackend {
                    device,
                    scene: None,
                };
            }
            let scene = sys::rtcNewScene(device);
            let geom = sys::rtcNewGeometry(device, sys::RTCGeometryType::TRIANGLE);
            let n = triangles.len();
            let verts = sys::rtcSetNewGeometryBuffer(
                geom,
                sys::RTCBufferType::VERTEX,
                0,
                sys::RTCFormat::FLOAT3,
                12,
                3 * n,
            ) as *mut [f32; 3];
            let index = sys::rtcSetNewGeometryBuffer(
                geom,
                sys::RTCBufferType::INDEX,
                0,
                sys::RTCFormat::UINT3,
                12,
                n,
            ) as *mut [u32; 3];
            for (i, t) in triangles.iter().enumerate() {
                *verts.add(3 * i) = t.v0.to_array();
                *verts.add(3 * i + 1) = t.v1.to_array();
                *verts.add(3 * i + 2) = t.v2.to_array();
                let b = 3 * i as u32;
                *index.add(i) = [b, b + 1, b + 2];
            }
            sys::rtcCommitGeometry(geom);
            sys::rtcAttachGeometry(scene, geom);
            sys::rtcReleaseGeometry(geom);
            sys::rtcCommitScene(scene);
            EmbreeBackend {
                device,
                scene: Some(scene),
            }
        }
    }

    #[inline]
    pub fn occluded<F: FnMut(u32, f32, f32) -> bool>(&self, ray: &Ray, mut accept: F) -> bool {
        let Some(scene) = self.scene else {
            return false;
        };
        let mut ctx = context(&mut accept);
        let mut r = rtc_ray(ray);
        // SAFETY: the arguments and context outlive the call.
        unsafe {
            let mut args: Args<sys::RTCOccludedArguments> = std::mem::zeroed();
            args.args.flags = sys::RTCRayQueryFlags::INVOKE_ARGUMENT_FILTER;
            args.args.feature_mask = sys::RTCFeatureFlags::RTC_FEATURE_FLAG_ALL;
            args.args.context = &mut ctx.base;
            args.args.filter = Some(filter);
            sys::rtcOccluded1(scene, &mut r, &mut args.args);
        }
        r.tfar == f32::NEG_INFINITY
    }

    #[inline]
    pub fn intersect<F: FnMut(u32, f32, f32) -> bool>(
        &self,
        ray: &Ray,
        mut accept: F,
    ) -> Option<Hit> {
        let scene = self.scene?;
        let mut ctx = context(&mut accept);
        // SAFETY: as above.
        let rh = unsafe {
            let mut rh = sys::RTCRayHit {
                ray: rtc_ray(ray),
                hit: std::mem::zeroed(),
            };
            rh.hit.geomID = u32::MAX;
            let mut args: Args<sys::RTCIntersectArguments> = std::mem::zeroed();
            args.args.flags = sys::RTCRayQueryFlags::INVOKE_ARGUMENT_FILTER;
            args.args.feature_mask = sys::RTCFeatureFlags::RTC_FEATURE_FLAG_ALL;
            args.args.context = &mut ctx.base;
            args.args.filter = Some(filter);
            sys::rtcIntersect1(scene, &mut rh, &mut args.args);
            rh
        };
        (rh.hit.geomID != u32::MAX).then_some(Hit {
            t: rh.ray.tfar,
            prim: rh.hit.primID,
            b1: rh.hit.u,
            b2: rh.hit.v,
        })
    }
}

impl Drop for EmbreeBackend {
    fn drop(&mut self) {
        // SAFETY: releasing what `build` created, once.
        unsafe {
            if let Some(s) = self.scene {
                sys::rtcReleaseScene(s);
            }
            sys::rtcReleaseDevice(self.device);
        }
    }
}

//! Pairwise MIS, the part of `reuse.rs` that its 400 lines could not hold (twin of
//! `shaders/shared/reuse_pairwise.wgsl`), and the bit sets of both.

use super::*;

/// Which of neighbour `index`'s two shadow rays are needed: bit 2 index (the receiver gq
/// to the neighbour's sample) and bit 2 index + 1 (the neighbour to the receiver's sample).
pub(super) fn pairwise_needs_rays(
    (scene, hooks): (&Scene, &dyn ReuseHooks),
    u: &FrameUniforms,
    need: &mut Bits,
    gq: &GBufferEntry,
    own: &Reservoir,
    s: &Source,
    index: u32,
) {
    let (gi, ri) = (&s.g, &s.r);
    // On a bitwise identical surface each side sees what the other holds, where nothing
    // that moved is in the way.
    let unchanged_sees = |y| s.unchanged && hooks.visibility_unchanged(scene, u, gq, y);
    if ri.light != NO_LIGHT
        && ri.w > 0.0
        && !holds(own, ri.sample())
        && !unchanged_sees(ri.sample())
        && source_target(scene, gq, false, ri.sample()) > 0.0
    {
        need.set(2 * index);
    }
    if own.light != NO_LIGHT
        && own.w > 0.0
        && !holds(ri, own.sample())
        && !unchanged_sees(own.sample())
        && source_target(scene, gi, s.previous, own.sample()) > 0.0
    {
        need.set(2 * index + 1);
    }
}

/// Traces the rays `need` names (`pairwise_needs_rays`) and returns those that hit.
pub(super) fn trace_pairs(
    (scene, u, hooks): (&Scene, &FrameUniforms, &dyn ReuseHooks),
    listed: &[Source],
    need: Bits,
    own: &Reservoir,
) -> Bits {
    let mut blocked = Bits::default();
    let mut left = need;
    // From the pixel to a point light the ray is the same whichever neighbour holds the
    // light: traced once a light (a bit for each of lights 0-31 asked and hit).
    let (mut asked, mut hit) = (0u32, 0u32);
    while let Some(b) = left.first() {
        left.clear(b);
        let s = &listed[(b >> 1) as usize];
        let (g, pixels, previous, y) = if b & 1 == 1 {
            (s.g, (s.pixel, s.prev_pixel), s.previous, own.sample())
        } else {
            (
                listed[0].g,
                (listed[0].pixel, NO_PIXEL),
                false,
                s.r.sample(),
            )
        };
        let l = source_light(scene, previous, y.light).expect("a needed ray has its light");
        let shared = b & 1 == 0 && l.area == 0.0 && y.light < 32;
        let bit = if shared { 1u32 << y.light } else { 0 };
        let occluded = if asked & bit != 0 {
            hit & bit != 0
        } else {
            source_occluded((scene, u, hooks), pixels, &g, (l, previous), y)
        };
        asked |= bit;
        if occluded {
            hit |= bit;
            blocked.set(b);
        }
    }
    blocked
}

/// Up to 128 bits: which of a combination's shadow rays are needed, and which hit.
#[derive(Clone, Copy, Default, PartialEq, Debug)]
pub struct Bits([u32; 4]);

impl Bits {
    pub fn set(&mut self, i: u32) {
        self.0[(i >> 5) as usize] |= 1 << (i & 31);
    }
    pub fn clear(&mut self, i: u32) {
        self.0[(i >> 5) as usize] &= !(1 << (i & 31));
    }
    pub fn get(&self, i: u32) -> bool {
        self.0[(i >> 5) as usize] & (1 << (i & 31)) != 0
    }
    /// The lowest set bit.
    pub fn first(&self) -> Option<u32> {
        (0..4)
            .find(|&w| self.0[w] != 0)
            .map(|w| 32 * w as u32 + self.0[w].trailing_zeros())
    }
}

/// a / (a + b), 0 when both are 0.
pub fn pair_share(a: f32, b: f32) -> f32 {
    if a + b > 0.0 {
        a / (a + b)
    } else {
        0.0
    }
}

/// Pairwise MIS (Bitterli 2022, dissertation sec. 9.1; Lin et al. 2022): with k reused
/// reservoirs i and the canonical c (the pixel's own), target t = p_hat_q * V_q and
/// a_i = M_i p'_i, b = (M_c / k) t: m_i(x) = a_i / (a_i + b) / k for reused samples and
/// m_c(x) = sum_i b / (a_i + b) / k for the canonical one; they sum to 1 for every x.
/// A reservoir with W > 0 sees its sample (see MisSum::add_unless_ray), so p'_i(y_i) needs no ray.
pub(super) struct Pairwise {
    c: Combine,
    k: f32,
    m_canonical: f32,
    /// The receiver's target of its own sample, computed once for every neighbour and the
    /// canonical sample (0 where it holds none).
    t_own: f32,
}

/// Whether source s's targets are the receiver's: in a still frame whose lights are
/// bitwise the previous frame's but for their pmf (`same_lights`), at a G-buffer entry bitwise the
/// receiver's, p_s(y) = p_q(y) for every y, and is not computed again.
fn mirrors_receiver(u: &FrameUniforms, gq: &GBufferEntry, gi: &GBufferEntry) -> bool {
    u.same_lights == 1 && same_entry(gq, gi)
}

impl Pairwise {
    pub(super) fn new(k: u32, key: u32, scene: &Scene, gq: &GBufferEntry, own: &Reservoir) -> Self {
        let t_own = if own.light != NO_LIGHT && own.w > 0.0 {
            target_fn(scene, gq, own.sample())
        } else {
            0.0
        };
        Pairwise {
            c: Combine::new(key, None),
            k: k as f32,
            m_canonical: 0.0,
            t_own,
        }
    }
    /// Adds neighbour `index` (source s); `blocked` holds its rays that hit (bits as
    /// `pairwise_needs_rays`).
    pub(super) fn neighbor(
        &mut self,
        (scene, u): (&Scene, &FrameUniforms),
        gq: &GBufferEntry,
        own: &Reservoir,
        s: &Source,
        index: u32,
        blocked: Bits,
    ) {
        let (gi, ri, previous) = (&s.g, &s.r, s.previous);
        self.c.m_sum += ri.m;
        let b_scale = own.m / self.k;
        let mirror = mirrors_receiver(u, gq, gi);
        if ri.light != NO_LIGHT && ri.w > 0.0 {
            let t_q = source_target(scene, gq, false, ri.sample());
            let t = if blocked.get(2 * index) { 0.0 } else { t_q };
            let p_i = if mirror {
                t_q
            } else {
                source_target(scene, gi, previous, ri.sample())
            };
            let a = ri.m * p_i;
            let w = pair_share(a, b_scale * t) / self.k * t * ri.w;
            self.c.stream(ri.sample(), w, t, index, s.draw);
        }
        if own.light != NO_LIGHT && own.w > 0.0 {
            let p_i = if mirror {
                self.t_own
            } else {
                source_target(scene, gi, previous, own.sample())
            };
            let seen = if blocked.get(2 * index + 1) { 0.0 } else { p_i };
            let a = ri.m * seen;
            let b = b_scale * self.t_own;
            self.m_canonical += pair_share(b, a) / self.k;
        }
    }
    pub(super) fn finish(mut self, own: &Reservoir, draw: u32) -> Reservoir {
        let m_c = if self.k > 0.0 { self.m_canonical } else { 1.0 };
        self.c.m_sum += own.m;
        if own.light != NO_LIGHT && own.w > 0.0 {
            let t = self.t_own;
            self.c.stream(own.sample(), m_c * t * own.w, t, 0, draw);
        }
        let w = if self.c.y.light != NO_LIGHT {
            self.c.w_sum / self.c.p_sel
        } else {
            0.0
        };
        // Selected with the shadowed target: W > 0 only where the pixel sees the sample.
        Reservoir {
            light: self.c.y.light,
            uv: self.c.y.uv,
            w,
            m: self.c.m_sum,
            visible: 1,
        }
    }
}

//! Pairwise MIS, the part of `reuse.rs` (twin of `shaders/shared/reuse.wgsl`) that its
//! 400 lines could not hold.

use super::*;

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
/// A reservoir with W > 0 sees its sample (see Mis::add), so p'_i(y_i) needs no ray.
pub(super) struct Pairwise {
    c: Combine,
    k: f32,
    m_canonical: f32,
}

impl Pairwise {
    pub(super) fn new(k: u32, key: u32) -> Self {
        Pairwise {
            c: Combine::new(key),
            k: k as f32,
            m_canonical: 0.0,
        }
    }
    #[allow(clippy::too_many_arguments)]
    pub(super) fn neighbor(
        &mut self,
        scene: &Scene,
        u: &FrameUniforms,
        gq: &GBufferEntry,
        own: &Reservoir,
        gi: &GBufferEntry,
        previous: bool,
        ri: &Reservoir,
        index: u32,
        draw: u32,
        same_surface: bool,
    ) {
        self.c.m_sum += ri.m;
        let b_scale = own.m / self.k;
        // On a bitwise identical surface each side sees what the other holds, where
        // nothing that moved is in the way.
        let twin_sees = |l| same_surface && visibility_unchanged(scene, u, v3(gq.position), l);
        if ri.light != NO_LIGHT && ri.w > 0.0 {
            let trace = !holds(own, ri.light) && !twin_sees(ri.light);
            let t = visible_target_if(scene, u, gq, false, ri.light, trace);
            let a = ri.m * source_target(scene, u, gi, previous, ri.light);
            let w = pair_share(a, b_scale * t) / self.k * t * ri.w;
            self.c.stream(ri.light, w, t, index, draw);
        }
        if own.light != NO_LIGHT && own.w > 0.0 {
            let trace = !holds(ri, own.light) && !twin_sees(own.light);
            let a = ri.m * visible_target_if(scene, u, gi, previous, own.light, trace);
            let b = b_scale * target_fn(scene, gq, own.light);
            self.m_canonical += pair_share(b, a) / self.k;
        }
    }
    pub(super) fn finish(
        mut self,
        scene: &Scene,
        gq: &GBufferEntry,
        own: &Reservoir,
        draw: u32,
    ) -> Reservoir {
        let m_c = if self.k > 0.0 { self.m_canonical } else { 1.0 };
        self.c.m_sum += own.m;
        if own.light != NO_LIGHT && own.w > 0.0 {
            let t = target_fn(scene, gq, own.light);
            self.c.stream(own.light, m_c * t * own.w, t, 0, draw);
        }
        let w = if self.c.light != NO_LIGHT {
            self.c.w_sum / self.c.p_sel
        } else {
            0.0
        };
        // Selected with the shadowed target: W > 0 only where the pixel sees the sample.
        Reservoir {
            light: self.c.light,
            w,
            m: self.c.m_sum,
            visible: 1,
        }
    }
}

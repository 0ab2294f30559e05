//! The renderer: buffers and pipelines from the tables, and one submission per run of
//! dispatches, with a timestamp pair around each.

use crate::pipelines::{Mode, Pipelines};
use crate::rays::RayCounts;
use crate::resources::{self, Buffers};
use crate::timing::{self, Queries, Timings};
use crate::{label, GpuContext};
use anyhow::{bail, Result};
use restir_frame::*;
use restir_scene::Scene;
use std::collections::HashMap;

pub struct GpuRenderer<'c> {
    pub(crate) ctx: &'c GpuContext,
    pub width: u32,
    pub height: u32,
    pub(crate) buffers: Buffers,
    pipelines: Pipelines,
    scene_group: wgpu::BindGroup,
    frame_groups: [wgpu::BindGroup; 2],
    pass_groups: HashMap<(Slot, Slot, u32), wgpu::BindGroup>,
    queries: Option<Queries>,
    rays: RayCounts,
    /// Rays pass `gbuffer` traces: one a pixel where the scene has geometry.
    primary_rays: u64,
    /// The dispatch of the passes over the pixels that see geometry (`crate::active`).
    pub(crate) active_args: wgpu::Buffer,
    /// Which G-buffer is current: flips at every frame, like `FrameState::begin_frame`.
    pub(crate) parity: usize,
    /// The frame and camera whose G-buffer `render_frame` left current, if it did: a still
    /// frame right after it holds that G-buffer instead of tracing it again.
    /// (A hash of the camera's bytes; a state written from the host clears it.)
    pub(crate) gbuffer_of: std::cell::Cell<Option<(u32, u64)>>,
    /// The frame whose surfaces the `point_visibility` words answer for
    /// (`FrameState::words_of`).
    pub(crate) words_of: std::cell::Cell<Option<u32>>,
}

/// A dispatch that only names a parity-independent binding set (groups 0 and 1).
pub(crate) const ANY: Dispatch = Dispatch {
    pass: Pass::Gbuffer,
    iteration: 0,
    input: Slot::A,
    output: Slot::B,
};

impl<'c> GpuRenderer<'c> {
    pub fn new(ctx: &'c GpuContext, scene: &Scene, width: u32, height: u32) -> Result<Self> {
        let sizes = scene.sizes(width, height);
        crate::limits::check_limits(ctx, scene, (width, height), &sizes)?;
        let device = &ctx.device;
        let (buffers, layouts, pipeline_layout) = ctx.checked("allocating the buffers", || {
            let buffers = Buffers::new(ctx, scene, &sizes);
            let layouts = [0, 1, 2].map(|g| resources::layout(device, g));
            let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("restir"),
                bind_group_layouts: &[Some(&layouts[0]), Some(&layouts[1]), Some(&layouts[2])],
                immediate_size: 0,
            });
            (buffers, layouts, pipeline_layout)
        })?;
        let buffers = buffers?;
        let pipelines = Pipelines::new(ctx, pipeline_layout)?;
        let (scene_group, frame_groups, pass_groups) =
            ctx.checked("binding the buffers", || {
                let group = |g: u32, parity: usize, d: &Dispatch| {
                    resources::bind_group(device, &layouts[g as usize], &buffers, g, parity, d)
                };
                let mut pass_groups = HashMap::new();
                for iteration in 0..MAX_SPATIAL_ITERATIONS {
                    for (input, output) in [(Slot::A, Slot::B), (Slot::B, Slot::A)] {
                        let d = Dispatch {
                            iteration,
                            input,
                            output,
                            ..ANY
                        };
                        pass_groups.insert((input, output, iteration), group(2, 0, &d));
                    }
                }
                (
                    group(0, 0, &ANY),
                    [0, 1].map(|p| group(1, p, &ANY)),
                    pass_groups,
                )
            })?;
        Ok(GpuRenderer {
            ctx,
            width,
            height,
            buffers,
            pipelines,
            scene_group,
            frame_groups,
            pass_groups,
            queries: ctx.timestamps.then(|| Queries::new(device)),
            rays: RayCounts::new(device),
            active_args: crate::active::args_buffer(device),
            primary_rays: match scene.primitives.is_empty() {
                true => 0,
                false => width as u64 * height as u64,
            },
            parity: 0,
            gbuffer_of: std::cell::Cell::new(None),
            words_of: std::cell::Cell::new(None),
        })
    }

    /// Uploads the lights and light-id translation of `scene`, one frame of an animation
    /// (`Scene::at`); a still scene's are uploaded once, at creation.
    pub fn set_frame(&mut self, scene: &Scene) {
        if scene.animation.is_some() {
            self.buffers.upload_frame(self.ctx, scene);
        }
    }

    /// The G-buffer just written becomes the previous one.
    pub fn begin_frame(&mut self) {
        self.parity = 1 - self.parity;
    }

    /// Runs `dispatches` with uniforms `u` in one submission and waits for them.
    /// A frame rendered after it traces its G-buffer and starts its point-light words
    /// afresh (the twin's `run_dispatch` leaves `FrameState::words_of` to its caller).
    pub fn run(&mut self, u: &FrameUniforms, dispatches: &[Dispatch]) -> Result<Timings> {
        self.gbuffer_of.set(None);
        self.words_of.set(None);
        self.run_holding(u, dispatches, (false, false))
    }

    /// `run`; with `held`, pass `gbuffer` traces nothing and its G-buffer is the previous
    /// one, copied (`render_frame` in a still frame); with `copy_words` the point-light
    /// words become the previous frame's first (`FrameState::keep_previous_words`).
    fn run_holding(
        &mut self,
        u: &FrameUniforms,
        dispatches: &[Dispatch],
        (held, copy_words): (bool, bool),
    ) -> Result<Timings> {
        if dispatches.len() as u32 > MAX_DISPATCHES {
            bail!(
                "{} dispatches in one frame; at most {MAX_DISPATCHES}",
                dispatches.len()
            );
        }
        if u.defect != 0 {
            bail!("deliberately broken estimators (defects) exist in the CPU twin only: use --backend cpu");
        }
        self.ctx
            .check_candidates(
                "the frame's candidates (--candidates, or --motion-candidates under motion)",
                u.candidates,
            )
            .map_err(anyhow::Error::msg)?;
        let mode = Mode::of(u);
        for d in dispatches {
            self.pipelines.get(self.ctx, d.pass, mode)?;
        }
        let names: Vec<&str> = dispatches.iter().map(|d| d.pass.name()).collect();
        let what = format!("running passes {}", names.join(", "));
        let ctx = self.ctx;
        ctx.checked(&what, || {
            self.encode_and_submit(u, dispatches, mode, (held, copy_words))
        })??;
        let words: Vec<u32> = self.map_read(&self.rays.readback, crate::rays::BYTES)?;
        let primary = if held { 0 } else { self.primary_rays };
        let rays = crate::rays::per_pass(&words, dispatches, primary);
        let Some(q) = &self.queries else {
            return Ok(Timings {
                rays,
                ..Timings::default()
            });
        };
        let ticks: Vec<u64> = self.map_read(&q.readback, dispatches.len() as u64 * 16)?;
        let period = self.ctx.queue.get_timestamp_period() as f64;
        Ok(Timings {
            rays,
            ..timing::timings(&ticks, period, dispatches)
        })
    }

    fn encode_and_submit(
        &mut self,
        u: &FrameUniforms,
        dispatches: &[Dispatch],
        mode: Mode,
        (held, copy_words): (bool, bool),
    ) -> Result<()> {
        let device = &self.ctx.device;
        self.ctx
            .queue
            .write_buffer(&self.buffers.own["frame_block"], 0, bytemuck::bytes_of(u));
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("restir.frame"),
        });
        self.before_passes(&mut enc, dispatches, (held, copy_words));
        for (k, d) in dispatches.iter().enumerate() {
            if d.iteration >= MAX_SPATIAL_ITERATIONS {
                bail!(
                    "spatial iteration {} beyond the supported {MAX_SPATIAL_ITERATIONS}",
                    d.iteration
                );
            }
            // Passes that touch one slot bind the other one on the unused side, so that no
            // buffer is bound twice as writable storage.
            let (input, output) =
                match (d.pass.uses("reservoirs_in"), d.pass.uses("reservoirs_out")) {
                    (true, true) => (d.input, d.output),
                    (true, false) => (d.input, d.input.other()),
                    _ => (d.output.other(), d.output),
                };
            if input == output {
                bail!(
                    "pass {} reads and writes reservoir slot {input:?}",
                    d.pass.name()
                );
            }
            let label = label(d.pass);
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(&label),
                timestamp_writes: self.queries.as_ref().map(|q| q.writes(k)),
            });
            pass.set_pipeline(self.pipelines.get(self.ctx, d.pass, mode)?);
            pass.set_bind_group(0, &self.scene_group, &[]);
            pass.set_bind_group(1, &self.frame_groups[self.parity], &[]);
            pass.set_bind_group(2, &self.pass_groups[&(input, output, d.iteration)], &[]);
            let info = d.pass.info();
            match info.grid {
                // Its timestamps still open the frame, so that the copy below is timed.
                _ if held && d.pass == Pass::Gbuffer => {}
                Grid::Pixels => pass.dispatch_workgroups(
                    self.width.div_ceil(info.workgroup[0]),
                    self.height.div_ceil(info.workgroup[1]),
                    1,
                ),
                Grid::ActivePixels => pass.dispatch_workgroups_indirect(&self.active_args, 0),
                Grid::LightTiles => pass.dispatch_workgroups(
                    light_tile_entries(u).div_ceil(info.workgroup[0]).max(1),
                    1,
                    1,
                ),
            }
            drop(pass);
            if d.pass == Pass::Gbuffer {
                self.after_gbuffer(&mut enc, held);
            }
        }
        self.rays.copy(&mut enc, &self.buffers.own["ray_counts"]);
        if let Some(q) = &self.queries {
            q.resolve(&mut enc, dispatches.len() as u32 * 2);
        }
        self.ctx.queue.submit([enc.finish()]);
        Ok(())
    }

    /// Before the passes: the ray counters cleared, the point-light words copied into the
    /// previous frame's (`copy_words`), the list of pixels that see geometry reset where
    /// `gbuffer` writes it (a held G-buffer keeps its list too).
    fn before_passes(
        &self,
        enc: &mut wgpu::CommandEncoder,
        dispatches: &[Dispatch],
        (held, copy_words): (bool, bool),
    ) {
        enc.clear_buffer(&self.buffers.own["ray_counts"], 0, None);
        if copy_words {
            let (words, previous) = (
                &self.buffers.own["point_visibility"],
                &self.buffers.own["point_visibility_previous"],
            );
            enc.copy_buffer_to_buffer(words, 0, previous, 0, words.size());
        }
        if !held && dispatches.iter().any(|d| d.pass == Pass::Gbuffer) {
            let active = &self.buffers.own["active_pixels"];
            crate::active::reset(&self.ctx.queue, enc, active);
        }
    }

    /// After pass `gbuffer`: its G-buffer (or, `held`, the previous one) into the current
    /// buffer's texture, and the list of pixels that see geometry into the dispatch's
    /// arguments.
    fn after_gbuffer(&self, enc: &mut wgpu::CommandEncoder, held: bool) {
        if held {
            self.buffers.hold_gbuffer(enc, self.parity);
        }
        self.buffers.copy_gbuffer(enc, self.parity);
        let active = &self.buffers.own["active_pixels"];
        crate::active::copy_args(enc, active, &self.active_args);
    }

    /// One whole frame of the schedule.
    pub fn render_frame(
        &mut self,
        scene: &Scene,
        settings: &Settings,
        frame: u32,
    ) -> Result<Timings> {
        let scene = &*scene.at(frame);
        self.set_frame(scene);
        let mut u = scene.frame_uniforms(settings, self.width, self.height, frame);
        let words_of = self.words_of.take();
        restir_frame::set_words(&mut u, frame, words_of);
        self.begin_frame();
        // Where nothing moved since the frame whose G-buffer is current, this frame's is
        // that one bit for bit (a pixel's primary ray goes through its centre): copied,
        // not traced. The CPU twin traces it again, the same bits.
        let camera = {
            use std::hash::{Hash, Hasher};
            let mut h = std::collections::hash_map::DefaultHasher::new();
            bytemuck::bytes_of(&u.camera).hash(&mut h);
            h.finish()
        };
        let held = u.still == 1
            && frame
                .checked_sub(1)
                .is_some_and(|f| self.gbuffer_of.get() == Some((f, camera)));
        self.gbuffer_of.set(None);
        let copy_words = u.previous_words == 1;
        let t = self.run_holding(&u, &settings.schedule(), (held, copy_words))?;
        self.gbuffer_of.set(Some((frame, camera)));
        self.words_of.set((u.point_targets != 0).then_some(frame));
        Ok(t)
    }
}

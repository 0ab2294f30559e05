//! Shader assembly and the pipeline cache. A pass's WGSL module is: the constants, structs
//! and bindings generated from Rust (`restir-frame`), the override constants of [`Mode`],
//! the shared files the pass table lists, then `shaders/<pass name>.wgsl`.

use anyhow::Result;
use restir_frame::*;
use std::collections::HashMap;

// `pass_file` and `shared_file`: the WGSL files of the pass table, compiled in by
// build.rs (a pass without its file does not build). A test checks that every file under
// shaders/ is reachable this way.
include!(concat!(env!("OUT_DIR"), "/shader_files.rs"));

/// The WGSL source of a pass's own file.
pub fn pass_source(pass: Pass) -> &'static str {
    pass_file(pass.name()).expect("every pass has shaders/<name>.wgsl")
}

/// The names of [`Mode`]'s overrides that a pass's module reads (anywhere but their
/// declarations: the generated texel readers read `TRIANGLE_LIGHTS`): its pipelines are
/// specialised on these only, so that a mode field that changes between frames (`still`)
/// builds no second pipeline of a pass that ignores it (on lavapipe each build is a JIT
/// compilation).
pub fn used_overrides(pass: Pass) -> Vec<&'static str> {
    let text = shader_source(pass).replacen(&Mode::wgsl_overrides(), "", 1);
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let words: std::collections::HashSet<&str> = text.split(|c: char| !ident(c)).collect();
    let mode = Mode::of(&Settings::default().mode_uniforms());
    mode.overrides()
        .iter()
        .map(|(n, _, _)| *n)
        .filter(|n| words.contains(n))
        .collect()
}

/// The whole WGSL module of a pass.
pub fn shader_source(pass: Pass) -> String {
    let mut s = String::new();
    s.push_str(&wgsl_consts());
    s.push_str(&rng::wgsl_rng_consts());
    // Which of `ray_counts`' groups the pass's rays are counted in.
    // and how many threads its workgroups have.
    s.push_str(&format!("const PASS_INDEX: u32 = {}u;\n", pass as u32));
    let [x, y, z] = pass.info().workgroup;
    s.push_str(&format!("const WORKGROUP_THREADS: u32 = {}u;\n", x * y * z));
    s.push('\n');
    s.push_str(&wgsl_structs());
    s.push('\n');
    s.push_str(&resources::wgsl_bindings());
    s.push('\n');
    s.push_str(&Mode::wgsl_overrides());
    for stem in pass.info().shared {
        s.push('\n');
        s.push_str(shared_file(stem).expect("the pass table names existing shared files"));
    }
    s.push('\n');
    s.push_str(pass_source(pass));
    s
}

/// The mode fields of [`FrameUniforms`] that pipelines are specialised on: WGSL
/// `override` constants of the same names in upper case, so that a SIMD back end such as
/// lavapipe compiles only the branches a mode uses (an untaken branch that holds a
/// shadow ray still costs it time).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Mode {
    pub unbiased: bool,
    pub mis: u32,
    pub reuse_visibility: bool,
    pub shade_ray: bool,
    pub light_sampler: u32,
    pub triangle_lights: bool,
    pub point_targets: u32,
    pub still: bool,
    pub few_lights: u32,
    pub alpha_mask: bool,
    pub glossy: bool,
    pub emissive_textures: bool,
    pub vertex_normals: bool,
    pub vertex_colors: bool,
    pub base_textures: bool,
}

impl Mode {
    pub fn of(u: &FrameUniforms) -> Mode {
        Mode {
            unbiased: u.unbiased != 0,
            mis: u.mis,
            reuse_visibility: u.reuse_visibility != 0,
            shade_ray: u.shade_ray != 0,
            light_sampler: u.light_sampler,
            triangle_lights: u.triangle_lights != 0,
            point_targets: u.point_targets,
            still: u.still != 0,
            few_lights: u.few_lights,
            alpha_mask: u.alpha_mask != 0,
            glossy: u.glossy != 0,
            emissive_textures: u.emissive_textures != 0,
            vertex_normals: u.vertex_normals != 0,
            vertex_colors: u.vertex_colors != 0,
            base_textures: u.base_textures != 0,
        }
    }
    /// (WGSL name, WGSL type, value) of every override.
    pub fn overrides(&self) -> [(&'static str, &'static str, f64); 15] {
        let b = |v: bool| if v { 1.0 } else { 0.0 };
        [
            ("UNBIASED", "bool", b(self.unbiased)),
            ("MIS", "u32", self.mis as f64),
            ("REUSE_VISIBILITY", "bool", b(self.reuse_visibility)),
            ("SHADE_RAY", "bool", b(self.shade_ray)),
            ("LIGHT_SAMPLER", "u32", self.light_sampler as f64),
            ("TRIANGLE_LIGHTS", "bool", b(self.triangle_lights)),
            ("POINT_TARGETS", "u32", self.point_targets as f64),
            ("STILL", "bool", b(self.still)),
            ("FEW_LIGHTS", "u32", self.few_lights as f64),
            ("ALPHA_MASK", "bool", b(self.alpha_mask)),
            ("GLOSSY", "bool", b(self.glossy)),
            ("EMISSIVE_TEXTURES", "bool", b(self.emissive_textures)),
            ("VERTEX_NORMALS", "bool", b(self.vertex_normals)),
            ("VERTEX_COLORS", "bool", b(self.vertex_colors)),
            ("BASE_TEXTURES", "bool", b(self.base_textures)),
        ]
    }
    /// The override declarations; their defaults are the default settings' mode.
    pub fn wgsl_overrides() -> String {
        let default = Mode::of(&Settings::default().mode_uniforms());
        let mut s = String::new();
        for (name, ty, v) in default.overrides() {
            let lit = match ty {
                "bool" => (v != 0.0).to_string(),
                _ => format!("{}u", v as u32),
            };
            s.push_str(&format!("override {name}: {ty} = {lit};\n"));
        }
        s
    }
}

/// The values a pipeline is built with: the overrides its pass reads (name, value bits).
type Constants = Vec<(&'static str, u64)>;

/// Shader modules, built once, and pipelines per (pass, the mode's values of the overrides
/// the pass reads), built on first use.
pub struct Pipelines {
    layout: wgpu::PipelineLayout,
    modules: HashMap<Pass, (wgpu::ShaderModule, Vec<&'static str>)>,
    cache: HashMap<(Pass, Constants), wgpu::ComputePipeline>,
}

impl Pipelines {
    pub fn new(ctx: &crate::GpuContext, layout: wgpu::PipelineLayout) -> Result<Self> {
        let mut modules = HashMap::new();
        for p in Pass::ALL {
            let module = ctx.checked(
                &format!("compiling the shader of pass {}", p.name()),
                || {
                    ctx.device
                        .create_shader_module(wgpu::ShaderModuleDescriptor {
                            label: Some(&crate::label(p)),
                            source: wgpu::ShaderSource::Wgsl(shader_source(p).into()),
                        })
                },
            )?;
            modules.insert(p, (module, used_overrides(p)));
        }
        Ok(Pipelines {
            layout,
            modules,
            cache: HashMap::new(),
        })
    }

    pub fn get(
        &mut self,
        ctx: &crate::GpuContext,
        pass: Pass,
        mode: Mode,
    ) -> Result<&wgpu::ComputePipeline> {
        let (module, used) = &self.modules[&pass];
        let key: Constants = mode
            .overrides()
            .iter()
            .filter(|(n, _, _)| used.contains(n))
            .map(|(n, _, v)| (*n, v.to_bits()))
            .collect();
        if !self.cache.contains_key(&(pass, key.clone())) {
            // The others keep their declared defaults: the pass never reads them.
            let constants: Vec<(&str, f64)> =
                key.iter().map(|(n, v)| (*n, f64::from_bits(*v))).collect();
            let what = format!("building the pipeline of pass {} ({mode:?})", pass.name());
            let pipeline = ctx.checked(&what, || {
                ctx.device
                    .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                        label: Some(&crate::label(pass)),
                        layout: Some(&self.layout),
                        module,
                        entry_point: Some("main"),
                        // The only workgroup variables (temporal reuse's ray queue) are
                        // written before they are read; zeroing them would open every
                        // temporal pipeline, queued or not, with stores and a barrier.
                        compilation_options: wgpu::PipelineCompilationOptions {
                            constants: &constants,
                            zero_initialize_workgroup_memory: false,
                        },
                        cache: None,
                    })
            })?;
            self.cache.insert((pass, key.clone()), pipeline);
        }
        Ok(&self.cache[&(pass, key)])
    }
}

#[cfg(test)]
mod tests;

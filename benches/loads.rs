//! `cargo bench --bench loads`: what one read costs the adapter, by kind of binding. Each
//! of 480,000 threads makes 64 dependent reads of a `vec4<u32>` at hashed indices, from a
//! storage buffer, from an `rgba32uint` texture (`textureLoad`) and from a uniform buffer,
//! over a table of 64 KiB (held in cache) and of 4 MiB (storage and texture only: a
//! uniform binding holds 64 KiB); a row that reads nothing gives the cost of the rest.
//! On lavapipe a storage read is a loop over the lanes with a branch per lane and word
//! (docs/design.md section 5): why the scene's most-read tables are textures. Median of
//! 5 dispatches after one; writes target/bench/loads.csv.

use restir_gpu::GpuContext;
use std::path::Path;
use std::time::Instant;
use wgpu::util::DeviceExt;

/// Texels in a row of the texture.
const ROW: u32 = 4096;
const THREADS: (u32, u32) = (800, 600);
const READS: u32 = 64;

fn shader(read: &str, elements: u32) -> String {
    format!(
        r#"
@group(0) @binding(0) var<storage, read> sdata: array<vec4<u32>>;
@group(0) @binding(1) var tdata: texture_2d<u32>;
@group(0) @binding(2) var<uniform> udata: array<vec4<u32>, 4096>;
@group(0) @binding(3) var<storage, read_write> result: array<u32>;
fn hash(v: u32) -> u32 {{
    let s = v * 747796405u + 2891336453u;
    let w = ((s >> ((s >> 28u) + 4u)) ^ s) * 277803737u;
    return (w >> 22u) ^ w;
}}
fn fetch(i: u32) -> vec4<u32> {{ {read} }}
@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {{
    var k = hash(id.x + {w}u * id.y);
    var acc = 0u;
    for (var j = 0u; j < {READS}u; j++) {{
        let v = fetch(k % {elements}u);
        acc ^= v.x + v.y + v.z + v.w;
        k = hash(k ^ acc);
    }}
    result[id.x + {w}u * id.y] = acc;
}}"#,
        w = THREADS.0
    )
}

fn main() {
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e:#}"));
    let (device, queue) = (&ctx.device, &ctx.queue);
    let big: u32 = 4 * 1024 * 1024 / 16;
    let small = 4096u32;
    let data: Vec<u32> = (0..big * 4)
        .map(|i| i.wrapping_mul(2_654_435_761))
        .collect();
    let bytes: &[u8] = bytemuck::cast_slice(&data);
    let buffer = |contents: &[u8], usage| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("loads"),
            contents,
            usage,
        })
    };
    let storage = buffer(bytes, wgpu::BufferUsages::STORAGE);
    let uniform = buffer(&bytes[..small as usize * 16], wgpu::BufferUsages::UNIFORM);
    let out = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("loads.out"),
        size: (THREADS.0 * THREADS.1 * 4) as u64,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    let texture = device.create_texture_with_data(
        queue,
        &wgpu::TextureDescriptor {
            label: Some("loads"),
            size: wgpu::Extent3d {
                width: ROW,
                height: big / ROW,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba32Uint,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        bytes,
    );
    let view = texture.create_view(&Default::default());
    let texel = format!("return textureLoad(tdata, vec2<u32>(i % {ROW}u, i / {ROW}u), 0);");
    let rows = [
        ("storage", "64 KiB", shader("return sdata[i];", small)),
        ("texture", "64 KiB", shader(&texel, small)),
        ("uniform", "64 KiB", shader("return udata[i];", small)),
        ("storage", "4 MiB", shader("return sdata[i];", big)),
        ("texture", "4 MiB", shader(&texel, big)),
        (
            "none",
            "-",
            shader("return vec4<u32>(i, i + 1u, i * 3u, i ^ 5u);", big),
        ),
    ];
    println!(
        "{} reads of vec4<u32> on {}",
        THREADS.0 * THREADS.1 * READS,
        ctx.adapter_description()
    );
    let mut csv = String::from("binding,table,median_ms\n");
    for (kind, table, src) in &rows {
        let pipeline = ctx
            .checked("the loads shader", || {
                let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some("loads"),
                    source: wgpu::ShaderSource::Wgsl(src.into()),
                });
                device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some("loads"),
                    layout: None,
                    module: &module,
                    entry_point: Some("main"),
                    compilation_options: Default::default(),
                    cache: None,
                })
            })
            .unwrap_or_else(|e| panic!("{e:#}"));
        // The automatic layout holds only the bindings the shader uses.
        let mut entries = vec![wgpu::BindGroupEntry {
            binding: 3,
            resource: out.as_entire_binding(),
        }];
        match *kind {
            "storage" => entries.push(wgpu::BindGroupEntry {
                binding: 0,
                resource: storage.as_entire_binding(),
            }),
            "texture" => entries.push(wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(&view),
            }),
            "uniform" => entries.push(wgpu::BindGroupEntry {
                binding: 2,
                resource: uniform.as_entire_binding(),
            }),
            _ => {}
        }
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("loads"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        let mut ms: Vec<f64> = (0..6)
            .map(|_| {
                let mut enc = device.create_command_encoder(&Default::default());
                {
                    let mut pass = enc.begin_compute_pass(&Default::default());
                    pass.set_pipeline(&pipeline);
                    pass.set_bind_group(0, &group, &[]);
                    pass.dispatch_workgroups(THREADS.0 / 8, THREADS.1 / 8, 1);
                }
                let t = Instant::now();
                queue.submit([enc.finish()]);
                device
                    .poll(wgpu::PollType::wait_indefinitely())
                    .expect("the dispatch finishes");
                t.elapsed().as_secs_f64() * 1e3
            })
            .skip(1)
            .collect();
        ctx.take_uncaptured("the loads dispatch")
            .unwrap_or_else(|e| panic!("{e:#}"));
        let median = restir_eval::median(&mut ms);
        println!("{kind:8} {table:7} {median:8.1} ms");
        csv.push_str(&format!("{kind},{table},{median:.3}\n"));
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("loads.csv"), csv).unwrap();
    println!("-> target/bench/loads.csv");
}

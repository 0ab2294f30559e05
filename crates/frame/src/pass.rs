//! The passes and the one pass table (the frame schedule is `schedule`). The pass name is the key
//! everywhere: the WGSL file `shaders/<name>.wgsl`, the CPU twin `restir_cpu::<name>` (in
//! `crates/cpu/src/<name>.rs`), the GPU label `restir.<name>` and the bench row. Pipelines,
//! bindings, both backends' pass lookup and the pass graph of docs/design.md are derived
//! from this table and the resource table (docs/design.md section 10: adding a pass).

/// The passes, in schedule order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Pass {
    Gbuffer,
    PresampleLights,
    InitialRis,
    Visibility,
    TemporalReuse,
    SpatialReuse,
    Shade,
}

/// What a pass's threads run over.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grid {
    /// One thread per pixel.
    Pixels,
    /// One thread per pixel that sees geometry, from the list `gbuffer` writes (`active_pixels`),
    /// in an indirect dispatch of its length.
    ActivePixels,
    /// One thread per light-tile entry.
    LightTiles,
}

/// One row of the pass table.
pub struct PassInfo {
    pub pass: Pass,
    pub name: &'static str,
    /// Workgroup size of the WGSL entry point `main` (a naga test checks it).
    pub workgroup: [u32; 3],
    pub grid: Grid,
    /// Shared WGSL files (`shaders/shared/<stem>.wgsl`) the pass is assembled with, in order.
    pub shared: &'static [&'static str],
    /// Resource-table rows (WGSL names) the pass reads, and those it writes; a naga test
    /// checks both lists against what the entry point really touches.
    pub reads: &'static [&'static str],
    pub writes: &'static [&'static str],
}

/// `gbuffer`'s strips of 64 x 1 pixels (`swizzled` in gbuffer.wgsl).
const STRIP: [u32; 3] = [64, 1, 1];
const ACTIVE: [u32; 3] = [crate::consts::ACTIVE_WORKGROUP, 1, 1];

pub const PASS_TABLE: [PassInfo; 7] = [
    PassInfo {
        pass: Pass::Gbuffer,
        name: "gbuffer",
        workgroup: STRIP,
        grid: Grid::Pixels,
        shared: &["geometry", "traversal", "textures"],
        reads: &[
            "nodes",
            "primitives",
            "frame_block",
            "pass_params",
            "materials",
            "prim_objects",
            "textures",
            "texel_quads",
            "prim_uvs",
            "prim_normals",
            "prim_colors",
            "active_pixels",
        ],
        writes: &["gbuffer_out", "image", "active_pixels"],
    },
    PassInfo {
        pass: Pass::PresampleLights,
        name: "presample_lights",
        workgroup: [64, 1, 1],
        grid: Grid::LightTiles,
        shared: &["rng", "lights", "light_tree"],
        reads: &[
            "frame_block",
            "pass_params",
            "lights",
            "light_table",
            "light_tree",
            "gbuffer_current",
        ],
        writes: &["light_tiles"],
    },
    PassInfo {
        pass: Pass::InitialRis,
        name: "initial_ris",
        workgroup: ACTIVE,
        grid: Grid::ActivePixels,
        shared: &["rng", "lights", "geometry", "textures"],
        reads: &[
            "frame_block",
            "pass_params",
            "lights",
            "light_table",
            "gbuffer_current",
            "light_tiles",
            "active_pixels",
            "emitter_textures",
            "texel_quads",
            "textures",
        ],
        writes: &["reservoirs_out"],
    },
    PassInfo {
        pass: Pass::Visibility,
        name: "visibility",
        workgroup: ACTIVE,
        grid: Grid::ActivePixels,
        shared: &["geometry", "traversal", "textures"],
        reads: &[
            "nodes",
            "primitives",
            "materials",
            "textures",
            "texel_quads",
            "prim_uvs",
            "frame_block",
            "pass_params",
            "lights",
            "gbuffer_current",
            "reservoirs_out",
            "ray_counts",
            "active_pixels",
            "point_visibility",
        ],
        writes: &["reservoirs_out", "ray_counts", "point_visibility"],
    },
    PassInfo {
        pass: Pass::TemporalReuse,
        name: "temporal_reuse",
        workgroup: ACTIVE,
        grid: Grid::ActivePixels,
        shared: &[
            "rng",
            "geometry",
            "traversal",
            "textures",
            "reuse",
            "reuse_pairwise",
        ],
        reads: &[
            "nodes",
            "primitives",
            "materials",
            "textures",
            "texel_quads",
            "prim_uvs",
            "frame_block",
            "pass_params",
            "lights",
            "lights_previous",
            "light_links",
            "objects",
            "moved",
            "gbuffer_current",
            "gbuffer_previous",
            "stored",
            "reservoirs_in",
            "ray_counts",
            "active_pixels",
            "emitter_textures",
            "point_visibility",
            "point_visibility_previous",
        ],
        writes: &["reservoirs_out", "ray_counts", "point_visibility"],
    },
    PassInfo {
        pass: Pass::SpatialReuse,
        name: "spatial_reuse",
        workgroup: ACTIVE,
        grid: Grid::ActivePixels,
        shared: &[
            "rng",
            "geometry",
            "traversal",
            "textures",
            "reuse",
            "reuse_pairwise",
        ],
        reads: &[
            "nodes",
            "primitives",
            "materials",
            "textures",
            "texel_quads",
            "prim_uvs",
            "frame_block",
            "pass_params",
            "lights",
            "gbuffer_current",
            "reservoirs_in",
            "ray_counts",
            "active_pixels",
            "emitter_textures",
            "point_visibility",
        ],
        writes: &["reservoirs_out", "ray_counts"],
    },
    PassInfo {
        pass: Pass::Shade,
        name: "shade",
        workgroup: ACTIVE,
        grid: Grid::ActivePixels,
        shared: &["geometry", "traversal", "textures"],
        reads: &[
            "nodes",
            "primitives",
            "materials",
            "textures",
            "texel_quads",
            "prim_uvs",
            "frame_block",
            "pass_params",
            "lights",
            "gbuffer_current",
            "reservoirs_in",
            "ray_counts",
            "active_pixels",
            "emitter_textures",
            "point_visibility",
        ],
        writes: &["image", "stored", "ray_counts"],
    },
];

impl Pass {
    pub const ALL: [Pass; 7] = [
        Pass::Gbuffer,
        Pass::PresampleLights,
        Pass::InitialRis,
        Pass::Visibility,
        Pass::TemporalReuse,
        Pass::SpatialReuse,
        Pass::Shade,
    ];
    pub fn info(self) -> &'static PassInfo {
        &PASS_TABLE[self as usize]
    }
    pub fn name(self) -> &'static str {
        self.info().name
    }
    /// Whether the pass touches resource `name` (reads or writes it).
    pub fn uses(self, name: &str) -> bool {
        let i = self.info();
        i.reads.contains(&name) || i.writes.contains(&name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_rows_are_in_enum_order_with_snake_case_names() {
        for (k, p) in Pass::ALL.iter().enumerate() {
            assert_eq!(PASS_TABLE[k].pass, *p, "row {k}");
            let debug = format!("{p:?}");
            let snake: String = debug
                .chars()
                .enumerate()
                .flat_map(|(i, c)| {
                    let sep = (i > 0 && c.is_uppercase()).then_some('_');
                    sep.into_iter().chain(c.to_lowercase())
                })
                .collect();
            assert_eq!(p.name(), snake, "the name of {debug}");
        }
    }

    #[test]
    fn every_used_resource_is_in_the_resource_table() {
        for i in &PASS_TABLE {
            for r in i.reads.iter().chain(i.writes) {
                assert!(
                    crate::resources::RESOURCES.iter().any(|row| row.name == *r),
                    "{}: `{r}` is not in the resource table",
                    i.name
                );
            }
        }
    }
}

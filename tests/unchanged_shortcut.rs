//! The temporal pass's unchanged-surface shortcut against tracing both frames.

mod common;
use common::*;
use restir_frame::*;

/// The unchanged-surface shortcut (a surface bitwise last frame's sees what its reservoir held) is
/// exact where `visibility_unchanged` lets it be taken: from every G-buffer surface, each
/// light is seen in this frame's geometry as it was in the previous frame's. It must be
/// taken often (else it saves nothing) and refused sometimes; and both of its conditions
/// matter: without the moved boxes, or ignoring where the light was, a change is missed.
#[test]
fn unchanged_shortcut_is_exact_where_it_is_taken() {
    use restir_cpu::temporal_reuse::visibility_unchanged;
    use restir_cpu::traversal::occluded_from;
    let v3 = glam::Vec3::from;
    for file in ["scenes/moving_objects.toml", "scenes/moving_lights.toml"] {
        let base = scene(file);
        let (mut taken, mut refused, mut missed_by_boxes, mut missed_by_light) = (0, 0, 0, 0);
        for f in 1..base.frames().unwrap() {
            let s = base.at(f);
            let u = s.frame_uniforms(&Settings::default(), 48, 36, f);
            let no_boxes = FrameUniforms {
                moved_count: 0,
                ..u
            };
            for i in 0..48 * 36 {
                let g = restir_cpu::gbuffer_pixel(&s, &u, i % 48, i / 48);
                if g.hit == 0 {
                    continue;
                }
                for light in 0..s.lights.len() as u32 {
                    let k = s.light_links[light as usize].to_previous;
                    if k == NO_LIGHT {
                        continue;
                    }
                    let (now, then) = (s.lights[light as usize], s.prev_lights[k as usize]);
                    let seen_now = occluded_from(&s, &g, v3(now.position), false);
                    let seen_then = occluded_from(&s, &g, v3(then.position), true);
                    let y = Sample { light, uv: 0 };
                    if visibility_unchanged(&s, &u, &g, y) {
                        taken += 1;
                        assert_eq!(
                            seen_now, seen_then,
                            "{file} frame {f} pixel {i} light {light}"
                        );
                    } else {
                        refused += 1;
                    }
                    let changed = seen_now != seen_then;
                    if changed && visibility_unchanged(&s, &no_boxes, &g, y) {
                        missed_by_boxes += 1;
                    }
                    if changed && now.position != then.position && u.moved_count == 0 {
                        missed_by_light += 1;
                    }
                }
            }
        }
        eprintln!("{file}: taken {taken}, refused {refused}, missed without boxes {missed_by_boxes}, by a moved light {missed_by_light}");
        assert!(
            taken > refused && refused > 0,
            "{file}: taken {taken}, refused {refused}"
        );
        let missed = if file.contains("objects") {
            missed_by_boxes
        } else {
            missed_by_light
        };
        assert!(missed > 0, "{file}: the condition is never needed");
    }
}

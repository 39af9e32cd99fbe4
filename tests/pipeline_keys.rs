//! Mesh pipeline keys: a material's map set is part of its pipeline (compiled into the
//! fragment shader), and every key still fits the draw sort key's pipeline field distinctly.

use piazza::render::draw_list::PIPELINE_BITS;
use piazza::render::pipelines::{MeshPass, PipelineKey};
use piazza::render::scene_input::{Cull, Material, Shader, TextureId};
use std::collections::HashSet;

/// `plain` with the maps whose bits (0 albedo .. 5 emissive) are set in `maps`.
fn with_maps(maps: u32) -> Material {
    let mut m = Material::plain(glam::Vec3::ONE, 0.5, 0.0);
    let slots = [
        &mut m.maps.albedo,
        &mut m.maps.normal,
        &mut m.maps.roughness,
        &mut m.maps.metallic,
        &mut m.maps.ao,
        &mut m.maps.emissive,
    ];
    for (bit, slot) in slots.into_iter().enumerate() {
        if maps & (1 << bit) != 0 {
            *slot = Some(TextureId(bit));
        }
    }
    m
}

#[test]
fn every_map_set_and_render_state_has_its_own_ordinal_within_the_sort_key() {
    // The pass has a field of its own in the sort key, so ordinals are unique within a pass.
    for pass in [MeshPass::GBuffer, MeshPass::Layered, MeshPass::Forward] {
        let mut seen = HashSet::new();
        for shader in [Shader::Pbr, Shader::Unlit] {
            for cull in [Cull::Back, Cull::Front, Cull::None] {
                for wireframe in [false, true] {
                    for maps in 0..64 {
                        let mut m = with_maps(maps);
                        (m.shader, m.cull, m.wireframe) = (shader, cull, wireframe);
                        let key = PipelineKey::of(pass, &m);
                        assert_eq!(key.maps, maps, "the key carries the material's map set");
                        let ordinal = key.ordinal();
                        assert!(ordinal < 1 << PIPELINE_BITS, "{key:?}: ordinal {ordinal} overflows the sort key");
                        assert!(seen.insert(ordinal), "{key:?}: ordinal {ordinal} shared with another key");
                    }
                }
            }
        }
        assert_eq!(seen.len(), 2 * 3 * 2 * 64, "{pass:?}");
    }
}

//! The Vulkan 1.2 route loads each Vulkan 1.3 command piazza calls from its extension
//! (`piazza::vk::promoted::PROMOTED_COMMANDS`); a 1.3 command called but missing from that table
//! would be ash's panicking stub on a 1.2 device. This reads the source for every command of
//! Vulkan 1.3 core (ash 0.38's `DeviceFnV1_3`) and fails on one called but not mapped.

use piazza::vk::promoted::PROMOTED_COMMANDS;
use std::path::Path;

/// The commands Vulkan 1.3 added to the device, as ash names its methods.
const VULKAN_1_3_COMMANDS: &[&str] = &[
    "create_private_data_slot",
    "destroy_private_data_slot",
    "set_private_data",
    "get_private_data",
    "cmd_set_event2",
    "cmd_reset_event2",
    "cmd_wait_events2",
    "cmd_pipeline_barrier2",
    "cmd_write_timestamp2",
    "queue_submit2",
    "cmd_copy_buffer2",
    "cmd_copy_image2",
    "cmd_copy_buffer_to_image2",
    "cmd_copy_image_to_buffer2",
    "cmd_blit_image2",
    "cmd_resolve_image2",
    "cmd_begin_rendering",
    "cmd_end_rendering",
    "cmd_set_cull_mode",
    "cmd_set_front_face",
    "cmd_set_primitive_topology",
    "cmd_set_viewport_with_count",
    "cmd_set_scissor_with_count",
    "cmd_bind_vertex_buffers2",
    "cmd_set_depth_test_enable",
    "cmd_set_depth_write_enable",
    "cmd_set_depth_compare_op",
    "cmd_set_depth_bounds_test_enable",
    "cmd_set_stencil_test_enable",
    "cmd_set_stencil_op",
    "cmd_set_rasterizer_discard_enable",
    "cmd_set_depth_bias_enable",
    "cmd_set_primitive_restart_enable",
    "get_device_buffer_memory_requirements",
    "get_device_image_memory_requirements",
    "get_device_image_sparse_memory_requirements",
];

/// `cmd_begin_rendering` -> `vkCmdBeginRendering`.
fn vulkan_name(method: &str) -> String {
    let mut name = String::from("vk");
    for part in method.split('_') {
        let mut chars = part.chars();
        if let Some(first) = chars.next() {
            name.extend(first.to_uppercase());
            name.push_str(chars.as_str());
        }
    }
    name
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn every_vulkan_1_3_command_called_is_loaded_from_its_extension_on_1_2() {
    let mut files = Vec::new();
    rust_files(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"), &mut files);
    assert!(files.len() > 50, "expected the crate's sources under src/");
    let mapped: Vec<String> = PROMOTED_COMMANDS.iter().map(|(core, _)| core.to_string_lossy().into_owned()).collect();
    let mut unmapped = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap();
        for method in VULKAN_1_3_COMMANDS {
            if text.contains(&format!(".{method}(")) && !mapped.contains(&vulkan_name(method)) {
                unmapped.push(format!("{}: {method} ({})", file.display(), vulkan_name(method)));
            }
        }
    }
    assert!(
        unmapped.is_empty(),
        "Vulkan 1.3 commands called but not in PROMOTED_COMMANDS (src/vk/promoted.rs):\n{}",
        unmapped.join("\n")
    );
}

#[test]
fn the_table_maps_only_real_vulkan_1_3_commands() {
    let names: Vec<String> = VULKAN_1_3_COMMANDS.iter().map(|m| vulkan_name(m)).collect();
    for (core, _) in PROMOTED_COMMANDS {
        assert!(names.contains(&core.to_string_lossy().into_owned()), "{core:?} is not a Vulkan 1.3 command");
    }
}

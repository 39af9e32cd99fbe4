//! The pixel probe: one texel of every G-buffer and output target copied into a small
//! host-visible buffer per frame slot, read a frame later when that slot's fence has signalled,
//! so probing never stalls the frame. The viewer's workbench panel shows what it read.

use crate::render::frame_refs::FrameRefs;
use crate::render::graph::{Access, Graph, Lifetime, Queue};
use crate::render::readback::srgb_to_linear;
use crate::vk::barrier::{BufferAccess, ImageAccess};
use crate::vk::{Buffer, BufferDesc, Device, VkResult};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// The targets read, each at its byte offset in the slot's buffer (offsets 4-byte aligned, as
/// buffer-image copies require).
const LAYOUT: [(&str, usize); 7] = [
    ("albedo_metallic", 0),
    ("normal_roughness", 8),
    ("emissive_ao", 16),
    ("depth", 24),
    ("ao", 28),
    ("hdr", 32),
    ("output", 40),
];
const BYTES: u64 = 48;

/// What the targets held at one pixel, decoded to floats.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ProbeSample {
    /// The pixel, from the top-left.
    pub pixel: (u32, u32),
    /// Linear albedo (decoded from the sRGB target) and metallic.
    pub albedo: [f32; 3],
    pub metallic: f32,
    /// World-space normal as stored (unit length where geometry was drawn) and roughness.
    pub normal: [f32; 3],
    pub roughness: f32,
    pub emissive: [f32; 3],
    /// Material AO (the emissive target's alpha) and screen-space AO (1 = unoccluded).
    pub material_ao: f32,
    pub ssao: f32,
    /// Reverse-Z depth: 1 at the near plane, 0 where nothing was drawn.
    pub depth: f32,
    /// Linear HDR radiance before tonemapping.
    pub hdr: [f32; 3],
    /// The final image's sRGB bytes.
    pub output: [u8; 4],
    /// The frame the sample was taken in (the renderer's frame number).
    pub frame: u64,
}

/// A slot's buffer, and the pixel and frame it was filled for.
type ProbeSlot = (Buffer, Option<((u32, u32), u64)>);

pub struct ProbeReadback {
    /// Per slot: the buffer, and the pixel and frame it was filled for.
    slots: Vec<ProbeSlot>,
    latest: Option<ProbeSample>,
}

impl ProbeReadback {
    pub fn new(device: &Arc<Device>, frames_in_flight: usize) -> VkResult<ProbeReadback> {
        let slots = (0..frames_in_flight.max(1))
            .map(|i| {
                let desc = BufferDesc {
                    name: &format!("probe readback {i}"),
                    size: BYTES,
                    usage: vk::BufferUsageFlags::TRANSFER_DST,
                    location: MemoryLocation::GpuToCpu,
                };
                Ok((Buffer::new(device, &desc)?, None))
            })
            .collect::<VkResult<Vec<_>>>()?;
        Ok(ProbeReadback { slots, latest: None })
    }

    /// Declares `probe`: `pixel` of every probed target copied into this slot's buffer (after
    /// the frame's passes), read by the host once the frame's fence has signalled.
    pub fn add<'a>(&'a mut self, g: &mut Graph<'a>, f: &FrameRefs<'a>, pixel: (u32, u32)) {
        let (targets, slot, t) = (f.targets, f.slot, f.ids);
        let extent = targets.output_extent;
        let (x, y) = (pixel.0.min(extent.width - 1), pixel.1.min(extent.height - 1));
        self.slots[slot].1 = Some(((x, y), f.number));
        let buffer = &self.slots[slot].0;
        let id = g.buffer("probe", Lifetime::Imported, buffer);
        g.export_as(id, Access::Buffer(BufferAccess::HostRead));
        let mut pass = g.pass("probe", Queue::Transfer).write_buffer(id, BufferAccess::TransferDst).side_effects();
        let ids = [t.albedo_metallic, t.normal_roughness, t.emissive_ao, t.depth, t.ao, t.hdr, t.output];
        for id in ids {
            pass = pass.read(id, ImageAccess::TransferSrc);
        }
        let buffer = buffer.raw;
        // The output pixel's texel in each target: the targets before TAA may be rendered at a
        // smaller size (`--render-scale`).
        let at = move |size: vk::Extent2D| {
            let scaled = |p: u32, from: u32, to: u32| ((p as u64 * to as u64 / from.max(1) as u64) as u32).min(to - 1);
            vk::Offset3D {
                x: scaled(x, extent.width, size.width) as i32,
                y: scaled(y, extent.height, size.height) as i32,
                z: 0,
            }
        };
        pass.record(move |ctx| {
            let (d, cmd) = (&ctx.device.raw, ctx.cmd);
            for (name, offset) in LAYOUT {
                let Some(target) = targets.get(name) else { continue };
                let region = vk::BufferImageCopy::default()
                    .buffer_offset(offset as u64)
                    .image_subresource(
                        vk::ImageSubresourceLayers::default().aspect_mask(target.image.aspect).layer_count(1),
                    )
                    .image_offset(at(target.image.extent))
                    .image_extent(vk::Extent3D { width: 1, height: 1, depth: 1 });
                // SAFETY: one texel inside the image, into the slot's buffer, which the CPU reads
                // only after this slot's fence (`collect`); `cmd` is recording.
                unsafe {
                    d.cmd_copy_image_to_buffer(
                        cmd,
                        target.image.raw,
                        vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                        buffer,
                        &[region],
                    )
                };
            }
            Ok(())
        });
    }

    /// Reads what `slot`'s last frame copied (call once its fence has signalled).
    pub fn collect(&mut self, slot: usize) -> VkResult<()> {
        let Some((buffer, filled)) = self.slots.get_mut(slot) else { return Ok(()) };
        let Some((pixel, frame)) = filled.take() else { return Ok(()) };
        let bytes = buffer.mapped_mut()?;
        self.latest = Some(decode(bytes, pixel, frame));
        Ok(())
    }

    /// The most recent sample read back.
    pub fn latest(&self) -> Option<ProbeSample> {
        self.latest
    }
}

fn decode(b: &[u8], pixel: (u32, u32), frame: u64) -> ProbeSample {
    let half = |at: usize| half::f16::from_le_bytes([b[at], b[at + 1]]).to_f32();
    let halves = |at: usize| [half(at), half(at + 2), half(at + 4), half(at + 6)];
    let [nx, ny, nz, roughness] = halves(8);
    let [ex, ey, ez, material_ao] = halves(16);
    let [hr, hg, hb, _] = halves(32);
    ProbeSample {
        pixel,
        albedo: [srgb_to_linear(b[0]), srgb_to_linear(b[1]), srgb_to_linear(b[2])],
        metallic: f32::from(b[3]) / 255.0,
        normal: [nx, ny, nz],
        roughness,
        emissive: [ex, ey, ez],
        material_ao,
        ssao: f32::from(b[28]) / 255.0,
        depth: f32::from_le_bytes([b[24], b[25], b[26], b[27]]),
        hdr: [hr, hg, hb],
        output: [b[40], b[41], b[42], b[43]],
        frame,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decoding_reads_each_target_at_its_offset() {
        let mut b = vec![0u8; BYTES as usize];
        b[0..4].copy_from_slice(&[255, 0, 188, 51]);
        b[8..16].copy_from_slice(&[0, 0, 0, 0x3c, 0, 0, 0, 0x38]); // normal (0, 1, 0), roughness 0.5
        b[24..28].copy_from_slice(&0.25f32.to_le_bytes());
        b[28] = 255;
        b[32..34].copy_from_slice(&0x4000u16.to_le_bytes()); // hdr red 2.0
        b[40..44].copy_from_slice(&[1, 2, 3, 255]);
        let s = decode(&b, (3, 4), 9);
        assert_eq!(s.albedo[0], 1.0);
        assert_eq!(s.albedo[1], 0.0);
        assert!((s.albedo[2] - 0.5).abs() < 0.01, "sRGB 188 is about linear 0.5: {}", s.albedo[2]);
        assert!((s.metallic - 0.2).abs() < 1e-6);
        assert_eq!((s.normal, s.roughness), ([0.0, 1.0, 0.0], 0.5));
        assert_eq!((s.depth, s.ssao, s.hdr[0], s.output), (0.25, 1.0, 2.0, [1, 2, 3, 255]));
        assert_eq!((s.pixel, s.frame), ((3, 4), 9));
    }
}

//! The validation counter is real: a deliberate usage error and a deliberate synchronization
//! hazard are each seen, on this test's own instance.

use ash::vk;
use gpu_allocator::MemoryLocation;
use piazza::testing::GpuTest;
use piazza::vk::command::submit_and_wait;
use piazza::vk::{Buffer, BufferDesc};

#[test]
fn a_usage_error_is_counted() {
    let mut gpu = GpuTest::new();
    assert_eq!(gpu.validation().errors(), 0);
    let device = &gpu.ctx.device;
    // Size 0 is invalid (VUID-VkBufferCreateInfo-size-00912).
    let info = vk::BufferCreateInfo::default().size(0).usage(vk::BufferUsageFlags::TRANSFER_DST);
    // SAFETY: deliberately invalid but harmless on lavapipe; destroyed right away.
    if let Ok(buffer) = unsafe { device.raw.create_buffer(&info, None) } {
        unsafe { device.raw.destroy_buffer(buffer, None) };
    }
    gpu.expect_validation_error("VUID-VkBufferCreateInfo-size-00912");
}

#[test]
fn a_synchronization_hazard_is_counted() {
    let mut gpu = GpuTest::new();
    let device = gpu.ctx.device.clone();
    let make = |name: &str, usage| {
        Buffer::new(&device, &BufferDesc { name, size: 256, usage, location: MemoryLocation::GpuOnly }).unwrap()
    };
    let src = make("hazard src", vk::BufferUsageFlags::TRANSFER_SRC);
    let dst = make("hazard dst", vk::BufferUsageFlags::TRANSFER_DST);
    // Two transfer writes to one buffer with no barrier between them: write-after-write.
    submit_and_wait(&device, "hazard", |cmd| {
        let region = vk::BufferCopy::default().size(256);
        unsafe {
            device.raw.cmd_copy_buffer(cmd, src.raw, dst.raw, &[region]);
            device.raw.cmd_copy_buffer(cmd, src.raw, dst.raw, &[region]);
        }
        Ok(())
    })
    .unwrap();
    gpu.expect_validation_error("SYNC-HAZARD-WRITE-AFTER-WRITE");
}

#[test]
fn the_same_copies_with_a_barrier_are_clean() {
    use piazza::vk::barrier::{buffer_barrier, cmd_barriers, BufferAccess};
    let gpu = GpuTest::new();
    let device = gpu.ctx.device.clone();
    let make = |name: &str, usage| {
        Buffer::new(&device, &BufferDesc { name, size: 256, usage, location: MemoryLocation::GpuOnly }).unwrap()
    };
    let src = make("src", vk::BufferUsageFlags::TRANSFER_SRC);
    let dst = make("dst", vk::BufferUsageFlags::TRANSFER_DST);
    submit_and_wait(&device, "ordered copies", |cmd| {
        let region = vk::BufferCopy::default().size(256);
        unsafe { device.raw.cmd_copy_buffer(cmd, src.raw, dst.raw, &[region]) };
        cmd_barriers(
            &device.raw,
            cmd,
            &[],
            &[],
            &[buffer_barrier(dst.raw, BufferAccess::TransferDst, BufferAccess::TransferDst)],
        );
        unsafe { device.raw.cmd_copy_buffer(cmd, src.raw, dst.raw, &[region]) };
        Ok(())
    })
    .unwrap();
    gpu.assert_no_validation_errors();
}

#[test]
fn counts_belong_to_one_instance() {
    // An error on one instance does not show up on another created after it.
    {
        let mut first = GpuTest::new();
        let info = vk::BufferCreateInfo::default().size(0).usage(vk::BufferUsageFlags::TRANSFER_DST);
        if let Ok(b) = unsafe { first.ctx.device.raw.create_buffer(&info, None) } {
            unsafe { first.ctx.device.raw.destroy_buffer(b, None) };
        }
        first.expect_validation_error("VUID-VkBufferCreateInfo-size-00912");
    }
    let second = GpuTest::new();
    assert_eq!(second.validation().errors(), 0);
}

#[test]
fn mapping_gpu_only_memory_is_refused_even_where_it_would_work() {
    let gpu = GpuTest::new();
    let mut b = Buffer::new(
        &gpu.ctx.device,
        &BufferDesc {
            name: "gpu only",
            size: 16,
            usage: vk::BufferUsageFlags::VERTEX_BUFFER,
            location: MemoryLocation::GpuOnly,
        },
    )
    .unwrap();
    let err = b.mapped_mut().unwrap_err().to_string();
    assert!(err.contains("gpu only") && err.contains("staging"), "{err}");
}

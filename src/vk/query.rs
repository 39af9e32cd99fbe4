//! GPU timestamps keyed by pass name: no hand-numbered query slots.
//!
//! One `TimestampQueries` per frame in flight: reset inside the frame's command buffer, spans
//! opened and closed around passes (nested names join with `/`), results read after the frame's
//! fence. Both stamps of a span are written at BOTTOM_OF_PIPE, once every earlier command has
//! finished, so a span covers the work recorded inside it and never ends at a top-of-pipe stamp
//! that would read early. (In a first synchronization scope, which is what a timestamp's stage
//! is, sync2 defines BOTTOM_OF_PIPE as ALL_COMMANDS with no access: the same stamp, without the
//! best-practices warning that ALL_COMMANDS raises.)

use super::deferred::Retired;
use super::device::Device;
use super::error::{Context, VkResult};
use ash::vk;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The measured GPU time of one span.
#[derive(Clone, Debug, PartialEq)]
pub struct SpanTiming {
    /// Full path, e.g. `post/fxaa`.
    pub name: String,
    /// 0 for top-level passes.
    pub depth: usize,
    pub ms: f64,
    /// Milliseconds from the frame's first timestamp to this span's start: where it lies on the
    /// frame's GPU timeline (the profile's trace places it on the CPU clock from there).
    pub start_ms: f64,
    /// Where the span started on the CPU's monotonic clock, from VK_EXT_calibrated_timestamps
    /// (`None` where the device lacks it: the trace then aligns the frame at submit).
    pub cpu_start: Option<Instant>,
}

/// One calibration of the device's timestamp clock against the CPU's: a device tick and the
/// CPU instant it was sampled at.
#[derive(Clone, Copy, Debug)]
pub struct GpuClock {
    /// The device timestamp, masked to `timestampValidBits`.
    pub ticks: u64,
    /// The CPU instant of that tick: the middle of the `Instant::now()` pair bracketing
    /// `vkGetCalibratedTimestampsEXT` (std's `Instant` reads CLOCK_MONOTONIC on Linux but keeps
    /// its value opaque, so the host timestamp the call returns cannot be mapped onto it exactly).
    pub cpu: Instant,
    /// Bound on the placement error: half the bracket plus the call's maxDeviation.
    pub error: Duration,
}

impl GpuClock {
    /// Samples the device clock and CLOCK_MONOTONIC together; `None` without the extension.
    pub fn sample(device: &Device) -> Option<GpuClock> {
        let ext = device.calibrated_timestamps.as_ref()?;
        let infos = [
            vk::CalibratedTimestampInfoEXT::default().time_domain(vk::TimeDomainEXT::DEVICE),
            vk::CalibratedTimestampInfoEXT::default().time_domain(vk::TimeDomainEXT::CLOCK_MONOTONIC),
        ];
        let before = Instant::now();
        // SAFETY: the extension is enabled on this device and both domains were reported.
        let (stamps, deviation_ns) = unsafe { ext.get_calibrated_timestamps(&infos) }.ok()?;
        let after = Instant::now();
        let half = after.duration_since(before) / 2;
        let mask = valid_mask(device.info.timestamp_valid_bits);
        Some(GpuClock { ticks: stamps[0] & mask, cpu: before + half, error: half + Duration::from_nanos(deviation_ns) })
    }

    /// The CPU instant of device tick `ticks` (taken before this calibration, within one
    /// wraparound of it), with `period_ns` nanoseconds per tick.
    pub fn cpu_instant(&self, ticks: u64, period_ns: f64, mask: u64) -> Instant {
        let back = ticks_between(ticks & mask, self.ticks, mask) as f64 * period_ns;
        self.cpu.checked_sub(Duration::from_nanos(back.round() as u64)).unwrap_or(self.cpu)
    }
}

struct Span {
    name: String,
    depth: usize,
    begin: u32,
    end: Option<u32>,
}

pub struct TimestampQueries {
    pool: vk::QueryPool,
    capacity: u32,
    next: u32,
    spans: Vec<Span>,
    open: Vec<usize>,
    /// Spans that did not fit this frame; reported once so a too-small pool is noticed.
    dropped: u32,
    period_ns: f64,
    valid_mask: u64,
    device: Arc<Device>,
}

impl TimestampQueries {
    /// `capacity` is in spans (two queries each). `None` if the queue has no timestamps.
    pub fn new(device: &Arc<Device>, name: &str, capacity: u32) -> VkResult<Option<TimestampQueries>> {
        let bits = device.info.timestamp_valid_bits;
        if bits == 0 {
            return Ok(None);
        }
        let info = vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(capacity * 2);
        // SAFETY: plain creation on a live device.
        let pool = unsafe { device.raw.create_query_pool(&info, None) }.call("vkCreateQueryPool")?;
        device.set_name(pool, name);
        Ok(Some(TimestampQueries {
            pool,
            capacity: capacity * 2,
            next: 0,
            spans: Vec::new(),
            open: Vec::new(),
            dropped: 0,
            period_ns: f64::from(device.info.timestamp_period_ns),
            valid_mask: valid_mask(bits),
            device: device.clone(),
        }))
    }

    /// Starts a frame: resets every query in `cmd`, forgetting the previous frame's spans.
    pub fn reset(&mut self, cmd: vk::CommandBuffer) {
        // SAFETY: `cmd` is recording; the previous frame using this pool has completed.
        unsafe { self.device.raw.cmd_reset_query_pool(cmd, self.pool, 0, self.capacity) };
        self.next = 0;
        self.spans.clear();
        self.open.clear();
    }

    /// Opens span `name` below the innermost open span.
    pub fn begin(&mut self, cmd: vk::CommandBuffer, name: &str) {
        let full = match self.open.last() {
            Some(&parent) => format!("{}/{name}", self.spans[parent].name),
            None => name.to_string(),
        };
        if self.next + 2 > self.capacity {
            if self.dropped == 0 {
                log::warn!("timestamp pool full: span {full} and later ones are not timed");
            }
            self.dropped += 1;
            self.open.push(usize::MAX);
            return;
        }
        let begin = self.stamp(cmd);
        self.spans.push(Span { name: full, depth: self.open.len(), begin, end: None });
        self.open.push(self.spans.len() - 1);
    }

    /// Closes the innermost open span.
    pub fn end(&mut self, cmd: vk::CommandBuffer) {
        match self.open.pop() {
            Some(usize::MAX) | None => {}
            Some(i) => {
                let end = self.stamp(cmd);
                self.spans[i].end = Some(end);
            }
        }
    }

    fn stamp(&mut self, cmd: vk::CommandBuffer) -> u32 {
        let q = self.next;
        self.next += 1;
        // SAFETY: `cmd` is recording and query `q` was reset at the start of this frame.
        unsafe { self.device.raw.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::BOTTOM_OF_PIPE, self.pool, q) };
        q
    }

    /// The spans of the frame recorded since `reset`, in the order they were opened. Call after
    /// that frame's fence has signalled; an empty list if nothing was recorded.
    pub fn read(&self) -> VkResult<Vec<SpanTiming>> {
        if self.next == 0 {
            return Ok(Vec::new());
        }
        let mut raw = vec![0u64; self.next as usize];
        // SAFETY: the frame has completed, so every written query is available.
        unsafe { self.device.raw.get_query_pool_results(self.pool, 0, &mut raw, vk::QueryResultFlags::TYPE_64) }
            .call("vkGetQueryPoolResults")?;
        let to_ms = |ticks: u64| ticks as f64 * self.period_ns / 1e6;
        // Query 0 is the first span's begin: the origin of the frame's GPU timeline.
        let origin = raw[0];
        // The frame has completed, so every stamp lies before this calibration.
        let clock = GpuClock::sample(&self.device);
        Ok(self
            .spans
            .iter()
            .filter_map(|s| {
                let end = s.end?;
                let ticks = ticks_between(raw[s.begin as usize], raw[end as usize], self.valid_mask);
                let start = ticks_between(origin, raw[s.begin as usize], self.valid_mask);
                let cpu_start = clock.map(|c| c.cpu_instant(raw[s.begin as usize], self.period_ns, self.valid_mask));
                Some(SpanTiming {
                    name: s.name.clone(),
                    depth: s.depth,
                    ms: to_ms(ticks),
                    start_ms: to_ms(start),
                    cpu_start,
                })
            })
            .collect())
    }
}

impl Drop for TimestampQueries {
    fn drop(&mut self) {
        self.device.retire(Retired::QueryPool(self.pool));
    }
}

fn valid_mask(bits: u32) -> u64 {
    if bits >= 64 {
        u64::MAX
    } else {
        (1u64 << bits) - 1
    }
}

/// Ticks from `begin` to `end`, masked to the valid bits, across one wraparound.
fn ticks_between(begin: u64, end: u64, mask: u64) -> u64 {
    (end & mask).wrapping_sub(begin & mask) & mask
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elapsed_ticks_survive_counter_wraparound() {
        let mask = valid_mask(36);
        assert_eq!(ticks_between(mask - 5, 10, mask), 16);
        assert_eq!(ticks_between(100, 250, mask), 150);
        assert_eq!(ticks_between(u64::MAX - 1, 3, valid_mask(64)), 5);
    }

    #[test]
    fn calibrated_ticks_map_back_from_the_calibration_across_wraparound() {
        let mask = valid_mask(32);
        let cpu = Instant::now() + Duration::from_secs(10);
        let clock = GpuClock { ticks: 100, cpu, error: Duration::ZERO };
        // 200 ticks before the calibration, across the wrap, at 2.5 ns per tick: 500 ns earlier.
        let at = clock.cpu_instant(mask - 99, 2.5, mask);
        assert_eq!(cpu.duration_since(at), Duration::from_nanos(500));
        assert_eq!(clock.cpu_instant(100, 1.0, mask), cpu);
    }

    #[test]
    fn garbage_above_the_valid_bits_is_ignored() {
        let mask = valid_mask(32);
        assert_eq!(ticks_between(0xdead_0000_0000_0010, 0xbeef_0000_0000_0020, mask), 0x10);
    }
}

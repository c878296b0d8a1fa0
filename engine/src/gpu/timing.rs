//! Optional per-pass GPU timings from timestamp queries (adapters with `TIMESTAMP_QUERY`,
//! lavapipe included). Reading them back stalls the frame, so they are only taken when a caller
//! (a benchmark, `lucent render --timings`) turns them on.

use super::context::GpuContext;

/// The pass groups of one frame, in order.
pub const PASSES: [&str; 4] = ["light maps", "radiance geometry", "accumulate", "combine"];

/// GPU time of each pass group of the last frame in milliseconds (`None`: it did not run).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PassTimings {
    pub ms: [Option<f64>; 4],
}

impl PassTimings {
    pub fn total_ms(&self) -> f64 {
        self.ms.iter().flatten().sum()
    }
}

pub struct Profiler {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    period_ns: f64,
}

const COUNT: u32 = 2 * PASSES.len() as u32;

impl Profiler {
    /// `None` where the device has no timestamp queries.
    pub fn new(ctx: &GpuContext) -> Option<Profiler> {
        if !ctx.has_timestamps() {
            return None;
        }
        let d = &ctx.device;
        let bytes = COUNT as u64 * 8;
        Some(Profiler {
            queries: d.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("pass timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: COUNT,
            }),
            resolve: d.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamp resolve"),
                size: bytes,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
            readback: d.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamp readback"),
                size: bytes,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            period_ns: ctx.queue.get_timestamp_period() as f64,
        })
    }

    /// Timestamp writes for one render pass of group `group`: the first pass of the group writes
    /// its start, the last its end.
    pub fn render(
        &self,
        group: usize,
        first: bool,
        last: bool,
    ) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        (first || last).then(|| wgpu::RenderPassTimestampWrites {
            query_set: &self.queries,
            beginning_of_pass_write_index: first.then_some(2 * group as u32),
            end_of_pass_write_index: last.then_some(2 * group as u32 + 1),
        })
    }

    pub fn compute(&self, group: usize) -> wgpu::ComputePassTimestampWrites<'_> {
        wgpu::ComputePassTimestampWrites {
            query_set: &self.queries,
            beginning_of_pass_write_index: Some(2 * group as u32),
            end_of_pass_write_index: Some(2 * group as u32 + 1),
        }
    }

    pub fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.resolve_query_set(&self.queries, 0..COUNT, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.readback, 0, COUNT as u64 * 8);
    }

    /// Waits for the frame and reads its timings; `ran` says which groups were encoded.
    pub fn read(&self, ctx: &GpuContext, ran: [bool; 4]) -> PassTimings {
        let slice = self.readback.slice(..);
        slice.map_async(wgpu::MapMode::Read, |r| {
            r.expect("the timestamp readback buffer maps")
        });
        ctx.device
            .poll(wgpu::PollType::wait_indefinitely())
            .expect("the device finishes the frame");
        let mut t = PassTimings::default();
        {
            let data = slice
                .get_mapped_range()
                .expect("the mapped timestamp readback covers the whole buffer");
            let ticks: &[u64] = bytemuck::cast_slice(&data);
            for g in 0..PASSES.len() {
                if ran[g] {
                    let dt = ticks[2 * g + 1].wrapping_sub(ticks[2 * g]) as f64;
                    t.ms[g] = Some(dt * self.period_ns * 1e-6);
                }
            }
        }
        self.readback.unmap();
        t
    }
}

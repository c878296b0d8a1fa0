//! Optional per-pass GPU timings from timestamp queries (adapters with `TIMESTAMP_QUERY`,
//! lavapipe included). Reading them back stalls the frame, so they are only taken when a caller
//! (a benchmark, `lucent render --timings`) turns them on.

use super::context::GpuContext;
use std::ops::{Index, IndexMut};

/// The pass groups of one frame, in the order they run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Pass {
    LightMaps,
    RadianceGeometry,
    Accumulate,
    /// The combination and the coverage count.
    Combine,
}

impl Pass {
    pub const COUNT: usize = 4;
    /// Every pass, in order.
    pub const ALL: [Pass; Pass::COUNT] = [
        Pass::LightMaps,
        Pass::RadianceGeometry,
        Pass::Accumulate,
        Pass::Combine,
    ];

    pub fn iter() -> std::array::IntoIter<Pass, { Pass::COUNT }> {
        Pass::ALL.into_iter()
    }

    /// The name reports and the player's panel show.
    pub fn name(self) -> &'static str {
        match self {
            Pass::LightMaps => "light maps",
            Pass::RadianceGeometry => "radiance geometry",
            Pass::Accumulate => "accumulate",
            Pass::Combine => "combine",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// One value per pass, indexed by [`Pass`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PerPass<T>([T; Pass::COUNT]);

impl<T> PerPass<T> {
    pub fn from_fn(mut f: impl FnMut(Pass) -> T) -> PerPass<T> {
        PerPass(Pass::ALL.map(&mut f))
    }

    /// Each pass with its value, in pass order.
    pub fn iter(&self) -> impl Iterator<Item = (Pass, &T)> {
        Pass::iter().zip(self.0.iter())
    }

    /// The values, in pass order.
    pub fn values(&self) -> impl Iterator<Item = &T> {
        self.0.iter()
    }

    pub fn map<U>(self, f: impl FnMut(T) -> U) -> PerPass<U> {
        PerPass(self.0.map(f))
    }
}

impl<T> Index<Pass> for PerPass<T> {
    type Output = T;
    fn index(&self, pass: Pass) -> &T {
        &self.0[pass.index()]
    }
}

impl<T> IndexMut<Pass> for PerPass<T> {
    fn index_mut(&mut self, pass: Pass) -> &mut T {
        &mut self.0[pass.index()]
    }
}

/// GPU time of each pass group of the last frame in milliseconds (`None`: it did not run).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PassTimings {
    pub ms: PerPass<Option<f64>>,
}

impl PassTimings {
    pub fn total_ms(&self) -> f64 {
        self.ms.values().flatten().sum()
    }
}

/// Per-pass GPU times over many frames: each pass's time in every frame it ran, for the means
/// of `lucent render --timings` and the player, and the benchmark's medians and ranges.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PassStats {
    ms: PerPass<Vec<f64>>,
}

impl PassStats {
    /// Adds one frame's timings.
    pub fn add(&mut self, t: &PassTimings) {
        for (pass, ms) in t.ms.iter() {
            self.ms[pass].extend(*ms);
        }
    }

    /// The times of `pass` in ms, one per frame it ran in, in frame order.
    pub fn times(&self, pass: Pass) -> &[f64] {
        &self.ms[pass]
    }

    /// The mean time of `pass` over the frames it ran in (`None`: it never ran).
    pub fn mean(&self, pass: Pass) -> Option<f64> {
        let t = self.times(pass);
        (!t.is_empty()).then(|| t.iter().sum::<f64>() / t.len() as f64)
    }
}

pub struct Profiler {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    period_ns: f64,
}

/// Two timestamps (start, end) per pass.
const COUNT: u32 = 2 * Pass::COUNT as u32;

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
        group: Pass,
        first: bool,
        last: bool,
    ) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        let start = 2 * group.index() as u32;
        (first || last).then(|| wgpu::RenderPassTimestampWrites {
            query_set: &self.queries,
            beginning_of_pass_write_index: first.then_some(start),
            end_of_pass_write_index: last.then_some(start + 1),
        })
    }

    pub fn compute(&self, group: Pass) -> wgpu::ComputePassTimestampWrites<'_> {
        let start = 2 * group.index() as u32;
        wgpu::ComputePassTimestampWrites {
            query_set: &self.queries,
            beginning_of_pass_write_index: Some(start),
            end_of_pass_write_index: Some(start + 1),
        }
    }

    pub fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.resolve_query_set(&self.queries, 0..COUNT, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.readback, 0, COUNT as u64 * 8);
    }

    /// Waits for the frame and reads its timings; `ran` says which groups were encoded.
    pub fn read(&self, ctx: &GpuContext, ran: PerPass<bool>) -> PassTimings {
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
            for (pass, &ran) in ran.iter() {
                if ran {
                    let g = pass.index();
                    let dt = ticks[2 * g + 1].wrapping_sub(ticks[2 * g]) as f64;
                    t.ms[pass] = Some(dt * self.period_ns * 1e-6);
                }
            }
        }
        self.readback.unmap();
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(ms: [Option<f64>; Pass::COUNT]) -> PassTimings {
        PassTimings {
            ms: PerPass::from_fn(|p| ms[p as usize]),
        }
    }

    #[test]
    fn pass_stats_count_only_the_frames_a_pass_ran_in() {
        let mut s = PassStats::default();
        s.add(&frame([Some(9.0), None, Some(3.0), Some(1.0)]));
        s.add(&frame([None, None, Some(1.0), Some(2.0)]));
        s.add(&frame([None, None, Some(8.0), Some(4.0)]));
        assert_eq!(s.times(Pass::LightMaps), &[9.0]);
        assert_eq!(s.mean(Pass::RadianceGeometry), None);
        assert_eq!(s.times(Pass::Accumulate), &[3.0, 1.0, 8.0]);
        assert_eq!(s.mean(Pass::Accumulate), Some(4.0));
        s.add(&frame([None, None, None, Some(5.0)]));
        assert_eq!(s.mean(Pass::Combine), Some(3.0));
    }

    #[test]
    fn passes_are_named_in_order() {
        let names: Vec<&str> = Pass::iter().map(Pass::name).collect();
        assert_eq!(
            names,
            ["light maps", "radiance geometry", "accumulate", "combine"]
        );
        let p = PerPass::from_fn(|p| p.name().len());
        assert_eq!(p[Pass::Accumulate], "accumulate".len());
    }
}

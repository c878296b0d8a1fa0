//! How much of the visible translucent surface receives subsurface light: after the combination
//! pass, a compute pass (`coverage.wgsl`) counts the camera pixels by which radiance layers gave
//! them their subsurface light. A pixel no layer sees is a hole (black where the real image is
//! lit). The counts are read back without stalling the frame: each frame copies them into a
//! staging buffer when the previous copy has been read, and [`CoverageReadback::latest`] gives
//! the newest counts that arrived; [`CoverageReadback::read_now`] waits for the last frame's.

use super::bind::{self, Inputs};
use super::buffers::SceneBuffers;
use super::targets::Targets;
use std::sync::Arc;
use std::sync::atomic::{AtomicU8, Ordering};
use std::time::{Duration, Instant};

/// Pixel counts of one frame.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Coverage {
    /// Visible translucent pixels.
    pub translucent: u32,
    /// Of those, the pixels that none of the K fixed radiance layers sees, lit from the camera
    /// layer instead.
    pub camera_only: u32,
    /// Of those, the pixels that no layer sees, the camera layer included: holes.
    pub uncovered: u32,
}

impl Coverage {
    /// The fraction of the visible translucent pixels that no layer sees (0 without any).
    pub fn uncovered_fraction(&self) -> f64 {
        self.uncovered as f64 / self.translucent.max(1) as f64
    }

    /// The fraction that only the camera layer sees: the holes the fixed directions would leave.
    pub fn camera_only_fraction(&self) -> f64 {
        self.camera_only as f64 / self.translucent.max(1) as f64
    }
}

impl std::fmt::Display for Coverage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "uncovered {:.3} % of {} translucent pixels (camera layer fills {:.3} %)",
            100.0 * self.uncovered_fraction(),
            self.translucent,
            100.0 * self.camera_only_fraction()
        )
    }
}

/// Workgroup size of `coverage.wgsl` in x and y.
const GROUP: u32 = 8;

/// Bytes of the counts buffer: four u32.
const COUNTS_BYTES: u64 = 16;

pub struct CoveragePass {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
}

impl CoveragePass {
    pub fn new(device: &wgpu::Device) -> CoveragePass {
        let c = wgpu::ShaderStages::COMPUTE;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("coverage"),
            entries: &[
                bind::texture(0, c, bind::UINT, bind::PLAIN),
                bind::storage(1, c, false),
            ],
        });
        let pipeline = bind::compute_pipeline(device, lucent_shaders::Shader::Coverage, &layout);
        CoveragePass { pipeline, layout }
    }

    /// The bind group over the camera's coverage target; made again when the camera targets are.
    pub fn bind_group(
        &self,
        device: &wgpu::Device,
        t: &Targets,
        b: &SceneBuffers,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("coverage"),
            layout: &self.layout,
            entries: &[
                bind::view(0, &t.coverage),
                bind::whole(1, &b.coverage_counts),
            ],
        })
    }

    /// Clears the counts and counts the coverage target of this frame's combination.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, inputs: &Inputs<'_>) {
        encoder.clear_buffer(&inputs.buffers.coverage_counts, 0, None);
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("coverage"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &inputs.groups.coverage, &[]);
        let (w, h) = inputs.targets.layout.size;
        pass.dispatch_workgroups(w.div_ceil(GROUP), h.div_ceil(GROUP), 1);
    }
}

const PENDING: u8 = 0;
const READY: u8 = 1;
const FAILED: u8 = 2;

/// The staging buffer the counts travel back through, and the newest counts read.
pub struct CoverageReadback {
    staging: wgpu::Buffer,
    /// A copy into `staging` was submitted and is not read yet.
    in_flight: bool,
    /// The map's state, set by its callback: [`PENDING`], [`READY`] or [`FAILED`].
    map: Arc<AtomicU8>,
    latest: Option<Coverage>,
}

impl CoverageReadback {
    pub fn new(device: &wgpu::Device) -> CoverageReadback {
        CoverageReadback {
            staging: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("coverage readback"),
                size: COUNTS_BYTES,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            in_flight: false,
            map: Arc::new(AtomicU8::new(PENDING)),
            latest: None,
        }
    }

    /// Encodes a copy of this frame's counts unless the previous copy is still on its way;
    /// returns whether it did (then call [`CoverageReadback::submitted`] after the submit).
    pub fn copy(&mut self, encoder: &mut wgpu::CommandEncoder, counts: &wgpu::Buffer) -> bool {
        self.collect();
        if self.in_flight {
            return false;
        }
        encoder.copy_buffer_to_buffer(counts, 0, &self.staging, 0, COUNTS_BYTES);
        self.in_flight = true;
        true
    }

    /// Asks for the copy's buffer to be mapped once the GPU has done the frame.
    pub fn submitted(&mut self) {
        let map = self.map.clone();
        self.staging
            .slice(..)
            .map_async(wgpu::MapMode::Read, move |r| {
                map.store(if r.is_ok() { READY } else { FAILED }, Ordering::Release);
            });
    }

    /// Reads the staging buffer if its map has completed; a failed map (a lost device) keeps
    /// the last counts.
    fn collect(&mut self) {
        if !self.in_flight {
            return;
        }
        match self.map.swap(PENDING, Ordering::Acquire) {
            READY => {}
            FAILED => {
                self.in_flight = false;
                return;
            }
            _ => return,
        }
        {
            let data = self
                .staging
                .slice(..)
                .get_mapped_range()
                .expect("the mapped coverage readback covers the whole buffer");
            let c: &[u32] = bytemuck::cast_slice(&data);
            self.latest = Some(Coverage {
                translucent: c[0],
                camera_only: c[1],
                uncovered: c[2],
            });
        }
        self.staging.unmap();
        self.in_flight = false;
    }

    /// The newest counts that have arrived, without waiting (`None` before the first).
    pub fn latest(&mut self, device: &wgpu::Device) -> Option<Coverage> {
        // Only runs the map callbacks that are due; a lost device keeps the last counts.
        let _ = device.poll(wgpu::PollType::Poll);
        self.collect();
        self.latest
    }

    /// The counts of the last frame submitted: waits for any copy on its way, then copies
    /// `counts` (which hold the last frame's until the next frame clears them) and waits for it.
    pub fn read_now(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        counts: &wgpu::Buffer,
    ) -> Option<Coverage> {
        self.wait(device);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("read coverage"),
        });
        if self.copy(&mut encoder, counts) {
            queue.submit([encoder.finish()]);
            self.submitted();
            self.wait(device);
        }
        self.latest
    }

    /// Waits until the copy on its way has been read, or its map has failed. The map's callback
    /// runs on whichever thread polls the device when the copy is done: where several threads
    /// share one device (tests, a host's own threads) it may run on another thread a moment
    /// after this thread's poll returns, so one poll is not enough. Gives up after a minute, as
    /// a lost device would.
    fn wait(&mut self, device: &wgpu::Device) {
        let deadline = Instant::now() + Duration::from_secs(60);
        while self.in_flight && Instant::now() < deadline {
            let _ = device.poll(wgpu::PollType::wait_indefinitely());
            self.collect();
            if self.in_flight {
                std::thread::yield_now();
            }
        }
    }
}

//! The GPU time of a frame's two passes, from wgpu timestamp queries where the adapter has them
//! ([`wgpu::Features::TIMESTAMP_QUERY`] and [`wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS`],
//! requested by [`GpuContext::request`](super::GpuContext::request) only where offered): three
//! timestamps in the frame's encoder (before the scene pass, between it and the egui pass, after
//! the egui pass) give [`FrameTimes::passes`](crate::profile::FrameTimes::passes), the scene
//! pass and the egui pass (`--profile-frames`). Without the features there is no [`PassTimer`]
//! and the profile says the GPU part is not split.

use std::sync::mpsc;

/// Timestamps written per frame: before the scene pass, between the passes, after egui's.
const MARKS: u32 = 3;

/// Bytes of the resolved timestamps (one `u64` each).
const BYTES: u64 = MARKS as u64 * wgpu::QUERY_SIZE as u64;

/// The features a [`PassTimer`] needs.
pub const FEATURES: wgpu::Features =
    wgpu::Features::TIMESTAMP_QUERY.union(wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS);

/// Three timestamps around a frame's scene pass and egui pass, and their readback.
pub struct PassTimer {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    /// Timestamps written into the frame being recorded.
    marks: u32,
}

impl PassTimer {
    /// A timer on `device`, or `None` where the device lacks [`FEATURES`].
    pub fn new(device: &wgpu::Device) -> Option<PassTimer> {
        if !device.features().contains(FEATURES) {
            return None;
        }
        Some(PassTimer {
            queries: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("pass timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: MARKS,
            }),
            resolve: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("pass timestamps resolved"),
                size: BYTES,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
            readback: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("pass timestamps readback"),
                size: BYTES,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            marks: 0,
        })
    }

    /// Write the next timestamp into `encoder` (the first starts a frame; a fourth is ignored).
    pub fn mark(&mut self, encoder: &mut wgpu::CommandEncoder) {
        if self.marks < MARKS {
            encoder.write_timestamp(&self.queries, self.marks);
            self.marks += 1;
        }
    }

    /// After the last pass: write the last timestamp if not yet written and copy the frame's
    /// timestamps to the readback buffer. Whether a frame was timed (all three written).
    pub fn finish(&mut self, encoder: &mut wgpu::CommandEncoder) -> bool {
        if self.marks == 0 {
            return false;
        }
        while self.marks < MARKS {
            self.mark(encoder);
        }
        encoder.resolve_query_set(&self.queries, 0..MARKS, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.readback, 0, BYTES);
        true
    }

    /// After the frame `finish`ed was submitted: wait for it and return the scene pass's and
    /// the egui pass's GPU time (ms), or `None` if no frame was timed or the read failed.
    pub fn read(&mut self, device: &wgpu::Device, queue: &wgpu::Queue) -> Option<[f64; 2]> {
        if self.marks < MARKS {
            return None;
        }
        self.marks = 0;
        let slice = self.readback.slice(..);
        let (tx, rx) = mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        device.poll(wgpu::PollType::wait_indefinitely()).ok()?;
        rx.recv().ok()?.ok()?;
        let ticks: Vec<u64> = {
            let data = slice.get_mapped_range().ok()?;
            data.chunks_exact(8)
                .map(|b| u64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]))
                .collect()
        };
        self.readback.unmap();
        let ms_per_tick = f64::from(queue.get_timestamp_period()) * 1e-6;
        let span = |a: u64, b: u64| b.saturating_sub(a) as f64 * ms_per_tick;
        Some([span(ticks[0], ticks[1]), span(ticks[1], ticks[2])])
    }
}

//! Moving data between the GPU and the host: the image, and (for tests and tools that
//! compare with the CPU twin) every frame buffer as `FrameState` holds it.

use crate::encode::GpuRenderer;
use crate::resources::slot_index;
use anyhow::{anyhow, bail, Context, Result};
use restir_frame::resources::resource;
use restir_frame::{FrameState, Role};

impl GpuRenderer<'_> {
    pub(crate) fn wait(&self) -> Result<()> {
        self.ctx
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| anyhow!("GPU wait failed: {e}"))?;
        Ok(())
    }

    pub(crate) fn map_read<T: bytemuck::Pod>(
        &self,
        buffer: &wgpu::Buffer,
        size: u64,
    ) -> Result<Vec<T>> {
        let slice = buffer.slice(0..size);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.wait()?;
        rx.recv()
            .context("map callback lost")?
            .map_err(|e| anyhow!("buffer map failed: {e}"))?;
        let data = {
            let view = slice
                .get_mapped_range()
                .map_err(|e| anyhow!("buffer map failed: {e:?}"))?;
            bytemuck::cast_slice(&view).to_vec()
        };
        buffer.unmap();
        Ok(data)
    }

    /// Copies a GPU buffer back (the typed read-back helper).
    fn read<T: bytemuck::Pod>(&self, src: &wgpu::Buffer) -> Result<Vec<T>> {
        let size = src.size();
        let staging = self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("restir.readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        enc.copy_buffer_to_buffer(src, 0, &staging, 0, size);
        self.ctx.queue.submit([enc.finish()]);
        self.map_read(&staging, size)
    }

    /// The last frame's linear HDR image.
    pub fn read_image(&self) -> Result<Vec<[f32; 4]>> {
        self.read(&self.buffers.own["image"])
    }

    /// The buffer a part of the state mirrors.
    fn state_buffer(&self, role: Role) -> &wgpu::Buffer {
        match role {
            Role::Slot(s) => &self.buffers.slots[slot_index(s)],
            Role::Binding(name) => {
                self.buffers
                    .resolve(resource(name), self.parity, &crate::encode::ANY)
            }
        }
    }

    fn upload(&self, s: &FrameState) -> Result<()> {
        if (s.width, s.height) != (self.width, self.height) {
            bail!(
                "state is {}x{}, renderer {}x{}",
                s.width,
                s.height,
                self.width,
                self.height
            );
        }
        for (role, bytes) in s.buffers() {
            self.ctx
                .queue
                .write_buffer(self.state_buffer(role), 0, bytes);
        }
        // A still frame after this one traces its G-buffer again; the words answer for
        // the state's frame.
        self.gbuffer_of.set(None);
        self.words_of.set(s.words_of);
        // The list of pixels that see geometry is the uploaded G-buffer's.
        let list = &self.buffers.own["active_pixels"];
        let words = crate::active::from_gbuffer(&s.gbuffer_current);
        self.ctx
            .queue
            .write_buffer(list, 0, bytemuck::cast_slice(&words));
        // The passes read the G-buffers' texture copies, and are dispatched by the list.
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        for k in 0..2 {
            self.buffers.copy_gbuffer(&mut enc, k);
        }
        crate::active::copy_args(&mut enc, list, &self.active_args);
        self.ctx.queue.submit([enc.finish()]);
        self.wait()
    }

    /// Forgets all history (G-buffers, stored reservoirs), as before a first frame.
    pub fn reset(&self) -> Result<()> {
        self.upload(&FrameState::new(self.width, self.height))
    }
}

/// Test hooks: the whole frame state in and out, so that a pass can be compared with
/// its CPU twin from identical inputs. Not part of rendering.
pub trait StateTransfer {
    /// Every frame buffer, by role, as the CPU twin holds them.
    fn read_state(&self) -> Result<FrameState>;
    /// Uploads a CPU state.
    fn write_state(&self, s: &FrameState) -> Result<()>;
}

impl StateTransfer for GpuRenderer<'_> {
    fn read_state(&self) -> Result<FrameState> {
        let mut s = FrameState::new(self.width, self.height);
        s.words_of = self.words_of.get();
        for (role, bytes) in s.buffers_mut() {
            let got: Vec<u8> = self.read(self.state_buffer(role))?;
            bytes.copy_from_slice(&got);
        }
        Ok(s)
    }
    fn write_state(&self, s: &FrameState) -> Result<()> {
        self.upload(s)
    }
}

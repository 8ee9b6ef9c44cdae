//! [`GpuContext`]: the device and queue, the waits that notice a lost device, error scopes
//! and buffer read-backs.

use crate::GpuError;
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// How long a wait for the device may take before it counts as hung (a last resort: waits
/// return at once when the device is lost).
const WAIT_TIMEOUT: Duration = Duration::from_secs(300);

/// Step of the polling loop of every wait: how soon a lost device is noticed.
const POLL_STEP: Duration = Duration::from_millis(50);

/// A wgpu device and queue, with the adapter's description.
#[derive(Clone, Debug)]
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What the adapter says about itself.
    pub adapter_info: wgpu::AdapterInfo,
    /// The device-lost callback's reason and message (or [`GpuContext::destroy`]'s).
    lost: Arc<Mutex<Option<String>>>,
    /// The first error raised outside an error scope since the last check.
    uncaptured: Arc<Mutex<Option<wgpu::Error>>>,
}

impl GpuContext {
    /// Opens a device on the best adapter (of the backends `WGPU_BACKEND` names, if set): a
    /// high-performance one if there is one, else any adapter, software ones (lavapipe, WARP)
    /// included. The device gets the adapter's own limits, and `TIMESTAMP_QUERY` where the
    /// adapter has it.
    pub fn new() -> Result<GpuContext, GpuError> {
        // The primary backends (Vulkan, Metal, DX12) first, then GL, unless `WGPU_BACKEND`
        // names some: probing GL needs a display and complains on stderr without one, so it
        // is only tried when nothing else is there.
        match wgpu::Backends::from_env() {
            Some(b) => Self::open(b),
            None => Self::open(wgpu::Backends::PRIMARY)
                .or_else(|_| Self::open(wgpu::Backends::SECONDARY)),
        }
    }

    /// [`GpuContext::new`] on the given backends.
    fn open(backends: wgpu::Backends) -> Result<GpuContext, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = backends;
        let instance = wgpu::Instance::new(desc);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        }))
        .or_else(|_| {
            pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::None,
                force_fallback_adapter: true,
                ..Default::default()
            }))
        })?;
        check_adapter(&adapter)?;
        let features = adapter.features() & wgpu::Features::TIMESTAMP_QUERY;
        let (device, queue) =
            pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
                label: Some("linedraw-gpu"),
                required_features: features,
                required_limits: adapter.limits(),
                ..Default::default()
            }))?;
        Ok(Self::from_device(device, queue, adapter.get_info()))
    }

    /// Wraps a device and queue opened elsewhere (for example by a window's renderer, so that
    /// the line drawing is rendered on the device that presents it). Installs a device-lost
    /// callback and an uncaptured-error handler on `device` (replacing any installed before),
    /// whose errors the next GPU call reports as a [`GpuError`] instead of panicking.
    ///
    /// The buffers and passes of this crate size themselves from `device.limits()`; a device
    /// opened with low limits refuses large meshes with [`GpuError::TooLarge`].
    pub fn from_device(
        device: wgpu::Device,
        queue: wgpu::Queue,
        adapter_info: wgpu::AdapterInfo,
    ) -> GpuContext {
        let lost = Arc::new(Mutex::new(None));
        let l = lost.clone();
        device.set_device_lost_callback(move |reason, msg| {
            *l.lock().unwrap() = Some(format!("{reason:?}: {msg}"));
        });
        // Errors outside an error scope are kept (the default handler panics) and reported by
        // the next call that checks.
        let uncaptured = Arc::new(Mutex::new(None));
        let u = uncaptured.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            let mut slot = u.lock().unwrap();
            if slot.is_none() {
                *slot = Some(e);
            }
        }));
        GpuContext {
            device,
            queue,
            adapter_info,
            lost,
            uncaptured,
        }
    }

    /// Destroys the device: every later call on this context (and the extractors and
    /// renderers made from it) returns [`GpuError::DeviceLost`] instead of touching it.
    pub fn destroy(&self) {
        self.lost
            .lock()
            .unwrap()
            .get_or_insert_with(|| "destroyed by GpuContext::destroy".into());
        self.device.destroy();
    }

    /// Whether the device is lost (the device-lost callback fired, or [`Self::destroy`]).
    pub fn is_lost(&self) -> bool {
        self.lost.lock().unwrap().is_some()
    }

    /// [`GpuError::DeviceLost`] if the device is lost.
    fn check_lost(&self) -> Result<(), GpuError> {
        match self.lost.lock().unwrap().clone() {
            Some(m) => Err(GpuError::DeviceLost(m)),
            None => Ok(()),
        }
    }

    /// An error reported since the last check: device loss first, then uncaptured errors.
    pub(crate) fn check(&self) -> Result<(), GpuError> {
        self.check_lost()?;
        match self.uncaptured.lock().unwrap().take() {
            Some(e) => Err(e.into()),
            None => Ok(()),
        }
    }

    /// Polls the device in steps of [`POLL_STEP`] until `done` says so, returning early with
    /// [`GpuError::DeviceLost`] once the device is lost; a device that neither finishes nor
    /// reports loss within [`WAIT_TIMEOUT`] counts as hung.
    fn poll_until(&self, mut done: impl FnMut() -> bool) -> Result<(), GpuError> {
        let start = std::time::Instant::now();
        loop {
            self.check()?;
            let r = self.device.poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: Some(POLL_STEP),
            });
            self.check()?;
            match r {
                Ok(_) | Err(wgpu::PollError::Timeout) => {}
                Err(e) => return Err(GpuError::Poll(e)),
            }
            if done() {
                return Ok(());
            }
            if start.elapsed() > WAIT_TIMEOUT {
                return Err(GpuError::Timeout(WAIT_TIMEOUT));
            }
        }
    }

    /// Blocks until the queue's work is done (polling in steps, so that a lost device is noticed).
    pub fn wait(&self) -> Result<(), GpuError> {
        let mut idle = false;
        self.poll_until(|| {
            // A non-blocking poll that reports an empty queue.
            idle = idle
                || matches!(
                    self.device.poll(wgpu::PollType::Poll),
                    Ok(wgpu::PollStatus::QueueEmpty)
                );
            idle
        })
    }

    /// Runs `f` inside out-of-memory and validation error scopes. An error the scopes caught
    /// after the device was lost is [`GpuError::DeviceLost`]; else out of memory comes first.
    pub(crate) fn scoped<T>(&self, f: impl FnOnce() -> T) -> Result<T, GpuError> {
        self.check()?;
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let val = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let r = f();
        let v = pollster::block_on(val.pop());
        let o = pollster::block_on(oom.pop());
        if o.is_some() || v.is_some() {
            self.check_lost()?;
        }
        if let Some(e) = o.or(v) {
            return Err(e.into());
        }
        self.check()?;
        Ok(r)
    }

    /// Maps `buf`'s first `bytes` bytes for reading, waits, and returns a copy.
    pub(crate) fn read_buffer(&self, buf: &wgpu::Buffer, bytes: u64) -> Result<Vec<u8>, GpuError> {
        self.with_mapped(buf, bytes, <[u8]>::to_vec)
    }

    /// Maps `buf`'s first `bytes` bytes for reading, waits, and hands them to `f` (no copy:
    /// what the per-frame read-backs use).
    pub(crate) fn with_mapped<T>(
        &self,
        buf: &wgpu::Buffer,
        bytes: u64,
        f: impl FnOnce(&[u8]) -> T,
    ) -> Result<T, GpuError> {
        if bytes == 0 {
            return Ok(f(&[]));
        }
        self.check()?;
        let (tx, rx) = mpsc::channel();
        buf.map_async(wgpu::MapMode::Read, 0..bytes, move |r| {
            let _ = tx.send(r);
        });
        let mut result = None;
        let waited = self.poll_until(|| {
            if result.is_none() {
                result = rx.try_recv().ok();
            }
            result.is_some()
        });
        if let Err(e) = waited {
            buf.unmap();
            return Err(e);
        }
        if let Some(Err(e)) = result {
            // A map fails when the device is lost: say so rather than that the map failed.
            self.check_lost()?;
            return Err(e.into());
        }
        let out = {
            let view = buf.get_mapped_range(0..bytes)?;
            f(&view)
        };
        buf.unmap();
        Ok(out)
    }
}

/// Whether `adapter` can run this crate's passes (compute shaders): the one check of
/// [`GpuContext::new`] and of a window that lends its device (the viewer).
pub fn check_adapter(adapter: &wgpu::Adapter) -> Result<(), GpuError> {
    let caps = adapter.get_downlevel_capabilities();
    if caps.flags.contains(wgpu::DownlevelFlags::COMPUTE_SHADERS) {
        Ok(())
    } else {
        Err(GpuError::Unsupported(format!(
            "{} has no compute shaders",
            adapter.get_info().name
        )))
    }
}

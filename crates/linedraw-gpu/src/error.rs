//! [`GpuError`]: what can go wrong on the GPU path, sorted by the type of the error wgpu
//! reports (never by its message).

use std::time::Duration;

/// What can go wrong on the GPU path.
///
/// Errors from wgpu keep their own type: the error scopes' and the uncaptured-error handler's
/// [`wgpu::Error`] becomes [`GpuError::OutOfMemory`], [`GpuError::Validation`] or
/// [`GpuError::Internal`] by its variant ([`From<wgpu::Error>`]); any of them raised once the
/// device is lost is reported as [`GpuError::DeviceLost`] instead (the context checks its
/// device-lost flag first).
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter (hardware or software) was found.
    #[error("no GPU adapter: {0}")]
    NoAdapter(#[source] wgpu::RequestAdapterError),
    /// The adapter refused to create a device.
    #[error("device request failed: {0}")]
    DeviceRequest(#[source] wgpu::RequestDeviceError),
    /// The device ran out of memory creating a buffer or running a pass
    /// ([`wgpu::Error::OutOfMemory`]).
    #[error("out of GPU memory: {0}")]
    OutOfMemory(#[source] wgpu::Error),
    /// wgpu rejected a call ([`wgpu::Error::Validation`]): a bug of this crate or of the
    /// device's limits.
    #[error("wgpu validation error: {0}")]
    Validation(#[source] wgpu::Error),
    /// wgpu or the driver failed otherwise ([`wgpu::Error::Internal`]).
    #[error("wgpu internal error: {0}")]
    Internal(#[source] wgpu::Error),
    /// The device was lost (driver reset, removal, [`crate::GpuContext::destroy`]): the
    /// reason and message of the device-lost callback.
    #[error("GPU device lost: {0}")]
    DeviceLost(String),
    /// Polling the device failed ([`wgpu::PollError`] other than a timeout step).
    #[error("polling the device failed: {0}")]
    Poll(#[source] wgpu::PollError),
    /// Mapping a read-back buffer failed.
    #[error("mapping a buffer failed: {0}")]
    Map(#[source] wgpu::BufferAsyncError),
    /// A mapped buffer's range could not be read.
    #[error("reading a mapped buffer failed: {0}")]
    MapRange(#[source] wgpu::MapRangeError),
    /// A wait for the device did not finish in time.
    #[error("GPU did not finish within {0:?}")]
    Timeout(Duration),
    /// A buffer the mesh needs exceeds a device limit.
    #[error("{what} needs {bytes} bytes, above the device's limit of {limit} bytes")]
    TooLarge {
        /// Which buffer.
        what: &'static str,
        /// Its size in bytes.
        bytes: u64,
        /// The limit it exceeds.
        limit: u64,
    },
    /// A face range produced more segments than its buffer holds (the buffer has grown since;
    /// run the view again), or more than its worst case (a bug).
    #[error("{count} segments do not fit the segment buffer of {capacity}")]
    SegmentOverflow {
        /// Segments the view produced.
        count: u32,
        /// Segments the buffer holds.
        capacity: u32,
    },
    /// The extraction parameters ask for line types the GPU shaders do not extract yet.
    #[error("the GPU path does not extract {0} lines yet")]
    UnsupportedLines(String),
    /// A camera's image size is not the renderer's.
    #[error("camera is {}x{}, the renderer {}x{}", camera.0, camera.1, renderer.0, renderer.1)]
    SizeMismatch {
        /// The camera's image size, pixels.
        camera: (u32, u32),
        /// The renderer's target size, pixels.
        renderer: (u32, u32),
    },
    /// The request cannot be met on the GPU path for this mesh.
    #[error("not supported on the GPU: {0}")]
    Unsupported(String),
}

impl From<wgpu::Error> for GpuError {
    /// Sorts a wgpu error by its variant.
    fn from(e: wgpu::Error) -> GpuError {
        match e {
            wgpu::Error::OutOfMemory { .. } => GpuError::OutOfMemory(e),
            wgpu::Error::Validation { .. } => GpuError::Validation(e),
            wgpu::Error::Internal { .. } => GpuError::Internal(e),
        }
    }
}

impl From<wgpu::RequestAdapterError> for GpuError {
    fn from(e: wgpu::RequestAdapterError) -> GpuError {
        GpuError::NoAdapter(e)
    }
}

impl From<wgpu::RequestDeviceError> for GpuError {
    fn from(e: wgpu::RequestDeviceError) -> GpuError {
        GpuError::DeviceRequest(e)
    }
}

impl From<wgpu::BufferAsyncError> for GpuError {
    fn from(e: wgpu::BufferAsyncError) -> GpuError {
        GpuError::Map(e)
    }
}

impl From<wgpu::MapRangeError> for GpuError {
    fn from(e: wgpu::MapRangeError) -> GpuError {
        GpuError::MapRange(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug)]
    struct Cause;
    impl std::fmt::Display for Cause {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            // A message that the old substring matching would have misfiled.
            f.write_str("device lost: out of memory")
        }
    }
    impl std::error::Error for Cause {}

    #[test]
    fn wgpu_errors_are_sorted_by_variant_not_by_message() {
        let oom = wgpu::Error::OutOfMemory {
            source: Box::new(Cause),
        };
        assert!(matches!(GpuError::from(oom), GpuError::OutOfMemory(_)));
        let val = wgpu::Error::Validation {
            source: Box::new(Cause),
            description: "Out of Memory; parent device is lost".into(),
        };
        assert!(matches!(GpuError::from(val), GpuError::Validation(_)));
        let int = wgpu::Error::Internal {
            source: Box::new(Cause),
            description: "out of memory".into(),
        };
        assert!(matches!(GpuError::from(int), GpuError::Internal(_)));
    }

    #[test]
    fn gpu_errors_cross_threads() {
        fn send_sync<T: Send + Sync + 'static>() {}
        send_sync::<GpuError>();
    }
}

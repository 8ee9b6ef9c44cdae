//! Whether a device's pass timestamps can be believed: the one place this rule lives (the
//! viewer's panel and anything else that shows GPU pass times ask
//! [`GpuContext::timestamps_trusted`]).

use crate::GpuContext;

/// Whether timestamp queries on an adapter of type `device_type` measure how long its passes
/// take. A software device ([`wgpu::DeviceType::Cpu`]: Mesa's lavapipe or llvmpipe, WARP,
/// SwiftShader) is not trusted: lavapipe runs rasterisation deferred, and once the device has
/// drawn its timestamps follow that deferred work instead of the passes, so that compute
/// passes read as almost nothing (Igea in the viewer: fields 0.02 ms, extraction 0.10 ms at
/// 1.9 frames/s). Hardware adapters of every other type are trusted.
pub fn timestamps_trusted_on(device_type: wgpu::DeviceType) -> bool {
    device_type != wgpu::DeviceType::Cpu
}

impl GpuContext {
    /// Whether this device's pass timings ([`crate::GpuExtractor::pass_timings`],
    /// [`crate::render::GpuRenderer::pass_timings`]) can be shown as GPU times: the device has
    /// timestamp queries and its adapter is trusted by [`timestamps_trusted_on`].
    pub fn timestamps_trusted(&self) -> bool {
        self.device
            .features()
            .contains(wgpu::Features::TIMESTAMP_QUERY)
            && timestamps_trusted_on(self.adapter_info.device_type)
    }
}

#[cfg(test)]
mod tests {
    use super::timestamps_trusted_on;
    use wgpu::DeviceType;

    #[test]
    fn software_devices_are_the_untrusted_ones() {
        assert!(!timestamps_trusted_on(DeviceType::Cpu));
        for t in [
            DeviceType::DiscreteGpu,
            DeviceType::IntegratedGpu,
            DeviceType::VirtualGpu,
            DeviceType::Other,
        ] {
            assert!(timestamps_trusted_on(t), "{t:?}");
        }
    }
}

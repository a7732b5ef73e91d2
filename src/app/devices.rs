//! `illum devices`: what Vulkan devices exist and which one illum would pick.

use super::cli::DeviceArgs;
use crate::gpu::device::{choose_adapter, type_name, Adapter};
use crate::gpu::{Instance, InstanceDesc};
use anyhow::Result;

pub fn run(args: &DeviceArgs) -> Result<()> {
    let instance = Instance::new(&InstanceDesc { validation: args.validation, extensions: Vec::new() })?;
    // SAFETY: plain enumeration on a live instance.
    let physicals = unsafe { instance.raw.enumerate_physical_devices() }?;
    let mut adapters = Vec::new();
    for raw in physicals {
        // SAFETY: `raw` came from this instance.
        let props = unsafe { instance.raw.get_physical_device_properties(raw) };
        let name = props.device_name_as_c_str().map(|c| c.to_string_lossy().into_owned()).unwrap_or_default();
        println!(
            "{name} ({}), Vulkan {}.{}",
            type_name(props.device_type),
            ash::vk::api_version_major(props.api_version),
            ash::vk::api_version_minor(props.api_version)
        );
        adapters.push(Adapter { raw, name, kind: props.device_type, queue_family: 0 });
    }
    // No match for --device (or no usable device) is an error: exit non-zero, on stderr.
    let chosen = choose_adapter(&adapters, args.device.as_deref()).map_err(anyhow::Error::msg)?;
    println!("chosen: {}", chosen.name);
    Ok(())
}

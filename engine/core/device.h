// Which processor runs a computation, chosen at run time (--device).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace rime::core {

enum class Device { Cpu, Cuda };

const char* deviceName(Device d);

// Parses "cpu" or "cuda"; throws DeviceError naming the accepted values.
Device parseDevice(std::string_view text);

// True when this binary was built with -DRIME_CUDA=ON.
bool cudaCompiled();

// Number of usable CUDA GPUs (0 in a CPU build or without a driver/GPU).
int cudaDeviceCount();

// Throws DeviceError explaining why `d` cannot be used here:
// a CPU-only build, no driver, or no GPU.
void requireDevice(Device d);

// The devices this process can run on: always Cpu, plus Cuda when usable.
std::vector<Device> availableDevices();

// Devices compiled into this binary (Cuda even when no GPU is present), so
// tests can report a skipped CUDA instance instead of silently omitting it.
std::vector<Device> compiledDevices();

// One line describing the device: name, memory, driver (for logs/metadata).
std::string describeDevice(Device d);

}  // namespace rime::core

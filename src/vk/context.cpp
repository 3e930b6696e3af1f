#include "vk/context.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#if defined(__SANITIZE_ADDRESS__)
#include <dlfcn.h>
#endif

#include "util/error.hpp"
#include "vk/check.hpp"

namespace vkslam::vk {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";
constexpr const char* kNoDeviceMessage =
    "no Vulkan device found: install a Vulkan driver (Debian package mesa-vulkan-drivers "
    "provides lavapipe, a CPU driver) and the loader (libvulkan1)";

DeviceType to_device_type(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return DeviceType::DiscreteGpu;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return DeviceType::IntegratedGpu;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return DeviceType::VirtualGpu;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return DeviceType::Cpu;
    default:
      return DeviceType::Other;
  }
}

int preference(DeviceType type) {
  switch (type) {
    case DeviceType::DiscreteGpu:
      return 0;
    case DeviceType::IntegratedGpu:
      return 1;
    case DeviceType::VirtualGpu:
      return 2;
    case DeviceType::Other:
      return 3;
    case DeviceType::Cpu:
      return 4;
  }
  return 5;
}

std::optional<std::uint32_t> compute_queue_family(VkPhysicalDevice physical, bool* timestamps) {
  std::uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, families.data());
  std::optional<std::uint32_t> any;
  for (std::uint32_t i = 0; i < count; ++i) {
    if ((families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) == 0) {
      continue;
    }
    if (families[i].timestampValidBits > 0) {
      *timestamps = true;
      return i;
    }
    if (!any) {
      any = i;
    }
  }
  *timestamps = false;
  return any;
}

DeviceInfo describe(VkPhysicalDevice physical, std::uint32_t index) {
  VkPhysicalDeviceDriverProperties driver{};
  driver.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES;
  VkPhysicalDeviceSubgroupProperties subgroup{};
  subgroup.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES;
  subgroup.pNext = &driver;
  VkPhysicalDeviceProperties2 properties{};
  properties.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2;
  VkPhysicalDeviceProperties basic{};
  vkGetPhysicalDeviceProperties(physical, &basic);
  const bool has_1_2 = basic.apiVersion >= VK_API_VERSION_1_2;
  if (has_1_2) {
    properties.pNext = &subgroup;
    vkGetPhysicalDeviceProperties2(physical, &properties);
  } else {
    properties.properties = basic;
  }
  const VkPhysicalDeviceLimits& limits = properties.properties.limits;

  DeviceInfo info;
  info.index = index;
  info.name = properties.properties.deviceName;
  info.type = to_device_type(properties.properties.deviceType);
  info.api_version = properties.properties.apiVersion;
  if (has_1_2) {
    info.driver_name = driver.driverName;
    info.driver_info = driver.driverInfo;
    info.subgroup_size = subgroup.subgroupSize;
  }
  info.max_shared_memory_bytes = limits.maxComputeSharedMemorySize;
  info.max_workgroup_invocations = limits.maxComputeWorkGroupInvocations;
  for (int i = 0; i < 3; ++i) {
    info.max_workgroup_count[i] = limits.maxComputeWorkGroupCount[i];
  }
  info.max_storage_buffer_range = limits.maxStorageBufferRange;
  info.max_push_constants_bytes = limits.maxPushConstantsSize;
  info.timestamp_period_ns = limits.timestampPeriod;

  bool queue_timestamps = false;
  const auto family = compute_queue_family(physical, &queue_timestamps);
  info.timestamps = queue_timestamps && limits.timestampPeriod > 0;
  info.usable = has_1_2 && family.has_value();

  VkPhysicalDeviceMemoryProperties memory{};
  vkGetPhysicalDeviceMemoryProperties(physical, &memory);
  for (std::uint32_t h = 0; h < memory.memoryHeapCount; ++h) {
    if (memory.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) {
      info.device_local_bytes =
          std::max<std::uint64_t>(info.device_local_bytes, memory.memoryHeaps[h].size);
    }
  }
  // The first device-local type is the one buffers get; staging is skipped if it is mappable.
  for (std::uint32_t t = 0; t < memory.memoryTypeCount; ++t) {
    const VkMemoryPropertyFlags flags = memory.memoryTypes[t].propertyFlags;
    if (flags & VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT) {
      info.device_local_host_visible = (flags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) &&
                                       (flags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
      break;
    }
  }
  return info;
}

VkInstance create_instance(bool validation, VkDebugUtilsMessengerCreateInfoEXT* messenger_info) {
  VkApplicationInfo app{};
  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.pApplicationName = "vkslam";
  app.applicationVersion = VK_MAKE_VERSION(0, 1, 0);
  app.pEngineName = "vkslam";
  app.apiVersion = VK_API_VERSION_1_2;

  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  VkValidationFeatureEnableEXT enables[] = {
      VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
  VkValidationFeaturesEXT features{};
  features.sType = VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT;
  features.enabledValidationFeatureCount = 1;
  features.pEnabledValidationFeatures = enables;

  VkInstanceCreateInfo create{};
  create.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  create.pApplicationInfo = &app;
  if (validation) {
    std::uint32_t count = 0;
    vkEnumerateInstanceLayerProperties(&count, nullptr);
    std::vector<VkLayerProperties> available(count);
    vkEnumerateInstanceLayerProperties(&count, available.data());
    const bool found = std::any_of(available.begin(), available.end(), [](const auto& layer) {
      return std::strcmp(layer.layerName, kValidationLayer) == 0;
    });
    if (!found) {
      throw Error(
          "VKSLAM_VALIDATION=1 but the Khronos validation layer is not installed (Debian "
          "package vulkan-validationlayers)");
    }
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    // Chained so that instance creation itself is checked; the real messenger comes after.
    features.pNext = messenger_info;
    create.pNext = &features;
  }
  create.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
  create.ppEnabledLayerNames = layers.data();
  create.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
  create.ppEnabledExtensionNames = extensions.data();

  VkInstance instance = VK_NULL_HANDLE;
  const VkResult result = vkCreateInstance(&create, nullptr, &instance);
  if (result == VK_ERROR_INCOMPATIBLE_DRIVER) {
    throw Error(kNoDeviceMessage);
  }
  check(result, "vkCreateInstance");
  return instance;
}

std::vector<VkPhysicalDevice> physical_devices(VkInstance instance) {
  std::uint32_t count = 0;
  const VkResult result = vkEnumeratePhysicalDevices(instance, &count, nullptr);
  if (result != VK_SUCCESS || count == 0) {
    throw Error(kNoDeviceMessage);
  }
  std::vector<VkPhysicalDevice> devices(count);
  check(vkEnumeratePhysicalDevices(instance, &count, devices.data()), "vkEnumeratePhysicalDevices");
  return devices;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string device_list(const std::vector<DeviceInfo>& infos) {
  std::string list;
  for (const DeviceInfo& info : infos) {
    list += (list.empty() ? "" : ", ") + std::to_string(info.index) + ": " + info.name;
  }
  return list;
}

std::uint32_t choose_device(const std::vector<DeviceInfo>& infos,
                            const std::optional<std::string>& selector) {
  if (selector && !selector->empty()) {
    const bool is_index = std::all_of(selector->begin(), selector->end(),
                                      [](unsigned char c) { return std::isdigit(c); });
    for (const DeviceInfo& info : infos) {
      const bool match = is_index ? std::to_string(info.index) == *selector
                                  : lower(info.name).find(lower(*selector)) != std::string::npos;
      if (match) {
        if (!info.usable) {
          throw Error("VKSLAM_DEVICE=" + *selector + " selects '" + info.name +
                      "', which lacks Vulkan 1.2 or a compute queue");
        }
        return info.index;
      }
    }
    throw Error("VKSLAM_DEVICE=" + *selector + " matches no Vulkan device (have " +
                device_list(infos) + ")");
  }
  std::optional<std::uint32_t> best;
  for (const DeviceInfo& info : infos) {
    if (info.usable && (!best || preference(info.type) < preference(infos[*best].type))) {
      best = info.index;
    }
  }
  if (!best) {
    throw Error("no Vulkan device with Vulkan 1.2 and a compute queue (have " + device_list(infos) +
                ")");
  }
  return *best;
}

}  // namespace

const char* device_type_name(DeviceType type) {
  switch (type) {
    case DeviceType::DiscreteGpu:
      return "discrete GPU";
    case DeviceType::IntegratedGpu:
      return "integrated GPU";
    case DeviceType::VirtualGpu:
      return "virtual GPU";
    case DeviceType::Cpu:
      return "CPU";
    case DeviceType::Other:
      return "other";
  }
  return "other";
}

ContextOptions ContextOptions::from_environment() {
  ContextOptions options;
  if (const char* v = std::getenv("VKSLAM_VALIDATION")) {
    options.validation = std::strcmp(v, "") != 0 && std::strcmp(v, "0") != 0;
  }
  if (const char* s = std::getenv("VKSLAM_FORCE_STAGING")) {
    options.force_staging = std::strcmp(s, "") != 0 && std::strcmp(s, "0") != 0;
  }
  if (const char* d = std::getenv("VKSLAM_DEVICE")) {
    options.device = d;
  }
  return options;
}

std::vector<DeviceInfo> list_devices() {
  VkInstance instance = create_instance(false, nullptr);
  std::vector<DeviceInfo> infos;
  try {
    const auto devices = physical_devices(instance);
    for (std::uint32_t i = 0; i < devices.size(); ++i) {
      infos.push_back(describe(devices[i], i));
    }
  } catch (...) {
    vkDestroyInstance(instance, nullptr);
    throw;
  }
  vkDestroyInstance(instance, nullptr);
  return infos;
}

VKAPI_ATTR VkBool32 VKAPI_CALL Context::debug_callback(
    VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT,
    const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* self = static_cast<Context*>(user);
  if (severity < VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
    return VK_FALSE;
  }
  ++self->validation_messages_;
  const std::string_view message = data && data->pMessage ? data->pMessage : "(no message)";
  if (self->options_.on_validation_message) {
    self->options_.on_validation_message(message);
  } else {
    std::fprintf(stderr, "[vulkan validation] %.*s\n", static_cast<int>(message.size()),
                 message.data());
  }
  return VK_FALSE;
}

#if defined(__SANITIZE_ADDRESS__)
// Under `make test-asan` only: the loader unloads the driver and the layers when the instance
// goes away, and LeakSanitizer, which reports at exit, can then no longer name the library that
// made an allocation ("<unknown module>"), so the suppressions in tools/sanitizers/lsan.supp,
// which match library names, could not apply. Loading them once more, never to be unloaded and
// without exporting their symbols, keeps them named. A library that is not installed is skipped.
static void keep_vulkan_libraries_loaded() {
  static const bool loaded = [] {
    for (const char* library : {"libvulkan_lvp.so", "libVkLayer_khronos_validation.so"}) {
      dlopen(library, RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    }
    return true;
  }();
  (void)loaded;
}
#endif

Context::Context(ContextOptions options) : options_(std::move(options)) {
#if defined(__SANITIZE_ADDRESS__)
  keep_vulkan_libraries_loaded();
#endif
  validation_ = options_.validation;
  VkDebugUtilsMessengerCreateInfoEXT messenger_info{};
  messenger_info.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT;
  messenger_info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                   VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                               VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                               VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  messenger_info.pfnUserCallback = &Context::debug_callback;
  messenger_info.pUserData = this;

  if (validation_) {
    // Without a driver the loader's own complaints would reach the messenger as validation
    // messages; find out first, without the layer, so that case stays one clear error.
    list_devices();
  }
  instance_ = create_instance(validation_, &messenger_info);
  try {
    if (validation_) {
      auto create_messenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
      if (!create_messenger) {
        throw Error("the validation layer does not provide VK_EXT_debug_utils");
      }
      check(create_messenger(instance_, &messenger_info, nullptr, &messenger_),
            "vkCreateDebugUtilsMessengerEXT");
    }

    const auto devices = physical_devices(instance_);
    std::vector<DeviceInfo> infos;
    for (std::uint32_t i = 0; i < devices.size(); ++i) {
      infos.push_back(describe(devices[i], i));
    }
    const std::uint32_t chosen = choose_device(infos, options_.device);
    physical_device_ = devices[chosen];
    info_ = infos[chosen];
    bool timestamps = false;
    queue_family_ = *compute_queue_family(physical_device_, &timestamps);
    vkGetPhysicalDeviceMemoryProperties(physical_device_, &memory_properties_);

    // Optional features that later kernels use where the device has them.
    VkPhysicalDeviceVulkan12Features supported12{};
    supported12.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES;
    VkPhysicalDeviceFeatures2 supported{};
    supported.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2;
    supported.pNext = &supported12;
    vkGetPhysicalDeviceFeatures2(physical_device_, &supported);

    VkPhysicalDeviceVulkan12Features enabled12{};
    enabled12.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES;
    enabled12.storageBuffer8BitAccess = supported12.storageBuffer8BitAccess;
    enabled12.shaderInt8 = supported12.shaderInt8;
    enabled12.scalarBlockLayout = supported12.scalarBlockLayout;
    VkPhysicalDeviceFeatures2 enabled{};
    enabled.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2;
    enabled.pNext = &enabled12;
    enabled.features.shaderInt64 = supported.features.shaderInt64;
    enabled.features.shaderFloat64 = supported.features.shaderFloat64;
    enabled.features.shaderInt16 = supported.features.shaderInt16;

    const float priority = 1.0f;
    VkDeviceQueueCreateInfo queue_info{};
    queue_info.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
    queue_info.queueFamilyIndex = queue_family_;
    queue_info.queueCount = 1;
    queue_info.pQueuePriorities = &priority;
    VkDeviceCreateInfo device_info{};
    device_info.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
    device_info.pNext = &enabled;
    device_info.queueCreateInfoCount = 1;
    device_info.pQueueCreateInfos = &queue_info;
    check(vkCreateDevice(physical_device_, &device_info, nullptr, &device_),
          "vkCreateDevice(" + info_.name + ")");
    vkGetDeviceQueue(device_, queue_family_, 0, &queue_);

    VkCommandPoolCreateInfo pool_info{};
    pool_info.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
    pool_info.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pool_info.queueFamilyIndex = queue_family_;
    check(vkCreateCommandPool(device_, &pool_info, nullptr, &command_pool_), "vkCreateCommandPool");
    VkFenceCreateInfo fence_info{};
    fence_info.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
    check(vkCreateFence(device_, &fence_info, nullptr, &fence_), "vkCreateFence");
  } catch (...) {
    release();
    throw;
  }
}

Context::~Context() {
  release();
}

void Context::release() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    if (fence_) {
      vkDestroyFence(device_, fence_, nullptr);
    }
    if (command_pool_) {
      vkDestroyCommandPool(device_, command_pool_, nullptr);
    }
    vkDestroyDevice(device_, nullptr);
  }
  if (messenger_) {
    auto destroy_messenger = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy_messenger) {
      destroy_messenger(instance_, messenger_, nullptr);
    }
  }
  if (instance_) {
    vkDestroyInstance(instance_, nullptr);
  }
  fence_ = VK_NULL_HANDLE;
  command_pool_ = VK_NULL_HANDLE;
  device_ = VK_NULL_HANDLE;
  messenger_ = VK_NULL_HANDLE;
  instance_ = VK_NULL_HANDLE;
}

std::optional<std::uint32_t> Context::find_memory_type(std::uint32_t type_bits,
                                                       VkMemoryPropertyFlags required,
                                                       VkMemoryPropertyFlags preferred) const {
  std::optional<std::uint32_t> fallback;
  for (std::uint32_t i = 0; i < memory_properties_.memoryTypeCount; ++i) {
    const VkMemoryPropertyFlags flags = memory_properties_.memoryTypes[i].propertyFlags;
    if ((type_bits & (1u << i)) == 0 || (flags & required) != required) {
      continue;
    }
    if ((flags & preferred) == preferred) {
      return i;
    }
    if (!fallback) {
      fallback = i;
    }
  }
  return fallback;
}

VkMemoryPropertyFlags Context::memory_type_flags(std::uint32_t index) const {
  return memory_properties_.memoryTypes[index].propertyFlags;
}

void Context::submit_now(const std::function<void(VkCommandBuffer)>& record) {
  VkCommandBufferAllocateInfo alloc{};
  alloc.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
  alloc.commandPool = command_pool_;
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  check(vkAllocateCommandBuffers(device_, &alloc, &cmd), "vkAllocateCommandBuffers");
  VkCommandBufferBeginInfo begin{};
  begin.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  try {
    check(vkBeginCommandBuffer(cmd, &begin), "vkBeginCommandBuffer");
    record(cmd);
    check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
    submit_and_wait(cmd);
  } catch (...) {
    vkFreeCommandBuffers(device_, command_pool_, 1, &cmd);
    throw;
  }
  vkFreeCommandBuffers(device_, command_pool_, 1, &cmd);
}

void Context::submit_and_wait(VkCommandBuffer command_buffer) {
  VkSubmitInfo submit{};
  submit.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &command_buffer;
  check(vkResetFences(device_, 1, &fence_), "vkResetFences");
  check(vkQueueSubmit(queue_, 1, &submit, fence_), "vkQueueSubmit");
  check(vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX), "vkWaitForFences");
}

}  // namespace vkslam::vk

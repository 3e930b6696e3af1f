#include "vk/kernel.hpp"

#include <dlfcn.h>
#include <link.h>

#include <cstdlib>
#include <utility>

#include "util/error.hpp"
#include "util/files.hpp"
#include "vk/check.hpp"
#include "vk/context.hpp"

namespace vkslam::vk {

namespace {

// The file this code was loaded from: libvkslam.so (or the Python module) when it is linked as a
// shared library, else the executable. dladdr names a shared object by its loaded path; the main
// program has an empty name in its link map, so /proc/self/exe names it.
std::filesystem::path binary_holding_this_code() {
  Dl_info info{};
  link_map* map = nullptr;
  if (dladdr1(reinterpret_cast<void*>(&binary_holding_this_code), &info,
              reinterpret_cast<void**>(&map), RTLD_DL_LINKMAP) != 0 &&
      map != nullptr && map->l_name != nullptr && map->l_name[0] != '\0') {
    return std::filesystem::weakly_canonical(map->l_name);
  }
  return util::executable_dir() / "executable";
}

}  // namespace

KernelDesc image_kernel_desc(std::string shader, std::uint32_t storage_buffers,
                             std::uint32_t local_x, std::uint32_t local_y) {
  KernelDesc desc;
  desc.shader = std::move(shader);
  desc.storage_buffers = storage_buffers;
  desc.workgroup_invocations = local_x * local_y;
  desc.spec.set(0, local_x).set(1, local_y);
  return desc;
}

std::filesystem::path shader_dir() {
  if (const char* dir = std::getenv("VKSLAM_SHADER_DIR"); dir && *dir) {
    return dir;
  }
  const std::filesystem::path binary = binary_holding_this_code();
  // The install layout (and the build tree's, which mirrors it): bin/ or lib/ beside share/.
  const bool in_library = binary.filename().string().rfind("lib", 0) == 0 &&
                          binary.filename().string().find(".so") != std::string::npos;
  // The two are one path unless the library directory is deeper, as Debian's multiarch
  // lib/x86_64-linux-gnu under /usr.
  // NOLINTNEXTLINE(bugprone-branch-clone)
  return binary.parent_path() / (in_library ? VKSLAM_LIB_TO_SHADERS : VKSLAM_BIN_TO_SHADERS);
}

Kernel::Kernel(Context& context, KernelDesc desc) : context_(&context), desc_(std::move(desc)) {
  const DeviceInfo& info = context.info();
  const std::string what = "kernel '" + desc_.shader + "'";
  if (desc_.bram_bytes > info.max_shared_memory_bytes) {
    throw Error(what + ": its Bram tier needs " + std::to_string(desc_.bram_bytes) +
                " bytes of shared memory; " + info.name + " has " +
                std::to_string(info.max_shared_memory_bytes) +
                " (maxComputeSharedMemorySize): lower the tile, window or workgroup size that "
                "sets it");
  }
  if (desc_.workgroup_invocations > info.max_workgroup_invocations) {
    throw Error(what + ": workgroup of " + std::to_string(desc_.workgroup_invocations) +
                " invocations exceeds the device's " +
                std::to_string(info.max_workgroup_invocations) +
                " (maxComputeWorkGroupInvocations): lower the workgroup size");
  }
  if (desc_.push_constant_bytes > info.max_push_constants_bytes) {
    throw Error(what + ": " + std::to_string(desc_.push_constant_bytes) +
                " bytes of push constants exceed the device's " +
                std::to_string(info.max_push_constants_bytes));
  }

  const std::filesystem::path path = shader_dir() / (desc_.shader + ".spv");
  const std::vector<std::uint8_t> code = util::read_file(path);
  if (code.size() < 20 || code.size() % 4 != 0 ||
      *reinterpret_cast<const std::uint32_t*>(code.data()) != 0x07230203u) {
    throw Error(path.string() + ": not a SPIR-V module");
  }

  try {
    VkShaderModuleCreateInfo module_info{};
    module_info.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
    module_info.codeSize = code.size();
    module_info.pCode = reinterpret_cast<const std::uint32_t*>(code.data());
    check(vkCreateShaderModule(context.device(), &module_info, nullptr, &module_),
          what + ": vkCreateShaderModule");

    std::vector<VkDescriptorSetLayoutBinding> bindings(desc_.storage_buffers);
    for (std::uint32_t i = 0; i < desc_.storage_buffers; ++i) {
      bindings[i].binding = i;
      bindings[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      bindings[i].descriptorCount = 1;
      bindings[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    }
    VkDescriptorSetLayoutCreateInfo set_info{};
    set_info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
    set_info.bindingCount = desc_.storage_buffers;
    set_info.pBindings = bindings.data();
    check(vkCreateDescriptorSetLayout(context.device(), &set_info, nullptr, &set_layout_),
          what + ": vkCreateDescriptorSetLayout");

    VkPushConstantRange push{};
    push.stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    push.size = desc_.push_constant_bytes;
    VkPipelineLayoutCreateInfo layout_info{};
    layout_info.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
    layout_info.setLayoutCount = 1;
    layout_info.pSetLayouts = &set_layout_;
    layout_info.pushConstantRangeCount = desc_.push_constant_bytes > 0 ? 1 : 0;
    layout_info.pPushConstantRanges = &push;
    check(vkCreatePipelineLayout(context.device(), &layout_info, nullptr, &layout_),
          what + ": vkCreatePipelineLayout");

    const auto& ids = desc_.spec.ids();
    std::vector<VkSpecializationMapEntry> entries(ids.size());
    for (std::size_t i = 0; i < ids.size(); ++i) {
      entries[i].constantID = ids[i];
      entries[i].offset = static_cast<std::uint32_t>(i * 4);
      entries[i].size = 4;
    }
    VkSpecializationInfo spec{};
    spec.mapEntryCount = static_cast<std::uint32_t>(entries.size());
    spec.pMapEntries = entries.data();
    spec.dataSize = desc_.spec.words().size() * 4;
    spec.pData = desc_.spec.words().data();

    VkComputePipelineCreateInfo pipeline_info{};
    pipeline_info.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
    pipeline_info.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    pipeline_info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    pipeline_info.stage.module = module_;
    pipeline_info.stage.pName = "main";
    pipeline_info.stage.pSpecializationInfo = entries.empty() ? nullptr : &spec;
    pipeline_info.layout = layout_;
    check(vkCreateComputePipelines(context.device(), VK_NULL_HANDLE, 1, &pipeline_info, nullptr,
                                   &pipeline_),
          what + ": vkCreateComputePipelines");
    ++context.live().kernels;
  } catch (...) {
    release();
    throw;
  }
}

Kernel::~Kernel() {
  release();
}

Kernel::Kernel(Kernel&& other) noexcept
    : context_(other.context_),
      desc_(std::move(other.desc_)),
      module_(std::exchange(other.module_, VK_NULL_HANDLE)),
      set_layout_(std::exchange(other.set_layout_, VK_NULL_HANDLE)),
      layout_(std::exchange(other.layout_, VK_NULL_HANDLE)),
      pipeline_(std::exchange(other.pipeline_, VK_NULL_HANDLE)) {}

void Kernel::release() {
  VkDevice device = context_->device();
  if (pipeline_) {
    vkDestroyPipeline(device, pipeline_, nullptr);
    --context_->live().kernels;
  }
  if (layout_) {
    vkDestroyPipelineLayout(device, layout_, nullptr);
  }
  if (set_layout_) {
    vkDestroyDescriptorSetLayout(device, set_layout_, nullptr);
  }
  if (module_) {
    vkDestroyShaderModule(device, module_, nullptr);
  }
  pipeline_ = VK_NULL_HANDLE;
  layout_ = VK_NULL_HANDLE;
  set_layout_ = VK_NULL_HANDLE;
  module_ = VK_NULL_HANDLE;
}

}  // namespace vkslam::vk

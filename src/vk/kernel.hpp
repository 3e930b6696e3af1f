#pragma once
// A compute kernel: one SPIR-V shader, its storage-buffer bindings, its push-constant block and
// its specialization constants (shapes known when the graph is built).
#include <vulkan/vulkan.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <type_traits>
#include <vector>

namespace vkslam::vk {

class Context;

// Specialization constants by constant_id; each value is 32 bits (int, uint, float or bool).
class SpecConstants {
 public:
  template <class T>
  SpecConstants& set(std::uint32_t id, T value) {
    static_assert(sizeof(T) == 4 && std::is_trivially_copyable_v<T>,
                  "specialization constants are 32-bit scalars");
    std::uint32_t word = 0;
    std::memcpy(&word, &value, 4);
    ids_.push_back(id);
    words_.push_back(word);
    return *this;
  }
  const std::vector<std::uint32_t>& ids() const { return ids_; }
  const std::vector<std::uint32_t>& words() const { return words_; }

 private:
  std::vector<std::uint32_t> ids_;
  std::vector<std::uint32_t> words_;
};

struct KernelDesc {
  std::string shader;                 // "<pipeline>/<kernel>", e.g. "synth/render_scene"
  std::uint32_t storage_buffers = 0;  // bindings 0..n-1 of set 0, all storage buffers
  std::uint32_t push_constant_bytes = 0;
  SpecConstants spec;
  std::uint32_t workgroup_invocations = 0;  // local_size_x*y*z, checked against the device
  std::uint32_t bram_bytes = 0;             // shared memory the shader declares: the Bram tier
};

// A kernel over an image (a 2-D grid) whose workgroup size is its specialization constants 0 (x)
// and 1 (y), as the image kernels declare it: `layout(local_size_x_id = 0, local_size_y_id = 1)`.
KernelDesc image_kernel_desc(std::string shader, std::uint32_t storage_buffers,
                             std::uint32_t local_x, std::uint32_t local_y);

// The folder of compiled shaders: VKSLAM_SHADER_DIR, else found relative to the binary that holds
// this code, in the install layout: <prefix>/lib/libvkslam.so or <prefix>/bin/<executable> ->
// <prefix>/share/vkslam/shaders (the build tree has the same layout).
std::filesystem::path shader_dir();

class Kernel {
 public:
  Kernel(Context& context, KernelDesc desc);
  ~Kernel();
  Kernel(Kernel&& other) noexcept;
  Kernel& operator=(Kernel&&) = delete;
  Kernel(const Kernel&) = delete;
  Kernel& operator=(const Kernel&) = delete;

  const KernelDesc& desc() const { return desc_; }
  const std::string& name() const { return desc_.shader; }
  VkPipeline pipeline() const { return pipeline_; }
  VkPipelineLayout layout() const { return layout_; }
  VkDescriptorSetLayout set_layout() const { return set_layout_; }

 private:
  void release();

  Context* context_;
  KernelDesc desc_;
  VkShaderModule module_ = VK_NULL_HANDLE;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
};

}  // namespace vkslam::vk

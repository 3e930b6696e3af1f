#include "pipelines/kfusion/marching_cubes.hpp"

#include <algorithm>
#include <string>

#include "util/error.hpp"
#include "vk/kernel.hpp"

namespace vkslam::kfusion {
namespace {

// The triangle table of Paul Bourke's "Polygonising a scalar field" (Cory Gene Bloyd's table),
// transcribed: for case c (bit i set where corner i is inside), its triangles' cell edges as hex
// digits, three a triangle. With kCubeCorners and kCubeEdges above (Bourke's numbering), every
// case uses exactly its cut edges and neighbouring cells agree on every shared face; the tests
// check both, and that the meshes it makes are closed.
constexpr const char* kTriangleTable[256] = {"",
                                             "083",
                                             "019",
                                             "183981",
                                             "12a",
                                             "08312a",
                                             "92a029",
                                             "2832a8a98",
                                             "3b2",
                                             "0b28b0",
                                             "19023b",
                                             "1b219b98b",
                                             "3a1ba3",
                                             "0a108a8ba",
                                             "3903b9ba9",
                                             "98aa8b",
                                             "478",
                                             "430734",
                                             "019847",
                                             "419471731",
                                             "12a847",
                                             "34730412a",
                                             "92a902847",
                                             "2a9297273794",
                                             "8473b2",
                                             "b47b24204",
                                             "90184723b",
                                             "47b94b9b2921",
                                             "3a13ba784",
                                             "1ba14b1047b4",
                                             "47890b9bab03",
                                             "47b4b99ba",
                                             "954",
                                             "954083",
                                             "054150",
                                             "854835315",
                                             "12a954",
                                             "30812a495",
                                             "52a542402",
                                             "2a5325354348",
                                             "95423b",
                                             "0b208b495",
                                             "05401523b",
                                             "21525828b485",
                                             "a3ba13954",
                                             "4950818a18ba",
                                             "54050b5bab03",
                                             "54858aa8b",
                                             "978579",
                                             "930953573",
                                             "078017157",
                                             "153357",
                                             "978957a12",
                                             "a12950530573",
                                             "802825857a52",
                                             "2a5253357",
                                             "7957893b2",
                                             "95797292027b",
                                             "23b018178157",
                                             "b21b17715",
                                             "958857a13a3b",
                                             "5705097b010aba0",
                                             "ba0b03a50807570",
                                             "ba57b5",
                                             "a65",
                                             "0835a6",
                                             "9015a6",
                                             "1831985a6",
                                             "165261",
                                             "165126308",
                                             "965906026",
                                             "598582526328",
                                             "23ba65",
                                             "b08b20a65",
                                             "01923b5a6",
                                             "5a61929b298b",
                                             "63b653513",
                                             "08b0b50515b6",
                                             "3b6036065059",
                                             "65969bb98",
                                             "5a6478",
                                             "43047365a",
                                             "1905a6847",
                                             "a65197173794",
                                             "612651478",
                                             "125526304347",
                                             "847905065026",
                                             "739794329596269",
                                             "3b2784a65",
                                             "5a647242027b",
                                             "01947823b5a6",
                                             "9219b294b7b45a6",
                                             "8473b53515b6",
                                             "51b5b610b7b404b",
                                             "059065036b63847",
                                             "65969b4797b9",
                                             "a4964a",
                                             "4a649a083",
                                             "a01a60640",
                                             "83181686461a",
                                             "149124264",
                                             "308129249264",
                                             "024426",
                                             "832824426",
                                             "a49a64b23",
                                             "08228b49a4a6",
                                             "3b201606461a",
                                             "64161a48121b8b1",
                                             "964936913b63",
                                             "8b1810b61914641",
                                             "3b6360064",
                                             "648b68",
                                             "7a678a89a",
                                             "0730a709a67a",
                                             "a671a7178180",
                                             "a67a71173",
                                             "126168189867",
                                             "269291679093739",
                                             "780706602",
                                             "732672",
                                             "23ba68a89867",
                                             "20727b09767a9a7",
                                             "1801781a767a23b",
                                             "b21b17a61671",
                                             "896867916b63136",
                                             "091b67",
                                             "7807063b0b60",
                                             "7b6",
                                             "76b",
                                             "308b76",
                                             "019b76",
                                             "819831b76",
                                             "a126b7",
                                             "12a3086b7",
                                             "2902a96b7",
                                             "6b72a3a83a98",
                                             "723627",
                                             "708760620",
                                             "276237019",
                                             "162186198876",
                                             "a76a17137",
                                             "a7617a187108",
                                             "03707a0a96a7",
                                             "76a7a88a9",
                                             "684b86",
                                             "36b306046",
                                             "86b846901",
                                             "946963931b36",
                                             "6846b82a1",
                                             "12a30b06b046",
                                             "4b846b0292a9",
                                             "a93a32943b36463",
                                             "823842462",
                                             "042462",
                                             "190234246438",
                                             "194142246",
                                             "8138618466a1",
                                             "a10a06604",
                                             "4634386a3039a93",
                                             "a946a4",
                                             "49576b",
                                             "083495b76",
                                             "50154076b",
                                             "b76834354315",
                                             "954a1276b",
                                             "6b712a083495",
                                             "76b54a42a402",
                                             "348354325a52b76",
                                             "723762549",
                                             "954086062687",
                                             "362376150540",
                                             "628687218485158",
                                             "954a16176137",
                                             "16a176107870954",
                                             "40a4a503a6a737a",
                                             "76a7a854a48a",
                                             "6956b9b89",
                                             "36b063056095",
                                             "0b805b01556b",
                                             "6b3635531",
                                             "12a95b9b8b56",
                                             "0b306b09656912a",
                                             "b85b56805a52025",
                                             "6b36352a3a53",
                                             "589528562382",
                                             "956960062",
                                             "158180568382628",
                                             "156216",
                                             "13616a386569896",
                                             "a10a06950560",
                                             "03856a",
                                             "a56",
                                             "b5a75b",
                                             "b5ab75830",
                                             "5b75ab190",
                                             "a75ab7981831",
                                             "b12b71751",
                                             "08312717572b",
                                             "9759279022b7",
                                             "75272b592328982",
                                             "25a235375",
                                             "820852875a25",
                                             "9015a35373a2",
                                             "982921872a25752",
                                             "135375",
                                             "087071175",
                                             "903935537",
                                             "987597",
                                             "5845a8ab8",
                                             "5045b05abb30",
                                             "01984a8aba45",
                                             "ab4a45b34941314",
                                             "2512852b8458",
                                             "04b0b345b2b151b",
                                             "0250592b5458b85",
                                             "9452b3",
                                             "25a352345384",
                                             "5a2524420",
                                             "3a235a385458019",
                                             "5a2524192942",
                                             "845853351",
                                             "045105",
                                             "845853905035",
                                             "945",
                                             "4b749b9ab",
                                             "0834979b79ab",
                                             "1ab1b414074b",
                                             "3143481a474bab4",
                                             "4b79b492b912",
                                             "9749b791b2b1083",
                                             "b74b42240",
                                             "b74b42834324",
                                             "29a279237749",
                                             "9a7974a27870207",
                                             "37a3a274a1a040a",
                                             "1a2874",
                                             "491417713",
                                             "491417081871",
                                             "403743",
                                             "487",
                                             "9a8ab8",
                                             "30939bb9a",
                                             "01a0a88ab",
                                             "31ab3a",
                                             "12b1b99b8",
                                             "30939b1292b9",
                                             "02b80b",
                                             "32b",
                                             "23828aa89",
                                             "9a2092",
                                             "23828a0181a8",
                                             "1a2",
                                             "138918",
                                             "091",
                                             "038",
                                             ""};

constexpr std::uint32_t kLocalX = 64;       // every kernel but scan
constexpr std::uint32_t kScanLocalX = 256;  // scan: one workgroup
// A voxel's code holds its first vertex within its column in 12 bits (3 * 1024 - 3 at most), and
// a vertex's edge is its voxel index << 2 | axis in 32 bits.
constexpr std::uint32_t kMaxResolution = 1024;
constexpr std::uint32_t kMaxGroupsX = 32768;

int hex_digit(char c) {
  return c <= '9' ? c - '0' : c - 'a' + 10;
}

std::array<CubeCase, 256> parse_table() {
  std::array<CubeCase, 256> cases{};
  for (std::uint32_t c = 0; c < 256; ++c) {
    const std::string_view row = kTriangleTable[c];
    cases[c].count = static_cast<std::uint32_t>(row.size() / 3);
    for (std::size_t i = 0; i < row.size(); ++i) {
      cases[c].edges[i] = static_cast<std::uint8_t>(hex_digit(row[i]));
    }
  }
  return cases;
}

// The table buffer the shaders read (std430 uint[]):
//   [2c], [2c + 1]  case c: its triangles' edges as nibbles 0..14 (8 in the first word, 7 in the
//                   second), the triangle count in bits 28..31 of the second
//   [512 + e]       cell edge e: bits 0..2 the offset (x, y, z) of the voxel that owns it from
//                   the cell's first voxel, bits 3..4 its axis (0 x, 1 y, 2 z)
constexpr std::uint32_t kEdgeInfoOffset = 512;
constexpr std::uint32_t kTableWords = kEdgeInfoOffset + 12;

std::vector<std::uint32_t> packed_tables() {
  std::vector<std::uint32_t> words(kTableWords, 0);
  for (std::uint32_t c = 0; c < 256; ++c) {
    const CubeCase& k = cube_case_triangles(c);
    for (std::uint32_t n = 0; n < 3 * k.count; ++n) {
      words[2 * c + n / 8] |= std::uint32_t{k.edges[n]} << (4 * (n % 8));
    }
    words[2 * c + 1] |= k.count << 28;
  }
  for (std::uint32_t e = 0; e < 12; ++e) {
    const glm::ivec3 a = kCubeCorners[kCubeEdges[e][0]];
    const glm::ivec3 b = kCubeCorners[kCubeEdges[e][1]];
    const glm::ivec3 owner = glm::min(a, b);
    std::uint32_t axis = 0;
    while (a[axis] == b[axis]) {
      ++axis;
    }
    words[kEdgeInfoOffset + e] = static_cast<std::uint32_t>(owner.x) |
                                 (static_cast<std::uint32_t>(owner.y) << 1) |
                                 (static_cast<std::uint32_t>(owner.z) << 2) | (axis << 3);
  }
  return words;
}

void check_volume(const VolumeDesc& desc) {
  if (desc.resolution < 2 || desc.resolution > kMaxResolution) {
    throw Error("kfusion marching cubes: volume resolution " + std::to_string(desc.resolution) +
                " is out of range (2..1024)");
  }
  if (!(desc.size_m > 0.0f)) {
    throw Error("kfusion marching cubes: volume size must be positive, not " +
                std::to_string(desc.size_m) + " m");
  }
}

vk::KernelDesc kernel_desc(const char* shader, const VolumeDesc& desc, std::uint32_t buffers,
                           bool size_too) {
  vk::KernelDesc k;
  k.shader = shader;
  k.storage_buffers = buffers;
  k.workgroup_invocations = kLocalX;
  k.spec.set(0, desc.resolution);
  if (size_too) {
    k.spec.set(1, desc.size_m);
  }
  return k;
}

// One invocation per item, as many as `items`: rows of kMaxGroupsX groups where one row is not
// enough (the shaders index items as x + y * groups along x * 64).
vk::Groups item_groups(std::uint64_t items) {
  const std::uint64_t groups = (items + kLocalX - 1) / kLocalX;
  const std::uint64_t x = std::min<std::uint64_t>(std::max<std::uint64_t>(groups, 1), kMaxGroupsX);
  return {static_cast<std::uint32_t>(x), static_cast<std::uint32_t>((groups + x - 1) / x), 1};
}

vk::KernelDesc scan_desc(const VolumeDesc& desc) {
  vk::KernelDesc k;
  k.shader = "kfusion/marching_cubes_scan";
  k.storage_buffers = 3;
  k.workgroup_invocations = kScanLocalX;
  k.bram_bytes = kScanLocalX * 12;  // partial sums (uvec2) and carry flags (uint)
  k.spec.set(0, desc.resolution * desc.resolution);
  return k;
}

std::size_t voxel_count(const VolumeDesc& desc) {
  const std::size_t r = desc.resolution;
  return r * r * r;
}

}  // namespace

const CubeCase& cube_case_triangles(std::uint32_t cube_case) {
  static const std::array<CubeCase, 256> cases = parse_table();
  return cases.at(cube_case);
}

struct MarchingCubes::Impl {
  Impl(vk::Context& context, const VolumeDesc& desc, const vk::Buffer& volume,
       MarchingCubesOptions options)
      : context(&context),
        desc(desc),
        volume(&volume),
        options(options),
        tables(context, "marching cubes tables", kTableWords * 4, vk::Tier::Dram),
        codes(context, "marching cubes voxel codes", voxel_count(desc) * 4, vk::Tier::Dram),
        column_counts(context, "marching cubes column counts",
                      std::size_t{desc.resolution} * desc.resolution * 16, vk::Tier::Dram),
        column_offsets(context, "marching cubes column offsets",
                       std::size_t{desc.resolution} * desc.resolution * 8, vk::Tier::Dram),
        totals(context, "marching cubes totals", 16, vk::Tier::Host),
        classify(context, kernel_desc("kfusion/marching_cubes_classify", desc, 4, false)),
        scan(context, scan_desc(desc)),
        compact(context, kernel_desc("kfusion/marching_cubes_compact", desc, 6, false)),
        vertices_kernel(context, kernel_desc("kfusion/marching_cubes_vertices", desc, 3, true)),
        triangles_kernel(context, kernel_desc("kfusion/marching_cubes_triangles", desc, 5, false)),
        count_graph(context, "marching cubes count") {
    const std::vector<std::uint32_t> words = packed_tables();
    tables.upload(std::span<const std::uint32_t>(words));
    // Classify: 4 columns an invocation.
    const vk::Groups quads{vk::groups_for(vk::groups_for(desc.resolution, 4), kLocalX),
                           desc.resolution, 1};
    count_graph.dispatch("kfusion/marching_cubes_classify", classify, quads)
        .read(0, volume)
        .read(1, tables)
        .write(2, codes)
        .write(3, column_counts);
    count_graph.dispatch("kfusion/marching_cubes_scan", scan, {1, 1, 1})
        .read(0, column_counts)
        .write(1, column_offsets)
        .write(2, totals)
        .bram(kScanLocalX * 12);
  }

  void ensure_capacity(std::uint64_t vertex_count, std::uint64_t triangle_count) {
    if (generate_graph && vertex_count <= vertex_capacity && triangle_count <= triangle_capacity) {
      return;
    }
    // A quarter more than this mesh needs, so a growing map rebuilds the graph rarely, but never
    // past what one buffer may hold where the mesh itself still fits.
    const std::uint64_t range = context->info().max_storage_buffer_range;
    auto grown = [range](std::uint64_t needed, std::uint64_t current, std::uint64_t item_bytes) {
      const std::uint64_t wanted = std::max(current, needed + needed / 4 + 1);
      return std::max(needed, std::min(wanted, range / item_bytes));
    };
    const std::uint64_t new_vertex_capacity =
        grown(vertex_count, vertex_capacity, sizeof(MeshVertex));
    const std::uint64_t new_triangle_capacity =
        grown(triangle_count, triangle_capacity, sizeof(glm::uvec3));
    generate_graph.reset();
    // The Buffer constructor names the buffer when the device cannot hold it.
    vertices = vk::Buffer(*context, "marching cubes vertices",
                          static_cast<std::size_t>(new_vertex_capacity) * sizeof(MeshVertex),
                          vk::Tier::Dram);
    triangles = vk::Buffer(*context, "marching cubes triangles",
                           static_cast<std::size_t>(new_triangle_capacity) * sizeof(glm::uvec3),
                           vk::Tier::Dram);
    vertex_capacity = new_vertex_capacity;
    triangle_capacity = new_triangle_capacity;
    generate_graph = std::make_unique<vk::Graph>(*context, "marching cubes generate");
    const vk::Groups columns{vk::groups_for(desc.resolution, kLocalX), desc.resolution, 1};
    generate_graph->dispatch("kfusion/marching_cubes_compact", compact, columns)
        .read(0, tables)
        .read(1, column_offsets)
        .read(2, codes)
        .write(3, vertices)
        .write(4, triangles)
        .read(5, column_counts);
    generate_graph
        ->dispatch("kfusion/marching_cubes_vertices", vertices_kernel, item_groups(vertex_capacity))
        .read(0, *volume)
        .read(1, totals)
        .read_write(2, vertices);
    generate_graph
        ->dispatch("kfusion/marching_cubes_triangles", triangles_kernel,
                   item_groups(triangle_capacity))
        .read(0, tables)
        .read(1, column_offsets)
        .read(2, codes)
        .read(3, totals)
        .read_write(4, triangles);
  }

  vk::Context* context;
  VolumeDesc desc;
  const vk::Buffer* volume;
  MarchingCubesOptions options;
  vk::Buffer tables, codes, column_counts, column_offsets, totals;
  vk::Kernel classify, scan, compact, vertices_kernel, triangles_kernel;
  vk::Graph count_graph;
  vk::Buffer vertices, triangles;
  std::uint64_t vertex_capacity = 0, triangle_capacity = 0;
  std::unique_ptr<vk::Graph> generate_graph;
  double last_ms = 0;
};

MarchingCubes::MarchingCubes(vk::Context& context, const VolumeDesc& desc, const vk::Buffer& volume,
                             MarchingCubesOptions options) {
  check_volume(desc);
  if (volume.size() != voxel_count(desc) * 4) {
    throw Error("kfusion marching cubes: buffer '" + volume.name() + "' holds " +
                std::to_string(volume.size()) + " bytes, not the " +
                std::to_string(voxel_count(desc) * 4) + " of a " + std::to_string(desc.resolution) +
                "^3 volume");
  }
  impl_ = std::make_unique<Impl>(context, desc, volume, options);
}

MarchingCubes::~MarchingCubes() = default;

Mesh MarchingCubes::extract() {
  Impl& m = *impl_;
  if (m.options.poison) {
    const std::uint32_t word = *m.options.poison;
    m.codes.fill(word);
    m.column_counts.fill(word);
    m.column_offsets.fill(word);
    m.totals.fill(word);
  }
  m.count_graph.run();
  m.last_ms = m.count_graph.last_run_ms();
  const std::vector<std::uint32_t> totals = m.totals.download_as<std::uint32_t>(4);
  const std::uint64_t vertex_count = totals[0];
  const std::uint64_t triangle_count = totals[1];
  const std::string volume_name =
      std::to_string(m.desc.resolution) + "^3 volume '" + m.volume->name() + "'";
  if (totals[2] != 0) {
    throw Error("kfusion marching cubes: the mesh of the " + volume_name +
                " has more than 2^32 - 1 vertices or triangles");
  }
  Mesh mesh;
  if (vertex_count == 0) {
    return mesh;
  }
  m.ensure_capacity(vertex_count, triangle_count);
  if (m.options.poison) {
    m.vertices.fill(*m.options.poison);
    m.triangles.fill(*m.options.poison);
  }
  m.generate_graph->run();
  m.last_ms += m.generate_graph->last_run_ms();
  mesh.vertices = m.vertices.download_as<MeshVertex>(static_cast<std::size_t>(vertex_count));
  mesh.triangles = m.triangles.download_as<glm::uvec3>(static_cast<std::size_t>(triangle_count));
  return mesh;
}

std::vector<const vk::Graph*> MarchingCubes::graphs() const {
  std::vector<const vk::Graph*> out{&impl_->count_graph};
  if (impl_->generate_graph) {
    out.push_back(impl_->generate_graph.get());
  }
  return out;
}

double MarchingCubes::last_run_ms() const {
  return impl_->last_ms;
}

Mesh extract_mesh(vk::Context& context, const VolumeDesc& desc,
                  std::span<const std::uint32_t> voxels) {
  check_volume(desc);
  if (voxels.size() != voxel_count(desc)) {
    throw Error("kfusion marching cubes: " + std::to_string(voxels.size()) + " voxels for a " +
                std::to_string(desc.resolution) + "^3 volume");
  }
  vk::Buffer volume(context, "kfusion volume", voxels.size_bytes(), vk::Tier::Dram);
  volume.upload(voxels);
  MarchingCubes cubes(context, desc, volume);
  return cubes.extract();
}

}  // namespace vkslam::kfusion

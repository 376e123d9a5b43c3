#include "semslam/mapping/map_io.h"

#include <cmath>
#include <cstring>
#include <fstream>

#include <fmt/format.h>

#include "semslam/core/file_util.h"

namespace semslam::mapping {

namespace {

constexpr char kMagic[16] = {'S', 'E', 'M', 'S', 'L', 'A', 'M', '_', 'T', 'S', 'D', 'F', '_', 'M', 'A', 'P'};
constexpr uint32_t kVersion = 1;

template <typename T>
void Put(std::ostream& out, const T& value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

template <typename T>
bool Get(std::istream& in, T* value) {
  in.read(reinterpret_cast<char*>(value), sizeof(T));
  return static_cast<bool>(in);
}

void PutVoxel(std::ostream& out, const TsdfVoxel& v) {
  Put(out, v.distance);
  Put(out, v.weight);
  Put(out, v.color_weight);
  out.write(reinterpret_cast<const char*>(v.rgb.data()), 3);
  Put(out, uint8_t{0});
}

bool GetVoxel(std::istream& in, TsdfVoxel* v) {
  uint8_t pad = 0;
  if (!Get(in, &v->distance) || !Get(in, &v->weight) || !Get(in, &v->color_weight)) return false;
  in.read(reinterpret_cast<char*>(v->rgb.data()), 3);
  return Get(in, &pad);
}

void PutSemantic(std::ostream& out, const SemanticVoxel& s) {
  for (float f : s.log_prob) Put(out, f);
  for (uint16_t l : s.label) Put(out, l);
  Put(out, s.floor_log_prob);
  Put(out, s.instance);
  Put(out, s.instance_votes);
  Put(out, s.observations);
}

bool GetSemantic(std::istream& in, SemanticVoxel* s) {
  for (float& f : s->log_prob)
    if (!Get(in, &f)) return false;
  for (uint16_t& l : s->label)
    if (!Get(in, &l)) return false;
  return Get(in, &s->floor_log_prob) && Get(in, &s->instance) && Get(in, &s->instance_votes) &&
         Get(in, &s->observations);
}

}  // namespace

Status SaveMap(const std::filesystem::path& path, const TsdfMap& map) {
  return AtomicWrite(
      path,
      [&](std::ostream& out) -> Status {
        out.write(kMagic, sizeof(kMagic));
        Put(out, kVersion);
        Put(out, static_cast<uint32_t>(kBlockSize));
        Put(out, map.voxel_size());
        Put(out, map.truncation_m());
        Put(out, static_cast<int32_t>(map.semantic_num_classes()));
        const std::vector<BlockIndex> order = map.SortedBlockIndices();
        Put(out, static_cast<uint64_t>(order.size()));
        for (const BlockIndex& bi : order) {
          const Block& b = *map.FindBlock(bi);
          Put(out, static_cast<int32_t>(bi.x));
          Put(out, static_cast<int32_t>(bi.y));
          Put(out, static_cast<int32_t>(bi.z));
          Put(out, static_cast<uint8_t>(b.semantic ? 1 : 0));
          for (const TsdfVoxel& v : b.voxels) PutVoxel(out, v);
          if (b.semantic)
            for (const SemanticVoxel& s : *b.semantic) PutSemantic(out, s);
        }
        if (!out) return IoError(fmt::format("{}: write failed", path.string()));
        return Status::Ok();
      },
      /*binary=*/true);
}

Expected<TsdfMap> LoadMap(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound(fmt::format("{}: cannot open map file", path.string()));
  const std::string name = path.string();
  char magic[16];
  in.read(magic, sizeof(magic));
  if (!in || std::memcmp(magic, kMagic, sizeof(kMagic)) != 0)
    return ParseError(name, 0, "not a semslam TSDF map (expected the magic 'SEMSLAM_TSDF_MAP')");
  uint32_t version = 0, block_size = 0;
  double voxel_size = 0, truncation = 0;
  int32_t classes = 0;
  uint64_t count = 0;
  if (!Get(in, &version) || !Get(in, &block_size) || !Get(in, &voxel_size) || !Get(in, &truncation) ||
      !Get(in, &classes) || !Get(in, &count))
    return ParseError(name, 0, "truncated header");
  if (version != kVersion)
    return ParseError(name, 0, fmt::format("unsupported map version {} (expected {})", version, kVersion));
  if (block_size != static_cast<uint32_t>(kBlockSize))
    return ParseError(name, 0, fmt::format("block size {} (this build uses {})", block_size, kBlockSize));
  if (!(voxel_size > 0.0) || !std::isfinite(voxel_size))
    return ParseError(name, 0, fmt::format("voxel size {} is not a positive finite number", voxel_size));
  if (!std::isfinite(truncation) || truncation < 0)
    return ParseError(name, 0, fmt::format("truncation {} is not a finite number >= 0", truncation));
  if (classes < 0) return ParseError(name, 0, fmt::format("semantic class count {} is negative", classes));
  // The block count against the bytes left, before any block is allocated.
  std::error_code ec;
  const uintmax_t file_size = std::filesystem::file_size(path, ec);
  constexpr uint64_t kMinBlockBytes = 13 + 16 * kVoxelsPerBlock;  // index, flag, TSDF voxels
  const uint64_t header_bytes = 16 + 4 + 4 + 8 + 8 + 4 + 8;
  if (!ec && file_size >= header_bytes && count > (file_size - header_bytes) / kMinBlockBytes)
    return ParseError(name, 0,
                      fmt::format("truncated or corrupt: {} blocks of at least {} bytes do not fit in the {} bytes "
                                  "after the header",
                                  count, kMinBlockBytes, file_size - header_bytes));
  TsdfMap map(voxel_size);
  map.set_truncation_m(truncation);
  map.set_semantic_num_classes(classes);
  for (uint64_t k = 0; k < count; ++k) {
    int32_t x, y, z;
    uint8_t has_semantic;
    if (!Get(in, &x) || !Get(in, &y) || !Get(in, &z) || !Get(in, &has_semantic))
      return ParseError(name, 0, fmt::format("truncated at block {} of {}", k, count));
    if (has_semantic > 1)
      return ParseError(name, 0, fmt::format("block {} of {}: semantic flag {} is not 0 or 1", k, count, has_semantic));
    const BlockIndex bi{x, y, z};
    if (map.FindBlock(bi) != nullptr)
      return ParseError(name, 0, fmt::format("block ({}, {}, {}) appears twice", x, y, z));
    Block* b = map.AllocateBlock(bi);
    for (TsdfVoxel& v : b->voxels) {
      if (!GetVoxel(in, &v)) return ParseError(name, 0, fmt::format("truncated in block {} of {}", k, count));
      if (!std::isfinite(v.distance) || !std::isfinite(v.weight) || !std::isfinite(v.color_weight))
        return ParseError(name, 0, fmt::format("block {} of {} has a non-finite voxel", k, count));
    }
    if (has_semantic) {
      b->EnsureSemantic();
      for (SemanticVoxel& s : *b->semantic)
        if (!GetSemantic(in, &s))
          return ParseError(name, 0, fmt::format("truncated in the semantic voxels of block {} of {}", k, count));
    }
  }
  char extra;
  if (in.read(&extra, 1)) return ParseError(name, 0, "trailing bytes after the last block");
  return map;
}

}  // namespace semslam::mapping

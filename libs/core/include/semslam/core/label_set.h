// LabelSet: the class ids, names and display colours of a labelling (CSV "id,name,r,g,b").
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "semslam/core/status.h"

namespace semslam {

struct LabelInfo {
  uint16_t id = 0;
  std::string name;
  std::array<uint8_t, 3> rgb{0, 0, 0};
};

class LabelSet {
 public:
  LabelSet() = default;

  // Fails on a duplicated id or name.
  Status Add(LabelInfo info);
  size_t size() const { return labels_.size(); }
  const std::vector<LabelInfo>& labels() const { return labels_; }
  const LabelInfo* FindById(uint16_t id) const;
  const LabelInfo* FindByName(const std::string& name) const;
  // Display colour of `id`; a deterministic hashed colour for ids not in the set.
  std::array<uint8_t, 3> Color(uint16_t id) const;

  // CSV with header "id,name,r,g,b"; '#' comments and blank lines allowed.
  static Expected<LabelSet> ReadCsv(const std::filesystem::path& path);
  static Expected<LabelSet> ParseCsv(const std::string& text, const std::string& source_name);
  std::string ToCsv() const;
  Status WriteCsv(const std::filesystem::path& path) const;  // atomic

 private:
  std::vector<LabelInfo> labels_;
};

// semslam's indoor label set, shared by the synthetic generator, the geometric structure
// labeller and the VOC/COCO mappings of the segmenters (docs/labels.md). Ids are stable.
namespace indoor {
enum : uint16_t {
  kUnknown = 0, kFloor = 1, kWall = 2, kCeiling = 3, kTable = 4, kChair = 5, kSofa = 6, kBed = 7,
  kCabinet = 8, kShelf = 9, kTvMonitor = 10, kDoor = 11, kWindow = 12, kPlant = 13, kPerson = 14,
  kBottle = 15, kLamp = 16, kPicture = 17, kAnimal = 18, kOtherObject = 19,
};
constexpr uint16_t kNumClasses = 20;
}  // namespace indoor
LabelSet IndoorLabelSet();

}  // namespace semslam

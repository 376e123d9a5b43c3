#include "semslam/core/label_set.h"

#include <algorithm>
#include <sstream>
#include <unordered_set>

#include "semslam/core/file_util.h"

namespace semslam {

Status LabelSet::Add(LabelInfo info) {
  if (FindById(info.id)) return InvalidArgument("label id " + std::to_string(info.id) + " is defined twice");
  if (FindByName(info.name)) return InvalidArgument("label name '" + info.name + "' is defined twice");
  labels_.push_back(std::move(info));
  return Status::Ok();
}

const LabelInfo* LabelSet::FindById(uint16_t id) const {
  for (const auto& l : labels_)
    if (l.id == id) return &l;
  return nullptr;
}

const LabelInfo* LabelSet::FindByName(const std::string& name) const {
  for (const auto& l : labels_)
    if (l.name == name) return &l;
  return nullptr;
}

std::array<uint8_t, 3> LabelSet::Color(uint16_t id) const {
  if (const LabelInfo* l = FindById(id)) return l->rgb;
  uint32_t h = static_cast<uint32_t>(id) * 2654435761u;
  return {static_cast<uint8_t>(64 + (h >> 24) % 192), static_cast<uint8_t>(64 + (h >> 16) % 192),
          static_cast<uint8_t>(64 + (h >> 8) % 192)};
}

Expected<LabelSet> LabelSet::ParseCsv(const std::string& text, const std::string& source) {
  LabelSet set;
  // Duplicates found in O(1) per line (ids are at most 65536, so the set stays small); Add()'s
  // linear search made a 65536-line file quadratic.
  std::unordered_set<uint16_t> ids;
  std::unordered_set<std::string> names;
  std::istringstream in(text);
  std::string line;
  long line_no = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = Trim(line);
    if (t.empty() || t[0] == '#') continue;
    // Count the fields before splitting, so a huge line is not split into a huge vector.
    const size_t num_fields = static_cast<size_t>(std::count(t.begin(), t.end(), ',')) + 1;
    if (!header_seen && Trim(t.substr(0, t.find(','))) == "id") {
      header_seen = true;
      continue;
    }
    if (num_fields != 5)
      return ParseError(source, line_no, "expected 5 fields 'id,name,r,g,b', found " + std::to_string(num_fields));
    auto fields = SplitString(t, ',');
    for (auto& f : fields) f = Trim(f);
    int64_t id, r, g, b;
    if (!ParseInt64(fields[0], &id) || id < 0 || id > 65535)
      return ParseError(source, line_no, "id '" + fields[0] + "' is not an integer in [0, 65535]");
    if (!ParseInt64(fields[2], &r) || !ParseInt64(fields[3], &g) || !ParseInt64(fields[4], &b) || r < 0 || r > 255 ||
        g < 0 || g > 255 || b < 0 || b > 255)
      return ParseError(source, line_no, "colour must be three integers in [0, 255]");
    if (fields[1].empty()) return ParseError(source, line_no, "empty label name");
    if (!ids.insert(static_cast<uint16_t>(id)).second)
      return ParseError(source, line_no, "label id " + std::to_string(id) + " is defined twice");
    if (!names.insert(fields[1]).second)
      return ParseError(source, line_no, "label name '" + fields[1] + "' is defined twice");
    set.labels_.push_back({static_cast<uint16_t>(id), fields[1],
                           {static_cast<uint8_t>(r), static_cast<uint8_t>(g), static_cast<uint8_t>(b)}});
  }
  return set;
}

Expected<LabelSet> LabelSet::ReadCsv(const std::filesystem::path& path) {
  SEMSLAM_ASSIGN_OR_RETURN(std::string text, ReadFileToString(path));
  return ParseCsv(text, path.string());
}

std::string LabelSet::ToCsv() const {
  std::ostringstream out;
  out << "id,name,r,g,b\n";
  for (const auto& l : labels_)
    out << l.id << ',' << l.name << ',' << int(l.rgb[0]) << ',' << int(l.rgb[1]) << ',' << int(l.rgb[2]) << '\n';
  return out.str();
}

Status LabelSet::WriteCsv(const std::filesystem::path& path) const { return AtomicWriteString(path, ToCsv()); }

LabelSet IndoorLabelSet() {
  static const LabelInfo kLabels[] = {
      {indoor::kUnknown, "unknown", {0, 0, 0}},         {indoor::kFloor, "floor", {152, 223, 138}},
      {indoor::kWall, "wall", {174, 199, 232}},         {indoor::kCeiling, "ceiling", {78, 71, 183}},
      {indoor::kTable, "table", {255, 152, 150}},       {indoor::kChair, "chair", {188, 189, 34}},
      {indoor::kSofa, "sofa", {140, 86, 75}},           {indoor::kBed, "bed", {255, 187, 120}},
      {indoor::kCabinet, "cabinet", {31, 119, 180}},    {indoor::kShelf, "shelf", {148, 103, 189}},
      {indoor::kTvMonitor, "tv_monitor", {23, 190, 207}}, {indoor::kDoor, "door", {214, 39, 40}},
      {indoor::kWindow, "window", {197, 176, 213}},     {indoor::kPlant, "plant", {44, 160, 44}},
      {indoor::kPerson, "person", {227, 119, 194}},     {indoor::kBottle, "bottle", {247, 182, 210}},
      {indoor::kLamp, "lamp", {219, 219, 141}},         {indoor::kPicture, "picture", {196, 156, 148}},
      {indoor::kAnimal, "animal", {255, 127, 14}},      {indoor::kOtherObject, "other_object", {82, 84, 163}},
  };
  LabelSet set;
  for (const auto& l : kLabels) (void)set.Add(l);
  return set;
}

}  // namespace semslam

// Datasets whose frames are numbered instead of stamped: 7-Scenes / 3DMatch, Replica (NICE-SLAM
// layout), Redwood. Frame number N gets t = N / 30 s (FrameNumberStamp).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <regex>

#include <nlohmann/json.hpp>

#include "semslam/core/file_util.h"
#include "semslam/io/trajectory_io.h"
#include "spec_source.h"

namespace semslam::datasets::internal {
namespace fs = std::filesystem;

namespace {

std::vector<fs::path> SortedEntries(const fs::path& dir) {
  std::vector<fs::path> v;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return v;
  for (const auto& e : fs::directory_iterator(dir, ec)) v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}

// Per-file pose problems of one kind (diagnostic code): how many, and the first one's message.
struct PoseErrors {
  std::map<std::string, std::pair<size_t, std::string>> by_code;
  void Add(const std::string& code, const std::string& message) {
    auto& e = by_code[code];
    if (e.first++ == 0) e.second = message;
  }
  // One error diagnostic per kind, naming the first bad file and the count. A bad pose is an
  // error, never a frame left without ground truth (whose pose a tool would then interpolate).
  void Report(SourceSpec* spec, const std::string& what) const {
    for (const auto& [code, e] : by_code)
      spec->Add(Severity::kError, code,
                e.second + (e.first > 1 ? " (and " + std::to_string(e.first - 1) + " more " + what + ")" : ""));
  }
};

// Parses 16 numbers (row-major 4x4; 12 for 3x4) into a camera-to-world pose; nullopt with the
// problem added to *errors when the file does not hold a finite rigid transform.
Expected<std::optional<Rigid3d>> ReadPoseMatrix(const fs::path& p, PoseErrors* errors) {
  SEMSLAM_ASSIGN_OR_RETURN(std::vector<double> v, ReadNumbers(p));
  if (v.size() != 16 && v.size() != 12)
    return ParseError(p.string(), 0, "expected a 4x4 matrix (16 numbers), found " + std::to_string(v.size()));
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (size_t k = 0; k < v.size(); ++k) m(k / 4, k % 4) = v[k];
  std::string code;
  const std::string problem = RigidTransformProblem(m, &code);
  if (!problem.empty()) {
    errors->Add(code, p.string() + ": " + problem + ", expected a finite rigid 4x4 camera-to-world matrix");
    return std::optional<Rigid3d>();
  }
  return std::optional<Rigid3d>(Rigid3d::FromMatrix(m));
}

Expected<Trajectory> TrajectoryFromFrames(const std::vector<FrameRecord>& frames,
                                          const std::vector<std::optional<Rigid3d>>& gt) {
  std::vector<StampedPose> poses;
  for (size_t i = 0; i < frames.size(); ++i)
    if (gt[i]) poses.push_back({frames[i].t_ns, *gt[i]});
  return Trajectory::FromUnsorted(std::move(poses));
}

bool Is7ScenesName(const fs::path& dir) {
  static const std::regex re("7-?scenes|(^|[^a-z])(chess|fire|heads|office|pumpkin|redkitchen|stairs)$");
  for (const auto& part : fs::absolute(dir).lexically_normal()) {
    const std::string s = LowerCase(part.string());
    if (std::regex_search(s, re)) return true;
  }
  return false;
}

}  // namespace

Status LoadSevenScenes(const fs::path& root, const OpenOptions& options, const std::string& layout, SourceSpec* spec) {
  spec->root = root;
  fs::path dir = root;
  if (!HasFrameFiles7Scenes(root)) {
    std::vector<fs::path> seqs;
    for (const auto& p : SortedEntries(root))
      if (HasFrameFiles7Scenes(p)) seqs.push_back(p);
    if (seqs.empty()) return NotFound(root.string() + ": no frame-XXXXXX.color.{png,jpg} files (7-Scenes/3DMatch)");
    dir = seqs.front();
    if (seqs.size() > 1)
      spec->Add(Severity::kWarning, "several_sequences",
                root.string() + " holds " + std::to_string(seqs.size()) + " sequences; reading " +
                    dir.filename().string() + " (pass a sequence folder to read another)");
  }

  // Intrinsics: camera-intrinsics.txt in the sequence folder or the scene folder above it.
  fs::path intr;
  for (const fs::path& p : {dir / "camera-intrinsics.txt", dir.parent_path() / "camera-intrinsics.txt"})
    if (intr.empty() && fs::exists(p)) intr = p;
  if (!intr.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(std::vector<double> k, ReadNumbers(intr));
    if (k.size() != 9)
      return ParseError(intr.string(), 0, "expected a 3x3 matrix (9 numbers), found " + std::to_string(k.size()));
    spec->camera = Camera::Pinhole(0, 0, k[0], k[4], k[2], k[5]);
  } else {
    spec->camera = Camera::Pinhole(0, 0, 585.0, 585.0, 320.0, 240.0);
    spec->Add(Severity::kInfo, "camera_defaulted",
              dir.string() + ": no camera-intrinsics.txt; using the 7-Scenes Kinect intrinsics 585/585/320/240");
  }
  spec->depth_units_per_metre = 1000.0;
  spec->invalid_raw = {0, 65535};

  std::string lay = layout;
  if (lay.empty() || lay == "auto")
    lay = (Is7ScenesName(dir) || (spec->camera.fx == 585.0 && spec->camera.fy == 585.0)) ? "7scenes" : "3dmatch";
  spec->layout = lay;
  // 7-Scenes depth is the raw Kinect depth camera, not registered to colour; 3DMatch's SUN3D /
  // analysis-by-synthesis sequences are registered.
  spec->depth_registered = lay != "7scenes";
  if (!spec->depth_registered)
    spec->Add(Severity::kInfo, "depth_not_registered",
              "7-Scenes depth is raw Kinect depth, not registered to the colour camera");

  static const std::regex frame_re("frame-([0-9]+)\\.color\\.(png|jpg|jpeg)");
  std::map<int64_t, fs::path> colors;
  for (const auto& p : SortedEntries(dir)) {
    std::smatch m;
    const std::string n = p.filename().string();
    if (std::regex_match(n, m, frame_re)) {
      SEMSLAM_ASSIGN_OR_RETURN(const int64_t num, ParseFrameNumber(m[1].str(), p));
      if (!colors.count(num) || p.extension() == ".png") colors[num] = p;
    }
  }
  PoseErrors pose_errors;
  for (const auto& [num, color] : colors) {
    const std::string stem = color.filename().string().substr(0, color.filename().string().find(".color."));
    FrameRecord r;
    r.t_ns = FrameNumberStamp(num);
    r.name = stem;
    r.color = color;
    r.depth = dir / (stem + ".depth.png");
    spec->frames.push_back(r);
    const fs::path pose = dir / (stem + ".pose.txt");
    std::optional<Rigid3d> gt;
    if (fs::exists(pose)) {
      auto g = ReadPoseMatrix(pose, &pose_errors);
      if (g.ok()) {
        gt = *g;
      } else {
        pose_errors.Add("gt_unreadable", g.status().message());
      }
    }
    spec->frame_gt.push_back(gt);
  }
  pose_errors.Report(spec, "pose files");
  bool any = false;
  for (const auto& g : spec->frame_gt) any = any || g.has_value();
  if (any) {
    SEMSLAM_ASSIGN_OR_RETURN(Trajectory t, TrajectoryFromFrames(spec->frames, spec->frame_gt));
    spec->gt = std::move(t);
  } else {
    spec->frame_gt.clear();
  }
  return Status::Ok();
}

Status LoadReplica(const fs::path& root, const OpenOptions& options, SourceSpec* spec) {
  spec->layout = "replica";
  fs::path scene = root;
  if (!fs::is_directory(root / "results")) {
    std::vector<fs::path> scenes;
    for (const auto& p : SortedEntries(root))
      if (fs::is_directory(p / "results")) scenes.push_back(p);
    if (scenes.empty()) return NotFound(root.string() + ": no results/ folder (Replica NICE-SLAM layout)");
    scene = scenes.front();
    if (scenes.size() > 1)
      spec->Add(Severity::kWarning, "several_sequences",
                root.string() + " holds " + std::to_string(scenes.size()) + " scenes; reading " +
                    scene.filename().string() + " (pass a scene folder to read another)");
  }
  spec->root = root;

  fs::path cam_json;
  for (const fs::path& p : {scene / "cam_params.json", scene.parent_path() / "cam_params.json"})
    if (cam_json.empty() && fs::exists(p)) cam_json = p;
  spec->camera = Camera::Pinhole(1200, 680, 600.0, 600.0, 599.5, 339.5);
  spec->depth_units_per_metre = 6553.5;
  if (!cam_json.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(std::string text, ReadFileToString(cam_json));
    const auto j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.contains("camera") || !j["camera"].is_object())
      return ParseError(cam_json.string(), 0, "expected a JSON object with a \"camera\" object");
    const auto& c = j["camera"];
    auto num = [&](const char* k, double* v) -> Status {
      if (!c.contains(k) || !c[k].is_number())
        return ParseError(cam_json.string(), 0, std::string("camera.") + k + " missing or not a number");
      *v = c[k].get<double>();
      return Status::Ok();
    };
    double w, h, fx, fy, cx, cy, scale;
    SEMSLAM_RETURN_IF_ERROR(num("w", &w));
    SEMSLAM_RETURN_IF_ERROR(num("h", &h));
    SEMSLAM_RETURN_IF_ERROR(num("fx", &fx));
    SEMSLAM_RETURN_IF_ERROR(num("fy", &fy));
    SEMSLAM_RETURN_IF_ERROR(num("cx", &cx));
    SEMSLAM_RETURN_IF_ERROR(num("cy", &cy));
    SEMSLAM_RETURN_IF_ERROR(num("scale", &scale));
    spec->camera = Camera::Pinhole(static_cast<int>(w), static_cast<int>(h), fx, fy, cx, cy);
    spec->depth_units_per_metre = scale;
  } else {
    spec->Add(Severity::kInfo, "camera_defaulted",
              scene.string() + ": no cam_params.json; using NICE-SLAM's Replica camera 1200x680, f=600, scale 6553.5");
  }

  static const std::regex frame_re("frame([0-9]+)\\.(jpg|png)");
  for (const auto& p : SortedEntries(scene / "results")) {
    std::smatch m;
    const std::string n = p.filename().string();
    if (!std::regex_match(n, m, frame_re)) continue;
    FrameRecord r;
    SEMSLAM_ASSIGN_OR_RETURN(const int64_t num, ParseFrameNumber(m[1].str(), p));
    r.t_ns = FrameNumberStamp(num);
    r.name = p.stem().string();
    r.color = p;
    r.depth = scene / "results" / ("depth" + m[1].str() + ".png");
    if (!spec->frames.empty() && spec->frames.back().t_ns == r.t_ns) continue;  // jpg and png of one frame
    spec->frames.push_back(r);
  }

  const fs::path traj = scene / "traj.txt";
  if (fs::exists(traj) && CheckFiniteNumbers(traj, spec, "traj.txt") && CheckRigidMatrixLines(traj, spec)) {
    io::TrajectoryReadOptions o;
    o.format = io::TrajectoryFormat::kMatrixLines;
    auto t = io::ReadTrajectory(traj, o);
    if (!t.ok()) {
      spec->Add(Severity::kError, "gt_unreadable", t.status().message());
    } else {
      // Line k is frame k: restamp at exactly k/30 s.
      Trajectory gt;
      for (size_t k = 0; k < t->size(); ++k)
        SEMSLAM_RETURN_IF_ERROR(gt.Append(FrameNumberStamp(static_cast<int64_t>(k)), t->pose(k)));
      spec->gt = std::move(gt);
    }
  }
  return Status::Ok();
}

namespace {

// Redwood / Open3D .log: blocks of "id id id" + 4 rows of a 4x4 camera-to-world matrix.
Status ReadRedwoodLog(const fs::path& p, SourceSpec* spec) {
  std::ifstream in(p);
  if (!in) return NotFound(p.string() + ": cannot open");
  std::string line;
  long n = 0;
  std::vector<StampedPose> poses;
  PoseErrors errors;
  while (std::getline(in, line)) {
    ++n;
    auto head = SplitWhitespace(line);
    if (head.empty()) continue;
    int64_t id;
    if (head.size() != 3 || !ParseInt64(head[0], &id))
      return ParseError(p.string(), n, "expected a '<frame> <frame> <next>' header line, found '" + Trim(line) + "'");
    if (id < 0 || id > kMaxFrameNumber)
      return ParseError(p.string(), n, "frame number " + head[0] + " is out of range (0 to " +
                                           std::to_string(kMaxFrameNumber) + ")");
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r) {
      if (!std::getline(in, line)) return ParseError(p.string(), n + 1, "truncated 4x4 matrix");
      ++n;
      auto tok = SplitWhitespace(line);
      if (tok.size() != 4) return ParseError(p.string(), n, "expected 4 numbers, found " + std::to_string(tok.size()));
      for (int c = 0; c < 4; ++c)
        if (!ParseDouble(tok[c], &m(r, c), true))
          return ParseError(p.string(), n, "expected a number, found '" + tok[c] + "'");
    }
    std::string code;
    const std::string problem = RigidTransformProblem(m, &code);
    if (!problem.empty()) {
      errors.Add(code, p.string() + ":" + std::to_string(n - 4) + ": pose of frame " + head[0] + " " + problem +
                           ", expected a finite rigid 4x4 camera-to-world matrix");
      continue;
    }
    poses.push_back({FrameNumberStamp(id), Rigid3d::FromMatrix(m)});
  }
  errors.Report(spec, "poses");
  auto t = Trajectory::FromUnsorted(std::move(poses));
  if (!t.ok()) {
    spec->Add(Severity::kError, "gt_unreadable", p.string() + ": " + t.status().message());
    return Status::Ok();
  }
  if (!t->empty()) spec->gt = std::move(t).value();
  return Status::Ok();
}

}  // namespace

Status LoadRedwood(const fs::path& root, const OpenOptions& options, SourceSpec* spec) {
  spec->layout = "redwood";
  spec->root = root;
  fs::path dir = root;
  auto color_dir = [](const fs::path& d) -> fs::path {
    for (const char* n : {"color", "image", "rgb"})
      if (fs::is_directory(d / n)) return d / n;
    return {};
  };
  if (color_dir(dir).empty() || !fs::is_directory(dir / "depth")) {
    for (const auto& p : SortedEntries(root))
      if (!color_dir(p).empty() && fs::is_directory(p / "depth")) {
        dir = p;
        break;
      }
  }
  const fs::path cdir = color_dir(dir);
  if (cdir.empty() || !fs::is_directory(dir / "depth"))
    return NotFound(root.string() + ": no color/ (or image/) and depth/ folders (Redwood layout)");

  // Intrinsics: an Open3D PinholeCameraIntrinsic JSON beside the folders or one level up.
  spec->camera = Camera::Pinhole(0, 0, 525.0, 525.0, 319.5, 239.5);
  fs::path cam_json;
  for (const fs::path& d : {dir, dir.parent_path()})
    for (const auto& p : SortedEntries(d)) {
      const std::string n = LowerCase(p.filename().string());
      if (cam_json.empty() && p.extension() == ".json" &&
          (n.find("camera") != std::string::npos || n.find("intrinsic") != std::string::npos))
        cam_json = p;
    }
  if (!cam_json.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(std::string text, ReadFileToString(cam_json));
    const auto j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.contains("intrinsic_matrix") || !j["intrinsic_matrix"].is_array() ||
        j["intrinsic_matrix"].size() != 9)
      return ParseError(cam_json.string(), 0, "expected an Open3D intrinsic JSON with a 9-number intrinsic_matrix");
    const auto& k = j["intrinsic_matrix"];  // column-major
    spec->camera = Camera::Pinhole(j.value("width", 0), j.value("height", 0), k[0].get<double>(), k[4].get<double>(),
                                   k[6].get<double>(), k[7].get<double>());
  } else {
    spec->Add(Severity::kInfo, "camera_defaulted",
              dir.string() + ": no camera JSON; using the PrimeSense defaults 525/525/319.5/239.5");
  }
  spec->depth_units_per_metre = 1000.0;

  std::map<int64_t, fs::path> depth_by_num;
  static const std::regex num_re("([0-9]+)");
  // The number in a file's name, -1 for a name without digits.
  auto number_of = [](const fs::path& p) -> Expected<int64_t> {
    std::smatch m;
    const std::string s = p.stem().string();
    if (!std::regex_search(s, m, num_re)) return int64_t{-1};
    return ParseFrameNumber(m[1].str(), p);
  };
  for (const auto& p : SortedEntries(dir / "depth")) {
    if (p.extension() != ".png") continue;
    SEMSLAM_ASSIGN_OR_RETURN(const int64_t num, number_of(p));
    if (num >= 0) depth_by_num[num] = p;
  }
  size_t no_depth = 0;
  for (const auto& p : SortedEntries(cdir)) {
    const std::string ext = LowerCase(p.extension().string());
    if (ext != ".jpg" && ext != ".png" && ext != ".jpeg") continue;
    SEMSLAM_ASSIGN_OR_RETURN(const int64_t num, number_of(p));
    if (num < 0) continue;
    auto it = depth_by_num.find(num);
    if (it == depth_by_num.end()) {
      ++no_depth;
      continue;
    }
    spec->frames.push_back({FrameNumberStamp(num), p.stem().string(), p, {}, it->second});
  }
  if (no_depth > 0)
    spec->Add(
        Severity::kWarning, "association_partial",
        std::to_string(no_depth) + " colour image(s) in " + cdir.string() + " have no depth image and are left out");

  // Trajectory: a *traj*.log, else the only (or first) .log.
  std::vector<fs::path> logs;
  for (const fs::path& d : {dir, root})
    for (const auto& p : SortedEntries(d))
      if (p.extension() == ".log" && std::find(logs.begin(), logs.end(), p) == logs.end()) logs.push_back(p);
  if (!logs.empty()) {
    fs::path chosen = logs.front();
    for (const auto& p : logs)
      if (LowerCase(p.filename().string()).find("traj") != std::string::npos) {
        chosen = p;
        break;
      }
    if (logs.size() > 1)
      spec->Add(Severity::kInfo, "gt_source",
                "trajectory from " + chosen.string() + " (of " + std::to_string(logs.size()) + " .log files)");
    SEMSLAM_RETURN_IF_ERROR(ReadRedwoodLog(chosen, spec));
  }
  return Status::Ok();
}

// The posed RGB-D folder's frame order of `images`: numbered names ("00090.png") by number, others
// in natural order (NaturalLess: "f2" before "f10"). *numbers holds each kept image's number (its index when the names are
// not all numbers); of two images with one number (00090.png and 00090.jpg) the first is kept.
Expected<std::vector<size_t>> PosedRgbdFrameOrder(const std::vector<fs::path>& images, std::vector<int64_t>* numbers) {
  static const std::regex digits("[0-9]{1,18}");
  bool numbered = true;
  for (const auto& p : images) numbered = numbered && std::regex_match(p.stem().string(), digits);
  std::vector<size_t> order(images.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return NaturalLess(images[a].filename().string(), images[b].filename().string());
  });
  std::vector<int64_t> number(images.size());
  for (size_t r = 0; r < order.size(); ++r) {
    const size_t k = order[r];
    if (!numbered) {
      number[k] = static_cast<int64_t>(r);
      continue;
    }
    SEMSLAM_ASSIGN_OR_RETURN(number[k], ParseFrameNumber(images[k].stem().string(), images[k]));
  }
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return number[a] < number[b]; });
  std::vector<size_t> kept;
  numbers->clear();
  for (size_t k : order) {
    if (!numbers->empty() && numbers->back() == number[k]) continue;
    kept.push_back(k);
    numbers->push_back(number[k]);
  }
  return kept;
}

namespace {

// The posed RGB-D folder's colour images in frame order (PosedRgbdFrameOrder).
Expected<std::vector<fs::path>> PosedRgbdImages(const fs::path& cdir, std::vector<int64_t>* numbers) {
  std::vector<fs::path> images;
  for (const auto& p : SortedEntries(cdir)) {
    const std::string ext = LowerCase(p.extension().string());
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") images.push_back(p);
  }
  SEMSLAM_ASSIGN_OR_RETURN(const std::vector<size_t> order, PosedRgbdFrameOrder(images, numbers));
  std::vector<fs::path> sorted;
  for (size_t k : order) sorted.push_back(images[k]);
  return sorted;
}

// poses.txt: one row-major camera-to-world matrix per line (16 numbers, or 12 for 3x4), "#"
// comments and blank lines skipped. A pose that is not a finite rigid transform is a diagnostic
// (nullopt in its place); a line of another shape is a parse error naming file:line.
Expected<std::vector<std::optional<Rigid3d>>> ReadPoseLines(const fs::path& path, PoseErrors* errors) {
  std::ifstream in(path);
  if (!in) return NotFound(path.string() + ": cannot open");
  std::vector<std::optional<Rigid3d>> poses;
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::vector<std::string> tok = SplitWhitespace(line);
    if (tok.empty() || tok.front()[0] == '#') continue;
    if (tok.size() != 16 && tok.size() != 12)
      return ParseError(path.string(), n,
                        "expected a row-major 4x4 camera-to-world matrix (16 numbers), found " +
                            std::to_string(tok.size()) + " tokens");
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    for (size_t k = 0; k < tok.size(); ++k)
      if (!ParseDouble(tok[k], &m(static_cast<int>(k / 4), static_cast<int>(k % 4)), true))
        return ParseError(path.string(), n, "expected a number, found '" + tok[k] + "'");
    std::string code;
    const std::string problem = RigidTransformProblem(m, &code);
    if (!problem.empty()) {
      errors->Add(code, path.string() + ":" + std::to_string(n) + ": " + problem +
                            ", expected a finite rigid 4x4 camera-to-world matrix");
      poses.push_back(std::nullopt);
      continue;
    }
    poses.push_back(Rigid3d::FromMatrix(m));
  }
  return poses;
}

}  // namespace

// Generic posed RGB-D folder (DeepVideoMVS, many MVS / NeRF exports): images/ (or color/), depth/
// with the same file stems (16-bit PNG, millimetres), K.txt (3x3 intrinsics of the images) and
// poses.txt (one camera-to-world matrix per image, in frame order). docs/datasets.md.
Status LoadPosedRgbd(const fs::path& root, const OpenOptions& options, SourceSpec* spec) {
  spec->layout = "posed_rgbd";
  spec->root = root;
  fs::path cdir;
  for (const char* n : {"images", "color"})
    if (cdir.empty() && fs::is_directory(root / n)) cdir = root / n;
  if (cdir.empty() || !fs::is_directory(root / "depth"))
    return NotFound(root.string() + ": no images/ (or color/) and depth/ folders (posed RGB-D layout)");
  const fs::path kfile = root / "K.txt";
  SEMSLAM_ASSIGN_OR_RETURN(std::vector<double> k, ReadNumbers(kfile));
  if (k.size() != 9)
    return ParseError(kfile.string(), 0,
                      "expected a 3x3 intrinsic matrix (9 numbers), found " + std::to_string(k.size()));
  if (!(k[0] > 0 && k[4] > 0) || k[1] != 0 || k[3] != 0 || k[6] != 0 || k[7] != 0 || k[8] != 1)
    return ParseError(kfile.string(), 0, "expected [fx 0 cx; 0 fy cy; 0 0 1] with fx, fy > 0");
  spec->camera = Camera::Pinhole(0, 0, k[0], k[4], k[2], k[5]);
  spec->depth_units_per_metre = 1000.0;
  spec->invalid_raw = {0, 65535};

  std::vector<int64_t> numbers;
  SEMSLAM_ASSIGN_OR_RETURN(const std::vector<fs::path> images, PosedRgbdImages(cdir, &numbers));
  for (size_t i = 0; i < images.size(); ++i) {
    const std::string stem = images[i].stem().string();
    // depth/NAME.png (16-bit, millimetres), else depth/NAME.pfm (float metres, as mvs_depth writes).
    fs::path depth = root / "depth" / (stem + ".png");
    if (const fs::path pfm = root / "depth" / (stem + ".pfm"); !fs::exists(depth) && fs::exists(pfm)) depth = pfm;
    spec->frames.push_back({FrameNumberStamp(numbers[i]), stem, images[i], {}, depth});
  }
  // Float metres throughout: one unit per metre (what `dataset info` reports and a tool's
  // --depth_units_per_metre override is relative to).
  bool all_pfm = !spec->frames.empty();
  for (const auto& f : spec->frames) all_pfm = all_pfm && f.depth.extension() == ".pfm";
  if (all_pfm) spec->depth_units_per_metre = 1.0;

  const fs::path pose_file = root / "poses.txt";
  if (!fs::exists(pose_file)) return Status::Ok();
  PoseErrors errors;
  SEMSLAM_ASSIGN_OR_RETURN(std::vector<std::optional<Rigid3d>> poses, ReadPoseLines(pose_file, &errors));
  errors.Report(spec, "poses");
  if (poses.size() != spec->frames.size()) {
    // A window copied out of a longer sequence keeps the sequence's poses.txt: which line belongs
    // to which image cannot be told, so no pose is guessed.
    spec->Add(Severity::kWarning, "gt_count_mismatch",
              pose_file.string() + " holds " + std::to_string(poses.size()) + " poses for " +
                  std::to_string(spec->frames.size()) + " images in " + cdir.string() +
                  " (expected one pose per image, line k = k-th image in frame order); reading the frames "
                  "without ground truth");
    return Status::Ok();
  }
  spec->frame_gt = std::move(poses);
  bool any = false;
  for (const auto& g : spec->frame_gt) any = any || g.has_value();
  if (!any) {
    spec->frame_gt.clear();
    return Status::Ok();
  }
  SEMSLAM_ASSIGN_OR_RETURN(Trajectory t, TrajectoryFromFrames(spec->frames, spec->frame_gt));
  spec->gt = std::move(t);
  return Status::Ok();
}

}  // namespace semslam::datasets::internal

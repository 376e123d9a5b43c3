// The bad-input matrix (issue 14): every tool, run from its command line on broken inputs, under a
// small file-size limit, interrupted by SIGINT / SIGTERM, run twice into one --out at once, and run
// again into an --out that holds a larger previous output set. For each case it asserts the
// documented contract (docs/reliability.md):
//   (a) the exit code: 1 algorithm failed, 2 bad usage or input, 3 I/O error, 130 SIGINT, 143 SIGTERM;
//       never a death by a signal (134 SIGABRT, 139 SIGSEGV, 153 SIGXFSZ);
//   (b) one stderr line names the offending file (or option);
//   (c) stderr, not stdout, carries errors and warnings, and no library prints its own line
//       (libpng, libjpeg, OpenCV);
//   (d) --out is as it was: still absent, or every file of the previous successful run
//       byte-identical; the parent folder's listing unchanged (no staging leftovers); the input
//       folder untouched.
// Every input is built here from a small `dataset synth` sequence and hand-written files.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "semslam/core/image.h"
#include "semslam/io/image_io.h"
#include "test_paths.h"

namespace semslam {
namespace {

namespace fs = std::filesystem;

// ------------------------------------------------------------------------------------------------
// KNOWN FAILING ON THIS BRANCH. These cases run; when they violate the contract they report
// GTEST_SKIP("pending fix: <what went wrong>") instead of failing, and when they pass they print a
// notice asking for their removal. The fixes are on other branches (readers, decoders, numerics,
// run-level staging / locks / signals / stderr logging); the lead empties this list after merging.
// SEMSLAM_BAD_INPUT_STRICT=1 in the environment enforces every case regardless of the list;
// SEMSLAM_BAD_INPUT_KEEP=1 keeps every case's folder (inputs, stdout / stderr files) to inspect.
const std::set<std::string> kKnownFailingOnBranch = {
};
// ------------------------------------------------------------------------------------------------

using Violations = std::vector<std::string>;

std::string Q(const fs::path& p) { return "'" + p.string() + "'"; }
std::string Bin(const std::string& tool) { return Q(testing::BinDir() / tool); }

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  return lines;
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

// The first lines of a stream, for messages.
std::string Head(const std::string& text, size_t n = 4) {
  const auto lines = Lines(text);
  std::string s;
  for (size_t i = 0; i < lines.size() && i < n; ++i) s += (i ? " | " : "") + lines[i];
  if (lines.size() > n) s += " | ...";
  return s.empty() ? "(empty)" : s;
}

// ---- processes ------------------------------------------------------------------------------------

// Starts argv[0] (a path) with stdin from /dev/null and stdout / stderr into two files, in its own
// process group, with default dispositions for the signals the cases send or provoke.
pid_t Spawn(const std::vector<std::string>& argv, const fs::path& out, const fs::path& err) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const std::string o = out.string(), e = err.string();
  const pid_t pid = fork();
  if (pid != 0) return pid;
  setpgid(0, 0);
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  for (int s : {SIGINT, SIGTERM, SIGQUIT, SIGPIPE, SIGXFSZ}) sigaction(s, &dfl, nullptr);
  sigset_t none;
  sigemptyset(&none);
  sigprocmask(SIG_SETMASK, &none, nullptr);
  const int fi = open("/dev/null", O_RDONLY);
  const int fo = open(o.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int fe = open(e.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fi < 0 || fo < 0 || fe < 0) _exit(126);
  dup2(fi, 0);
  dup2(fo, 1);
  dup2(fe, 2);
  execv(args[0], args.data());
  _exit(127);
}

constexpr int kTimedOut = -1;
constexpr int kKilledBy = 1000;  // + the signal: the process did not exit, a signal ended it

// The exit code, or kKilledBy + the signal that ended the process; kTimedOut (after killing the
// process group) when it runs past timeout_s. (Through `sh -c`, a tool's death by a signal may also
// read as the shell's 128 + signal.)
int Wait(pid_t pid, double timeout_s = 180) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    int st = 0;
    const pid_t r = waitpid(pid, &st, WNOHANG);
    if (r == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : kKilledBy + WTERMSIG(st);
    if (r < 0) return kTimedOut;
    if (std::chrono::steady_clock::now() > deadline) {
      kill(-pid, SIGKILL);
      kill(pid, SIGKILL);
      waitpid(pid, &st, 0);
      return kTimedOut;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// True when the process has ended (then *code is its status, as Wait reports it).
bool TryWait(pid_t pid, int* code) {
  int st = 0;
  if (waitpid(pid, &st, WNOHANG) != pid) return false;
  *code = WIFEXITED(st) ? WEXITSTATUS(st) : kKilledBy + WTERMSIG(st);
  return true;
}

struct RunResult {
  int code = kTimedOut;
  std::string out, err;  // stdout and stderr, captured separately
};

// Runs a shell command line (so `ulimit` and redirections work) with stdout and stderr apart.
RunResult RunShell(const std::string& cmd, const fs::path& dir, const std::string& tag) {
  const fs::path out = dir / (tag + ".stdout"), err = dir / (tag + ".stderr");
  RunResult r;
  r.code = Wait(Spawn({"/bin/sh", "-c", cmd}, out, err));
  r.out = ReadText(out);
  r.err = ReadText(err);
  return r;
}

// ---- folder snapshots -----------------------------------------------------------------------------

uint64_t Fnv1a(const std::string& bytes) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return h;
}

// Relative path -> content hash (folders end in '/', hash 0). Empty when the folder is absent.
using Tree = std::map<std::string, uint64_t>;

Tree HashTree(const fs::path& root) {
  Tree tree;
  std::error_code ec;
  if (!fs::exists(root, ec)) return tree;
  if (!fs::is_directory(root, ec)) return {{"(not a folder)", Fnv1a(ReadText(root))}};
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const std::string rel = fs::relative(it->path(), root).string();
    if (it->is_directory())
      tree[rel + "/"] = 0;
    else
      tree[rel] = Fnv1a(ReadText(it->path()));
  }
  return tree;
}

std::set<std::string> Names(const Tree& tree) {
  std::set<std::string> names;
  for (const auto& [k, v] : tree) names.insert(k);
  return names;
}

std::set<std::string> Listing(const fs::path& dir) {
  std::set<std::string> names;
  std::error_code ec;
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec))
    names.insert(it->path().filename().string());
  return names;
}

std::string Join(const std::set<std::string>& names, size_t max = 8) {
  std::string s;
  size_t n = 0;
  for (const auto& x : names) {
    if (n++ == max) return s + ", ...";
    s += (s.empty() ? "" : ", ") + x;
  }
  return s.empty() ? "(none)" : s;
}

// What differs between two snapshots, in a few words; empty when they are equal.
std::string TreeDiff(const Tree& before, const Tree& after) {
  std::set<std::string> added, removed, changed;
  for (const auto& [k, v] : after)
    if (!before.count(k))
      added.insert(k);
    else if (before.at(k) != v)
      changed.insert(k);
  for (const auto& [k, v] : before)
    if (!after.count(k)) removed.insert(k);
  std::string s;
  if (!added.empty()) s += " added: " + Join(added) + ";";
  if (!removed.empty()) s += " removed: " + Join(removed) + ";";
  if (!changed.empty()) s += " changed: " + Join(changed) + ";";
  return s;
}

// ---- the checks -----------------------------------------------------------------------------------

std::string CodeText(int code) {
  if (code == kTimedOut) return "timed out";
  if (code >= kKilledBy) return "none: killed by signal " + std::to_string(code - kKilledBy);
  if (code > 128)
    return std::to_string(code) + " (the shell's code for a death by signal " + std::to_string(code - 128) + ")";
  return std::to_string(code);
}

// (a) the exit code.
void CheckExit(const RunResult& r, const std::set<int>& codes, Violations* v) {
  if (codes.count(r.code)) return;
  std::string want;
  for (int c : codes) want += (want.empty() ? "" : " or ") + std::to_string(c);
  v->push_back("exit " + CodeText(r.code) + ", expected " + want + "; stderr: " + Head(r.err));
}

// True when one line holds every name; a name may list alternatives as "a|b|c" (case-insensitive).
bool OneLineNamesAll(const std::string& text, const std::vector<std::string>& names) {
  for (const auto& line : Lines(text)) {
    const std::string l = Lower(line);
    bool all = true;
    for (const auto& name : names) {
      bool any = false;
      std::istringstream alts(name);
      for (std::string alt; std::getline(alts, alt, '|');) any = any || l.find(Lower(alt)) != std::string::npos;
      all = all && any;
    }
    if (all) return true;
  }
  return false;
}

// A line a library printed on its own (not a tool's message).
bool IsLibraryLine(const std::string& line) {
  for (const char* prefix : {"libpng", "Premature end of JPEG", "Corrupt JPEG", "Invalid SOS", "[ WARN:", "[ERROR:"})
    if (line.rfind(prefix, 0) == 0) return true;
  return false;
}

// (b) and (c): one stderr line names the file / option; stdout carries no error or warning (unless
// stdout is the tool's report, as for `dataset info`); no library line on either stream.
void CheckStreams(const RunResult& r, const std::vector<std::string>& names, const std::vector<std::string>& forbidden,
                  bool stdout_is_report, Violations* v) {
  if (!names.empty() && !OneLineNamesAll(r.err, names)) {
    std::string want;
    for (const auto& n : names) want += (want.empty() ? "'" : " and '") + n + "'";
    v->push_back("no stderr line names " + want + "; stderr: " + Head(r.err) +
                 (OneLineNamesAll(r.out, names) ? " (stdout does: " + Head(r.out, 2) + ")" : ""));
  }
  for (const auto& f : forbidden)
    if (r.err.find(f) != std::string::npos || r.out.find(f) != std::string::npos)
      v->push_back("the tool says '" + f + "': " + Head(r.err + r.out));
  for (const auto& line : Lines(r.out)) {
    const std::string l = Lower(line);
    if (!stdout_is_report && (l.find("error") != std::string::npos || l.find("warn") != std::string::npos)) {
      v->push_back("stdout carries an error / warning: " + line);
      break;
    }
  }
  for (const auto& line : Lines(r.out + "\n" + r.err))
    if (IsLibraryLine(line)) {
      v->push_back("a library printed its own line: " + line);
      break;
    }
}

// The state a failed run must leave as it found.
struct Snapshot {
  fs::path out;
  Tree out_tree, in_tree;
  std::set<std::string> parent;
  fs::path in;
};

Snapshot Take(const fs::path& out, const fs::path& in) {
  Snapshot s;
  s.out = out;
  s.in = in;
  if (!out.empty()) {
    s.out_tree = HashTree(out);
    s.parent = Listing(out.parent_path());
  }
  s.in_tree = HashTree(in);
  return s;
}

// (d) --out as it was (absent, or byte-identical), nothing new beside it, the inputs untouched.
void CheckUnchanged(const Snapshot& before, Violations* v) {
  if (!before.out.empty()) {
    const bool existed = !before.out_tree.empty();
    if (!existed && fs::exists(before.out))
      v->push_back("--out did not exist and now does, holding: " + Join(Names(HashTree(before.out))));
    else if (existed) {
      const std::string d = TreeDiff(before.out_tree, HashTree(before.out));
      if (!d.empty()) v->push_back("the previous output in --out changed:" + d);
    }
    std::set<std::string> now = Listing(before.out.parent_path()), stray;
    std::set_difference(now.begin(), now.end(), before.parent.begin(), before.parent.end(),
                        std::inserter(stray, stray.end()));
    stray.erase(before.out.filename().string());  // reported above
    if (!stray.empty()) v->push_back("left beside --out: " + Join(stray));
  }
  const std::string d = TreeDiff(before.in_tree, HashTree(before.in));
  if (!d.empty()) v->push_back("the input folder changed:" + d);
}

// ---- inputs ---------------------------------------------------------------------------------------

// The small synthetic sequences every dataset case copies. ctest runs each case in a process of
// its own, so they are shared between processes: one folder per sequence length and `dataset`
// binary (its size and modification time), published complete by a rename; those of other binaries
// are removed once an hour old.
fs::path SynthOnce(int frames) {
  static std::map<int, fs::path> made;
  if (made.count(frames)) return made[frames];
  const fs::path bin = testing::BinDir() / "dataset", root = fs::temp_directory_path() / "semslam_tests";
  std::error_code ec;
  const std::string prefix = "bad_input_synth" + std::to_string(frames) + "_";
  const fs::path shared = root / (prefix + std::to_string(fs::file_size(bin, ec)) + "_" +
                                  std::to_string(fs::last_write_time(bin, ec).time_since_epoch().count()));
  if (fs::is_directory(shared, ec)) return made[frames] = shared;
  for (auto it = fs::directory_iterator(root, ec); !ec && it != fs::directory_iterator(); it.increment(ec))
    if (it->path().filename().string().rfind(prefix, 0) == 0 &&
        fs::last_write_time(it->path(), ec) < fs::file_time_type::clock::now() - std::chrono::hours(1))
      fs::remove_all(it->path(), ec);
  const fs::path dir = testing::ScratchRoot() / ("synth" + std::to_string(frames));
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  const RunResult r = RunShell(Bin("dataset") + " synth --out " + Q(dir) + " --frames " + std::to_string(frames) +
                                   " --width 160 --height 120 --no_progress --quiet",
                               dir.parent_path(), "synth" + std::to_string(frames));
  if (r.code != 0) {
    ADD_FAILURE() << "dataset synth failed: " << r.err << r.out;
    return {};
  }
  fs::rename(dir, shared, ec);  // fails when another process published it first: then use that one
  if (ec) fs::remove_all(dir, ec);
  return made[frames] = shared;
}

// The frame every dataset case corrupts: the 10th of 20 (one `dataset info` samples for depth).
constexpr const char* kFrame = "1.300000";

// A 1 m square of two triangles at height z (ASCII PLY).
std::string SquarePly(double z) {
  std::ostringstream s;
  s << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 2\nproperty list uchar int vertex_indices\nend_header\n";
  s << "0 0 " << z << "\n1 0 " << z << "\n1 1 " << z << "\n0 1 " << z << "\n3 0 1 2\n3 0 2 3\n";
  return s.str();
}

std::string AsciiPlyHeader(const std::string& vertices, const std::string& faces) {
  return "ply\nformat ascii 1.0\nelement vertex " + vertices +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " + faces +
         "\nproperty list uchar int vertex_indices\nend_header\n";
}

const char* kSquareVertices = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n";

// A 217-byte binary PLY whose header declares 10^12 faces.
std::string HugeFaceCountBinaryPly() {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1000000000000\nproperty list uchar int vertex_indices\nend_header\n";
  const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  s.append(reinterpret_cast<const char*>(v), sizeof(v));
  const int32_t face[3] = {0, 1, 2};
  while (s.size() < 217) {
    s.push_back(3);
    s.append(reinterpret_cast<const char*>(face), sizeof(face));
  }
  s.resize(217);
  return s;
}

// A TUM trajectory of n poses on a helix (stamps 1.0, 1.1, ...), with an optional edit of one line.
std::string HelixTum(int n, const std::function<void(int, std::ostringstream&)>& line = nullptr) {
  std::ostringstream s;
  s.precision(17);
  s << "# timestamp tx ty tz qx qy qz qw\n";
  for (int i = 0; i < n; ++i) {
    if (line) {
      std::ostringstream l;
      l.precision(17);
      line(i, l);
      if (!l.str().empty()) {
        s << l.str() << "\n";
        continue;
      }
    }
    const double a = 0.2 * i;
    s << 1.0 + 0.1 * i << " " << std::cos(a) << " " << std::sin(a) << " " << 0.05 * i << " 0 0 " << std::sin(a / 2)
      << " " << std::cos(a / 2) << "\n";
  }
  return s.str();
}

// A darknet network of one 1x1 convolution (3 classes a, b, c at 32x32), with a config for
// `segment --indoor`, so that segment runs without the shared models.
fs::path WriteTinyModel(const fs::path& dir) {
  fs::create_directories(dir);
  WriteText(dir / "tiny.cfg",
            "[net]\nwidth=32\nheight=32\nchannels=3\n\n[convolutional]\nfilters=3\nsize=1\nstride=1\npad=0\n"
            "activation=linear\n");
  std::string w;
  const int32_t version[3] = {0, 2, 5};
  const uint64_t seen = 0;
  const float params[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};  // biases, then 3x3 identity weights
  w.append(reinterpret_cast<const char*>(version), sizeof(version));
  w.append(reinterpret_cast<const char*>(&seen), sizeof(seen));
  w.append(reinterpret_cast<const char*>(params), sizeof(params));
  WriteText(dir / "tiny.weights", w);
  WriteText(dir / "classes.txt", "a\nb\nc\n");
  WriteText(dir / "map.yaml", "default: other_object\na: unknown\nb: chair\nc: table\n");
  WriteText(dir / "tiny.yaml",
            "name: tiny\ntask: segmentation\nframework: darknet\nmodel: tiny.weights\nconfig: tiny.cfg\n"
            "input:\n  width: 32\n  height: 32\n  color_order: rgb\n  scale: 0.00392156862745098\n"
            "  mean: [0, 0, 0]\n  std: [1, 1, 1]\noutput:\n  layout: nchw\n  probabilities: false\n"
            "class_file: classes.txt\nlabel_map: map.yaml\n");
  return dir / "tiny.yaml";
}

// One case's folder: inputs under in/, the --out folder alone in its parent.
struct Env {
  fs::path dir, in, out;
  explicit Env(const fs::path& d) : dir(d), in(d / "in"), out(d / "outparent" / "run_output") {
    fs::create_directories(in);
    fs::create_directories(out.parent_path());
  }
  fs::path CopySynth(int frames = 20) {
    const fs::path src = SynthOnce(frames), dst = in / "seq";
    if (!src.empty()) fs::copy(src, dst, fs::copy_options::recursive);
    return dst;
  }
};

// ---- the case table -------------------------------------------------------------------------------

enum class Prior { kAbsent, kPrevious };

// A plain case: an optional good run into --out, then the bad run, checked for (a)-(d).
struct Plain {
  std::string cmd;       // the bad run (a shell command line)
  std::string previous;  // with Prior::kPrevious: a successful run into the same --out
  bool has_out = true;   // false: the tool writes no folder (dataset info)
  std::set<int> codes = {2};
  std::vector<std::string> names;      // one stderr line must hold all ("a|b": either)
  std::vector<std::string> forbidden;  // must appear on neither stream
  bool stdout_is_report = false;
};

Violations RunPlain(Env& env, const Plain& p) {
  Violations v;
  if (!p.previous.empty()) {
    const RunResult r = RunShell(p.previous, env.dir, "previous");
    if (r.code != 0) return {"setup: the previous good run failed (" + CodeText(r.code) + "): " + Head(r.err + r.out)};
  }
  const Snapshot before = Take(p.has_out ? env.out : fs::path(), env.in);
  const RunResult r = RunShell(p.cmd, env.dir, "run");
  CheckExit(r, p.codes, &v);
  CheckStreams(r, p.names, p.forbidden, p.stdout_is_report, &v);
  CheckUnchanged(before, &v);
  return v;
}

struct Case {
  std::string name;
  std::function<Violations(Env&)> run;
};

std::vector<Case>& Table() {
  static std::vector<Case> cases;
  return cases;
}

void Add(const std::string& name, std::function<Violations(Env&)> run) { Table().push_back({name, std::move(run)}); }

void AddPlain(const std::string& name, std::function<Plain(Env&)> make) {
  Add(name, [make](Env& env) {
    const Plain p = make(env);
    return RunPlain(env, p);
  });
}

// ---- eval_completeness: PLY files -----------------------------------------------------------------

struct BadPly {
  const char* name;
  std::function<std::string()> bytes;
};

const std::vector<BadPly>& BadPlys() {
  static const std::vector<BadPly> plys = {
      {"face_count_1e12_binary", [] { return HugeFaceCountBinaryPly(); }},
      {"vertex_count_4e9_ascii",
       [] { return AsciiPlyHeader("4000000000", "2") + kSquareVertices + "3 0 1 2\n3 0 2 3\n"; }},
      {"face_count_int64_max_ascii",
       [] { return AsciiPlyHeader("4", "9223372036854775807") + kSquareVertices + "3 0 1 2\n3 0 2 3\n"; }},
      {"more_faces_than_declared_ascii",
       [] { return AsciiPlyHeader("4", "1") + kSquareVertices + "3 0 1 2\n3 0 2 3\n"; }},
      {"face_index_3e27_ascii", [] { return AsciiPlyHeader("4", "2") + kSquareVertices + "3 0 1 2\n3 0 2 3.3e27\n"; }},
      {"vertices_cut_short_binary",
       [] {
         std::string s = HugeFaceCountBinaryPly();
         s.replace(s.find("1000000000000"), 13, "2");
         return s.substr(0, s.find("end_header\n") + 11 + 20);  // 20 of the 36 vertex bytes
       }},
      {"nan_vertex_ascii",
       [] { return AsciiPlyHeader("4", "2") + "0 0 0\n1 0 0\nnan 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n"; }},
  };
  return plys;
}

void AddPlyCases() {
  for (const auto& ply : BadPlys())
    for (const bool as_rec : {true, false}) {
      // The rec side runs over a previous good output, the gt side into an absent --out.
      AddPlain(std::string("eval_completeness_") + (as_rec ? "rec_" : "gt_") + ply.name, [ply, as_rec](Env& env) {
        const fs::path good = env.in / "square.ply", good_rec = env.in / "square_rec.ply",
                       bad = env.in / (std::string(ply.name) + ".ply");
        WriteText(good, SquarePly(0));
        WriteText(good_rec, SquarePly(0.001));
        WriteText(bad, ply.bytes());
        const std::string tail = " --out " + Q(env.out) + " --density_per_m2 2000 --quiet";
        Plain p;
        p.cmd = Bin("eval_completeness") + " --rec " + Q(as_rec ? bad : good_rec) + " --gt " + Q(as_rec ? good : bad) +
                tail;
        if (as_rec) p.previous = Bin("eval_completeness") + " --rec " + Q(good_rec) + " --gt " + Q(good) + tail;
        p.names = {bad.filename().string()};
        p.forbidden = {"-9223372036854775808"};  // a float index converted out of range
        return p;
      });
    }
}

// ---- eval_ate: trajectories and options -----------------------------------------------------------

void AddEvalAteCase(const std::string& name, Prior prior, const std::string& est_name,
                    const std::function<std::string()>& est_text, const std::string& flags, std::set<int> codes,
                    std::vector<std::string> names = {}, std::vector<std::string> forbidden = {}) {
  AddPlain("eval_ate_" + name, [=](Env& env) {
    const fs::path gt = env.in / "gt.txt", est = env.in / est_name, good = env.in / "est_good.txt";
    WriteText(gt, HelixTum(30));
    WriteText(good, HelixTum(30));
    if (est_text) WriteText(est, est_text());
    if (est_name == "est_folder") fs::create_directories(est);
    Plain p;
    const std::string tail = " --out " + Q(env.out) + " --quiet";
    p.cmd = Bin("eval_ate") + " --gt " + Q(gt) + " --est " + Q(est) + " " + flags + tail;
    if (prior == Prior::kPrevious) p.previous = Bin("eval_ate") + " --gt " + Q(gt) + " --est " + Q(good) + tail;
    p.codes = codes;
    p.names = names.empty() ? std::vector<std::string>{est_name} : names;
    p.forbidden = forbidden;
    return p;
  });
}

void AddEvalAteCases() {
  AddEvalAteCase("est_5mb_of_lines_a", Prior::kAbsent, "lines_of_a.txt",
                 [] {
                   std::string s;
                   for (int i = 0; i < 2'600'000; ++i) s += "a\n";
                   return s;
                 },
                 "", {2});
  AddEvalAteCase("est_stamps_10e9", Prior::kPrevious, "stamps_10e9.txt",
                 [] {
                   return HelixTum(20, [](int i, std::ostringstream& l) {
                     l << (10.0 + 0.1 * i) << "e9 " << 0.1 * i << " 0 0 0 0 0 1";
                   });
                 },
                 "", {2}, {}, {"duplicated stamp"});  // not an overflowed stamp
  const auto huge = [] {
    return HelixTum(30, [](int i, std::ostringstream& l) {
      const double a = 0.2 * i;
      l << 1.0 + 0.1 * i << " " << 1e308 << " " << std::sin(a) << " " << 0.05 * i << " 0 0 " << std::sin(a / 2) << " "
        << std::cos(a / 2);
    });
  };
  AddEvalAteCase("est_1e308_align_none", Prior::kAbsent, "est_1e308.txt", huge, "--align none", {1, 2});
  AddEvalAteCase("est_1e308_no_aligned", Prior::kPrevious, "est_1e308.txt", huge, "--no_aligned", {1, 2});
  AddEvalAteCase("est_nan_pose", Prior::kPrevious, "est_nan.txt",
                 [] {
                   return HelixTum(30, [](int i, std::ostringstream& l) {
                     if (i == 12) l << "2.2 nan 0 0 0 0 0 1";
                   });
                 },
                 "", {2});
  AddEvalAteCase("est_empty_file", Prior::kAbsent, "est_empty.txt", [] { return std::string(); }, "", {2});
  AddEvalAteCase("est_is_a_folder", Prior::kAbsent, "est_folder", nullptr, "", {2});
  AddEvalAteCase("est_missing_file", Prior::kAbsent, "est_missing.txt", nullptr, "", {2});
  AddEvalAteCase("n_to_align_negative", Prior::kPrevious, "est.txt", [] { return HelixTum(30); }, "--n_to_align -3",
                 {2}, {"--n_to_align"});
  AddPlain("eval_ate_gt_nan_pose", [](Env& env) {
    const fs::path gt = env.in / "gt_nan.txt", est = env.in / "est.txt";
    WriteText(gt, HelixTum(30, [](int i, std::ostringstream& l) {
                if (i == 12) l << "2.2 0 nan 0 0 0 0 1";
              }));
    WriteText(est, HelixTum(30));
    Plain p;
    p.cmd = Bin("eval_ate") + " --gt " + Q(gt) + " --est " + Q(est) + " --out " + Q(env.out) + " --quiet";
    p.names = {"gt_nan.txt"};
    return p;
  });
}

// ---- dataset folders ------------------------------------------------------------------------------

struct Corruption {
  const char* name;
  const char* file;  // the damaged file, relative to the dataset folder (named in the message)
  std::function<void(const fs::path& seq)> apply;
};

void Truncate(const fs::path& path, double keep) {
  const std::string bytes = ReadText(path);
  WriteText(path, bytes.substr(0, static_cast<size_t>(bytes.size() * keep)));
}

// Replaces `from` by `to` in the index file `list` (one entry).
void RenameInIndex(const fs::path& list, const std::string& from, const std::string& to) {
  std::string text = ReadText(list);
  const size_t at = text.find(from);
  if (at != std::string::npos) text.replace(at, from.size(), to);
  WriteText(list, text);
}

const std::vector<Corruption>& Corruptions() {
  static const std::string f = kFrame;
  static const std::string depth = "depth/" + f + ".png", rgb = "rgb/" + f + ".png", jpg = "rgb/" + f + ".jpg";
  static const std::vector<Corruption> all = {
      {"depth_png_replaced_by_text", depth.c_str(),
       [](const fs::path& s) { WriteText(s / depth, "this is not a PNG file\n"); }},
      {"depth_png_missing", depth.c_str(), [](const fs::path& s) { fs::remove(s / depth); }},
      {"depth_png_cut_short", depth.c_str(), [](const fs::path& s) { Truncate(s / depth, 0.5); }},
      {"depth_png_8bit", depth.c_str(),
       [](const fs::path& s) { ASSERT_TRUE(io::WriteGrayImage(s / depth, GrayImage(160, 120, 1, 100)).ok()); }},
      {"depth_png_wrong_size", depth.c_str(),
       [](const fs::path& s) { ASSERT_TRUE(io::WriteRawDepthPng(s / depth, RawDepthImage(80, 60, 1, 5000)).ok()); }},
      {"color_png_cut_short", rgb.c_str(), [](const fs::path& s) { Truncate(s / rgb, 0.5); }},
      {"color_jpeg_cut_short", jpg.c_str(),
       [](const fs::path& s) {
         auto image = io::ReadColorImage(s / rgb);
         ASSERT_TRUE(image.ok());
         ASSERT_TRUE(io::WriteColorImage(s / jpg, *image).ok());
         Truncate(s / jpg, 0.5);
         fs::remove(s / rgb);
         RenameInIndex(s / "rgb.txt", rgb, jpg);
       }},
      {"groundtruth_nan", "groundtruth.txt",
       [](const fs::path& s) {
         std::string text = ReadText(s / "groundtruth.txt");
         const size_t at = text.find("\n" + f + " ");
         ASSERT_NE(at, std::string::npos);
         const size_t x = at + f.size() + 2, end = text.find(' ', x);
         text.replace(x, end - x, "nan");
         WriteText(s / "groundtruth.txt", text);
       }},
  };
  return all;
}

// The command of `tool` on dataset `seq` into `out` (segment with the tiny model and --indoor, so
// that it decodes depth too; convert with --overwrite, which a second run into one folder needs).
std::string DatasetCommand(const std::string& tool, const fs::path& seq, const fs::path& out, const fs::path& model) {
  if (tool == "vio_run") return Bin("vio_run") + " --dataset " + Q(seq) + " --out " + Q(out) + " --quiet";
  if (tool == "fuse_tsdf")
    return Bin("fuse_tsdf") + " --dataset " + Q(seq) + " --out " + Q(out) + " --voxel_size_m 0.05 --quiet";
  if (tool == "segment")
    return Bin("segment") + " --dataset " + Q(seq) + " --model_config " + Q(model) + " --models_root " +
           Q(model.parent_path()) + " --indoor --structure_step_px 8 --threads 1 --out " + Q(out) + " --quiet";
  if (tool == "convert") return Bin("dataset") + " convert " + Q(seq) + " " + Q(out) + " --overwrite --quiet";
  return Bin("dataset") + " info " + Q(seq) + " --strict";  // info
}

void AddDatasetCases() {
  const std::vector<std::string> tools = {"vio_run", "fuse_tsdf", "segment", "info", "convert"};
  for (const auto& c : Corruptions())
    for (const auto& tool : tools) {
      const std::string cname = c.name;
      if (cname == "groundtruth_nan" && tool == "segment") continue;  // segment reads no poses
      // Over a previous good output for two corruptions, into an absent --out for the others.
      const bool previous = tool != "info" && (cname == "depth_png_replaced_by_text" ||
                                               cname == "color_png_cut_short" || cname == "groundtruth_nan");
      AddPlain((tool == "info" || tool == "convert" ? "dataset_" : "") + tool + "_" + cname,
               [c, tool, previous](Env& env) {
                 const fs::path seq = env.CopySynth();
                 const fs::path model = tool == "segment" ? WriteTinyModel(env.dir / "model") : fs::path();
                 Plain p;
                 p.has_out = tool != "info";
                 p.stdout_is_report = tool == "info";
                 if (previous) p.previous = DatasetCommand(tool, SynthOnce(20), env.out, model);
                 c.apply(seq);
                 p.cmd = DatasetCommand(tool, seq, env.out, model);
                 p.names = {c.file};
                 return p;
               });
    }
}

// ---- dataset folders with --skip_bad_frames ----------------------------------------------------------

// What a run with --skip_bad_frames must leave for the 20-frame sequence with one bad frame
// (kFrame, the 10th): the other 19 frames' outputs, the bad one left out and listed in run.json.
void CheckSkippedFrameOutputs(const std::string& tool, const fs::path& out, Violations* v) {
  const std::string frame = kFrame;
  if (tool == "vio_run") {
    const auto lines = Lines(ReadText(out / "trajectory.txt"));
    const long poses = std::count_if(lines.begin(), lines.end(), [](const std::string& l) { return l[0] != '#'; });
    if (poses != 19) v->push_back("trajectory.txt holds " + std::to_string(poses) + " poses, expected 19");
    for (const auto& l : lines)
      if (l.rfind(frame, 0) == 0) v->push_back("trajectory.txt has a pose for the skipped frame: " + l);
  } else if (tool == "fuse_tsdf") {
    if (!fs::exists(out / "mesh.ply")) v->push_back("no mesh.ply");
  } else if (tool == "segment") {
    const std::set<std::string> labels = Listing(out / "labels");
    if (labels.size() != 19) v->push_back("labels/ holds " + std::to_string(labels.size()) + " files, expected 19");
    if (labels.count(frame + ".png")) v->push_back("labels/ has the skipped frame's image");
  }
}

// Corrupts frame kFrame, runs `tool --skip_bad_frames`: exit 0, one warning naming the file,
// run.json's results.skipped_frames lists that frame (index 9), the other frames' outputs whole.
Violations RunSkipBadFrame(Env& env, const std::string& tool, const Corruption& c) {
  const fs::path seq = env.CopySynth();
  const fs::path model = tool == "segment" ? WriteTinyModel(env.dir / "model") : fs::path();
  c.apply(seq);
  if (::testing::Test::HasFatalFailure()) return {"setup: the corruption failed"};
  const RunResult r = RunShell(DatasetCommand(tool, seq, env.out, model) + " --skip_bad_frames", env.dir, "run");
  Violations v;
  CheckExit(r, {0}, &v);
  CheckStreams(r, {c.file, "skip"}, {}, false, &v);
  if (r.code != 0) return v;
  nlohmann::json run;
  try {
    run = nlohmann::json::parse(ReadText(env.out / "run.json"));
  } catch (const std::exception& e) {
    return {"run.json does not parse: " + std::string(e.what())};
  }
  nlohmann::json skipped = run["results"].value("skipped_frames", nlohmann::json());
  if (!skipped.is_object() || skipped.value("count", -1) != 1 || !skipped["frames"].is_array() ||
      skipped["frames"].size() != 1) {
    v.push_back("run.json's results.skipped_frames does not list one frame: " + skipped.dump());
  } else {
    const nlohmann::json& f = skipped["frames"][0];
    if (f.value("index", -1) != 9 || f.value("name", "") != kFrame) v.push_back("wrong frame listed: " + f.dump());
    const std::string file = f.value("file", "");
    if (file.size() < std::string(c.file).size() ||
        file.compare(file.size() - std::strlen(c.file), std::string::npos, c.file) != 0)
      v.push_back("run.json names " + file + ", expected " + c.file);
  }
  if (tool == "fuse_tsdf" && run["results"].value("frames_fused", 0) != 19)
    v.push_back("fuse_tsdf fused " + run["results"].value("frames_fused", nlohmann::json()).dump() +
                " frames, expected 19");
  CheckSkippedFrameOutputs(tool, env.out, &v);
  return v;
}

void AddSkipBadFrameCases() {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"vio_run", "color_png_cut_short"}, {"vio_run", "depth_png_wrong_size"},
      {"vio_run", "depth_png_missing"},   {"fuse_tsdf", "depth_png_replaced_by_text"},
      {"fuse_tsdf", "depth_png_8bit"},    {"segment", "color_jpeg_cut_short"},
      {"segment", "depth_png_cut_short"},
  };
  for (const auto& [tool, corruption] : cases)
    for (const Corruption& c : Corruptions())
      if (c.name == corruption)
        Add("skip_bad_frames_" + tool + "_" + corruption,
            [tool = tool, c](Env& env) { return RunSkipBadFrame(env, tool, c); });
}

// ---- options --------------------------------------------------------------------------------------

void AddOptionCases() {
  AddPlain("dataset_synth_seed_negative", [](Env& env) {
    Plain p;
    p.cmd = Bin("dataset") + " synth --seed -1 --frames 2 --width 160 --height 120 --out " + Q(env.out) + " --quiet";
    p.names = {"--seed"};
    return p;
  });
  AddPlain("fuse_tsdf_voxel_size_1e_9", [](Env& env) {
    Plain p;
    p.cmd =
        Bin("fuse_tsdf") + " --dataset " + Q(env.CopySynth()) + " --out " + Q(env.out) + " --voxel_size_m 1e-9 --quiet";
    p.names = {"--voxel_size_m"};
    p.forbidden = {"check the depth scale"};
    return p;
  });
  AddPlain("fuse_tsdf_first_frame_past_the_end", [](Env& env) {
    Plain p;
    p.cmd = DatasetCommand("fuse_tsdf", env.CopySynth(), env.out, {}) + " --first_frame 1000";
    p.names = {"--first_frame"};
    p.forbidden = {"no frame of"};
    return p;
  });
  AddPlain("dataset_unknown_subcommand", [](Env& env) {
    Plain p;
    p.cmd = Bin("dataset") + " nosuch " + Q(env.in);
    p.has_out = false;
    p.names = {"nosuch"};
    p.forbidden = {"A subcommand is required"};
    return p;
  });
  // An unknown flag in every tool (after the subcommand), its required options given.
  const std::vector<std::pair<std::string, std::string>> tools = {
      {"dataset_synth", "dataset synth --nosuch 1 --frames 2 --out OUT"},
      {"dataset_convert", "dataset convert --nosuch 1 SEQ OUT"},
      {"dataset_info", "dataset info --nosuch 1 SEQ"},
      {"vio_run", "vio_run --nosuch 1 --dataset SEQ --out OUT"},
      {"fuse_tsdf", "fuse_tsdf --nosuch 1 --dataset SEQ --out OUT"},
      {"segment", "segment --nosuch 1 --dataset SEQ --model_config SEQ/none.yaml --out OUT"},
      {"eval_ate", "eval_ate --nosuch 1 --gt SEQ/groundtruth.txt --est SEQ/groundtruth.txt --out OUT"},
      {"eval_completeness", "eval_completeness --nosuch 1 --rec SEQ/scene_mesh.ply --gt SEQ/scene_mesh.ply --out OUT"},
  };
  for (const auto& [name, args] : tools)
    AddPlain(name + "_unknown_flag", [args = args](Env& env) {
      std::string a = args;
      for (const auto& [key, value] : {std::pair<std::string, fs::path>{"SEQ", env.in / "seq"}, {"OUT", env.out}})
        for (size_t at; (at = a.find(key)) != std::string::npos;) a.replace(at, key.size(), value.string());
      env.CopySynth();
      Plain p;
      p.cmd = Bin(a.substr(0, a.find(' '))) + a.substr(a.find(' '));
      p.names = {"--nosuch"};
      p.forbidden = {"is required", "A subcommand is required"};
      return p;
    });
  AddPlain("vio_run_unknown_flag_required_missing", [](Env& env) {
    Plain p;
    p.cmd = Bin("vio_run") + " --nosuch 1";
    p.has_out = false;
    p.names = {"--nosuch"};
    p.forbidden = {"is required"};
    return p;
  });
}

// ---- run level: file-size limit -------------------------------------------------------------------

// `ulimit -f BLOCKS` (512-byte blocks in sh) below what the tool writes: exit 3 naming the output,
// not death by SIGXFSZ (153), and --out as it was.
void AddFileSizeLimitCase(const std::string& name, Prior prior, int blocks,
                          const std::function<std::string(Env&)>& command) {
  AddPlain("ulimit_f_" + name, [=](Env& env) {
    Plain p;
    const std::string cmd = command(env);
    if (prior == Prior::kPrevious) p.previous = cmd;
    p.cmd = "ulimit -f " + std::to_string(blocks) + "; exec " + cmd;
    p.codes = {3};
    p.names = {env.out.filename().string()};
    return p;
  });
}

void AddFileSizeLimitCases() {
  const auto synth = [](Env& env) {
    return Bin("dataset") + " synth --frames 20 --width 160 --height 120 --no_progress --quiet --out " + Q(env.out);
  };
  AddFileSizeLimitCase("dataset_synth", Prior::kAbsent, 64, synth);
  AddFileSizeLimitCase("dataset_synth_over_previous", Prior::kPrevious, 64, synth);
  AddFileSizeLimitCase("dataset_convert", Prior::kAbsent, 64,
                       [](Env& env) { return DatasetCommand("convert", env.CopySynth(), env.out, {}); });
  AddFileSizeLimitCase("fuse_tsdf_over_previous", Prior::kPrevious, 64,
                       [](Env& env) { return DatasetCommand("fuse_tsdf", env.CopySynth(), env.out, {}); });
  AddFileSizeLimitCase("vio_run", Prior::kAbsent, 2,
                       [](Env& env) { return DatasetCommand("vio_run", env.CopySynth(), env.out, {}); });
  AddFileSizeLimitCase("segment_over_previous", Prior::kPrevious, 2, [](Env& env) {
    return DatasetCommand("segment", env.CopySynth(), env.out, WriteTinyModel(env.dir / "model"));
  });
  AddFileSizeLimitCase("eval_ate_over_previous", Prior::kPrevious, 8, [](Env& env) {
    WriteText(env.in / "gt.txt", HelixTum(30));
    return Bin("eval_ate") + " --gt " + Q(env.in / "gt.txt") + " --est " + Q(env.in / "gt.txt") + " --out " +
           Q(env.out) + " --quiet";
  });
  AddFileSizeLimitCase("eval_completeness", Prior::kAbsent, 8, [](Env& env) {
    WriteText(env.in / "square.ply", SquarePly(0));
    return Bin("eval_completeness") + " --rec " + Q(env.in / "square.ply") + " --gt " + Q(env.in / "square.ply") +
           " --density_per_m2 20000 --out " + Q(env.out) + " --quiet";
  });
}

// ---- run level: full disk -------------------------------------------------------------------------

// A full disk: the LD_PRELOAD module enospc_shim (enospc_shim.cc) makes writes to files under
// --out's parent folder fail with ENOSPC once a byte budget is spent. Exit 3 with one line naming
// --out and "No space left on device", nothing on stdout, --out as it was, no staging folder left.
// Not under AddressSanitizer: ASan's own write interceptors and its library-order check make a
// preloaded module there a different experiment, not verified.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kEnospcUnderAsan = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kEnospcUnderAsan = true;
#else
constexpr bool kEnospcUnderAsan = false;
#endif
#else
constexpr bool kEnospcUnderAsan = false;
#endif

// When the disk fills: at once, halfway through the previous run's bytes, or in run.json (every
// byte of the previous run's other files fits).
enum class DiskFull { kAtOnce, kHalfway, kInRunJson };

// The bytes of the files under `dir`, and those of dir/run.json.
std::pair<uint64_t, uint64_t> EnospcOutputBytes(const fs::path& dir) {
  uint64_t all = 0;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec))
    if (it->is_regular_file()) all += it->file_size();
  return {all, fs::exists(dir / "run.json") ? fs::file_size(dir / "run.json") : 0};
}

Violations RunDiskFull(Env& env, DiskFull when, const std::string& cmd) {
  if (kEnospcUnderAsan) return {"skip: the ENOSPC module is not used under AddressSanitizer"};
  Violations v;
  uint64_t budget = 0;
  if (when != DiskFull::kAtOnce) {
    const RunResult r = RunShell(cmd, env.dir, "previous");
    if (r.code != 0) return {"setup: the previous good run failed (" + CodeText(r.code) + "): " + Head(r.err + r.out)};
    const auto [all, run_json] = EnospcOutputBytes(env.out);
    budget = when == DiskFull::kHalfway ? all / 2 : all - run_json + run_json / 2;
  }
  const Snapshot before = Take(env.out, env.in);
  const RunResult r = RunShell("SEMSLAM_TEST_ENOSPC_PREFIX=" + Q(fs::canonical(env.out.parent_path())) +
                                   " SEMSLAM_TEST_ENOSPC_AFTER_BYTES=" + std::to_string(budget) +
                                   " LD_PRELOAD=" + Q(SEMSLAM_ENOSPC_SHIM) + " exec " + cmd,
                               env.dir, "run");
  CheckExit(r, {3}, &v);
  CheckStreams(r, {env.out.filename().string(), "no space left on device"}, {}, false, &v);
  if (!r.out.empty()) v.push_back("stdout is not empty: " + Head(r.out));
  CheckUnchanged(before, &v);
  return v;
}

void AddDiskFullCase(const std::string& name, DiskFull when, const std::function<std::string(Env&)>& command) {
  Add("enospc_" + name, [=](Env& env) { return RunDiskFull(env, when, command(env)); });
}

void AddDiskFullCases() {
  const auto synth = [](Env& env) {
    return Bin("dataset") + " synth --frames 20 --width 160 --height 120 --no_progress --quiet --out " + Q(env.out);
  };
  AddDiskFullCase("dataset_synth", DiskFull::kAtOnce, synth);
  AddDiskFullCase("dataset_synth_halfway_over_previous", DiskFull::kHalfway, synth);
  AddDiskFullCase("dataset_synth_in_run_json_over_previous", DiskFull::kInRunJson, synth);
  AddDiskFullCase("dataset_convert_halfway_over_previous", DiskFull::kHalfway,
                  [](Env& env) { return DatasetCommand("convert", env.CopySynth(), env.out, {}); });
  AddDiskFullCase("fuse_tsdf", DiskFull::kAtOnce,
                  [](Env& env) { return DatasetCommand("fuse_tsdf", env.CopySynth(), env.out, {}); });
  AddDiskFullCase("fuse_tsdf_in_run_json_over_previous", DiskFull::kInRunJson,
                  [](Env& env) { return DatasetCommand("fuse_tsdf", env.CopySynth(), env.out, {}); });
  AddDiskFullCase("vio_run_halfway_over_previous", DiskFull::kHalfway,
                  [](Env& env) { return DatasetCommand("vio_run", env.CopySynth(), env.out, {}); });
  AddDiskFullCase("vio_run_in_run_json_over_previous", DiskFull::kInRunJson,
                  [](Env& env) { return DatasetCommand("vio_run", env.CopySynth(), env.out, {}); });
  AddDiskFullCase("segment_halfway_over_previous", DiskFull::kHalfway, [](Env& env) {
    return DatasetCommand("segment", env.CopySynth(), env.out, WriteTinyModel(env.dir / "model"));
  });
  const auto ate = [](Env& env) {
    WriteText(env.in / "gt.txt", HelixTum(30));
    return Bin("eval_ate") + " --gt " + Q(env.in / "gt.txt") + " --est " + Q(env.in / "gt.txt") + " --out " +
           Q(env.out) + " --quiet";
  };
  AddDiskFullCase("eval_ate", DiskFull::kAtOnce, ate);
  AddDiskFullCase("eval_ate_in_run_json_over_previous", DiskFull::kInRunJson, ate);
  AddDiskFullCase("eval_completeness_halfway_over_previous", DiskFull::kHalfway, [](Env& env) {
    WriteText(env.in / "square.ply", SquarePly(0));
    return Bin("eval_completeness") + " --rec " + Q(env.in / "square.ply") + " --gt " + Q(env.in / "square.ply") +
           " --density_per_m2 20000 --out " + Q(env.out) + " --quiet";
  });
}

// ---- run level: signals ---------------------------------------------------------------------------

// Polls until the process has started working: a progress line on stdout or stderr, something new
// in --out's parent folder after half a second, or three seconds of running. False if it ended
// first.
bool WaitUntilWorking(pid_t pid, const fs::path& out, const fs::path& err, const fs::path& parent,
                      const std::set<std::string>& listing) {
  static const std::regex progress(R"(\[\d+/\d+\])");
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    if (std::regex_search(ReadText(out), progress) || std::regex_search(ReadText(err), progress)) return true;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if ((s > 0.5 && Listing(parent) != listing) || s > 3.0) return true;
    if (int code = 0; TryWait(pid, &code)) return false;  // ended before it worked
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// Sends `sig` to a run once it works: exit 128 + sig, a line saying so, --out as it was.
Violations RunInterrupted(Env& env, const std::vector<std::string>& argv, const std::string& previous, int sig) {
  Violations v;
  if (!previous.empty()) {
    const RunResult r = RunShell(previous, env.dir, "previous");
    if (r.code != 0) return {"setup: the previous good run failed (" + CodeText(r.code) + "): " + Head(r.err + r.out)};
  }
  const Snapshot before = Take(env.out, env.in);
  const fs::path out = env.dir / "run.stdout", err = env.dir / "run.stderr";
  const pid_t pid = Spawn(argv, out, err);
  if (!WaitUntilWorking(pid, out, err, env.out.parent_path(), before.parent)) {
    Wait(pid, 1);
    return {"setup: the run ended or printed no progress before the signal could be sent: " +
            Head(ReadText(err) + ReadText(out))};
  }
  kill(pid, sig);
  RunResult r;
  r.code = Wait(pid);
  r.out = ReadText(out);
  r.err = ReadText(err);
  CheckExit(r, {128 + sig}, &v);
  CheckStreams(r, {"interrupt|signal|sigint|sigterm"}, {}, false, &v);
  CheckUnchanged(before, &v);
  return v;
}

std::vector<std::string> SynthArgv(const fs::path& out, int frames) {
  return {(testing::BinDir() / "dataset").string(),
          "synth",
          "--frames",
          std::to_string(frames),
          "--width",
          "160",
          "--height",
          "120",
          "--out",
          out.string()};
}

std::vector<std::string> FuseArgv(const fs::path& seq, const fs::path& out) {
  return {(testing::BinDir() / "fuse_tsdf").string(),
          "--dataset",
          seq.string(),
          "--out",
          out.string(),
          "--voxel_size_m",
          "0.01"};
}

std::string ShellOf(const std::vector<std::string>& argv) {
  std::string s;
  for (const auto& a : argv) s += (s.empty() ? "" : " ") + Q(a);
  return s + " --quiet";
}

void AddSignalCases() {
  for (const auto& [sig, sname] : {std::pair<int, std::string>{SIGINT, "sigint"}, {SIGTERM, "sigterm"}}) {
    Add(sname + "_dataset_synth",
        [sig = sig](Env& env) { return RunInterrupted(env, SynthArgv(env.out, 400), "", sig); });
    Add(sname + "_dataset_synth_over_previous", [sig = sig](Env& env) {
      return RunInterrupted(env, SynthArgv(env.out, 400), ShellOf(SynthArgv(env.out, 20)) + " --no_progress", sig);
    });
  }
  Add("sigint_fuse_tsdf",
      [](Env& env) { return RunInterrupted(env, FuseArgv(env.CopySynth(60), env.out), "", SIGINT); });
  Add("sigterm_fuse_tsdf_over_previous", [](Env& env) {
    const fs::path seq = env.CopySynth(60);
    return RunInterrupted(env, FuseArgv(seq, env.out), DatasetCommand("fuse_tsdf", seq, env.out, {}), SIGTERM);
  });
}

// ---- run level: concurrent runs and replaced output sets ------------------------------------------

// A second run into an --out that a running one holds is refused (2 or 3, saying so); the first
// completes normally and nothing is left beside --out.
Violations RunConcurrent(Env& env) {
  Violations v;
  const std::set<std::string> parent = Listing(env.out.parent_path());
  const fs::path out1 = env.dir / "first.stdout", err1 = env.dir / "first.stderr";
  // The first run must outlast the second one's start and refusal: 150 frames (0.6 s) did not
  // when other builds loaded the machine, 400 frames (1.7 s idle) leave a margin.
  constexpr int kFirstFrames = 400;
  const pid_t first = Spawn(SynthArgv(env.out, kFirstFrames), out1, err1);
  if (!WaitUntilWorking(first, out1, err1, env.out.parent_path(), parent)) {
    Wait(first, 5);
    return {"setup: the first run ended or printed no progress: " + Head(ReadText(err1) + ReadText(out1))};
  }
  const RunResult second = RunShell(ShellOf(SynthArgv(env.out, 20)) + " --no_progress", env.dir, "second");
  RunResult r1;
  const bool first_still_running = !TryWait(first, &r1.code);
  if (first_still_running) r1.code = Wait(first);
  r1.out = ReadText(out1);
  r1.err = ReadText(err1);
  if (!first_still_running) return {"setup: the first run ended before the second one did: " + CodeText(r1.code)};
  Violations w;
  CheckExit(second, {2, 3}, &w);
  CheckStreams(second, {env.out.filename().string(), "lock|another|in use|busy|running"}, {}, false, &w);
  for (const auto& x : w) v.push_back("second run: " + x);
  if (r1.code != 0) v.push_back("first run: exit " + CodeText(r1.code) + ": " + Head(r1.err));
  const auto frames = Lines(ReadText(env.out / "rgb.txt"));
  const long listed = std::count_if(frames.begin(), frames.end(), [](const std::string& l) { return l[0] != '#'; });
  if (listed != kFirstFrames || Listing(env.out / "rgb").size() != kFirstFrames)
    v.push_back("--out does not hold the first run's " + std::to_string(kFirstFrames) + " frames (rgb.txt lists " +
                std::to_string(listed) + ")");
  if (ReadText(env.out / "run.json").find("\"completed\": true") == std::string::npos)
    v.push_back("--out's run.json does not say completed");
  std::set<std::string> now = Listing(env.out.parent_path());
  now.erase(env.out.filename().string());
  if (now != parent) v.push_back("left beside --out: " + Join(now));
  return v;
}

// A second successful run into an --out that held a larger output set leaves exactly what a run
// into a fresh folder leaves (no stale files of the first).
Violations RunReplaced(Env& env, const std::string& first, const std::string& second_without_out) {
  const RunResult r1 = RunShell(first, env.dir, "first");
  if (r1.code != 0) return {"setup: the first run failed (" + CodeText(r1.code) + "): " + Head(r1.err + r1.out)};
  const fs::path fresh = env.dir / "fresh";
  const RunResult ref = RunShell(second_without_out + " --out " + Q(fresh), env.dir, "fresh");
  if (ref.code != 0) return {"setup: the run into a fresh folder failed: " + Head(ref.err + ref.out)};
  const std::set<std::string> parent = Listing(env.out.parent_path());
  const RunResult r2 = RunShell(second_without_out + " --out " + Q(env.out), env.dir, "second");
  Violations v;
  CheckExit(r2, {0}, &v);
  const std::set<std::string> want = Names(HashTree(fresh)), got = Names(HashTree(env.out));
  std::set<std::string> stale, missing;
  std::set_difference(got.begin(), got.end(), want.begin(), want.end(), std::inserter(stale, stale.end()));
  std::set_difference(want.begin(), want.end(), got.begin(), got.end(), std::inserter(missing, missing.end()));
  if (!stale.empty()) v.push_back("stale files of the first run left in --out: " + Join(stale));
  if (!missing.empty()) v.push_back("missing from --out: " + Join(missing));
  if (Listing(env.out.parent_path()) != parent)
    v.push_back("left beside --out: " + Join(Listing(env.out.parent_path())));
  return v;
}

void AddRunLevelCases() {
  Add("concurrent_dataset_synth_into_one_out", RunConcurrent);
  Add("replace_eval_ate_plots_then_no_plots", [](Env& env) {
    WriteText(env.in / "gt.txt", HelixTum(30));
    WriteText(env.in / "est.txt", HelixTum(30));
    const std::string base =
        Bin("eval_ate") + " --gt " + Q(env.in / "gt.txt") + " --est " + Q(env.in / "est.txt") + " --quiet";
    return RunReplaced(env, base + " --out " + Q(env.out), base + " --no_plots --no_aligned");
  });
  Add("replace_eval_completeness_colored_then_not", [](Env& env) {
    WriteText(env.in / "square.ply", SquarePly(0));
    const std::string base = Bin("eval_completeness") + " --rec " + Q(env.in / "square.ply") + " --gt " +
                             Q(env.in / "square.ply") + " --density_per_m2 2000 --quiet";
    return RunReplaced(env, base + " --out " + Q(env.out), base + " --no_colored --table_formats md");
  });
  Add("replace_dataset_synth_20_then_10_frames", [](Env& env) {
    const std::string base = Bin("dataset") + " synth --width 160 --height 120 --no_progress --quiet";
    return RunReplaced(env, base + " --frames 20 --out " + Q(env.out), base + " --frames 10");
  });
}

// ---- the test ---------------------------------------------------------------------------------------

const std::vector<Case>& Cases() {
  if (Table().empty()) {
    AddPlyCases();
    AddEvalAteCases();
    AddDatasetCases();
    AddSkipBadFrameCases();
    AddOptionCases();
    AddFileSizeLimitCases();
    AddDiskFullCases();
    AddSignalCases();
    AddRunLevelCases();
  }
  return Table();
}

bool Strict() {
  const char* s = std::getenv("SEMSLAM_BAD_INPUT_STRICT");
  return s != nullptr && std::string(s) == "1";
}

class BadInput : public ::testing::TestWithParam<size_t> {};

TEST_P(BadInput, MeetsTheContract) {
  const Case& c = Cases()[GetParam()];
  Env env(testing::ScratchDir());
  const Violations v = c.run(env);
  if (::testing::Test::HasFatalFailure()) return;
  std::string all;
  for (const auto& x : v) all += "\n  " + x;
  for (const auto& x : v)
    if (x.rfind("setup:", 0) == 0) FAIL() << c.name << ": " << x;
  for (const auto& x : v)
    if (x.rfind("skip: ", 0) == 0) GTEST_SKIP() << c.name << ": " << x.substr(6);
  const bool known = kKnownFailingOnBranch.count(c.name) && !Strict();
  if (known && !v.empty()) GTEST_SKIP() << "pending fix: " << c.name << ":" << all;
  if (known) std::cout << "[ NOTICE ] " << c.name << " passes: remove it from kKnownFailingOnBranch\n";
  EXPECT_TRUE(v.empty()) << c.name << ":" << all;
  if (v.empty() && std::getenv("SEMSLAM_BAD_INPUT_KEEP") == nullptr) fs::remove_all(env.dir);
}

// Every listed known failure names a case of the table.
TEST(BadInputTable, KnownFailuresNameCases) {
  std::set<std::string> names;
  for (const auto& c : Cases()) EXPECT_TRUE(names.insert(c.name).second) << "duplicate case " << c.name;
  for (const auto& k : kKnownFailingOnBranch) EXPECT_TRUE(names.count(k)) << "no case named " << k;
}

INSTANTIATE_TEST_SUITE_P(Matrix, BadInput, ::testing::Range<size_t>(0, Cases().size()),
                         [](const ::testing::TestParamInfo<size_t>& info) {
                           std::string n = Cases()[info.param].name;
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

// Removes this process's scratch folder at exit (SEMSLAM_BAD_INPUT_KEEP=1 keeps it to inspect).
class ScratchCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    const char* keep = std::getenv("SEMSLAM_BAD_INPUT_KEEP");
    if (keep == nullptr || std::string(keep) != "1") fs::remove_all(testing::ScratchRoot());
  }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

}  // namespace
}  // namespace semslam

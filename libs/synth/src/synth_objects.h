// The generator's object ground truth (docs/synth.md "Object ground truth"): gt_objects.json and
// gt_tracks.txt from the scene's oriented boxes and each frame's instance pixels. Private to
// libs/synth.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <vector>

#include "semslam/core/camera.h"
#include "semslam/core/image.h"
#include "semslam/core/label_set.h"
#include "semslam/core/status.h"
#include "semslam/synth/scene.h"

namespace semslam::synth::internal {

// Structure classes (floor, wall, ceiling, window, door, picture) are not objects; every other
// class of the scene (furniture, monitors, plants, people, bottles, lamps, other objects) is.
bool IsGroundTruthObjectClass(uint16_t label);

// An object is visible in a frame with at least this many pixels in instances/: 200 px at
// 640 x 480, scaled by the image area (at least 1).
int64_t GroundTruthMinPixels(const Camera& camera);

// counts[k] = pixels of instance k (counts sized to max instance + 1 of the scene).
std::vector<uint32_t> CountInstancePixels(const LabelImage& instances, size_t num_objects);

// gt_objects.json (objects visible in at least one frame) and gt_tracks.txt (per frame, one line
// per visible object with its box), through io's object-map codec. pixels[i] = CountInstancePixels
// of frame i; moving[instance][i] = a moving object's box at frame i (gt_objects.json: its box at
// the first frame it is visible in, "dynamic": true).
Status WriteObjectGroundTruth(const std::filesystem::path& dir, const Scene& scene, const LabelSet& labels,
                              const std::vector<int64_t>& stamps_ns,
                              const std::vector<std::vector<uint32_t>>& pixels, int64_t min_pixels,
                              const std::map<uint32_t, std::vector<OrientedBox3>>& moving);

}  // namespace semslam::synth::internal

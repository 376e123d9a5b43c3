// One codec for 4x4 transform files, the contract between eval_ate (which writes the alignment it
// found as alignment.txt), eval_completeness --transform and fuse_tsdf --transform (which read it).
// The file holds a row-major 4x4 matrix as 16 numbers (whitespace or commas, '#' comments). The
// last row is 0 0 0 1 and the upper-left block a positive scale times a rotation: a rigid or a
// Sim(3) transform, x -> s R x + t.
#pragma once

#include <filesystem>
#include <string>

#include <Eigen/Core>

#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"

namespace semslam::io {

// InvalidArgument unless m is finite, its last row 0 0 0 1 and its 3x3 block s R with s > 0 and R
// a rotation (|R^T R - I| <= 1e-4); the scale goes to *scale.
Status CheckSimilarity(const Eigen::Matrix4d& m, double* scale = nullptr);

// Reads and checks a transform file; errors name the file (and the line of a bad number).
Expected<Eigen::Matrix4d> ReadTransformFile(const std::filesystem::path& path);

// The similarity of a matrix that passed CheckSimilarity (R is re-orthonormalised).
Sim3d SimilarityFromMatrix(const Eigen::Matrix4d& m);

// The file's text: one '#' line per line of `comment`, then the matrix of `transform` at full
// precision (%.17g: ReadTransformFile gives back the same doubles).
std::string FormatTransformFile(const Sim3d& transform, const std::string& comment);
// Writes FormatTransformFile's text atomically.
Status WriteTransformFile(const std::filesystem::path& path, const Sim3d& transform, const std::string& comment);

}  // namespace semslam::io

// PLY meshes and point clouds: binary little-endian and ASCII; vertices with optional normals
// (nx ny nz), colour (red green blue, uchar), label (ushort), instance (uint), confidence
// (float); faces as "vertex_indices" lists, optional face label. Files open in MeshLab,
// CloudCompare and Open3D. Reading accepts float/double coordinates, uchar/int/uint indices,
// extra unknown properties (skipped) and binary big-endian.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "semslam/core/mesh.h"
#include "semslam/core/status.h"

namespace semslam::io {

enum class PlyEncoding { kBinaryLittleEndian, kAscii };

struct PlyWriteOptions {
  PlyEncoding encoding = PlyEncoding::kBinaryLittleEndian;
  std::string comment = "semslam";
};

// Errors name the file (and, for ASCII, the line) and what was expected; a truncated file is
// an error, never a short mesh. Bounded: every element count in the header is at most 2^31 - 1
// and is checked against the bytes after the header (binary: count * smallest record size; ASCII:
// two bytes per value) before anything is allocated, so memory stays within the file (read
// whole) plus the mesh it holds. Rejected: vertex coordinates that are not finite floats (NaN,
// inf, beyond the float range), face indices that are not integers in [0, vertices), list
// lengths above 10^6, and in ASCII files any data after the declared records.
Expected<Mesh> ReadPly(const std::filesystem::path& path);
Status WritePly(const std::filesystem::path& path, const Mesh& mesh, const PlyWriteOptions& options = {});
// A line set: the mesh's vertices (and faces, if any) followed by "element edge" with int
// properties vertex1 and vertex2 per edge (map_objects' boxes.ply; MeshLab, CloudCompare and
// Open3D's read_line_set show the edges). Edge indices must name vertices.
Status WritePlyLineSet(const std::filesystem::path& path, const Mesh& mesh,
                       const std::vector<std::array<uint32_t, 2>>& edges, const PlyWriteOptions& options = {});

}  // namespace semslam::io

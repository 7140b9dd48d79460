// Writing point clouds as PLY (binary little endian), e.g. the samples of `partasm sample`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/scene.h"

namespace partasm::io {

/// A point cloud made of the samples of several parts.
struct PointCloud {
    MatrixX3f points;                     ///< N x 3, any frame (the writer does not transform)
    MatrixX3f normals;                    ///< N x 3 unit normals, or 0 rows
    std::vector<std::int32_t> part_id;    ///< N part indices, or empty
    std::vector<std::string> part_names;  ///< written as header comments "part <id> <name>"
    std::vector<std::string> comments;    ///< more header comments (one line each)
};

/// Writes `binary_little_endian 1.0` PLY with one `vertex` element: float x, y, z, then
/// float nx, ny, nz when normals are present, then int part_id when part ids are present.
/// Written atomically; throws Error(output) when it cannot be written. Preconditions: normals
/// and part_id are empty or have one row / entry per point (PARTASM_ASSERT).
void write_point_cloud_ply(const std::string& path, const PointCloud& cloud);

/// Reads a PLY written by write_point_cloud_ply (binary little endian or ASCII, float xyz,
/// optional float normals and int part_id; other vertex properties must be float or int and
/// are skipped). Throws Error(input) when it cannot be read, Error(format) when malformed.
PointCloud read_point_cloud_ply(const std::string& path);

}  // namespace partasm::io

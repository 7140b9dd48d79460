// The one record that flows through training and assembly: a shape's parts as canonical point
// clouds with their ground-truth poses, equivalence ids and contacts (docs/dataset.md).
//
// Frames and units
// - Object space: the input scene's frame (file units).
// - Normalized object space: x_norm = (x_object - centre) / scale.
// - Part canonical frame: each part's own frame (canonical_frame stage); a canonical point c maps
//   to normalized object space by the part's pose: x_norm = R(q) * c + t.
// Point clouds, translations and contact points are all in normalized units.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace partasm::io {

/// Limits on a record read from a file (HDF5 shards, DGL-Net arrays), checked before anything is
/// allocated; a record beyond them is Error(format) (docs/dataset.md "Limits").
constexpr std::size_t kMaxShapeParts = 1024;         ///< parts per shape
constexpr std::size_t kMaxPointsPerPart = 1u << 20;  ///< points per part (1,048,576)
constexpr std::size_t kMaxShapePoints = 1u << 24;    ///< parts x points (16,777,216: 192 MB)

/// P x 7 float poses, one row per part: [tx, ty, tz, qw, qx, qy, qz] (DGL-Net convention):
/// translation in normalized units and a unit quaternion, mapping the part's canonical frame to
/// normalized object space (canonical -> assembled).
using PoseMatrix = Eigen::Matrix<float, Eigen::Dynamic, 7, Eigen::RowMajor>;
/// (P*P) x 4 float contacts, row i*P + j: [flag, x, y, z]; flag 1 when parts i and j touch, else
/// 0; xyz = the point of part i closest to part j, in part i's canonical frame (normalized
/// units), zero when flag is 0. The diagonal (i == j) is all zero.
using ContactMatrix = Eigen::Matrix<float, Eigen::Dynamic, 4, Eigen::RowMajor>;
/// n x 3 float points, row-major.
using PointMatrix = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// One preprocessed shape with P parts and n points per part.
struct ShapeRecord {
    std::string shape_id;  ///< unique within a dataset ("chair_0007", PartNet anno id, ...)
    std::string category;  ///< "chair", ...; may be empty
    std::string split;     ///< "train", "val" or "test"
    std::string source;    ///< the input file or folder it was made from

    std::vector<std::string> part_names;   ///< P, unique within the shape
    std::vector<std::string> part_labels;  ///< P semantic labels ("leg"); entries may be empty

    /// P clouds of n x 3 points each, part canonical frame, normalized units.
    std::vector<PointMatrix> points;
    /// P clouds of n x 3 unit normals (canonical frame) matching `points`, or empty when absent.
    std::vector<PointMatrix> normals;

    PoseMatrix poses;  ///< P x 7, see PoseMatrix
    /// P equivalence ids: parts with the same id are geometrically interchangeable. Ids are
    /// 0-based and numbered in order of first appearance.
    std::vector<std::int32_t> equivalence;
    ContactMatrix contacts;  ///< (P*P) x 4, see ContactMatrix

    /// Normalization: x_norm = (x_object - centre) / scale; scale in object (file) units.
    double scale = 1.0;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< object frame, file units

    std::size_t part_count() const { return part_names.size(); }
    /// Points per part (n), 0 when there are no parts.
    std::size_t points_per_part() const {
        return points.empty() ? 0 : static_cast<std::size_t>(points.front().rows());
    }
    /// Row of `contacts` for the ordered pair (i, j).
    Eigen::Index contact_row(std::size_t i, std::size_t j) const {
        return static_cast<Eigen::Index>(i * part_count() + j);
    }
};

/// The record with its parts in another order: part k of the result is part order[k] of
/// `record` (order is a permutation of 0..P-1). Every per-part field and both axes of the
/// contacts follow; equivalence ids are renumbered in order of first appearance.
ShapeRecord permute_parts(const ShapeRecord& record, const std::vector<std::size_t>& order);

/// Checks the documented shapes (P names/labels/clouds/poses/ids, (P*P) x 4 contacts, equal n
/// for every part, normals absent or matching). Throws Error(format) "<shape id>: <what>".
void validate_shape_record(const ShapeRecord& record);

}  // namespace partasm::io

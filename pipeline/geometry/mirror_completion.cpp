#include "pipeline/geometry/mirror_completion.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "pipeline/geometry/cloud_chamfer.h"

namespace partasm::pipeline {

namespace {

Eigen::Vector3d position_of(const io::PoseMatrix& poses, std::size_t i) {
    return poses.row(Eigen::Index(i)).head<3>().transpose().cast<double>();
}

Eigen::Matrix3d rotation_of(const io::PoseMatrix& poses, std::size_t i) {
    const auto e = Eigen::Index(i);
    return Eigen::Quaterniond(poses(e, 3), poses(e, 4), poses(e, 5), poses(e, 6))
        .normalized()
        .toRotationMatrix();
}

Eigen::Vector3d mirrored(Eigen::Vector3d x, const MirrorPlane& plane) {
    x[plane.axis] = 2.0 * plane.offset - x[plane.axis];
    return x;
}

Eigen::Matrix3d mirror_matrix(const MirrorPlane& plane) {
    Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
    m(plane.axis, plane.axis) = -1.0;
    return m;
}

// The first `points` points of a part's canonical cloud, turned by r (about the frame's origin).
Eigen::MatrixX3f turned(const io::PointMatrix& cloud, const Eigen::Matrix3d& r, int points) {
    const Eigen::Index n = std::min<Eigen::Index>(cloud.rows(), points);
    return cloud.topRows(n) * r.cast<float>().transpose();
}

// A place a part of one class may take: where, and turned how.
struct Slot {
    Eigen::Vector3d at;
    Eigen::Matrix3d rotation;  // the twin's rotation, mirrored; the part's own signs chosen later
    bool reflected = false;    // an odd number of mirrors: det(rotation) = -1
    std::size_t twin = 0;
};

// Support of the plane x_axis = c: the placed parts whose mirror image lies within tol of a
// placed part of their class.
int plane_support(const io::ShapeRecord& r, const std::vector<std::size_t>& placed_parts,
                  const MirrorPlane& plane, double tol) {
    int support = 0;
    for (const std::size_t k : placed_parts) {
        const Eigen::Vector3d m = mirrored(position_of(r.poses, k), plane);
        for (const std::size_t l : placed_parts)
            if (r.equivalence[l] == r.equivalence[k] &&
                (m - position_of(r.poses, l)).norm() < tol) {
                ++support;
                break;
            }
    }
    return support;
}

}  // namespace

std::vector<MirrorPlane> mirror_planes(const io::ShapeRecord& r, const std::vector<bool>& placed,
                                       const MirrorCompletionOptions& o) {
    std::vector<std::size_t> parts;
    for (std::size_t i = 0; i < r.part_count() && i < placed.size(); ++i)
        if (placed[i]) parts.push_back(i);
    const int needed = std::max(2, int(std::ceil(o.min_support * double(parts.size()) - 1e-9)));
    std::vector<MirrorPlane> planes;
    if (int(parts.size()) < needed) return planes;
    for (int axis = 0; axis < 3; ++axis) {
        // Candidate offsets: midway between two placed parts of one class (or through one).
        MirrorPlane best{axis, 0.0, 0};
        for (std::size_t a = 0; a < parts.size(); ++a)
            for (std::size_t b = a; b < parts.size(); ++b) {
                if (r.equivalence[parts[a]] != r.equivalence[parts[b]]) continue;
                const MirrorPlane plane{axis,
                                        0.5 * (position_of(r.poses, parts[a])[axis] +
                                               position_of(r.poses, parts[b])[axis]),
                                        0};
                const int s = plane_support(r, parts, plane, o.tolerance);
                if (s > best.support) best = MirrorPlane{axis, plane.offset, s};
            }
        if (best.support < needed) continue;
        // The offset refined: the mean of the midpoints of the pairs the plane maps.
        double sum = 0.0;
        int n = 0;
        for (const std::size_t k : parts) {
            const Eigen::Vector3d pk = position_of(r.poses, k), m = mirrored(pk, best);
            for (const std::size_t l : parts)
                if (r.equivalence[l] == r.equivalence[k] &&
                    (m - position_of(r.poses, l)).norm() < o.tolerance) {
                    sum += 0.5 * (pk[axis] + position_of(r.poses, l)[axis]);
                    ++n;
                    break;
                }
        }
        if (n > 0) best.offset = sum / double(n);
        planes.push_back(best);
    }
    return planes;
}

int complete_by_mirror(const io::ShapeRecord& r, const std::vector<bool>& placed,
                       io::PoseMatrix& poses, const MirrorCompletionOptions& o) {
    const std::size_t p = r.part_count();
    if (placed.size() != p || std::size_t(poses.rows()) != p || r.equivalence.size() != p) return 0;
    const std::vector<MirrorPlane> planes = mirror_planes(r, placed, o);
    if (planes.empty()) return 0;

    // Every mirror image of a placed part across one plane or two.
    std::vector<Slot> slots;
    for (std::size_t j = 0; j < p; ++j) {
        if (!placed[j]) continue;
        const Eigen::Vector3d tj = position_of(r.poses, j);
        const Eigen::Matrix3d rj = rotation_of(r.poses, j);
        for (std::size_t a = 0; a < planes.size(); ++a) {
            slots.push_back({mirrored(tj, planes[a]), mirror_matrix(planes[a]) * rj, true, j});
            for (std::size_t b = a + 1; b < planes.size(); ++b)
                slots.push_back({mirrored(mirrored(tj, planes[a]), planes[b]),
                                 mirror_matrix(planes[b]) * mirror_matrix(planes[a]) * rj, false,
                                 j});
        }
    }
    // A slot is free when no placed part of the twin's class stands there, nor a part to place
    // that took a slot before.
    std::vector<std::pair<std::int32_t, Eigen::Vector3d>> used;
    const auto taken = [&](const Slot& s) {
        const std::int32_t cls = r.equivalence[s.twin];
        for (std::size_t l = 0; l < p; ++l)
            if (placed[l] && r.equivalence[l] == cls &&
                (s.at - position_of(r.poses, l)).norm() < o.tolerance)
                return true;
        for (const auto& [c, x] : used)
            if (c == cls && (s.at - x).norm() < o.tolerance) return true;
        return false;
    };

    // Greedy: the part to place nearest to a free slot of its class takes it, and so on.
    std::vector<bool> done(p, false);
    int moved = 0;
    for (;;) {
        double best_d = std::numeric_limits<double>::max();
        std::size_t best_i = p, best_s = 0;
        for (std::size_t i = 0; i < p; ++i) {
            if (placed[i] || done[i]) continue;
            const Eigen::Vector3d at = position_of(poses, i);
            for (std::size_t s = 0; s < slots.size(); ++s) {
                if (r.equivalence[slots[s].twin] != r.equivalence[i]) continue;
                const double d = (slots[s].at - at).norm();
                if (d >= best_d || (o.reach > 0 && d > o.reach) || taken(slots[s])) continue;
                best_d = d;
                best_i = i;
                best_s = s;
            }
        }
        if (best_i == p) break;
        const Slot& s = slots[best_s];
        // The part's own canonical signs that lay its points best onto the twin's image (a
        // mirrored rotation needs an odd number of them to turn back into a rotation; two
        // twins' frames may also differ by the signs their principal axes took).
        static const Eigen::Vector3d kSigns[8] = {{1, 1, 1},   {1, -1, -1}, {-1, 1, -1},
                                                  {-1, -1, 1}, {-1, 1, 1},  {1, -1, 1},
                                                  {1, 1, -1},  {-1, -1, -1}};
        const int first = s.reflected ? 4 : 0;
        Eigen::Matrix3d rotation = s.rotation * kSigns[first].asDiagonal();
        double best_c = std::numeric_limits<double>::max();
        const Eigen::MatrixX3f image = turned(r.points[s.twin], s.rotation, o.points);
        for (int k = first; k < first + 4; ++k) {
            const Eigen::Matrix3d cand = s.rotation * kSigns[k].asDiagonal();
            const double c = cloud_chamfer(turned(r.points[best_i], cand, o.points), image);
            if (c < best_c) {
                best_c = c;
                rotation = cand;
            }
        }
        Eigen::Quaterniond q(rotation);
        q.normalize();
        if (q.w() < 0) q.coeffs() = -q.coeffs();
        poses.row(Eigen::Index(best_i)) << float(s.at.x()), float(s.at.y()), float(s.at.z()),
            float(q.w()), float(q.x()), float(q.y()), float(q.z());
        used.emplace_back(r.equivalence[best_i], s.at);
        done[best_i] = true;
        ++moved;
    }
    return moved;
}

}  // namespace partasm::pipeline

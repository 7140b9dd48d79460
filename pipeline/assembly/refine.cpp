// Pose refinement: snap, contact, symmetry, floor (pipeline/assembly/refine.h).
#include "pipeline/assembly/refine.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <sstream>

#include "io/error.h"
#include "pipeline/geometry/axis_rotations.h"

namespace partasm::pipeline {
namespace {

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;

struct PartPose {
    Mat3 r;
    Vec3 t;
};

PartPose read_pose(const io::PoseMatrix& poses, Eigen::Index i) {
    Eigen::Quaterniond q(poses(i, 3), poses(i, 4), poses(i, 5), poses(i, 6));
    if (q.norm() < 1e-12) q = Eigen::Quaterniond::Identity();
    return {q.normalized().toRotationMatrix(), Vec3(poses(i, 0), poses(i, 1), poses(i, 2))};
}

void write_pose(io::PoseMatrix& poses, Eigen::Index i, const PartPose& p) {
    Eigen::Quaterniond q(p.r);
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    poses.row(i) << float(p.t.x()), float(p.t.y()), float(p.t.z()), float(q.w()), float(q.x()),
        float(q.y()), float(q.z());
}

// Part points posed, the first `n` of the cloud.
Eigen::MatrixX3d posed(const io::PointMatrix& canonical, const PartPose& p, int n) {
    const Eigen::Index rows = std::min<Eigen::Index>(n, canonical.rows());
    return (canonical.topRows(rows).cast<double>() * p.r.transpose()).rowwise() + p.t.transpose();
}

// Closest pair between two point sets: distance and the vector from a's point to b's.
double closest_pair(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b, Vec3& a_to_b) {
    double best = 1e300;
    a_to_b = Vec3::Zero();
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
        const Eigen::VectorXd d = (b.rowwise() - a.row(i)).rowwise().squaredNorm();
        Eigen::Index j = 0;
        const double m = d.minCoeff(&j);
        if (m < best) {
            best = m;
            a_to_b = (b.row(j) - a.row(i)).transpose();
        }
    }
    return std::sqrt(best);
}

void snap(std::vector<PartPose>& parts, const RefineOptions& o, RefineSummary& s) {
    const double min_trace =
        1.0 + 2.0 * std::cos(o.snap_degrees * M_PI / 180.0);  // trace of R A^T at the limit
    for (PartPose& p : parts) {
        double best = -4;
        const Mat3* nearest = nullptr;
        for (const Mat3& a : axis_rotations()) {
            const double tr = (p.r * a.transpose()).trace();
            if (tr > best) best = tr, nearest = &a;
        }
        if (nearest && best >= min_trace && !p.r.isApprox(*nearest, 1e-12)) {
            p.r = *nearest;
            ++s.snapped;
        }
    }
}

void close_contacts(const io::ShapeRecord& rec, std::vector<PartPose>& parts,
                    const RefineOptions& o, RefineSummary& s) {
    const std::size_t P = parts.size();
    if (P < 2) return;
    // Smallest parts first (by canonical bounding-box diagonal): small parts move onto big ones.
    std::vector<double> size(P);
    for (std::size_t i = 0; i < P; ++i) {
        const io::PointMatrix& c = rec.points[i];
        size[i] = c.rows() ? double((c.colwise().maxCoeff() - c.colwise().minCoeff()).norm()) : 0.0;
    }
    std::vector<std::size_t> order(P);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return size[a] < size[b]; });
    std::vector<bool> moved(P, false);
    for (int round = 0; round < o.contact_rounds; ++round) {
        std::vector<Eigen::MatrixX3d> pts(P);
        for (std::size_t i = 0; i < P; ++i) pts[i] = posed(rec.points[i], parts[i], o.points);
        bool any = false;
        for (std::size_t i : order) {
            double nearest = 1e300;
            Vec3 step = Vec3::Zero();
            for (std::size_t j = 0; j < P; ++j) {
                if (j == i) continue;
                Vec3 v = Vec3::Zero();
                const double d = closest_pair(pts[i], pts[j], v);
                if (d < nearest) nearest = d, step = v;
            }
            if (nearest <= o.contact_touch || nearest >= o.contact_gap) continue;
            // Close the gap to contact_touch / 2 along the closest pair.
            const Vec3 delta = step * (1.0 - 0.5 * o.contact_touch / nearest);
            parts[i].t += delta;
            pts[i].rowwise() += delta.transpose();
            if (!moved[i]) ++s.contacts_closed;
            moved[i] = any = true;
        }
        if (!any) break;
    }
}

void symmetrize(const io::ShapeRecord& rec, std::vector<PartPose>& parts, const RefineOptions& o,
                RefineSummary& s) {
    const std::size_t P = parts.size();
    std::vector<bool> paired(P, false);
    for (std::size_t i = 0; i < P; ++i) {
        if (paired[i]) continue;
        // The nearest mirror partner of the same class.
        std::size_t best = P;
        double best_d = o.symmetry_tolerance;
        const Vec3 m(-parts[i].t.x(), parts[i].t.y(), parts[i].t.z());
        for (std::size_t k = i + 1; k < P; ++k) {
            if (paired[k] || rec.equivalence[k] != rec.equivalence[i]) continue;
            const double d = (m - parts[k].t).norm();
            if (d < best_d && std::abs(parts[i].t.x()) > 0.5 * o.symmetry_tolerance)
                best_d = d, best = k;
        }
        if (best < P) {
            const Vec3 a = parts[i].t, b = parts[best].t;
            const double x = 0.5 * (a.x() - b.x());
            const double y = 0.5 * (a.y() + b.y()), z = 0.5 * (a.z() + b.z());
            parts[i].t = Vec3(x, y, z);
            parts[best].t = Vec3(-x, y, z);
            paired[i] = paired[best] = true;
            s.symmetrized += 2;
        }
    }
    for (std::size_t i = 0; i < P; ++i) {
        if (paired[i]) continue;
        bool has_twin = false;  // a part with class mates that found no mirror partner stays
        for (std::size_t k = 0; k < P; ++k)
            has_twin = has_twin || (k != i && rec.equivalence[k] == rec.equivalence[i]);
        if (!has_twin && std::abs(parts[i].t.x()) < 0.5 * o.symmetry_tolerance &&
            parts[i].t.x() != 0.0) {
            parts[i].t.x() = 0.0;
            ++s.symmetrized;
        }
    }
}

void align_classes(const io::ShapeRecord& rec, std::vector<PartPose>& parts, const RefineOptions& o,
                   RefineSummary& s) {
    const std::size_t P = parts.size();
    std::vector<bool> moved(P, false);
    // Each part's extent along each object axis as posed: a run may not be wider than half of its
    // members' smallest extent, so that aligning never moves class mates onto each other (a bed's
    // slats, a few centimetres apart along its length, stay apart).
    std::vector<Vec3> extent(P);
    for (std::size_t i = 0; i < P; ++i) {
        const Eigen::MatrixX3d x = posed(rec.points[i], parts[i], o.points);
        extent[i] = x.rows() ? Vec3(x.colwise().maxCoeff() - x.colwise().minCoeff()) : Vec3::Zero();
    }
    std::vector<std::int32_t> classes(rec.equivalence.begin(), rec.equivalence.end());
    std::sort(classes.begin(), classes.end());
    classes.erase(std::unique(classes.begin(), classes.end()), classes.end());
    for (std::int32_t c : classes) {
        std::vector<std::size_t> members;
        for (std::size_t i = 0; i < P; ++i)
            if (rec.equivalence[i] == c) members.push_back(i);
        if (members.size() < 2) continue;
        for (int axis = 0; axis < 3; ++axis) {
            std::vector<std::size_t> order = members;
            std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
                return parts[a].t[axis] < parts[b].t[axis];
            });
            for (std::size_t first = 0; first < order.size();) {
                std::size_t last = first;
                double smallest = extent[order[first]][axis];
                while (last + 1 < order.size()) {
                    const double next = std::min(smallest, extent[order[last + 1]][axis]);
                    const double width =
                        parts[order[last + 1]].t[axis] - parts[order[first]].t[axis];
                    if (width >= o.align_tolerance || width >= 0.5 * next) break;
                    smallest = next;
                    ++last;
                }
                if (last > first) {
                    double mean = 0;
                    for (std::size_t k = first; k <= last; ++k) mean += parts[order[k]].t[axis];
                    mean /= double(last - first + 1);
                    for (std::size_t k = first; k <= last; ++k) {
                        if (parts[order[k]].t[axis] != mean) moved[order[k]] = true;
                        parts[order[k]].t[axis] = mean;
                    }
                }
                first = last + 1;
            }
        }
    }
    for (bool m : moved) s.aligned += m ? 1 : 0;
}

void floor_parts(const io::ShapeRecord& rec, std::vector<PartPose>& parts, const RefineOptions& o,
                 RefineSummary& s) {
    const std::size_t P = parts.size();
    std::vector<double> bottom(P);
    for (std::size_t i = 0; i < P; ++i)
        bottom[i] = posed(rec.points[i], parts[i], o.points).col(1).minCoeff();
    const double floor = *std::min_element(bottom.begin(), bottom.end());
    for (std::size_t i = 0; i < P; ++i) {
        const double gap = bottom[i] - floor;
        if (gap > 0 && gap < o.floor_gap) {
            parts[i].t.y() -= gap;
            ++s.floored;
        }
    }
}

}  // namespace

io::PoseMatrix refine_poses(const io::ShapeRecord& record, const io::PoseMatrix& poses,
                            const RefineOptions& o, RefineSummary* summary) {
    const std::size_t P = record.part_count();
    if (std::size_t(poses.rows()) != P || record.points.size() != P ||
        record.equivalence.size() != P)
        throw Error(ErrorKind::model, "refine: " + std::to_string(poses.rows()) + " poses for " +
                                          std::to_string(P) + " parts");
    RefineSummary s;
    std::vector<PartPose> parts(P);
    for (std::size_t i = 0; i < P; ++i) parts[i] = read_pose(poses, Eigen::Index(i));
    if (o.snap) snap(parts, o, s);
    if (o.contact) close_contacts(record, parts, o, s);
    if (o.symmetry) symmetrize(record, parts, o, s);
    if (o.align) align_classes(record, parts, o, s);
    if (o.floor && P > 1) floor_parts(record, parts, o, s);
    io::PoseMatrix out = poses;
    for (std::size_t i = 0; i < P; ++i) write_pose(out, Eigen::Index(i), parts[i]);
    if (summary) *summary = s;
    return out;
}

RefineOptions with_refine_steps(const std::string& steps, RefineOptions base) {
    base.snap = base.contact = base.symmetry = base.align = base.floor = false;
    if (steps.empty() || steps == "none") return base;
    std::stringstream in(steps);
    for (std::string step; std::getline(in, step, ',');) {
        if (step == "snap")
            base.snap = true;
        else if (step == "contact")
            base.contact = true;
        else if (step == "symmetry")
            base.symmetry = true;
        else if (step == "align")
            base.align = true;
        else if (step == "floor")
            base.floor = true;
        else
            throw Error(ErrorKind::usage,
                        "--refine-steps: unknown step '" + step +
                            "' (expected snap, contact, symmetry, align, floor or none)");
    }
    return base;
}

std::string refine_steps_text(const RefineOptions& o) {
    std::string out;
    for (auto [on, name] : {std::pair{o.snap, "snap"}, std::pair{o.contact, "contact"},
                            std::pair{o.symmetry, "symmetry"}, std::pair{o.align, "align"},
                            std::pair{o.floor, "floor"}})
        if (on) {
            if (!out.empty()) out += ',';
            out += name;
        }
    return out.empty() ? "none" : out;
}

}  // namespace partasm::pipeline

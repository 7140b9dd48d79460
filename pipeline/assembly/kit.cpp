// Preparing a kit for a pose provider: sampling, canonical frames, normalization, equivalence.
#include "pipeline/assembly/kit.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <chrono>
#include <filesystem>

#include "io/error.h"
#include "pipeline/geometry/canonical_frame.h"
#include "pipeline/geometry/normalization.h"
#include "pipeline/geometry/shape_record_builder.h"
#include "pipeline/duration.h"

namespace partasm::pipeline {

Eigen::Matrix4d pose_to_matrix(const Eigen::Matrix<float, 1, 7>& pose) {
    Eigen::Quaterniond q(double(pose(3)), double(pose(4)), double(pose(5)), double(pose(6)));
    if (!(q.norm() > 0)) throw Error(ErrorKind::model, "pose quaternion is zero or not finite");
    q.normalize();
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = q.toRotationMatrix();
    m.topRightCorner<3, 1>() = pose.head<3>().cast<double>().transpose();
    return m;
}

Eigen::Matrix<float, 1, 7> matrix_to_pose(const Eigen::Matrix4d& m) {
    Eigen::Quaterniond q(Eigen::Matrix3d(m.topLeftCorner<3, 3>()));
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    Eigen::Matrix<float, 1, 7> p;
    p << float(m(0, 3)), float(m(1, 3)), float(m(2, 3)), float(q.w()), float(q.x()), float(q.y()),
        float(q.z());
    return p;
}

Eigen::Matrix4d kit_to_assembled(const PreparedKit& kit, std::size_t i,
                                 const Eigen::Matrix<float, 1, 7>& pose,
                                 const Eigen::Vector3d& offset) {
    Eigen::Matrix4d m = pose_to_matrix(pose);
    m.topRightCorner<3, 1>() = m.topRightCorner<3, 1>() * kit.record.scale + offset;
    // canonical_to_kit is rigid: its inverse is the transpose of the rotation.
    const Eigen::Matrix4d& c = kit.canonical_to_kit[i];
    Eigen::Matrix4d inv = Eigen::Matrix4d::Identity();
    inv.topLeftCorner<3, 3>() = c.topLeftCorner<3, 3>().transpose();
    inv.topRightCorner<3, 1>() = -(c.topLeftCorner<3, 3>().transpose() * c.topRightCorner<3, 1>());
    return m * inv;
}

PreparedKit prepare_kit(const io::Scene& kit, const KitOptions& options) {
    if (kit.parts.empty()) throw Error(ErrorKind::format, "kit has no parts");
    io::Scene scene;
    scene.up_axis = kit.up_axis;
    scene.unit_scale = kit.unit_scale;
    for (const io::Part& part : kit.parts) {
        io::Part p;
        p.name = part.name;
        p.label = part.label;
        p.mesh = part.mesh;
        p.transform = part.transform;
        scene.parts.push_back(std::move(p));
    }
    scene = bake_transforms(scene);

    // Exactly the conventions of the training records (pipeline/geometry/shape_record_builder.h);
    // the kit's poses are the parts' poses where they lie in the kit.
    RecordOptions ro;
    ro.points = options.points;
    ro.seed = options.seed;
    ro.sample_mode = options.sample_mode;
    ro.farthest_point = options.farthest_point;
    ro.normals = true;
    ro.equivalence = options.equivalence;
    PreparedKit out;
    double normalization_ms = 0;
    PartRecords parts =
        build_part_records(scene, ro, [&](const char* stage, const std::function<void()>& f) {
            const auto t0 = std::chrono::steady_clock::now();
            f();
            const double ms = ms_since(t0);
            // Reported stages: "frames" (frames + scale), "sampling" (sampling + poses),
            // "equivalence".
            const std::string name = stage;
            if (name == "normalization")
                normalization_ms = ms;
            else if (name == "frames" || name == "sampling" || name == "equivalence")
                out.timings_ms.emplace_back(name, ms);
            else if (!out.timings_ms.empty())
                out.timings_ms.back().second += ms;
        });
    if (!out.timings_ms.empty() && out.timings_ms.front().first == "frames")
        out.timings_ms.front().second += normalization_ms;

    out.unit_scale = kit.unit_scale;
    out.record = std::move(parts.record);
    io::ShapeRecord& r = out.record;
    r.source = kit.source;
    r.shape_id = kit.source.empty() ? "kit" : std::filesystem::path(kit.source).stem().string();
    if (r.shape_id.empty()) r.shape_id = "kit";
    for (std::size_t i = 0; i < scene.parts.size(); ++i) {
        out.canonical_to_kit.push_back(parts.frames[i].canonical_to_local);
        out.kit_bounds.push_back(io::world_bounds(scene.parts[i]));
    }
    return out;
}

}  // namespace partasm::pipeline

#include "pipeline/assembly_kit.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <chrono>
#include <filesystem>

#include "io/error.h"
#include "pipeline/canonical_frame.h"
#include "pipeline/normalization.h"

namespace partasm::pipeline {

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// As pipeline/shape_record_builder: frames are fitted to the geometry where it sits, so a node
// transform with scale or shear is applied to the vertices first (canonical -> kit stays rigid).
io::Part baked(const io::Part& part) {
    io::Part out;
    out.name = part.name;
    out.mesh = part.mesh;
    const Eigen::Matrix4d& m = part.transform;
    if (m.isIdentity(0.0)) return out;
    const Eigen::Matrix3d a = m.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = m.topRightCorner<3, 1>();
    for (Eigen::Index v = 0; v < out.mesh.positions.rows(); ++v)
        out.mesh.positions.row(v) =
            (a * out.mesh.positions.row(v).cast<double>().transpose() + t).cast<float>().transpose();
    if (out.mesh.normals.rows() > 0) {
        const Eigen::Matrix3d n = a.inverse().transpose();
        for (Eigen::Index v = 0; v < out.mesh.normals.rows(); ++v)
            out.mesh.normals.row(v) =
                (n * out.mesh.normals.row(v).cast<double>().transpose()).normalized().cast<float>().transpose();
    }
    return out;
}

}  // namespace

Eigen::Matrix4d pose_to_matrix(const Eigen::Matrix<float, 1, 7>& pose) {
    Eigen::Quaterniond q(double(pose(3)), double(pose(4)), double(pose(5)), double(pose(6)));
    if (!(q.norm() > 0)) throw Error(ErrorKind::model, "pose quaternion is zero");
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
    p << float(m(0, 3)), float(m(1, 3)), float(m(2, 3)), float(q.w()), float(q.x()), float(q.y()), float(q.z());
    return p;
}

Eigen::Matrix4d kit_to_assembled(const PreparedKit& kit, std::size_t i, const Eigen::Matrix<float, 1, 7>& pose,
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
    const std::size_t p = kit.parts.size();
    PreparedKit out;
    io::Scene scene;
    scene.up_axis = kit.up_axis;
    scene.unit_scale = kit.unit_scale;
    for (const io::Part& part : kit.parts) scene.parts.push_back(baked(part));

    auto t0 = std::chrono::steady_clock::now();
    const std::vector<CanonicalFrame> frames = fit_canonical_frames(scene);
    const double scale = object_scale(frames);
    const Eigen::Vector3d centre = io::world_bounds(scene).center();
    out.timings_ms.emplace_back("frames", ms_since(t0));

    t0 = std::chrono::steady_clock::now();
    SampleOptions sample;
    sample.points = options.points;
    sample.mode = options.sample_mode;
    sample.seed = options.seed;
    sample.farthest_point = options.farthest_point;
    const std::vector<PartSamples> samples = sample_parts(scene, sample);
    out.timings_ms.emplace_back("sampling", ms_since(t0));

    io::ShapeRecord& r = out.record;
    r.source = kit.source;
    r.shape_id = kit.source.empty() ? "kit" : std::filesystem::path(kit.source).stem().string();
    if (r.shape_id.empty()) r.shape_id = "kit";
    r.scale = scale;
    r.centre = centre;
    r.poses.resize(Eigen::Index(p), 7);
    std::vector<Eigen::Vector3d> extents;
    for (std::size_t i = 0; i < p; ++i) {
        const io::Part& part = scene.parts[i];
        r.part_names.push_back(kit.parts[i].name);
        r.part_labels.push_back(kit.parts[i].label);
        io::PointMatrix pts = to_canonical_points(frames[i], samples[i].points);
        pts /= float(scale);
        r.points.push_back(std::move(pts));
        r.normals.push_back(to_canonical_normals(frames[i], samples[i].normals));
        const Eigen::Matrix4d c = frames[i].canonical_to_local;
        if (!(c.topLeftCorner<3, 3>().determinant() > 0.5))
            throw Error(ErrorKind::geometry, "part '" + part.name + "': canonical frame is not a rotation");
        out.canonical_to_kit.push_back(c);
        Eigen::Matrix4d pose = c;
        pose.topRightCorner<3, 1>() = (c.topRightCorner<3, 1>() - centre) / scale;
        r.poses.row(Eigen::Index(i)) = matrix_to_pose(pose);
        out.kit_bounds.push_back(io::world_bounds(part));
        extents.push_back(frames[i].extents);
    }
    t0 = std::chrono::steady_clock::now();
    const std::vector<int> classes = find_equivalence_classes(extents, options.equivalence);
    r.equivalence.assign(classes.begin(), classes.end());
    out.timings_ms.emplace_back("equivalence", ms_since(t0));
    r.contacts = io::ContactMatrix::Zero(Eigen::Index(p * p), 4);
    return out;
}

}  // namespace partasm::pipeline

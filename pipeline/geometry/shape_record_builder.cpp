// One shape -> one ShapeRecord: sampling, frames, normalization, equivalence, contacts.
#include "pipeline/geometry/shape_record_builder.h"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "io/error.h"
#include "pipeline/stage_error.h"
#include "pipeline/geometry/canonical_frame.h"
#include "pipeline/geometry/normalization.h"

namespace partasm::pipeline {

io::Scene bake_transforms(const io::Scene& scene) {
    io::Scene out = scene;
    for (io::Part& part : out.parts) {
        const Eigen::Matrix4d& m = part.transform;
        if (m.isIdentity(0.0)) continue;
        const Eigen::Matrix3d a = m.topLeftCorner<3, 3>();
        const Eigen::Vector3d t = m.topRightCorner<3, 1>();
        for (Eigen::Index v = 0; v < part.mesh.positions.rows(); ++v)
            part.mesh.positions.row(v) =
                (a * part.mesh.positions.row(v).cast<double>().transpose() + t)
                    .cast<float>()
                    .transpose();
        if (part.mesh.normals.rows() > 0) {
            const Eigen::Matrix3d n = a.inverse().transpose();
            for (Eigen::Index v = 0; v < part.mesh.normals.rows(); ++v)
                part.mesh.normals.row(v) = (n * part.mesh.normals.row(v).cast<double>().transpose())
                                               .normalized()
                                               .cast<float>()
                                               .transpose();
        }
        part.transform = Eigen::Matrix4d::Identity();
    }
    return out;
}

PartRecords build_part_records(const io::Scene& scene, const RecordOptions& options,
                               const StageRunner& run_stage) {
    auto run = [&](const char* stage, const std::function<void()>& f) {
        if (run_stage)
            run_stage(stage, f);
        else
            f();
    };
    const std::size_t p = scene.parts.size();
    PartRecords out;
    double scale = 1;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    run("frames", [&] { out.frames = fit_canonical_frames(scene); });
    run("normalization", [&] {
        scale = object_scale(out.frames);
        centre = io::world_bounds(scene).center();
    });

    SampleOptions sample;
    sample.points = options.points;
    sample.mode = options.sample_mode;
    sample.seed = options.seed;
    sample.farthest_point = options.farthest_point;
    std::vector<PartSamples> samples;
    run("sampling", [&] { samples = sample_parts(scene, sample); });

    io::ShapeRecord& r = out.record;
    r.scale = scale;
    r.centre = centre;
    r.poses.resize(static_cast<Eigen::Index>(p), 7);
    std::vector<Eigen::Vector3d> extents;
    run("pose", [&] {
        for (std::size_t i = 0; i < p; ++i) {
            const io::Part& part = scene.parts[i];
            const CanonicalFrame& frame = out.frames[i];
            r.part_names.push_back(part.name);
            r.part_labels.push_back(part.label);
            io::PointMatrix pts = to_canonical_points(frame, samples[i].points);
            pts /= static_cast<float>(scale);
            r.points.push_back(std::move(pts));
            if (options.normals)
                r.normals.push_back(to_canonical_normals(frame, samples[i].normals));
            const Eigen::Matrix3d rot = frame.canonical_to_local.topLeftCorner<3, 3>();
            const Eigen::Vector3d t =
                (frame.canonical_to_local.topRightCorner<3, 1>() - centre) / scale;
            if (!(rot.determinant() > 0.5))
                throw Error(ErrorKind::geometry,
                            "part '" + part.name + "': canonical frame is not a rotation");
            Eigen::Quaterniond q(rot);
            q.normalize();
            if (q.w() < 0) q.coeffs() = -q.coeffs();
            r.poses.row(static_cast<Eigen::Index>(i)) << static_cast<float>(t.x()),
                static_cast<float>(t.y()), static_cast<float>(t.z()), static_cast<float>(q.w()),
                static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z());
            extents.push_back(frame.extents);
        }
    });
    run("equivalence", [&] {
        const std::vector<int> classes = find_equivalence_classes(extents, options.equivalence);
        r.equivalence.assign(classes.begin(), classes.end());
    });
    r.contacts = io::ContactMatrix::Zero(static_cast<Eigen::Index>(p * p), 4);
    return out;
}

io::ShapeRecord build_shape_record(const io::Scene& input, const RecordOptions& options) {
    const std::size_t p = input.parts.size();
    in_stage("parts", [&] {
        if (p == 0) throw Error(ErrorKind::format, "no parts");
        if (p > options.max_parts)
            throw Error(ErrorKind::input, std::to_string(p) + " parts, over the limit of " +
                                              std::to_string(options.max_parts) + " (--max-parts)");
    });
    const io::Scene scene = bake_transforms(input);
    PartRecords parts = build_part_records(
        scene, options,
        [](const char* stage, const std::function<void()>& f) { in_stage(stage, f); });
    io::ShapeRecord r = std::move(parts.record);

    ContactOptions copt = options.contacts;
    copt.seed = options.seed;
    const std::vector<Contact> contacts =
        in_stage("contacts", [&] { return find_contacts(scene, parts.frames, r.scale, copt); });
    for (const Contact& c : contacts) {
        const auto row =
            r.contact_row(static_cast<std::size_t>(c.i), static_cast<std::size_t>(c.j));
        r.contacts.row(row) << 1.0f, static_cast<float>(c.point_i.x()),
            static_cast<float>(c.point_i.y()), static_cast<float>(c.point_i.z());
    }
    return r;
}

}  // namespace partasm::pipeline

// Pose providers that need no network: known poses from a file.
#include "pipeline/assembly/pose_provider.h"

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "io/assembly_report.h"
#include "io/atomic_file.h"
#include "io/error.h"

namespace partasm::pipeline {

KnownPoseProvider::KnownPoseProvider(std::string name,
                                     std::map<std::string, Eigen::Matrix4d> kit_to_assembled)
    : name_(std::move(name)), transforms_(std::move(kit_to_assembled)) {}

const Eigen::Matrix4d& KnownPoseProvider::transform_of(const std::string& part) const {
    const auto it = transforms_.find(part);
    if (it == transforms_.end())
        throw Error(ErrorKind::input, name_ + ": no transform for kit part '" + part + "'");
    return it->second;
}

Eigen::Vector3d KnownPoseProvider::known_assembly_centre(const PreparedKit& kit) const {
    io::Bounds assembled;
    for (std::size_t i = 0; i < kit.part_count(); ++i) {
        const Eigen::Matrix4d& m = transform_of(kit.record.part_names[i]);
        const io::Bounds& b = kit.kit_bounds[i];
        for (int corner = 0; corner < 8; ++corner) {
            const Eigen::Vector3d c((corner & 1) ? b.max.x() : b.min.x(),
                                    (corner & 2) ? b.max.y() : b.min.y(),
                                    (corner & 4) ? b.max.z() : b.min.z());
            assembled.extend((m * c.homogeneous()).head<3>());
        }
    }
    return assembled.center();
}

std::vector<io::PoseMatrix> KnownPoseProvider::predict(const PreparedKit& kit,
                                                       const PoseRequest& request) {
    if (!request.fixed.empty())
        throw Error(ErrorKind::usage,
                    "--fixed needs a model with an in-process decoder; known poses cannot keep "
                    "parts in place");
    const std::size_t p = kit.part_count();
    const Eigen::Vector3d centre = known_assembly_centre(kit);
    io::PoseMatrix poses(Eigen::Index(p), 7);
    for (std::size_t i = 0; i < p; ++i) {
        Eigen::Matrix4d pose = transform_of(kit.record.part_names[i]) * kit.canonical_to_kit[i];
        pose.topRightCorner<3, 1>() = (pose.topRightCorner<3, 1>() - centre) / kit.record.scale;
        poses.row(Eigen::Index(i)) = matrix_to_pose(pose);
    }
    return std::vector<io::PoseMatrix>(std::size_t(std::max(1, request.samples)), poses);
}

KnownPoseProvider load_known_poses(const std::string& path) {
    const std::string text = io::read_file(path);
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        throw Error(ErrorKind::format, path + ": not JSON: " + e.what());
    }
    std::map<std::string, Eigen::Matrix4d> transforms;
    if (j.is_object() && j.contains("schema")) {
        for (const auto& part : io::parse_assembly_report(text, path).parts)
            transforms[part.name] = part.matrix;
    } else if (j.is_object() && j.contains("parts") && j["parts"].is_array()) {
        // partasm scramble --report: {"parts": [{"name", "kit_to_assembled": 4x4 rows}]}
        for (const auto& part : j["parts"]) {
            if (!part.is_object() || !part.contains("name") || !part["name"].is_string() ||
                !part.contains("kit_to_assembled"))
                throw Error(ErrorKind::format, path + ": a part has no name or kit_to_assembled");
            const auto& rows = part["kit_to_assembled"];
            Eigen::Matrix4d m;
            bool ok = rows.is_array() && rows.size() == 4;
            for (int r = 0; ok && r < 4; ++r) {
                ok = rows[std::size_t(r)].is_array() && rows[std::size_t(r)].size() == 4;
                for (int c = 0; ok && c < 4; ++c) {
                    const auto& v = rows[std::size_t(r)][std::size_t(c)];
                    ok = v.is_number() && std::isfinite(v.get<double>());
                    if (ok) m(r, c) = v.get<double>();
                }
            }
            if (!ok)
                throw Error(ErrorKind::format,
                            path + ": part '" + part["name"].get<std::string>() +
                                "': kit_to_assembled is not 4 x 4 finite numbers");
            transforms[part["name"].get<std::string>()] = m;
        }
    } else {
        throw Error(
            ErrorKind::format,
            path + ": neither an assembly report (partasm.assembly/1) nor a scramble report");
    }
    return KnownPoseProvider("poses:" + std::filesystem::path(path).filename().string(),
                             std::move(transforms));
}

}  // namespace partasm::pipeline

// JSON forms of transforms for the reports of `sample`, `normalize` and `scramble`.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

namespace partasm::cli {

/// A 4x4 matrix as 4 rows of 4 numbers.
inline nlohmann::ordered_json matrix_json(const Eigen::Matrix4d& m) {
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
    return rows;
}

/// A rigid 4x4 as the reference's pose [tx, ty, tz, qw, qx, qy, qz] (qw >= 0).
inline nlohmann::ordered_json pose_json(const Eigen::Matrix4d& m) {
    Eigen::Quaterniond q(Eigen::Matrix3d(m.topLeftCorner<3, 3>()));
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    return {m(0, 3), m(1, 3), m(2, 3), q.w(), q.x(), q.y(), q.z()};
}

inline nlohmann::ordered_json vector_json(const Eigen::Vector3d& v) {
    return {v.x(), v.y(), v.z()};
}

}  // namespace partasm::cli

#include "tests/support/fixtures.h"

#include <Eigen/Geometry>

namespace partasm::test {

io::Mesh make_box(const Eigen::Vector3f& size) {
    const Eigen::Vector3f h = 0.5f * size;
    io::Mesh m;
    m.positions.resize(24, 3);
    m.normals.resize(24, 3);
    m.uvs.resize(24, 2);
    m.triangles.resize(12, 3);
    int v = 0, f = 0;
    for (int axis = 0; axis < 3; ++axis) {
        for (int sign = -1; sign <= 1; sign += 2) {
            const int u = (axis + 1) % 3, w = (axis + 2) % 3;
            Eigen::Vector3f n = Eigen::Vector3f::Zero();
            n[axis] = static_cast<float>(sign);
            const float cu[4] = {-1, 1, 1, -1}, cw[4] = {-1, -1, 1, 1};
            for (int k = 0; k < 4; ++k) {
                Eigen::Vector3f p;
                p[axis] = sign * h[axis];
                p[u] = cu[k] * h[u];
                p[w] = cw[k] * h[w];
                m.positions.row(v + k) = p.transpose();
                m.normals.row(v + k) = n.transpose();
                m.uvs.row(v + k) << 0.5f * (cu[k] + 1), 0.5f * (cw[k] + 1);
            }
            // (u, w, axis) is right-handed, so u x w = +axis: CCW seen from +axis.
            if (sign > 0) {
                m.triangles.row(f++) << v, v + 1, v + 2;
                m.triangles.row(f++) << v, v + 2, v + 3;
            } else {
                m.triangles.row(f++) << v, v + 2, v + 1;
                m.triangles.row(f++) << v, v + 3, v + 2;
            }
            v += 4;
        }
    }
    return m;
}

Eigen::Matrix4d make_transform(const Eigen::Vector3d& axis, double angle,
                               const Eigen::Vector3d& t) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    m.topRightCorner<3, 1>() = t;
    return m;
}

io::Scene make_chair_scene() {
    io::Scene s;
    s.format = "test";
    s.unit_scale = 1.0;
    s.materials = {io::Material{.name = "wood", .base_color = {0.6f, 0.4f, 0.2f, 1.0f}},
                   io::Material{.name = "fabric", .base_color = {0.2f, 0.3f, 0.8f, 1.0f}}};
    auto add = [&s](std::string name, std::string label, io::Mesh mesh, const Eigen::Vector3d& at,
                    int material) {
        io::Part p;
        p.name = std::move(name);
        p.label = std::move(label);
        p.mesh = std::move(mesh);
        p.transform = make_transform({0, 1, 0}, 0.0, at);
        p.set_material(material);
        s.parts.push_back(std::move(p));
    };
    const double lx[4] = {-0.2, 0.2, -0.2, 0.2}, lz[4] = {-0.2, -0.2, 0.2, 0.2};
    for (int i = 0; i < 4; ++i)
        add("leg_" + std::to_string(i), "leg", make_box({0.04f, 0.45f, 0.04f}),
            {lx[i], 0.225, lz[i]}, 0);
    add("seat", "seat", make_box({0.44f, 0.05f, 0.44f}), {0, 0.475, 0}, 1);
    add("back", "back", make_box({0.44f, 0.45f, 0.04f}), {0, 0.725, -0.2}, 1);
    return s;
}

}  // namespace partasm::test

// Scene helpers: part lookup, vertex and triangle counts, material ranges, bounds.
#include "io/scene.h"

#include <Eigen/Geometry>

namespace partasm::io {

const char* to_string(UpAxis axis) {
    switch (axis) {
        case UpAxis::x: return "+X";
        case UpAxis::y: return "+Y";
        case UpAxis::z: return "+Z";
    }
    return "+Y";
}

std::size_t Scene::vertex_count() const {
    std::size_t n = 0;
    for (const Part& p : parts) n += p.mesh.vertex_count();
    return n;
}

std::size_t Scene::triangle_count() const {
    std::size_t n = 0;
    for (const Part& p : parts) n += p.mesh.triangle_count();
    return n;
}

int Scene::find_part(const std::string& name) const {
    for (std::size_t i = 0; i < parts.size(); ++i)
        if (parts[i].name == name) return static_cast<int>(i);
    return -1;
}

void Part::set_material(int m) {
    materials.clear();
    if (m >= 0) materials.push_back({0, static_cast<std::uint32_t>(mesh.triangle_count()), m});
}

Eigen::Matrix4d to_metres_y_up(double unit_scale, UpAxis up) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    if (up == UpAxis::z) m.topLeftCorner<3, 3>() << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    if (up == UpAxis::x) m.topLeftCorner<3, 3>() << 0, -1, 0, 1, 0, 0, 0, 0, 1;
    if (unit_scale > 0) m.topLeftCorner<3, 3>() *= unit_scale;
    return m;
}

double surface_area(const Part& part) {
    const Eigen::MatrixX3d p = world_positions(part);
    const MatrixX3u& t = part.mesh.triangles;
    double area = 0;
    for (Eigen::Index f = 0; f < t.rows(); ++f) {
        const Eigen::Vector3d a = p.row(t(f, 0)).transpose(), b = p.row(t(f, 1)).transpose(),
                              c = p.row(t(f, 2)).transpose();
        area += 0.5 * (b - a).cross(c - a).norm();
    }
    return area;
}

void append_part_mesh(Part& a, const Part& b, const Eigen::Matrix4d& b_to_a) {
    Mesh& ma = a.mesh;
    const Mesh& mb = b.mesh;
    const auto va = ma.positions.rows(), fa = ma.triangles.rows();
    const bool keep_normals =
        (va == 0 || ma.normals.rows() == va) && mb.normals.rows() == mb.positions.rows();
    const bool keep_uvs = (va == 0 || ma.uvs.rows() == va) &&
                          mb.uvs.rows() == mb.positions.rows() && mb.uvs.rows() > 0;
    const Eigen::Matrix3d r = b_to_a.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = b_to_a.topRightCorner<3, 1>();
    const Eigen::Matrix3d nr = r.inverse().transpose();

    MatrixX3f pos(va + mb.positions.rows(), 3);
    pos.topRows(va) = ma.positions;
    pos.bottomRows(mb.positions.rows()) =
        ((mb.positions.cast<double>() * r.transpose()).rowwise() + t.transpose()).cast<float>();
    ma.positions.swap(pos);
    if (keep_normals) {
        MatrixX3f nrm(ma.positions.rows(), 3);
        nrm.topRows(va) = ma.normals;
        Eigen::MatrixX3d nb = mb.normals.cast<double>() * nr.transpose();
        nb.rowwise().normalize();
        nrm.bottomRows(mb.normals.rows()) = nb.cast<float>();
        ma.normals.swap(nrm);
    } else {
        ma.normals.resize(0, 3);
    }
    if (keep_uvs) {
        MatrixX2f uv(ma.positions.rows(), 2);
        uv.topRows(va) = ma.uvs;
        uv.bottomRows(mb.uvs.rows()) = mb.uvs;
        ma.uvs.swap(uv);
    } else {
        ma.uvs.resize(0, 2);
    }
    MatrixX3u tri(fa + mb.triangles.rows(), 3);
    tri.topRows(fa) = ma.triangles;
    tri.bottomRows(mb.triangles.rows()) = mb.triangles.array() + static_cast<std::uint32_t>(va);
    ma.triangles.swap(tri);
    for (MaterialRange r2 : b.materials) {
        r2.first_triangle += static_cast<std::uint32_t>(fa);
        if (!a.materials.empty() && a.materials.back().material == r2.material &&
            a.materials.back().first_triangle + a.materials.back().triangle_count ==
                r2.first_triangle)
            a.materials.back().triangle_count += r2.triangle_count;
        else
            a.materials.push_back(r2);
    }
}

void Bounds::extend(const Eigen::Vector3d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
}

void Bounds::extend(const Bounds& b) {
    if (b.empty()) return;
    extend(b.min);
    extend(b.max);
}

Eigen::MatrixX3d world_positions(const Part& part) {
    const Eigen::Matrix3d r = part.transform.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = part.transform.topRightCorner<3, 1>();
    Eigen::MatrixX3d w =
        (part.mesh.positions.cast<double>() * r.transpose()).rowwise() + t.transpose();
    return w;
}

Bounds world_bounds(const Part& part) {
    Bounds b;
    if (part.mesh.positions.rows() == 0) return b;
    const Eigen::MatrixX3d w = world_positions(part);
    b.min = w.colwise().minCoeff().transpose();
    b.max = w.colwise().maxCoeff().transpose();
    return b;
}

Bounds world_bounds(const Scene& scene) {
    Bounds b;
    for (const Part& p : scene.parts) b.extend(world_bounds(p));
    return b;
}

std::vector<bool> used_materials(const Scene& scene) {
    std::vector<bool> used(scene.materials.size(), false);
    for (const Part& part : scene.parts)
        for (const MaterialRange& r : part.materials)
            if (r.triangle_count > 0 && r.material >= 0 &&
                r.material < static_cast<int>(used.size()))
                used[std::size_t(r.material)] = true;
    return used;
}

void compute_vertex_normals(Mesh& mesh) {
    mesh.normals = MatrixX3f::Zero(mesh.positions.rows(), 3);
    for (Eigen::Index f = 0; f < mesh.triangles.rows(); ++f) {
        const auto i = mesh.triangles(f, 0), j = mesh.triangles(f, 1), k = mesh.triangles(f, 2);
        const Eigen::Vector3f a = mesh.positions.row(i), b = mesh.positions.row(j),
                              c = mesh.positions.row(k);
        const Eigen::Vector3f n = (b - a).cross(c - a);  // length = 2 * area: area weighting
        mesh.normals.row(i) += n.transpose();
        mesh.normals.row(j) += n.transpose();
        mesh.normals.row(k) += n.transpose();
    }
    for (Eigen::Index v = 0; v < mesh.normals.rows(); ++v) {
        const float len = mesh.normals.row(v).norm();
        if (len > 0.0f)
            mesh.normals.row(v) /= len;
        else
            mesh.normals.row(v) = Eigen::RowVector3f(0.0f, 1.0f, 0.0f);
    }
}

}  // namespace partasm::io

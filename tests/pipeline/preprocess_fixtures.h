// Fixtures for the preprocess and batch tests: box-made furniture scenes built in code, written
// as GLB through io::export_scene, and a PartNet-layout folder.
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <string>

#include "io/export.h"
#include "io/scene.h"
#include "tests/support/test_support.h"

namespace partasm::test {

/// An axis-aligned box part of the given size (full extents), centred at `centre` in its local
/// frame, placed by `transform`.
inline io::Part make_box_part(const std::string& name, const Eigen::Vector3f& size,
                              const Eigen::Matrix4d& transform = Eigen::Matrix4d::Identity(),
                              const std::string& label = "") {
    io::Part p;
    p.name = name;
    p.label = label;
    p.transform = transform;
    const Eigen::Vector3f h = size / 2;
    p.mesh.positions.resize(8, 3);
    for (int i = 0; i < 8; ++i)
        p.mesh.positions.row(i) << (i & 1 ? h.x() : -h.x()), (i & 2 ? h.y() : -h.y()),
            (i & 4 ? h.z() : -h.z());
    const std::uint32_t tris[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6},
                                       {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7},
                                       {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    p.mesh.triangles.resize(12, 3);
    for (int f = 0; f < 12; ++f) p.mesh.triangles.row(f) << tris[f][0], tris[f][1], tris[f][2];
    return p;
}

inline Eigen::Matrix4d translation(double x, double y, double z) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topRightCorner<3, 1>() = Eigen::Vector3d(x, y, z);
    return m;
}

/// A chair of `parts` (2..10) touching boxes: seat, 4 legs, back, 2 arms, 2 stretchers. `variant`
/// changes the proportions a little.
inline io::Scene make_chair(int variant, int parts = 10) {
    const float w = 0.5f + 0.01f * static_cast<float>(variant % 7);
    const float leg = 0.45f + 0.005f * static_cast<float>(variant % 5);
    io::Scene s;
    s.parts.push_back(make_box_part("seat", {w, 0.05f, w}, translation(0, leg + 0.025, 0), "seat"));
    const double o = w / 2 - 0.025;
    int k = 0;
    for (double sx : {-1.0, 1.0})
        for (double sz : {-1.0, 1.0})
            s.parts.push_back(make_box_part("leg_" + std::to_string(k++), {0.05f, leg, 0.05f},
                                            translation(sx * o, leg / 2, sz * o), "leg"));
    s.parts.push_back(
        make_box_part("back", {w, 0.5f, 0.04f}, translation(0, leg + 0.05 + 0.25, -o), "back"));
    // Rotated arms: canonical frames are not axis-aligned with the object.
    Eigen::Matrix4d arm = translation(-w / 2 - 0.02, leg + 0.2, 0);
    arm.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    s.parts.push_back(make_box_part("arm_0", {0.04f, 0.3f, w * 0.8f}, arm, "arm"));
    arm(0, 3) = w / 2 + 0.02;
    arm.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    s.parts.push_back(make_box_part("arm_1", {0.04f, 0.3f, w * 0.8f}, arm, "arm"));
    s.parts.push_back(make_box_part("stretcher_0", {w - 0.1f, 0.03f, 0.03f},
                                    translation(0, 0.15, -o), "stretcher"));
    s.parts.push_back(make_box_part("stretcher_1", {w - 0.1f, 0.03f, 0.03f},
                                    translation(0, 0.15, o), "stretcher"));
    s.parts.resize(static_cast<std::size_t>(std::clamp(parts, 1, 10)));
    return s;
}

/// Writes `count` chair GLBs into `dir`/chair/ (chair_000.glb, ...).
inline void write_chairs(const std::filesystem::path& dir, int count, int parts = 10) {
    std::filesystem::create_directories(dir / "chair");
    for (int i = 0; i < count; ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "chair_%03d.glb", i);
        io::export_scene(make_chair(i, parts), (dir / "chair" / name).string());
    }
}

/// A PartNet annotation folder: objs/new-*.obj and a hierarchy whose leaves are a seat (two
/// OBJs), two legs and a back; an inner node groups the legs.
inline void write_partnet_shape(const std::filesystem::path& dir) {
    namespace fs = std::filesystem;
    fs::create_directories(dir / "objs");
    const auto obj = [&](const std::string& name, const io::Part& part) {
        io::Scene s;
        s.parts.push_back(part);
        io::export_scene(s, (dir / "objs" / (name + ".obj")).string());
    };
    obj("new-0", make_box_part("a", {0.5f, 0.05f, 0.25f}, translation(0, 0.5, -0.125)));
    obj("new-1", make_box_part("b", {0.5f, 0.05f, 0.25f}, translation(0, 0.5, 0.125)));
    obj("new-2", make_box_part("c", {0.05f, 0.475f, 0.05f}, translation(-0.2, 0.2375, 0)));
    obj("new-3", make_box_part("d", {0.05f, 0.475f, 0.05f}, translation(0.2, 0.2375, 0)));
    obj("new-4", make_box_part("e", {0.5f, 0.5f, 0.04f}, translation(0, 0.775, -0.23)));
    write_text(dir / "result_after_merging.json", R"([{"text": "Chair", "name": "chair", "id": 0,
      "objs": ["new-0", "new-1", "new-2", "new-3", "new-4"], "children": [
        {"text": "Seat", "name": "seat", "id": 1, "objs": ["new-0", "new-1"]},
        {"text": "Base", "name": "chair_base", "id": 2, "objs": ["new-2", "new-3"], "children": [
          {"text": "Leg", "name": "leg", "id": 3, "objs": ["new-2"]},
          {"text": "Leg", "name": "leg", "id": 4, "objs": ["new-3"]}]},
        {"text": "Back", "name": "back", "id": 5, "objs": ["new-4"], "children": []}]}])");
}

}  // namespace partasm::test

// A tiny Sweet Home 3D furniture library (.sh3f) written by the tests themselves with libzip: a
// catalog and two small OBJ models (a three-part chair with a material library and a PNG
// texture, whose third part is tiny; a two-part lamp modelled Z-up with a modelRotation).
// Tests that include it link PkgConfig::PARTASM_LIBZIP (tests/CMakeLists.txt).
#pragma once

#include <zip.h>

#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>

#include "io/image.h"

namespace partasm::test {

/// Members of a library: archive path -> bytes.
using Sh3fMembers = std::map<std::string, std::string>;

/// Writes `members` as a ZIP archive at `path` (deflated). Throws std::runtime_error on failure.
inline void write_zip(const std::filesystem::path& path, const Sh3fMembers& members) {
    int err = 0;
    zip_t* z = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
    if (!z) throw std::runtime_error("zip_open failed: " + std::to_string(err));
    for (const auto& [name, bytes] : members) {
        // libzip copies nothing until zip_close, so the map must outlive it (it does).
        zip_source_t* src = zip_source_buffer(z, bytes.data(), bytes.size(), 0);
        if (!src || zip_file_add(z, name.c_str(), src, ZIP_FL_OVERWRITE | ZIP_FL_ENC_UTF_8) < 0) {
            if (src) zip_source_free(src);
            zip_discard(z);
            throw std::runtime_error("zip_file_add failed for " + name);
        }
    }
    if (zip_close(z) != 0) {
        zip_discard(z);
        throw std::runtime_error("zip_close failed");
    }
}

/// An axis-aligned box as OBJ text: `o name`, 8 vertices from `min` to `max`, 12 triangles with
/// outward winding; `first` is the 1-based index of its first vertex in the file.
inline std::string obj_box(const std::string& name, const std::string& material, double x0,
                           double y0, double z0, double x1, double y1, double z1, int first) {
    std::string s = "o " + name + "\n";
    if (!material.empty()) s += "usemtl " + material + "\n";
    const double xs[2] = {x0, x1}, ys[2] = {y0, y1}, zs[2] = {z0, z1};
    for (int i = 0; i < 8; ++i)
        s += "v " + std::to_string(xs[i & 1]) + " " + std::to_string(ys[(i >> 1) & 1]) + " " +
             std::to_string(zs[(i >> 2) & 1]) + "\n";
    s += "vt 0 0\nvt 1 0\nvt 1 1\n";
    // Faces of the cube over corners 0..7 (bit 0: x, bit 1: y, bit 2: z), counter-clockwise seen
    // from outside.
    const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                             {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : quads) {
        auto v = [&](int k) { return std::to_string(first + q[k]) + "/1"; };
        s += "f " + v(0) + " " + v(1) + " " + v(2) + "\nf " + v(0) + " " + v(2) + " " + v(3) + "\n";
    }
    return s;
}

/// The catalog of the fixture library. Entry 1: chair (cm: 50 x 40 x 90); entry 2: lamp (Z-up
/// model, rotated upright, 30 x 30 x 60).
inline std::string sh3f_fixture_catalog() {
    return "# A test catalog\n"
           "id=Test#Library\n"
           "name=Test furniture\n"
           "license=Public domain (test)\n"
           "\n"
           "id#1=Test#chair\n"
           "name#1=Oak chair\n"
           "category#1=Living room\n"
           "model#1=/test/chair/chair.obj\n"
           "multiPartModel#1=true\n"
           "width#1=50\n"
           "depth#1=40\n"
           "height#1=90\n"
           "creator#1=Jane Doe\n"
           "\n"
           "id#2=Test#lamp\n"
           "name#2 = Desk \\\n"
           "         lamp\n"
           "category#2=Lights\n"
           "model#2=/test/lamp.obj\n"
           "modelRotation#2=1 0 0 0 0 1 0 -1 0\n"
           "width#2=30\n"
           "depth#2=30\n"
           "height#2=60\n"
           "creator#2=Jos\\u00e9 \\u00c5ngstr\\u00f6m\n";
}

/// The members of the fixture library, with `catalog` as its properties file.
inline Sh3fMembers sh3f_fixture_members(const std::string& catalog = sh3f_fixture_catalog()) {
    Sh3fMembers m;
    m["PluginFurnitureCatalog.properties"] = catalog;
    m["LICENSE.TXT"] = "Test models, public domain.\n";
    // Chair (model units: decimetres, any scale; placement rescales): seat, back, and a tiny pin
    // far below 0.5 % of the surface touching the seat.
    std::string chair = "mtllib chair.mtl\n";
    chair += obj_box("seat", "wood", 0, 4, 0, 5, 5, 4, 1);
    chair += obj_box("back", "wood", 0, 5, 3.5, 5, 9, 4, 9);
    chair += obj_box("pin", "metal", 2.4, 3.9, 1.9, 2.5, 4.0, 2.0, 17);
    chair += obj_box("leg", "metal", 0, 0, 0, 0.5, 4, 0.5, 25);
    m["test/chair/chair.obj"] = chair;
    m["test/chair/chair.mtl"] =
        "newmtl wood\nKd 0.6 0.4 0.2\nmap_Kd textures/wood.png\n"
        "newmtl metal\nKd 0.5 0.5 0.5\n";
    io::Image img(2, 2, {200, 150, 100, 255});
    m["test/chair/textures/wood.png"] = io::encode_png(img);
    // Lamp modelled Z-up: base 3 x 3 x 1, stem up to z = 6.
    std::string lamp;
    lamp += obj_box("base", "", -1.5, -1.5, 0, 1.5, 1.5, 1, 1);
    lamp += obj_box("stem", "", -0.5, -0.5, 1, 0.5, 0.5, 6, 9);
    m["test/lamp.obj"] = lamp;
    return m;
}

/// Writes the fixture library to `path`.
inline void write_sh3f_fixture(const std::filesystem::path& path) {
    write_zip(path, sh3f_fixture_members());
}

}  // namespace partasm::test

// Furniture libraries (.sh3f): catalog, placement, small-part merging, attribution, bad input;
// on a fixture the test writes itself, and on Debian's sweethome3d-furniture when installed.
#include "io/sh3f_library.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

#include "io/error.h"
#include "io/export.h"
#include "io/import.h"
#include "tests/support/sh3f_fixture.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;

using test::kRealFurniture;

/// The error an import of `address` throws, or a failure.
Error import_error(const std::string& address, const io::ImportOptions& o = {}) {
    try {
        io::import_scene(address, o);
    } catch (const Error& e) {
        return e;
    }
    ADD_FAILURE() << address << ": no error";
    return Error(ErrorKind::usage, "none");
}

class Sh3fFixture : public ::testing::Test {
protected:
    void SetUp() override {
        lib_ = (tmp_ / "Test.sh3f").string();
        test::write_sh3f_fixture(lib_);
    }
    /// A library with `catalog` instead of the fixture's, and `edit` applied to its members.
    std::string variant(const std::string& name, const std::string& catalog,
                        const std::function<void(test::Sh3fMembers&)>& edit = {}) {
        test::Sh3fMembers m = test::sh3f_fixture_members(catalog);
        if (edit) edit(m);
        const std::string path = (tmp_ / name).string();
        test::write_zip(path, m);
        return path;
    }
    test::TempDir tmp_;
    std::string lib_;
};

TEST_F(Sh3fFixture, ReadsCatalogAndAttribution) {
    const io::Sh3fLibrary lib(lib_);
    const io::Sh3fCatalog& c = lib.catalog();
    EXPECT_EQ(c.name, "Test furniture");
    EXPECT_EQ(c.license, "Public domain (test)");
    ASSERT_EQ(c.entries.size(), 2u);
    EXPECT_EQ(c.entries[0].index, 1);
    EXPECT_EQ(c.entries[0].id, "Test#chair");
    EXPECT_EQ(c.entries[0].category, "chair");
    EXPECT_EQ(c.entries[0].creator, "Jane Doe");
    EXPECT_TRUE(c.entries[0].multi_part);
    EXPECT_EQ(c.entries[1].name, "Desk lamp");  // continuation line
    EXPECT_EQ(c.entries[1].category, "lamp");
    EXPECT_EQ(c.entries[1].creator, "Jos\xC3\xA9 \xC3\x85ngstr\xC3\xB6m");  // \uXXXX escapes
    EXPECT_EQ(c.find(2), &c.entries[1]);
    EXPECT_EQ(c.find(3), nullptr);
}

TEST_F(Sh3fFixture, PlacesEntryAsSweetHome3D) {
    const io::Scene s = io::import_scene(lib_ + "#1");
    const io::Bounds b = io::world_bounds(s);
    EXPECT_NEAR(b.size().x(), 0.50, 1e-5);
    EXPECT_NEAR(b.size().y(), 0.90, 1e-5);
    EXPECT_NEAR(b.size().z(), 0.40, 1e-5);
    EXPECT_NEAR(b.min.y(), 0.0, 1e-6);
    EXPECT_NEAR(b.center().x(), 0.0, 1e-6);
    EXPECT_NEAR(b.center().z(), 0.0, 1e-6);
    EXPECT_EQ(s.unit_scale, 1.0);
    EXPECT_EQ(s.up_axis, io::UpAxis::y);
    EXPECT_EQ(s.source, lib_ + "#1");
    for (const io::Part& p : s.parts) EXPECT_TRUE(p.transform.isIdentity()) << p.name;
}

TEST_F(Sh3fFixture, AppliesModelRotation) {
    // The lamp is modelled Z-up (stem along +z); modelRotation turns it upright.
    const io::Scene s = io::import_scene(lib_ + "#2");
    ASSERT_EQ(s.parts.size(), 2u);
    const io::Bounds b = io::world_bounds(s);
    EXPECT_NEAR(b.size().y(), 0.60, 1e-5);
    EXPECT_NEAR(b.size().x(), 0.30, 1e-5);
    EXPECT_NEAR(b.size().z(), 0.30, 1e-5);
    EXPECT_NEAR(b.min.y(), 0.0, 1e-6);
    const int stem = s.find_part("stem");
    ASSERT_GE(stem, 0);
    EXPECT_NEAR(io::world_bounds(s.parts[stem]).max.y(), 0.60, 1e-5);  // the stem is on top
    EXPECT_NEAR(io::world_bounds(s.parts[stem]).min.y(), 0.10, 1e-5);
}

TEST_F(Sh3fFixture, MergesSmallPartsIntoTheOneTheyTouch) {
    io::ImportOptions keep;
    keep.min_part_area_share = 0;
    const io::Scene all = io::import_scene(lib_ + "#1", keep);
    EXPECT_EQ(all.parts.size(), 4u);
    const io::Scene merged = io::import_scene(lib_ + "#1");  // default 0.5 %
    ASSERT_EQ(merged.parts.size(), 3u);
    EXPECT_EQ(merged.find_part("pin"), -1);
    const int seat = merged.find_part("seat");
    ASSERT_GE(seat, 0);
    EXPECT_EQ(merged.parts[seat].mesh.triangle_count(), 24u);  // seat + pin
    EXPECT_EQ(merged.triangle_count(), all.triangle_count());
    // A share above the leg's (about 7 % of the surface) merges it too.
    io::ImportOptions coarse;
    coarse.min_part_area_share = 0.1;
    EXPECT_EQ(io::import_scene(lib_ + "#1", coarse).parts.size(), 2u);
}

TEST_F(Sh3fFixture, KeepsMaterialsTexturesAndAttributionInGlb) {
    const io::Scene s = io::import_scene(lib_ + "#1");
    bool textured = false;
    for (const io::Material& m : s.materials) textured |= !m.base_color_image.empty();
    EXPECT_TRUE(textured) << "wood.png was not read from the archive";
    EXPECT_NE(s.copyright.find("Jane Doe"), std::string::npos) << s.copyright;
    EXPECT_NE(s.copyright.find("Public domain (test)"), std::string::npos) << s.copyright;
    const std::string glb = (tmp_ / "chair.glb").string();
    io::export_scene(s, glb);
    const std::string bytes = test::read_text(glb);
    EXPECT_NE(bytes.find("\"copyright\":\"Jane Doe; Test furniture, Public domain (test)\""),
              std::string::npos);
    EXPECT_NE(bytes.find("\"creator\":\"Jane Doe\""), std::string::npos);
    EXPECT_NE(bytes.find("image/png"), std::string::npos);
    const io::Scene back = io::import_scene(glb);
    EXPECT_EQ(back.parts.size(), s.parts.size());
    EXPECT_NEAR(io::world_bounds(back).size().y(), 0.9, 1e-5);
}

TEST(FurnitureCategory, Table) {
    EXPECT_EQ(io::furniture_category("Armchair", "Office"), "chair");
    EXPECT_EQ(io::furniture_category("Bar stool", "Kitchen"), "chair");
    EXPECT_EQ(io::furniture_category("Sofa 3 seats", "Living room"), "sofa");
    EXPECT_EQ(io::furniture_category("Corner sofa", "Living room"), "sofa");
    EXPECT_EQ(io::furniture_category("Coffee table", "Living room"), "table");
    EXPECT_EQ(io::furniture_category("Bedside table", "Bedroom"), "table");
    EXPECT_EQ(io::furniture_category("Desk", "Office"), "table");
    EXPECT_EQ(io::furniture_category("Bunk bed", "Bedroom"), "bed");
    EXPECT_EQ(io::furniture_category("Wardrobe", "Bedroom"), "storage");
    EXPECT_EQ(io::furniture_category("TV stand", "Living room"), "storage");
    EXPECT_EQ(io::furniture_category("Dresser with drawers", "Bedroom"), "storage");
    EXPECT_EQ(io::furniture_category("Desk lamp", "Office"), "lamp");
    EXPECT_EQ(io::furniture_category("Hanging light", "Lights"), "lamp");
    EXPECT_EQ(io::furniture_category("Street light", "Lights"), "");
    EXPECT_EQ(io::furniture_category("Table tennis", "Miscellaneous"), "");
    EXPECT_EQ(io::furniture_category("Wheelchair", "Miscellaneous"), "");
    EXPECT_EQ(io::furniture_category("Radiator", "Living room"), "");
    EXPECT_EQ(io::furniture_category("Chair", "Characters"), "");
    EXPECT_EQ(io::furniture_category("Table", "Kitchen", true), "");
}

TEST(Sh3fAddress, Splits) {
    std::string lib;
    int n = 0;
    EXPECT_TRUE(io::split_sh3f_address("a/B.sh3f#12", lib, n));
    EXPECT_EQ(lib, "a/B.sh3f");
    EXPECT_EQ(n, 12);
    EXPECT_TRUE(io::split_sh3f_address("x#1/SweetHome3D.JAR#7", lib, n));  // '#' in a folder
    EXPECT_EQ(lib, "x#1/SweetHome3D.JAR");
    EXPECT_EQ(n, 7);
    EXPECT_TRUE(io::split_sh3f_address("x.jar#1/B.sh3f#2", lib, n));
    EXPECT_EQ(lib, "x.jar#1/B.sh3f");
    EXPECT_EQ(n, 2);
    EXPECT_FALSE(io::split_sh3f_address("chair.glb", lib, n));
    EXPECT_FALSE(io::split_sh3f_address("lib.jar", lib, n));
    EXPECT_THROW(io::split_sh3f_address("B.sh3f#x", lib, n), Error);
    EXPECT_THROW(io::split_sh3f_address("B.sh3f#0", lib, n), Error);
}

// ---- bad input: one error naming LIB.sh3f#N, kind input/format (exit 2) ----------------------

void expect_entry_error(const Error& e, const std::string& address, const std::string& what) {
    EXPECT_TRUE(e.kind() == ErrorKind::input || e.kind() == ErrorKind::format)
        << to_string(e.kind());
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(address + ": ", 0), 0u) << m;
    EXPECT_NE(m.find(what), std::string::npos) << m;
}

TEST_F(Sh3fFixture, EntryThatDoesNotExist) {
    expect_entry_error(import_error(lib_ + "#7"), lib_ + "#7", "no entry 7");
}

TEST_F(Sh3fFixture, TruncatedOrCorruptArchive) {
    const std::string bytes = test::read_text(lib_);
    const std::string truncated = (tmp_ / "Truncated.sh3f").string();
    test::write_text(truncated, bytes.substr(0, bytes.size() / 2));
    expect_entry_error(import_error(truncated + "#1"), truncated + "#1", "ZIP");
    const std::string garbage = (tmp_ / "Garbage.sh3f").string();
    test::write_text(garbage, std::string(4096, 'x'));
    expect_entry_error(import_error(garbage + "#1"), garbage + "#1", "ZIP");
}

TEST_F(Sh3fFixture, CorruptMemberFailsItsCrc) {
    // Flip bytes inside the stored data of the chair's OBJ: the archive opens, the member does
    // not read back.
    std::string bytes = test::read_text(lib_);
    const std::string name = "test/chair/chair.obj";
    std::size_t at = bytes.find(name);  // local header's file name; the data follows it
    ASSERT_NE(at, std::string::npos);
    for (std::size_t k = at + name.size() + 40; k < at + name.size() + 80; ++k) bytes[k] ^= 0x5A;
    const std::string bad = (tmp_ / "Crc.sh3f").string();
    test::write_text(bad, bytes);
    expect_entry_error(import_error(bad + "#1"), bad + "#1",
                       "test/chair/chair.obj' is corrupt in the archive");
}

TEST_F(Sh3fFixture, MissingModel) {
    std::string cat = test::sh3f_fixture_catalog();
    cat.replace(cat.find("/test/lamp.obj"), 14, "/test/gone.obj");
    const std::string lib = variant("Missing.sh3f", cat);
    expect_entry_error(import_error(lib + "#2"), lib + "#2", "not in the archive");
}

TEST_F(Sh3fFixture, ModelPathLeavingTheArchive) {
    std::string cat = test::sh3f_fixture_catalog();
    cat.replace(cat.find("/test/lamp.obj"), 14, "/test/../../etc/passwd");
    const std::string lib = variant("Dotdot.sh3f", cat);
    expect_entry_error(import_error(lib + "#2"), lib + "#2", "leaves the archive");
    std::string abs = test::sh3f_fixture_catalog();
    abs.replace(abs.find("/test/lamp.obj"), 14, "//etc/passwd");
    const std::string lib2 = variant("Absolute.sh3f", abs);
    expect_entry_error(import_error(lib2 + "#2"), lib2 + "#2", "leaves the archive");
}

TEST_F(Sh3fFixture, MaterialLibraryLeavingTheArchive) {
    const std::string lib =
        variant("Mtl.sh3f", test::sh3f_fixture_catalog(), [](test::Sh3fMembers& m) {
            std::string& obj = m["test/chair/chair.obj"];
            obj.replace(0, obj.find('\n'), "mtllib ../../../etc/passwd");
        });
    expect_entry_error(import_error(lib + "#1"), lib + "#1", "material library");
}

TEST_F(Sh3fFixture, MalformedRotationAndSizes) {
    std::string cat = test::sh3f_fixture_catalog();
    cat.replace(cat.find("1 0 0 0 0 1 0 -1 0"), 18, "1 0 0 0 0 1 0 -1");
    const std::string lib = variant("Rot.sh3f", cat);
    expect_entry_error(import_error(lib + "#2"), lib + "#2", "malformed modelRotation");
    std::string scaled = test::sh3f_fixture_catalog();
    scaled.replace(scaled.find("1 0 0 0 0 1 0 -1 0"), 18, "2 0 0 0 0 1 0 -1 0");
    const std::string lib2 = variant("Scaled.sh3f", scaled);
    expect_entry_error(import_error(lib2 + "#2"), lib2 + "#2", "not a rotation");
    std::string size = test::sh3f_fixture_catalog();
    size.replace(size.find("height#1=90"), 11, "height#1=-9");
    const std::string lib3 = variant("Size.sh3f", size);
    expect_entry_error(import_error(lib3 + "#1"), lib3 + "#1",
                       "height '-9' is not a positive size");
    std::string zero = test::sh3f_fixture_catalog();
    zero.replace(zero.find("width#1=50"), 10, "width#1=0x");
    const std::string lib4 = variant("Zero.sh3f", zero);
    expect_entry_error(import_error(lib4 + "#1"), lib4 + "#1", "width");
}

TEST_F(Sh3fFixture, NoCatalog) {
    const std::string lib = variant("NoCatalog.sh3f", "", [](test::Sh3fMembers& m) {
        m.erase("PluginFurnitureCatalog.properties");
    });
    expect_entry_error(import_error(lib + "#1"), lib + "#1", "PluginFurnitureCatalog.properties");
}

TEST_F(Sh3fFixture, ReadsSweetHome3DsOwnArchiveByItsDefaultCatalog) {
    // sweethome3d.jar: the application's default catalog under its class path, models beside it.
    const std::string jar =
        variant("sweethome3d.jar", test::sh3f_fixture_catalog(), [](test::Sh3fMembers& m) {
            auto node = m.extract("PluginFurnitureCatalog.properties");
            node.key() = "com/eteks/sweethome3d/io/DefaultFurnitureCatalog.properties";
            m.insert(std::move(node));
            m["com/eteks/sweethome3d/SweetHome3D.class"] = "not read";
        });
    EXPECT_TRUE(io::is_sh3f_path(jar));
    const io::Sh3fLibrary lib(jar);
    ASSERT_EQ(lib.catalog().entries.size(), 2u);
    EXPECT_EQ(lib.catalog().entries[0].category, "chair");
    const io::Scene direct = lib.import_entry(1);
    const io::Scene addressed = io::import_scene(jar + "#1");
    ASSERT_EQ(addressed.parts.size(), direct.parts.size());
    EXPECT_GE(direct.parts.size(), 2u);
    EXPECT_EQ(addressed.source, jar + "#1");
    // A jar with neither catalog is refused by name, like a library without its catalog.
    const std::string other = variant("other.jar", "", [](test::Sh3fMembers& m) {
        m.erase("PluginFurnitureCatalog.properties");
    });
    expect_entry_error(import_error(other + "#1"), other + "#1",
                       "PluginFurnitureCatalog.properties");
}

TEST_F(Sh3fFixture, WholeLibraryIsNotOneModel) {
    const Error e = import_error(lib_);
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_NE(std::string(e.what()).find("#N"), std::string::npos) << e.what();
}

TEST(MergeSmallParts, NearestWhenNothingTouches) {
    io::Scene s;
    auto box = [](const std::string& name, float x0, float size) {
        io::Part p;
        p.name = name;
        p.mesh.positions.resize(4, 3);
        p.mesh.positions << x0, 0, 0, x0 + size, 0, 0, x0, size, 0, x0, 0, size;
        p.mesh.triangles.resize(4, 3);
        p.mesh.triangles << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
        return p;
    };
    s.parts = {box("far", 0, 1), box("near", 5, 1), box("speck", 6.5f, 0.01f)};
    EXPECT_EQ(io::merge_small_parts(s, 0.005), 1u);
    ASSERT_EQ(s.parts.size(), 2u);
    EXPECT_EQ(s.parts[1].name, "near");
    EXPECT_EQ(s.parts[1].mesh.triangle_count(), 8u);
    EXPECT_EQ(io::merge_small_parts(s, 0.0), 0u);
}

// ---- Debian's sweethome3d-furniture (scripts/install-deps.sh --data) ---------------------------

TEST(Sh3fReal, BlendSwapCc0ListsAttributedEntries) {
    const fs::path file = fs::path(kRealFurniture) / "BlendSwap-CC-0.sh3f";
    if (!fs::exists(file)) GTEST_SKIP() << file << " absent (scripts/install-deps.sh --data)";
    const auto lib = io::open_sh3f_library(file.string());
    const io::Sh3fCatalog& c = lib->catalog();
    std::size_t attributed = 0, furniture = 0;
    for (const io::Sh3fEntry& e : c.entries) {
        attributed += !e.creator.empty() && !e.id.empty();
        furniture += !e.category.empty();
    }
    EXPECT_GE(attributed, 150u);
    EXPECT_GE(furniture, 40u);
    EXPECT_EQ(c.license, "Public domain");
}

TEST(Sh3fReal, MultiPartChairStandsOnTheFloor) {
    const fs::path file = fs::path(kRealFurniture) / "BlendSwap-CC-0.sh3f";
    if (!fs::exists(file)) GTEST_SKIP() << file << " absent (scripts/install-deps.sh --data)";
    const auto lib = io::open_sh3f_library(file.string());
    int tried = 0;
    for (const io::Sh3fEntry& e : lib->catalog().entries) {
        if (e.category != "chair" || !e.multi_part) continue;
        const io::Scene s = lib->import_entry(e.index);
        if (s.parts.size() < 2) continue;
        const io::Bounds b = io::world_bounds(s);
        EXPECT_NEAR(b.min.y(), 0.0, 1e-5) << e.name;
        EXPECT_GE(b.size().y(), 0.4) << e.name;
        EXPECT_LE(b.size().y(), 1.6) << e.name;
        EXPECT_FALSE(s.copyright.empty());
        if (++tried == 3) break;
    }
    EXPECT_EQ(tried, 3);
}

TEST(Sh3fCatalogText, ControlCharactersFromEscapesNeverReachTheOutput) {
    // \u001b in a catalog value would print an ANSI escape sequence (or forge a line) in `info`.
    test::TempDir tmp;
    std::string catalog = test::sh3f_fixture_catalog();
    const std::string jane = "creator#1=Jane Doe\n";
    ASSERT_NE(catalog.find(jane), std::string::npos);
    catalog.replace(catalog.find(jane), jane.size(),
                    "creator#1=Jane\\u001b[31m\\npartasm: error: forged\n");
    test::write_zip(tmp / "lib.sh3f", test::sh3f_fixture_members(catalog));
    const io::Sh3fLibrary lib((tmp / "lib.sh3f").string());
    const io::Sh3fEntry* e = lib.catalog().find(1);
    ASSERT_NE(e, nullptr);
    EXPECT_EQ(e->creator, "Jane_[31m_partasm: error: forged");
}

// Sweet Home 3D's own default catalog (scripts/install-deps.sh --data extracts the jar of Debian's
// sweethome3d package; the package itself installs it at the first path).
TEST(Sh3fReal, DefaultCatalogOfTheApplication) {
    std::string jar;
    for (const char* p : {"/usr/share/sweethome3d/sweethome3d.jar",
                          "/usr/local/share/partasm/sweethome3d/sweethome3d.jar"})
        if (fs::is_regular_file(p)) jar = p;
    if (jar.empty()) GTEST_SKIP() << "sweethome3d.jar absent (scripts/install-deps.sh --data)";
    const auto lib = io::open_sh3f_library(jar);
    std::size_t furniture = 0, chairs = 0;
    for (const io::Sh3fEntry& e : lib->catalog().entries) {
        furniture += !e.category.empty();
        if (e.category != "chair" || chairs == 2) continue;
        const io::Scene s = lib->import_entry(e.index);
        const io::Bounds b = io::world_bounds(s);
        EXPECT_NEAR(b.min.y(), 0.0, 1e-5) << e.name;
        EXPECT_GE(b.size().y(), 0.3) << e.name;
        EXPECT_LE(b.size().y(), 1.6) << e.name;
        ++chairs;
    }
    EXPECT_GE(furniture, 40u);
    EXPECT_EQ(chairs, 2u);
    EXPECT_NE(lib->catalog().license.find("GPL"), std::string::npos) << lib->catalog().license;
}

TEST(Sh3fReal, EveryLibraryOpens) {
    if (!fs::is_directory(kRealFurniture)) GTEST_SKIP() << kRealFurniture << " absent";
    std::size_t entries = 0;
    for (const auto& f : fs::directory_iterator(kRealFurniture)) {
        if (!io::is_sh3f_path(f.path().string())) continue;
        const io::Sh3fLibrary lib(f.path().string());
        EXPECT_FALSE(lib.catalog().license.empty()) << f.path();
        entries += lib.catalog().entries.size();
    }
    EXPECT_GE(entries, 800u);
}

}  // namespace
}  // namespace partasm

// The partasm.assembly/1 report: exact schema, round trip, malformed files.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "io/assembly_report.h"
#include "io/error.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

io::AssemblyReport sample_report() {
    io::AssemblyReport r;
    r.model = "assets/models/default";
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m(0, 3) = 0.25;
    m(1, 2) = -1.0;
    r.parts = {{"leg_0", m, 0}, {"seat", Eigen::Matrix4d::Identity(), 1}};
    r.timings_ms = {{"import", 1.5}, {"inference", 20.25}};
    return r;
}

TEST(AssemblyReport, HasExactlyTheSchemaKeys) {
    const auto j = nlohmann::ordered_json::parse(io::assembly_report_json(sample_report()));
    std::vector<std::string> keys;
    for (const auto& [k, v] : j.items()) keys.push_back(k);
    EXPECT_EQ(keys, (std::vector<std::string>{"schema", "model", "parts", "timings_ms"}));
    EXPECT_EQ(j["schema"], "partasm.assembly/1");
    std::vector<std::string> part_keys;
    for (const auto& [k, v] : j["parts"][0].items()) part_keys.push_back(k);
    EXPECT_EQ(part_keys, (std::vector<std::string>{"name", "matrix", "class"}));
    // Row-major nested 4 x 4.
    EXPECT_EQ(j["parts"][0]["matrix"][0][3], 0.25);
    EXPECT_EQ(j["parts"][0]["matrix"][1][2], -1.0);
    EXPECT_EQ(j["timings_ms"]["inference"], 20.25);
}

TEST(AssemblyReport, RoundTrips) {
    test::TempDir dir;
    const auto r = sample_report();
    io::write_assembly_report(r, (dir / "r.json").string());
    const auto back = io::read_assembly_report((dir / "r.json").string());
    EXPECT_EQ(back.model, r.model);
    ASSERT_EQ(back.parts.size(), 2u);
    EXPECT_EQ(back.parts[0].matrix, r.parts[0].matrix);
    EXPECT_EQ(back.parts[1].class_id, 1);
    EXPECT_EQ(back.timings_ms, r.timings_ms);
}

TEST(AssemblyReport, MalformedReportsAreFormatErrors) {
    const char* bad[] = {
        "not json",
        R"({"schema": "partasm.assembly/2", "parts": []})",
        R"({"schema": "partasm.assembly/1"})",
        R"({"schema": "partasm.assembly/1", "parts": [{"name": "a", "matrix": [[1,0,0,0]]}]})",
        R"({"schema": "partasm.assembly/1", "parts": [{"name": "a", "matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,"x"]]}]})",
        R"({"schema": "partasm.assembly/1", "parts": [{"name": "a", "matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]},
                                                     {"name": "a", "matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]})",
    };
    for (const char* text : bad) {
        try {
            io::parse_assembly_report(text, "r.json");
            ADD_FAILURE() << text;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::format) << text;
            EXPECT_EQ(std::string(e.what()).rfind("r.json", 0), 0u) << e.what();
        }
    }
}

}  // namespace
}  // namespace partasm

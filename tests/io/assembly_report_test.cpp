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

// The keys of a JSON object, in order.
std::vector<std::string> keys_of(const nlohmann::ordered_json& j) {
    std::vector<std::string> keys;
    for (const auto& [k, v] : j.items()) keys.push_back(k);
    return keys;
}

TEST(AssemblyReport, HasExactlyTheSchemaKeys) {
    const auto j = nlohmann::ordered_json::parse(io::assembly_report_json(sample_report()));
    EXPECT_EQ(keys_of(j), (std::vector<std::string>{"schema", "model", "parts", "timings_ms"}));
    EXPECT_EQ(j["schema"], "partasm.assembly/1");
    EXPECT_EQ(keys_of(j["parts"][0]), (std::vector<std::string>{"name", "matrix", "class"}));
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
    EXPECT_TRUE(back.selection.candidates.empty());
}

// With --samples K > 1 the report says which candidate the rule kept and every candidate's
// scores, between "parts" and "timings_ms"; it round-trips, and a "chosen" that is not a
// candidate is a format error.
TEST(AssemblyReport, SelectionOfSeveralCandidates) {
    io::AssemblyReport r = sample_report();
    r.selection.rule = "symmetry";
    r.selection.chosen = 1;
    r.selection.candidates = {{1, 4, 2, 0.003, 0.5, 0.02, 0.05, 0.01}, {0, 5, 1, 0.0005, 0.75}};
    const std::string text = io::assembly_report_json(r);
    const auto j = nlohmann::ordered_json::parse(text);
    EXPECT_EQ(keys_of(j),
              (std::vector<std::string>{"schema", "model", "parts", "selection", "timings_ms"}));
    EXPECT_EQ(j["selection"]["rule"], "symmetry");
    EXPECT_EQ(j["selection"]["candidates"][1]["contact_pairs"], 5);
    const auto back = io::parse_assembly_report(text);
    EXPECT_EQ(back.selection.chosen, 1);
    ASSERT_EQ(back.selection.candidates.size(), 2u);
    EXPECT_EQ(back.selection.candidates[0].penetrating_pairs, 1);
    EXPECT_EQ(back.selection.candidates[0].components, 2);
    EXPECT_DOUBLE_EQ(back.selection.candidates[1].asymmetry, 0.0005);
    EXPECT_DOUBLE_EQ(back.selection.candidates[1].agreement, 0.75);
    EXPECT_DOUBLE_EQ(back.selection.candidates[0].mean_gap, 0.02);
    EXPECT_DOUBLE_EQ(back.selection.candidates[0].max_gap, 0.05);
    EXPECT_DOUBLE_EQ(back.selection.candidates[0].max_penetration, 0.01);
    // A report written before the gaps and the penetration depth were scored reads them as 0.
    nlohmann::ordered_json old = j;
    for (auto& c : old["selection"]["candidates"])
        for (const char* key : {"mean_gap", "max_gap", "max_penetration"}) c.erase(key);
    EXPECT_DOUBLE_EQ(io::parse_assembly_report(old.dump()).selection.candidates[0].max_gap, 0.0);
    nlohmann::ordered_json bad = j;
    bad["selection"]["chosen"] = 2;
    EXPECT_THROW(io::parse_assembly_report(bad.dump(), "r.json"), Error);
    bad["selection"] = "symmetry";
    try {
        io::parse_assembly_report(bad.dump(), "r.json");
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::format);
        EXPECT_NE(std::string(e.what()).find("r.json"), std::string::npos);
    }
}

// A template library's report names the template it copied, right after "model"; it
// round-trips, and a malformed "template" is a format error naming the file.
TEST(AssemblyReport, NamesTheTemplateCopied) {
    io::AssemblyReport r = sample_report();
    r.source = io::TemplateSource{"chair_0042", "chair", 0.41, true};
    const std::string text = io::assembly_report_json(r);
    const auto j = nlohmann::ordered_json::parse(text);
    EXPECT_EQ(keys_of(j),
              (std::vector<std::string>{"schema", "model", "template", "parts", "timings_ms"}));
    EXPECT_EQ(j["template"]["id"], "chair_0042");
    EXPECT_EQ(j["template"]["category"], "chair");
    EXPECT_DOUBLE_EQ(j["template"]["cost"].get<double>(), 0.41);
    EXPECT_EQ(j["template"]["unlike"], true);
    const auto back = io::parse_assembly_report(text);
    ASSERT_TRUE(back.source.has_value());
    EXPECT_EQ(back.source->id, "chair_0042");
    EXPECT_EQ(back.source->category, "chair");
    EXPECT_DOUBLE_EQ(back.source->cost, 0.41);
    EXPECT_TRUE(back.source->unlike);
    nlohmann::ordered_json older = j;  // a report without "unlike" reads as not unlike
    older["template"].erase("unlike");
    EXPECT_FALSE(io::parse_assembly_report(older.dump()).source->unlike);
    EXPECT_FALSE(io::parse_assembly_report(io::assembly_report_json(sample_report())).source);
    for (const char* t : {R"("chair_0042")", R"({"category": "chair"})", R"({"id": 3})",
                          R"({"id": "a", "cost": "low"})", R"({"id": "a", "unlike": 1})"}) {
        nlohmann::ordered_json bad = j;
        bad["template"] = nlohmann::ordered_json::parse(t);
        try {
            io::parse_assembly_report(bad.dump(), "r.json");
            ADD_FAILURE() << t;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::format) << t;
            EXPECT_EQ(std::string(e.what()).rfind("r.json", 0), 0u) << e.what();
        }
    }
}

// With a template library each candidate of "selection" names the template it copied; the key
// is left out where a candidate has none, and a malformed one is a format error.
TEST(AssemblyReport, SelectionCandidatesNameTheirTemplates) {
    io::AssemblyReport r = sample_report();
    r.selection.rule = "symmetry";
    r.selection.chosen = 1;
    r.selection.candidates = {
        {0, 3, 1, 0.01, 0.0, 0.0, 0.0, 0.0, io::TemplateSource{"a", "chair", 0.2, false}},
        {1, 4, 1, 0.02, 0.0, 0.0, 0.0, 0.0, io::TemplateSource{"b", "table", 0.3, false}},
        {0, 2, 2, 0.03, 0.0, 0.0, 0.0, 0.0, std::nullopt}};
    const std::string text = io::assembly_report_json(r);
    const auto j = nlohmann::ordered_json::parse(text);
    const auto& c = j["selection"]["candidates"];
    EXPECT_EQ(c[0]["template"]["id"], "a");
    EXPECT_EQ(c[1]["template"]["category"], "table");
    EXPECT_DOUBLE_EQ(c[1]["template"]["cost"].get<double>(), 0.3);
    EXPECT_FALSE(c[2].contains("template"));
    const io::AssemblyReport back = io::parse_assembly_report(text);
    ASSERT_EQ(back.selection.candidates.size(), 3u);
    ASSERT_TRUE(back.selection.candidates[1].source.has_value());
    EXPECT_EQ(back.selection.candidates[1].source->id, "b");
    EXPECT_DOUBLE_EQ(back.selection.candidates[1].source->cost, 0.3);
    EXPECT_FALSE(back.selection.candidates[2].source.has_value());
    nlohmann::ordered_json bad = j;
    bad["selection"]["candidates"][0]["template"] = nlohmann::ordered_json::parse(R"({"id": 7})");
    try {
        io::parse_assembly_report(bad.dump(), "r.json");
        ADD_FAILURE() << "read a candidate template without a string id";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::format);
        EXPECT_NE(std::string(e.what()).find("r.json: a candidate"), std::string::npos) << e.what();
    }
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

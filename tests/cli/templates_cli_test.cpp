// partasm templates as users run it: a library from a preprocessed data set, then used as a model
// by eval and assemble (also around fixed parts); its errors; the bundled default library.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <nlohmann/json.hpp>

#include "io/export.h"
#include "pipeline/geometry/scramble.h"
#include "tests/support/fixtures.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

namespace fs = std::filesystem;
using test::run_partasm;

std::string q(const fs::path& p) { return test::shell_quote(p.string()); }

TEST(TemplatesCli, ALibraryOfADataSetAssemblesItsOwnShapesExactly) {
    test::TempDir dir;
    ASSERT_EQ(
        run_partasm("-q synth --category table --count 5 --seed 3 --out-dir " + q(dir / "synth"))
            .exit_code,
        0);
    const auto pre = run_partasm("-q preprocess " + q(dir / "synth") + " --out-dir " +
                                 q(dir / "data") + " --seed 1 --progress none");
    ASSERT_EQ(pre.exit_code, 0) << pre.err;
    const auto t = run_partasm("templates --data " + q(dir / "data") +
                               " --data-split all --points 128 -o " + q(dir / "lib"));
    ASSERT_EQ(t.exit_code, 0) << t.err;
    EXPECT_NE(t.err.find("5 templates"), std::string::npos) << t.err;
    const auto info = nlohmann::json::parse(test::read_text(dir / "lib" / "model.json"));
    EXPECT_EQ(info["format"], "partasm-templates");
    EXPECT_EQ(info["points"], 128);
    EXPECT_EQ(info["templates"].size(), 5u);
    EXPECT_EQ(info["dataset"]["sources"][0]["shapes"], 5);
    // The matching weights go to model.json: the offsets' default, and one given.
    EXPECT_DOUBLE_EQ(info["options"]["offset_weight"].get<double>(), 3.0);
    EXPECT_DOUBLE_EQ(info["options"]["stretch"].get<double>(), 0.75);
    EXPECT_DOUBLE_EQ(info["options"]["orient"].get<double>(), 0.7);
    EXPECT_DOUBLE_EQ(info["options"]["shape_weight"].get<double>(), 3.0);
    EXPECT_DOUBLE_EQ(info["options"]["mirror"].get<double>(), 0.05);
    EXPECT_DOUBLE_EQ(info["options"]["mirror_support"].get<double>(), 0.6);
    EXPECT_DOUBLE_EQ(info["options"]["inprocess_cost_weight"].get<double>(), 0.1);
    EXPECT_DOUBLE_EQ(info["options"]["inprocess_float_gap"].get<double>(), 0.1);
    EXPECT_DOUBLE_EQ(info["options"]["inprocess_neighbour_weight"].get<double>(), 0.1);
    EXPECT_DOUBLE_EQ(info["options"]["distinct_samples"].get<double>(), 0.01);
    EXPECT_DOUBLE_EQ(info["options"]["cover_categories_from"].get<double>(), 7.0);
    const auto t2 = run_partasm("-q templates --data " + q(dir / "data") +
                                " --data-split all --points 128 --offset-weight 0.5 --stretch 0 "
                                "--orient 0 --shape-weight 0.5 --mirror 0 --mirror-support 0.8 "
                                "--inprocess-cost-weight 2 --inprocess-float-gap 0.3 "
                                "--inprocess-neighbour-weight 0.7 --distinct-samples 0.02 "
                                "--cover-categories-from 3 -o " +
                                q(dir / "lib2"));
    ASSERT_EQ(t2.exit_code, 0) << t2.err;
    const auto info2 = nlohmann::json::parse(test::read_text(dir / "lib2" / "model.json"));
    EXPECT_DOUBLE_EQ(info2["options"]["offset_weight"].get<double>(), 0.5);
    EXPECT_DOUBLE_EQ(info2["options"]["stretch"].get<double>(), 0.0);
    EXPECT_DOUBLE_EQ(info2["options"]["orient"].get<double>(), 0.0);
    EXPECT_DOUBLE_EQ(info2["options"]["shape_weight"].get<double>(), 0.5);
    EXPECT_DOUBLE_EQ(info2["options"]["mirror"].get<double>(), 0.0);
    EXPECT_DOUBLE_EQ(info2["options"]["mirror_support"].get<double>(), 0.8);
    EXPECT_DOUBLE_EQ(info2["options"]["inprocess_cost_weight"].get<double>(), 2.0);
    EXPECT_DOUBLE_EQ(info2["options"]["inprocess_float_gap"].get<double>(), 0.3);
    EXPECT_DOUBLE_EQ(info2["options"]["inprocess_neighbour_weight"].get<double>(), 0.7);
    EXPECT_DOUBLE_EQ(info2["options"]["distinct_samples"].get<double>(), 0.02);
    EXPECT_DOUBLE_EQ(info2["options"]["cover_categories_from"].get<double>(), 3.0);
    EXPECT_EQ(run_partasm("-q templates --data " + q(dir / "data") + " --offset-weight -1 -o " +
                          q(dir / "lib3"))
                  .exit_code,
              1);
    EXPECT_FALSE(fs::exists(dir / "lib3"));
    EXPECT_EQ(run_partasm("-q templates --data " + q(dir / "data") + " --stretch -1 -o " +
                          q(dir / "lib3"))
                  .exit_code,
              1);
    EXPECT_FALSE(fs::exists(dir / "lib3"));
    EXPECT_EQ(run_partasm("-q templates --data " + q(dir / "data") + " --mirror-support 1.5 -o " +
                          q(dir / "lib3"))
                  .exit_code,
              1);
    EXPECT_FALSE(fs::exists(dir / "lib3"));

    // eval takes the library as a model: every shape finds itself, every part is right.
    const auto e = run_partasm("-q eval --model " + q(dir / "lib") + " --data " + q(dir / "data") +
                               " --data-split all --samples 2 --no-inprocess --gallery 0 --json" +
                               " --candidates " + q(dir / "cand.jsonl"));
    ASSERT_EQ(e.exit_code, 0) << e.err;
    const auto rep = nlohmann::json::parse(e.out);
    const auto& zero = rep["tables"][2];  // zero noise: the cheapest template
    ASSERT_NE(zero["title"].get<std::string>().find("Zero noise"), std::string::npos);
    EXPECT_DOUBLE_EQ(zero["rows"].back()["pa"].get<double>(), 1.0);
    // Each shape's row names the template its kept sample copied: itself.
    ASSERT_EQ(rep["shapes"].size(), 5u);
    for (const auto& s : rep["shapes"]) {
        EXPECT_EQ(s["template"]["id"], s["shape_id"]);
        EXPECT_EQ(s["template"]["category"], s["category"]);
        EXPECT_EQ(s["template"]["cost"], 0.0);  // itself: nothing differs
    }
    // --by-category: the report says so (the data set's one category is the library's: the
    // same figures).
    const auto bc = run_partasm("-q eval --model " + q(dir / "lib") + " --data " + q(dir / "data") +
                                " --data-split all --samples 2 --no-inprocess --gallery 0 --json "
                                "--by-category");
    ASSERT_EQ(bc.exit_code, 0) << bc.err;
    const auto bcr = nlohmann::json::parse(bc.out);
    EXPECT_EQ(bcr["by_category"], true);
    EXPECT_FALSE(rep.contains("by_category"));
    EXPECT_EQ(bcr["tables"], rep["tables"]);
    // --candidates names every sample's template: itself first, then the next cheapest.
    {
        std::istringstream in(test::read_text(dir / "cand.jsonl"));
        int lines = 0;
        for (std::string line; std::getline(in, line); ++lines) {
            const auto l = nlohmann::json::parse(line);
            ASSERT_EQ(l["samples"].size(), 2u) << line;
            EXPECT_EQ(l["samples"][0]["template"]["id"], l["shape_id"]);
            EXPECT_EQ(l["samples"][0]["template"]["cost"], 0.0);
            EXPECT_NE(l["samples"][1]["template"]["id"], l["shape_id"]);
            EXPECT_GT(l["samples"][1]["template"]["cost"].get<double>(), 0.0);
        }
        EXPECT_EQ(lines, 5);
    }

    // assemble takes it too, in both executables (the library is torch-free).
    const auto kit = pipeline::scramble_scene(test::make_chair_scene(), 4);
    io::export_scene(kit.kit, (dir / "kit.glb").string());
    const auto a = run_partasm("-q assemble " + q(dir / "kit.glb") + " --model " + q(dir / "lib") +
                               " --samples 3 -o " + q(dir / "out.glb") + " --json");
    ASSERT_EQ(a.exit_code, 0) << a.err;
    const auto ar = nlohmann::json::parse(a.out);
    EXPECT_EQ(ar["model"], (dir / "lib").string());
    EXPECT_EQ(ar["parts"].size(), 6u);
    EXPECT_TRUE(fs::exists(dir / "out.glb"));
    // The report and the log line name the template the kept candidate copied.
    const std::string copied = ar["template"]["id"].get<std::string>();
    EXPECT_EQ(copied.rfind("table_", 0), 0u) << copied;
    EXPECT_EQ(ar["template"]["category"], "table");
    EXPECT_GE(ar["template"]["cost"].get<double>(), 0.0);
    const auto loud = run_partasm("assemble " + q(dir / "kit.glb") + " --model " + q(dir / "lib") +
                                  " -o " + q(dir / "out2.glb"));
    ASSERT_EQ(loud.exit_code, 0) << loud.err;
    EXPECT_NE(loud.err.find(", like template table_"), std::string::npos) << loud.err;
    // A kit unlike every template (here: a library whose unlike_cost every kit reaches) gets a
    // one-line warning, even with -q, and its report says so; a library that finds every kit
    // alike says nothing.
    for (const char* cost : {"0", "1000"}) {
        const fs::path lib = dir / (std::string("lib-") + cost);
        ASSERT_EQ(
            run_partasm("-q templates --data " + q(dir / "data") +
                        " --data-split all --points 128 --unlike-cost " + cost + " -o " + q(lib))
                .exit_code,
            0);
        const auto u = run_partasm("-q assemble " + q(dir / "kit.glb") + " --model " + q(lib) +
                                   " -o " + q(dir / "u.glb") + " --report " + q(dir / "u.json"));
        ASSERT_EQ(u.exit_code, 0) << u.err;
        const bool unlike = std::string(cost) == "0";
        EXPECT_EQ(u.err.find("is unlike every template") != std::string::npos, unlike) << u.err;
        EXPECT_EQ(std::count(u.err.begin(), u.err.end(), '\n'), unlike ? 1 : 0) << u.err;
        // The warning says what may help: the kit's category, unless it was given, and the
        // nearest designs, unless they are being written.
        EXPECT_EQ(u.err.find("--category NAME") != std::string::npos, unlike) << u.err;
        EXPECT_EQ(u.err.find("--candidates-dir DIR") != std::string::npos, unlike) << u.err;
        if (unlike) {
            const auto given =
                run_partasm("-q assemble " + q(dir / "kit.glb") + " --model " + q(lib) + " -o " +
                            q(dir / "u.glb") + " --category table --samples 2 --candidates-dir " +
                            q(dir / "u-cands"));
            ASSERT_EQ(given.exit_code, 0) << given.err;
            EXPECT_NE(given.err.find("is unlike every template"), std::string::npos) << given.err;
            EXPECT_EQ(given.err.find("--category NAME"), std::string::npos) << given.err;
            EXPECT_EQ(given.err.find("--candidates-dir DIR"), std::string::npos) << given.err;
        }
        EXPECT_EQ(nlohmann::json::parse(test::read_text(dir / "u.json"))["template"]["unlike"],
                  unlike);
        EXPECT_EQ(
            nlohmann::json::parse(test::read_text(lib / "model.json"))["options"]["unlike_cost"],
            std::stod(cost));
        // In batch mode the summary counts them and the shard records list them.
        const fs::path kits = dir / "kits", out = dir / (std::string("batch-") + cost);
        fs::create_directories(kits);
        for (const char* k : {"a.glb", "b.glb"})
            fs::copy_file(dir / "kit.glb", kits / k, fs::copy_options::overwrite_existing);
        const auto bj = run_partasm("-q assemble " + q(kits) + " --out-dir " + q(out) +
                                    " --model " + q(lib) + " --json");
        ASSERT_EQ(bj.exit_code, 0) << bj.err;
        EXPECT_EQ(nlohmann::json::parse(bj.out)["unlike"], unlike ? 2 : 0) << bj.out;
        const auto shard =
            nlohmann::json::parse(test::read_text(out / "shards" / "shard-000000.json"));
        EXPECT_EQ(shard["unlike"].size(), unlike ? 2u : 0u) << shard.dump();
        // Resumed, the count comes from the shard records on disk.
        const auto bt = run_partasm("assemble " + q(kits) + " --out-dir " + q(out) + " --model " +
                                    q(lib) + " --resume");
        ASSERT_EQ(bt.exit_code, 0) << bt.err;
        EXPECT_NE(bt.out.find(unlike ? ", 2 unlike every template" : ", 0 unlike every template"),
                  std::string::npos)
            << bt.out;
    }

    // --fixed: the named part stays exactly where it is in the kit (identity matrix), the
    // others are posed around it.
    const auto f = run_partasm("-q assemble " + q(dir / "kit.glb") + " --model " + q(dir / "lib") +
                               " --fixed seat -o " + q(dir / "fixed.glb") + " --json");
    ASSERT_EQ(f.exit_code, 0) << f.err;
    bool seat = false;
    const auto fixed = nlohmann::json::parse(f.out);
    for (const auto& part : fixed["parts"]) {
        if (part["name"] != "seat") continue;
        seat = true;
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j)
                EXPECT_NEAR(part["matrix"][i][j].get<double>(), i == j ? 1.0 : 0.0, 1e-6);
    }
    EXPECT_TRUE(seat);
    EXPECT_TRUE(fs::exists(dir / "fixed.glb"));
}

TEST(TemplatesCli, RequestOnlyTemplatesServeOnlyKitsOfTheirCategory) {
    test::TempDir dir;
    for (const char* c : {"table", "lamp"})
        ASSERT_EQ(run_partasm(std::string("-q synth --category ") + c +
                              " --count 3 --seed 3 --out-dir " + q(dir / c))
                      .exit_code,
                  0);
    const auto pre = run_partasm("-q preprocess " + q(dir / "table") + " " + q(dir / "lamp") +
                                 " --out-dir " + q(dir / "data") + " --seed 1 --progress none");
    ASSERT_EQ(pre.exit_code, 0) << pre.err;
    const std::string base = "-q templates --data " + q(dir / "data") + " --data-split all " +
                             "--points 128 -o " + q(dir / "lib");
    // Every category request-only: no kit of no category could be assembled.
    const auto all = run_partasm(base + " --request-only lamp --request-only table");
    EXPECT_EQ(all.exit_code, 1) << all.err;
    EXPECT_NE(all.err.find("every category of the data (lamp, table)"), std::string::npos)
        << all.err;
    EXPECT_EQ(std::count(all.err.begin(), all.err.end(), '\n'), 1) << all.err;
    EXPECT_FALSE(fs::exists(dir / "lib"));

    const auto empty = run_partasm(base + " --request-only ''");
    EXPECT_EQ(empty.exit_code, 1) << empty.err;
    EXPECT_NE(empty.err.find("--request-only needs a category name"), std::string::npos)
        << empty.err;
    EXPECT_FALSE(fs::exists(dir / "lib"));

    ASSERT_EQ(run_partasm(base + " --request-only lamp").exit_code, 0);
    const auto info = nlohmann::json::parse(test::read_text(dir / "lib" / "model.json"));
    EXPECT_EQ(info["options"]["request_only"], nlohmann::json::array({"lamp"}));
    const std::string eval = "-q eval --model " + q(dir / "lib") + " --data " + q(dir / "data") +
                             " --data-split all --samples 1 --no-inprocess --gallery 0 --json";
    // Without categories the lamps meet only tables; by their own category, themselves.
    const auto plain = run_partasm(eval);
    ASSERT_EQ(plain.exit_code, 0) << plain.err;
    const auto by = run_partasm(eval + " --by-category");
    ASSERT_EQ(by.exit_code, 0) << by.err;
    const auto pr = nlohmann::json::parse(plain.out), br = nlohmann::json::parse(by.out);
    ASSERT_EQ(pr["shapes"].size(), 6u);
    ASSERT_EQ(br["shapes"].size(), 6u);
    for (std::size_t i = 0; i < 6; ++i) {
        EXPECT_EQ(pr["shapes"][i]["template"]["category"], "table") << pr["shapes"][i].dump();
        EXPECT_EQ(br["shapes"][i]["template"]["id"], br["shapes"][i]["shape_id"]);
    }

    // --request-only-cost: held back by a cost, the lamps compete without a category too. At 0
    // every shape finds itself; at a cost beyond any match the lamps meet only tables again.
    const auto lone = run_partasm(base + " --request-only-cost 0.3");
    EXPECT_EQ(lone.exit_code, 1) << lone.err;
    EXPECT_NE(lone.err.find("name their category with --request-only"), std::string::npos)
        << lone.err;
    EXPECT_EQ(run_partasm(base + " --request-only lamp --request-only-cost -1").exit_code, 1);
    for (const char* cost : {"0", "1000"}) {
        const fs::path lib = dir / (std::string("lib-held-") + cost);
        ASSERT_EQ(run_partasm("-q templates --data " + q(dir / "data") +
                              " --data-split all --points 128 --request-only lamp "
                              "--request-only-cost " +
                              cost + " -o " + q(lib))
                      .exit_code,
                  0);
        EXPECT_EQ(nlohmann::json::parse(
                      test::read_text(lib / "model.json"))["options"]["request_only_cost"],
                  std::stod(cost));
        const auto held = run_partasm("-q eval --model " + q(lib) + " --data " + q(dir / "data") +
                                      " --data-split all --samples 1 --no-inprocess --gallery 0 "
                                      "--json");
        ASSERT_EQ(held.exit_code, 0) << held.err;
        const auto hr = nlohmann::json::parse(held.out);
        ASSERT_EQ(hr["shapes"].size(), 6u);
        for (const auto& s : hr["shapes"]) {
            if (std::string(cost) == "0")
                EXPECT_EQ(s["template"]["id"], s["shape_id"]) << s.dump();
            else
                EXPECT_EQ(s["template"]["category"], "table") << s.dump();
        }
    }
    // Held back, not refused: naming every category is then a library that assembles.
    EXPECT_EQ(run_partasm("-q templates --data " + q(dir / "data") +
                          " --data-split all --points 128 --request-only lamp --request-only table "
                          "--request-only-cost 0.3 -o " +
                          q(dir / "lib-all-held"))
                  .exit_code,
              0);
}

// --keep F: a fraction of a data set's shapes, drawn by their ids, so that the libraries of a
// learning curve (scripts/library-curve.sh) each hold a subset of the next one's designs.
TEST(TemplatesCli, KeepTakesANestedFractionOfEachDataSetsShapes) {
    test::TempDir dir;
    const test::RunResult made =
        test::make_synth_dataset(dir / "synth", dir / "data", "table", 16, 3);
    ASSERT_EQ(made.exit_code, 0) << made.err;
    const std::string base =
        "-q templates --data " + q(dir / "data") + " --data-split all --points 64 -o ";
    const auto ids = [&](const std::string& name) {
        const auto info = nlohmann::json::parse(test::read_text(dir / name / "model.json"));
        std::vector<std::string> out;
        for (const auto& t : info["templates"]) out.push_back(t["id"]);
        std::sort(out.begin(), out.end());
        return out;
    };
    ASSERT_EQ(run_partasm(base + q(dir / "all")).exit_code, 0);
    ASSERT_EQ(run_partasm(base + q(dir / "half") + " --keep 0.5").exit_code, 0);
    ASSERT_EQ(run_partasm(base + q(dir / "half2") + " --keep 0.5").exit_code, 0);
    ASSERT_EQ(run_partasm(base + q(dir / "quarter") + " --keep 0.25").exit_code, 0);
    const auto all = ids("all"), half = ids("half"), quarter = ids("quarter");
    ASSERT_EQ(all.size(), 16u);
    // Drawn by the ids: the same shapes each time, about the fraction asked, nested.
    EXPECT_EQ(ids("half2"), half);
    EXPECT_GE(half.size(), 4u);
    EXPECT_LE(half.size(), 12u);
    EXPECT_LT(quarter.size(), half.size());
    EXPECT_GT(quarter.size(), 0u);
    EXPECT_TRUE(std::includes(all.begin(), all.end(), half.begin(), half.end()));
    EXPECT_TRUE(std::includes(half.begin(), half.end(), quarter.begin(), quarter.end()));
    const auto info = nlohmann::json::parse(test::read_text(dir / "half" / "model.json"));
    EXPECT_DOUBLE_EQ(info["dataset"]["sources"][0]["keep"].get<double>(), 0.5);
    EXPECT_EQ(info["dataset"]["sources"][0]["shapes"], half.size());
    EXPECT_FALSE(
        nlohmann::json::parse(test::read_text(dir / "all" / "model.json"))["dataset"]["sources"][0]
            .contains("keep"));

    // Leaving each shape out works on a kept library: the dropped shapes have nothing to leave.
    const auto loo =
        run_partasm("-q eval --model " + q(dir / "half") + " --data " + q(dir / "data") +
                    " --data-split all --samples 1 --no-inprocess --gallery 0 "
                    "--json --leave-one-out");
    ASSERT_EQ(loo.exit_code, 0) << loo.err;
    const nlohmann::json report = nlohmann::json::parse(loo.out);  // outlives the loop
    for (const auto& s : report["shapes"])
        EXPECT_NE(s["template"]["id"], s["shape_id"]) << s.dump();

    // Refused: a fraction outside [0, 1], more fractions than data sets, nothing kept.
    for (const std::string bad : {" --keep 1.5", " --keep 1 1", " --keep 0"}) {
        const auto r = run_partasm(base + q(dir / "bad") + bad);
        EXPECT_EQ(r.exit_code, 1) << bad << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_FALSE(fs::exists(dir / "bad")) << bad;
    }
}

// eval --leave-one-out: a library evaluated on the shapes it was made of, each shape's own
// template left out; and the calls that cannot mean anything.
TEST(TemplatesCli, LeaveOneOutEvaluatesALibraryOnTheShapesItWasMadeOf) {
    test::TempDir dir;
    ASSERT_EQ(
        run_partasm("-q synth --category table --count 4 --seed 3 --out-dir " + q(dir / "table"))
            .exit_code,
        0);
    ASSERT_EQ(
        run_partasm("-q synth --category lamp --count 1 --seed 3 --out-dir " + q(dir / "lamp"))
            .exit_code,
        0);
    const auto pre = run_partasm("-q preprocess " + q(dir / "table") + " " + q(dir / "lamp") +
                                 " --out-dir " + q(dir / "data") + " --seed 1 --progress none");
    ASSERT_EQ(pre.exit_code, 0) << pre.err;
    ASSERT_EQ(run_partasm("-q templates --data " + q(dir / "data") +
                          " --data-split all --points 128 -o " + q(dir / "lib"))
                  .exit_code,
              0);
    const std::string eval = "-q eval --model " + q(dir / "lib") + " --data-split all " +
                             "--samples 2 --gallery 0 --json";
    const std::string data = " --data " + q(dir / "data");

    // Every shape copies another: itself is not in the running, in no sample, in-process too.
    const auto loo =
        run_partasm(eval + data + " --leave-one-out --candidates " + q(dir / "cand.jsonl"));
    ASSERT_EQ(loo.exit_code, 0) << loo.err;
    const auto rep = nlohmann::json::parse(loo.out);
    EXPECT_EQ(rep["leave_one_out"], true);
    ASSERT_EQ(rep["shapes"].size(), 5u);
    for (const auto& sh : rep["shapes"]) {
        EXPECT_NE(sh["template"]["id"], sh["shape_id"]) << sh.dump();
        EXPECT_GT(sh["template"]["cost"].get<double>(), 0.0) << sh.dump();
        // The one lamp has no other lamp to copy.
        if (sh["category"] == "lamp") EXPECT_EQ(sh["template"]["category"], "table");
    }
    bool inprocess = false;
    for (const auto& t : rep["tables"])
        inprocess |= t["title"].get<std::string>().find("In-process") != std::string::npos;
    EXPECT_TRUE(inprocess);
    {
        std::istringstream in(test::read_text(dir / "cand.jsonl"));
        int lines = 0;
        for (std::string line; std::getline(in, line); ++lines) {
            const auto l = nlohmann::json::parse(line);
            for (const auto& smp : l["samples"])
                EXPECT_NE(smp["template"]["id"], l["shape_id"]) << line;
        }
        EXPECT_EQ(lines, 5);
    }
    // Without the flag each shape finds itself, and the report has no such key.
    const auto plain = run_partasm(eval + data + " --no-inprocess");
    ASSERT_EQ(plain.exit_code, 0) << plain.err;
    const auto pr = nlohmann::json::parse(plain.out);
    EXPECT_FALSE(pr.contains("leave_one_out"));
    for (const auto& sh : pr["shapes"]) EXPECT_EQ(sh["template"]["id"], sh["shape_id"]);

    // Usage errors, one line each: the lamp's own template was the only lamp (by category); a
    // data set the library holds nothing of; a network; a folder of runs.
    auto expect_usage = [](const test::RunResult& r, const std::string& needle) {
        EXPECT_EQ(r.exit_code, 1) << r.err;
        EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    };
    expect_usage(run_partasm(eval + data + " --no-inprocess --leave-one-out --by-category"),
                 "only one of category 'lamp', and it is left out");
    const auto other = run_partasm("-q preprocess " + q(dir / "lamp") + " --out-dir " +
                                   q(dir / "other") + " --seed 1 --progress none");
    ASSERT_EQ(other.exit_code, 0) << other.err;
    expect_usage(run_partasm(eval + " --data " + q(dir / "other") + " --leave-one-out"),
                 "holds no shape of");
    const fs::path network = fs::path(PARTASM_SOURCE_DIR) / "assets" / "models" / "network";
    if (fs::exists(network / "model.json"))
        expect_usage(run_partasm("-q eval --model " + q(network) + data +
                                 " --data-split all --samples 1 --no-inprocess --gallery 0 "
                                 "--leave-one-out"),
                     "needs a template library");
    expect_usage(run_partasm("-q eval --ablation --model " + q(dir.path()) + data +
                             " --data-split all --leave-one-out"),
                 "--leave-one-out evaluates a template library");
}

TEST(TemplatesCli, BadDataIsAOneLineErrorAndWritesNothing) {
    test::TempDir dir;
    const auto r = run_partasm("templates --data " + q(dir / "nowhere") + " -o " + q(dir / "lib"));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("nowhere"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir / "lib"));
    EXPECT_EQ(run_partasm("templates -o " + q(dir / "lib")).exit_code, 1);  // --data required

    // A model file that is neither a network nor a library.
    fs::create_directories(dir / "bad");
    test::write_text(dir / "bad" / "model.json", R"({"format": "partasm-templates"})");
    const auto kit = pipeline::scramble_scene(test::make_chair_scene(), 4);
    io::export_scene(kit.kit, (dir / "kit.glb").string());
    const auto b = run_partasm("assemble " + q(dir / "kit.glb") + " --model " + q(dir / "bad") +
                               " -o " + q(dir / "out.glb"));
    EXPECT_EQ(b.exit_code, 2) << b.err;
    EXPECT_NE(b.err.find("model.json"), std::string::npos) << b.err;
    EXPECT_FALSE(fs::exists(dir / "out.glb"));
}

// The bundled models' folder (assets/models), or empty when the library or the network is
// missing (a checkout without them: the tests that need them skip).
fs::path bundled_models() {
    const fs::path models = fs::path(PARTASM_SOURCE_DIR) / "assets" / "models";
    return fs::exists(models / "default" / "model.json") &&
                   fs::exists(models / "network" / "model.json")
               ? models
               : fs::path();
}

// The bundled default is a template library, also for --fixed; the network ships beside it.
TEST(TemplatesCli, TheBundledDefaultIsALibraryAlsoForFixedParts) {
    const fs::path models = bundled_models();
    if (models.empty()) GTEST_SKIP() << "no bundled models";
    const auto info = nlohmann::json::parse(test::read_text(models / "default" / "model.json"));
    EXPECT_EQ(info["format"], "partasm-templates");
    test::TempDir dir;
    const auto kit = pipeline::scramble_scene(test::make_chair_scene(), 4);
    io::export_scene(kit.kit, (dir / "kit.glb").string());
    const auto d =
        run_partasm("-q assemble " + q(dir / "kit.glb") + " -o " + q(dir / "d.glb") + " --json");
    ASSERT_EQ(d.exit_code, 0) << d.err;
    EXPECT_EQ(nlohmann::json::parse(d.out)["model"], "default");
    const auto f = run_partasm("-q assemble " + q(dir / "kit.glb") + " -o " + q(dir / "f.glb") +
                               " --fixed seat --json");
    ASSERT_EQ(f.exit_code, 0) << f.err;
    EXPECT_EQ(nlohmann::json::parse(f.out)["model"], "default");
    const auto n = run_partasm("-q assemble " + q(dir / "kit.glb") + " -o " + q(dir / "n.glb") +
                               " --fixed seat --model " + q(models / "network") + " --json");
    ASSERT_EQ(n.exit_code, 0) << n.err;
}

// assemble --category: only the library's templates of that category compete, for every
// candidate; a category it lacks, a network or known poses are usage errors that write nothing.
TEST(TemplatesCli, CategoryChoosesWhichTemplatesCompete) {
    const fs::path models = bundled_models();
    if (models.empty()) GTEST_SKIP() << "no bundled models";
    test::TempDir dir;
    const auto kit = pipeline::scramble_scene(test::make_chair_scene(), 4);
    io::export_scene(kit.kit, (dir / "kit.glb").string());
    for (const char* category : {"table", "lamp"}) {
        const auto a = run_partasm("-q assemble " + q(dir / "kit.glb") + " -o " + q(dir / "a.glb") +
                                   " --samples 4 --category " + category + " --json");
        ASSERT_EQ(a.exit_code, 0) << a.err;
        const auto rep = nlohmann::json::parse(a.out);
        EXPECT_EQ(rep["template"]["category"], category);
        for (const auto& c : rep["selection"]["candidates"])
            EXPECT_EQ(c["template"]["category"], category) << c.dump();
    }
    const auto bad = run_partasm("-q assemble " + q(dir / "kit.glb") + " -o " + q(dir / "b.glb") +
                                 " --category wardrobe");
    EXPECT_EQ(bad.exit_code, 1) << bad.err;
    EXPECT_NE(bad.err.find("'wardrobe'"), std::string::npos) << bad.err;
    EXPECT_NE(bad.err.find("bed, chair, lamp, other, sofa, storage, table"), std::string::npos) << bad.err;
    EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
    EXPECT_FALSE(fs::exists(dir / "b.glb"));
    const auto net = run_partasm("-q assemble " + q(dir / "kit.glb") + " -o " + q(dir / "b.glb") +
                                 " --category chair --model " + q(models / "network"));
    EXPECT_EQ(net.exit_code, 1) << net.err;
    EXPECT_NE(net.err.find("--category needs a template library"), std::string::npos) << net.err;
    const auto poses = run_partasm("-q assemble " + q(dir / "kit.glb") + " -o " + q(dir / "b.glb") +
                                   " --category chair --poses " + q(dir / "none.json"));
    EXPECT_EQ(poses.exit_code, 1) << poses.err;
    EXPECT_FALSE(fs::exists(dir / "b.glb"));
}

// assemble --out-dir --by-category: each kit drawn from its own category (here its folder's
// name) where the library holds it, from every template otherwise; one-kit and mixed uses are
// usage errors.
TEST(TemplatesCli, BatchByCategoryTakesEachKitsOwnCategory) {
    const fs::path models = bundled_models();
    if (models.empty()) GTEST_SKIP() << "no bundled models";
    test::TempDir dir;
    const auto kit = pipeline::scramble_scene(test::make_chair_scene(), 4);
    for (const char* sub : {"table", "lamp", "misc"}) {
        fs::create_directories(dir / "kits" / sub);
        io::export_scene(kit.kit, (dir / "kits" / sub / "k.glb").string());
    }
    const auto b = run_partasm("-q assemble " + q(dir / "kits") + " --out-dir " + q(dir / "out") +
                               " --samples 3 --by-category");
    ASSERT_EQ(b.exit_code, 0) << b.err;
    for (const char* sub : {"table", "lamp"}) {
        const auto rep = nlohmann::json::parse(test::read_text(dir / "out" / sub / "k.json"));
        EXPECT_EQ(rep["template"]["category"], sub);
        for (const auto& c : rep["selection"]["candidates"])
            EXPECT_EQ(c["template"]["category"], sub) << c.dump();
    }
    // "misc" is no category of the library: every template competes, as without the flag.
    const auto all = run_partasm("-q assemble " + q(dir / "kits" / "misc" / "k.glb") + " -o " +
                                 q(dir / "m.glb") + " --samples 3 --json");
    ASSERT_EQ(all.exit_code, 0) << all.err;
    EXPECT_EQ(nlohmann::json::parse(test::read_text(dir / "out" / "misc" / "k.json"))["template"],
              nlohmann::json::parse(all.out)["template"]);
    for (const std::string& args :
         {q(dir / "kits" / "table" / "k.glb") + " -o " + q(dir / "x.glb") + " --by-category",
          q(dir / "kits") + " --out-dir " + q(dir / "x") + " --by-category --category chair",
          q(dir / "kits") + " --out-dir " + q(dir / "x") + " --by-category --model " +
              q(models / "network")}) {
        const auto e = run_partasm("-q assemble " + args);
        EXPECT_EQ(e.exit_code, 1) << args << ": " << e.err;
        EXPECT_NE(e.err.find("--by-category"), std::string::npos) << e.err;
        EXPECT_FALSE(fs::exists(dir / "x.glb"));
        EXPECT_FALSE(fs::exists(dir / "x"));
    }
}

}  // namespace
}  // namespace partasm

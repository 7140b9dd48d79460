// partasm synth throughput: shapes per second generated in memory (per category and all) and
// generated + written as GLB files with manifest.json, at a given thread count. Prints one
// JSON object (medians over --repeat runs); docs/benchmarks.md ("Synth") has the figures.
//
//   synth_bench [--count N] [--threads T] [--repeat R] [--out DIR]
//     N shapes per category (default 200), T worker threads (default 2), R repeats (default 5),
//     DIR scratch folder for the written set (default: a folder under the system temp dir,
//     removed afterwards).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>
#include <unistd.h>

#include "pipeline/synth/synth.h"

namespace {

using namespace partasm::pipeline::synth;

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
    int count = 200, threads = 2, repeat = 5;
    std::string out;
    for (int i = 1; i < argc; ++i) {
        auto next = [&](const char* name) {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "synth_bench: %s needs a value\n", name);
                std::exit(1);
            }
            return std::string(argv[++i]);
        };
        if (!std::strcmp(argv[i], "--count"))
            count = std::atoi(next("--count").c_str());
        else if (!std::strcmp(argv[i], "--threads"))
            threads = std::atoi(next("--threads").c_str());
        else if (!std::strcmp(argv[i], "--repeat"))
            repeat = std::atoi(next("--repeat").c_str());
        else if (!std::strcmp(argv[i], "--out"))
            out = next("--out");
        else {
            std::fprintf(stderr,
                         "usage: synth_bench [--count N] [--threads T] [--repeat R] [--out DIR]\n");
            return 1;
        }
    }
    namespace fs = std::filesystem;
    const bool own_dir = out.empty();
    if (own_dir)
        out = (fs::temp_directory_path() / ("partasm-synth-bench-" + std::to_string(::getpid())))
                  .string();

    nlohmann::ordered_json j;
    j["count_per_category"] = count;
    j["threads"] = threads;
    j["repeat"] = repeat;
    nlohmann::ordered_json mem = nlohmann::ordered_json::object();
    for (Category c : all_categories()) {
        std::vector<double> rates;
        for (int r = 0; r < repeat; ++r) {
            SynthOptions o;
            o.categories = {c};
            o.count = count;
            o.seed = static_cast<std::uint64_t>(r);
            o.threads = threads;
            const SynthStats st = generate_dataset(o);
            rates.push_back(st.shapes / st.seconds);
        }
        mem[to_string(c)] = median(rates);
    }
    j["in_memory_shapes_per_s"] = mem;
    std::vector<double> all_mem, all_write;
    for (int r = 0; r < repeat; ++r) {
        SynthOptions o;
        o.count = count;
        o.seed = static_cast<std::uint64_t>(r);
        o.threads = threads;
        const SynthStats a = generate_dataset(o);
        all_mem.push_back(a.shapes / a.seconds);
        fs::remove_all(out);
        o.out_dir = out;
        const SynthStats b = generate_dataset(o);
        all_write.push_back(b.shapes / b.seconds);
    }
    j["all_in_memory_shapes_per_s"] = median(all_mem);
    j["all_written_glb_shapes_per_s"] = median(all_write);
    std::uintmax_t bytes = 0;
    for (const auto& e : fs::directory_iterator(out)) bytes += e.file_size();
    j["written_bytes_per_shape"] = static_cast<double>(bytes) / (5.0 * count);
    if (own_dir) fs::remove_all(out);
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
}

// Geometry-stage benchmark: sampling 20 parts x 1000 points from a ~50k-triangle model, per
// stage (Embree BVH build, line casting, farthest-point sampling, canonical frames) and end to
// end. bench/sampling_vs_open3d.sh runs it beside Open3D (bench/open3d_sampling.py) on the
// same meshes and cores; docs/benchmarks.md ("Geometry stages") has the figures.
//
//   sampling_bench --write-model DIR   write DIR/chair_50k.glb (the model) and
//                                      DIR/parts/NN.obj (its parts, each in its local frame,
//                                      for Open3D)
//   sampling_bench FILE [--threads T] [--repeat R] [--points N] [--oversampling K]
//                       [--mode outer|all]
//                                      sample FILE R times, print the median of each figure
//                                      as one JSON object on stdout
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/furniture_models.h"
#include "io/error.h"
#include "io/export.h"
#include "io/import.h"
#include "pipeline/geometry/normalization.h"
#include "pipeline/batch/parallel.h"
#include "pipeline/geometry/surface_sampling.h"

namespace {

using namespace partasm;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// CPU seconds of the whole process, all threads (robust against other load on the machine).
double process_cpu_s() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int write_model(const std::string& dir) {
    namespace fs = std::filesystem;
    fs::create_directories(fs::path(dir) / "parts");
    const io::Scene chair = bench::make_chair(1);
    const std::string glb = (fs::path(dir) / "chair_50k.glb").string();
    io::export_scene(chair, glb);
    // The parts as the pipeline sees them after import, each alone in its local frame.
    const io::Scene imported = io::import_scene(glb);
    for (std::size_t i = 0; i < imported.parts.size(); ++i) {
        io::Scene one;
        one.format = "generated";
        one.parts.push_back(imported.parts[i]);
        one.parts.back().transform.setIdentity();
        one.parts.back().materials.clear();
        io::export_scene(one, (fs::path(dir) / "parts" / fmt::format("{:02}.obj", i)).string());
    }
    std::printf("%s: %zu parts, %zu triangles\n", glb.c_str(), imported.parts.size(),
                imported.triangle_count());
    return 0;
}

struct Args {
    std::string file;
    int threads = 0;
    int repeat = 5;
    pipeline::SampleOptions sample;
};

int run(const Args& a) {
    pipeline::set_thread_count(a.threads);
    const io::Scene scene = io::import_scene(a.file);
    std::vector<double> end_to_end, cpu, sampling, frames, bvh, rays, fps;
    std::size_t candidates = 0;
    // One untimed run first: Embree's device, TBB's pool and the page cache warm up.
    (void)pipeline::sample_parts(scene, a.sample);
    for (int r = 0; r < a.repeat; ++r) {
        const double c0 = process_cpu_s();
        const auto t0 = Clock::now();
        const std::vector<pipeline::PartSamples> samples = pipeline::sample_parts(scene, a.sample);
        const double t_sampling = seconds_since(t0);
        const auto t1 = Clock::now();
        const std::vector<pipeline::CanonicalFrame> f = pipeline::fit_canonical_frames(scene);
        const double t_frames = seconds_since(t1);
        end_to_end.push_back(seconds_since(t0));
        cpu.push_back(process_cpu_s() - c0);
        sampling.push_back(t_sampling);
        frames.push_back(t_frames);
        double b = 0, ra = 0, fp = 0;
        candidates = 0;
        for (const auto& s : samples) {
            b += s.timings.bvh_build_s;
            ra += s.timings.rays_s;
            fp += s.timings.fps_s;
            candidates += s.timings.candidates;
            if (s.points.rows() != a.sample.points) {
                std::fprintf(stderr, "sampling_bench: a part got %td points\n", s.points.rows());
                return 2;
            }
        }
        bvh.push_back(b);
        rays.push_back(ra);
        fps.push_back(fp);
        if (f.size() != scene.parts.size()) return 2;
    }
    nlohmann::json j;
    j["tool"] = "partasm";
    j["file"] = a.file;
    j["parts"] = scene.parts.size();
    j["triangles"] = scene.triangle_count();
    j["points_per_part"] = a.sample.points;
    j["candidates_total"] = candidates;
    j["mode"] = pipeline::to_string(a.sample.mode);
    j["threads"] = pipeline::thread_count();
    j["repeat"] = a.repeat;
    // Wall-clock medians (s) of the whole object (cpu_end_to_end_s: process CPU seconds, all
    // threads); per-stage figures are summed over parts (with
    // more than one thread, parts run concurrently, so they add up to more than the wall time).
    j["wall_end_to_end_s"] = median(end_to_end);
    j["cpu_end_to_end_s"] = median(cpu);
    j["wall_sampling_s"] = median(sampling);
    j["wall_frames_s"] = median(frames);
    j["sum_bvh_build_s"] = median(bvh);
    j["sum_rays_s"] = median(rays);
    j["sum_fps_s"] = median(fps);
    std::printf("%s\n", j.dump().c_str());
    return 0;
}

int usage() {
    std::fprintf(stderr,
                 "usage: sampling_bench --write-model DIR\n"
                 "       sampling_bench FILE [--threads T] [--repeat R] [--points N]"
                 " [--oversampling K] [--mode outer|all]\n");
    return 1;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        if (argc == 3 && std::strcmp(argv[1], "--write-model") == 0) return write_model(argv[2]);
        Args a;
        for (int i = 1; i < argc; ++i) {
            const std::string arg = argv[i];
            const bool has_value = i + 1 < argc;
            if (arg == "--threads" && has_value)
                a.threads = std::atoi(argv[++i]);
            else if (arg == "--repeat" && has_value)
                a.repeat = std::max(1, std::atoi(argv[++i]));
            else if (arg == "--points" && has_value)
                a.sample.points = std::atoi(argv[++i]);
            else if (arg == "--oversampling" && has_value)
                a.sample.oversampling = std::atoi(argv[++i]);
            else if (arg == "--mode" && has_value)
                a.sample.mode = pipeline::parse_sample_mode(argv[++i]);
            else if (!arg.empty() && arg[0] != '-' && a.file.empty())
                a.file = arg;
            else
                return usage();
        }
        if (a.file.empty()) return usage();
        return run(a);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sampling_bench: %s\n", e.what());
        return 2;
    }
}

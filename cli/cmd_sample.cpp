// partasm sample FILE -n N [--mode outer|all] [--seed S] [--frame scene|local|canonical] -o OUT.ply
#include <spdlog/spdlog.h>

#include <Eigen/LU>

#include "cli/command.h"
#include "cli/import_options.h"
#include "io/error.h"
#include "io/import.h"
#include "io/point_cloud_ply.h"
#include "pipeline/geometry/canonical_frame.h"
#include "pipeline/geometry/normalization.h"
#include "pipeline/geometry/surface_sampling.h"

namespace partasm::cli {
namespace {

struct SampleArgs {
    std::string file, out;
    int points = pipeline::SampleOptions{}.points;
    std::string mode = "outer";
    std::uint64_t seed = 0;
    std::string frame = "scene";
    bool random = false;
    ImportFlags import;
};

io::PointCloud to_cloud(const io::Scene& scene, const std::vector<pipeline::PartSamples>& samples,
                        const std::string& frame) {
    std::vector<pipeline::CanonicalFrame> frames;
    if (frame == "canonical") frames = pipeline::fit_canonical_frames(scene);
    io::PointCloud cloud;
    Eigen::Index total = 0;
    for (const auto& s : samples) total += s.points.rows();
    cloud.points.resize(total, 3);
    cloud.normals.resize(total, 3);
    Eigen::Index row = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
        cloud.part_names.push_back(scene.parts[i].name);
        io::MatrixX3f p = samples[i].points, n = samples[i].normals;
        if (frame == "canonical") {
            p = pipeline::to_canonical_points(frames[i], p);
            n = pipeline::to_canonical_normals(frames[i], n);
        } else if (frame == "scene") {
            const Eigen::Matrix4d& t = scene.parts[i].transform;
            const Eigen::Matrix3d a = t.topLeftCorner<3, 3>();
            const Eigen::Matrix3d normal_map = a.inverse().transpose();
            for (Eigen::Index k = 0; k < p.rows(); ++k) {
                p.row(k) = (a * p.row(k).cast<double>().transpose() + t.topRightCorner<3, 1>())
                               .cast<float>()
                               .transpose();
                n.row(k) = (normal_map * n.row(k).cast<double>().transpose())
                               .normalized()
                               .cast<float>()
                               .transpose();
            }
        }
        cloud.points.middleRows(row, p.rows()) = p;
        cloud.normals.middleRows(row, n.rows()) = n;
        for (Eigen::Index k = 0; k < p.rows(); ++k) cloud.part_id.push_back(std::int32_t(i));
        row += p.rows();
    }
    return cloud;
}

PARTASM_COMMAND(
    "sample", "Sample each part's surface to a point cloud (PLY with normals and part ids)", 30,
    [](CLI::App& app, const GlobalOptions&) -> std::function<int()> {
        auto args = std::make_shared<SampleArgs>();
        add_scene_file_arg(app, args->file);
        app.add_option("-o,--output", args->out, "Output .ply")->required();
        app.add_option("-n,--points", args->points, "Points per part (exactly)")
            ->capture_default_str()
            ->check(CLI::PositiveNumber);
        app.add_option("--mode", args->mode,
                       "outer: surface reachable from outside; all: every surface, interior too")
            ->capture_default_str()
            ->check(CLI::IsMember({"outer", "all"}));
        app.add_option("--seed", args->seed, "Random seed")->capture_default_str();
        app.add_option("--frame", args->frame,
                       "Coordinates written: scene (as assembled), local (each part's mesh "
                       "frame) or canonical (each part's canonical frame)")
            ->capture_default_str()
            ->check(CLI::IsMember({"scene", "local", "canonical"}));
        app.add_flag("--random", args->random,
                     "Keep a uniform random subset of the hits instead of farthest-point sampling");
        add_import_flags(app, args->import);
        return [args] {
            const io::Scene scene = io::import_scene(args->file, args->import.options());
            pipeline::SampleOptions o;
            o.points = args->points;
            o.mode = pipeline::parse_sample_mode(args->mode);
            o.seed = args->seed;
            o.farthest_point = !args->random;
            const auto samples =
                with_context(scene.source, [&] { return pipeline::sample_parts(scene, o); });
            io::PointCloud cloud = to_cloud(scene, samples, args->frame);
            cloud.comments.push_back("partasm sample: mode " + args->mode + ", seed " +
                                     std::to_string(args->seed) + ", frame " + args->frame + ", " +
                                     std::to_string(args->points) + " points per part");
            io::write_point_cloud_ply(args->out, cloud);
            std::size_t fallback = 0;
            for (const auto& s : samples) fallback += s.used_fallback;
            spdlog::info("wrote {} ({} parts x {} points, {} by area fallback)", args->out,
                         samples.size(), args->points, fallback);
            return 0;
        };
    });

}  // namespace
}  // namespace partasm::cli

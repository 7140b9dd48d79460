// The assembly driver: kit -> prepared records -> poses -> assembled scene, report and thumbnail.
#include "pipeline/assembly/assembly.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <functional>
#include <future>
#include <mutex>
#include <thread>

#include "io/error.h"
#include "io/export.h"
#include "io/image.h"
#include "pipeline/duration.h"
#include "pipeline/stage_error.h"

namespace partasm::pipeline {

namespace {

using Clock = std::chrono::steady_clock;

template <class F>
decltype(auto) timed(const char* stage, StageTimings& timings, F&& f) {
    const auto t0 = Clock::now();
    struct Record {
        const char* stage;
        StageTimings& timings;
        Clock::time_point t0;
        ~Record() { timings.emplace_back(stage, ms_since(t0)); }
    } record{stage, timings, t0};
    return in_stage(stage, std::forward<F>(f));
}

// Every thumbnail of the process is rendered on this one thread. EGL contexts made and torn down
// on several threads (batch items), even one at a time, corrupt Mesa's state (heap corruption
// seen with llvmpipe); on one thread they are fine. The thread keeps one Renderer (one EGL
// context) for the process: opening it (loading the driver, JIT-compiling the shaders: most of a
// thumbnail's time on llvmpipe) is started by warm_up() when a job begins, so that it overlaps
// the import, geometry and network stages, and later thumbnails of a batch reuse it. The thread
// is leaked on purpose: it waits for work until the process ends, and no static destructor
// races it.
class RenderThread {
public:
    static RenderThread& instance() {
        static RenderThread* thread = new RenderThread();
        return *thread;
    }

    /// Opens the renderer for `egl` on the render thread and draws one triangle with `options`
    /// (the size and multisampling of the thumbnail to come), without waiting; nothing when it
    /// is open already. A failure is
    /// dropped here: the thumbnail itself tries again and reports it in its own stage.
    void warm_up(const EglOptions& egl, const RenderOptions& options) {
        post([this, egl, options] {
            // Open already (an earlier job of a batch): its shaders are compiled; nothing to do.
            if (renderer_ && renderer_device_ == egl.device) return io::Image{};
            try {
                io::Scene triangle;
                io::Part part;
                part.name = "warm_up";
                part.mesh.positions.resize(3, 3);
                part.mesh.positions << 0, 0, 0, 1, 0, 0, 0, 1, 0;
                part.mesh.triangles.resize(1, 3);
                part.mesh.triangles << 0, 1, 2;
                triangle.parts.push_back(std::move(part));
                renderer(egl).render(triangle, options);
            } catch (const std::exception& e) {
                renderer_.reset();
                spdlog::debug("renderer warm-up: {}", e.what());
            }
            return io::Image{};
        });
    }

    /// Renders one image on the render thread with its renderer and returns it (or rethrows).
    io::Image render(const io::Scene& scene, const RenderOptions& options, const EglOptions& egl) {
        std::future<io::Image> result = post([this, &scene, &options, &egl] {
            try {
                return renderer(egl).render(scene, options);
            } catch (...) {
                renderer_.reset();  // a failed context is not reused
                throw;
            }
        });
        return result.get();
    }

private:
    RenderThread() {
        std::thread([this] {
            for (;;) {
                std::packaged_task<io::Image()> task;
                {
                    std::unique_lock<std::mutex> lock(mutex_);
                    ready_.wait(lock, [this] { return !queue_.empty(); });
                    task = std::move(queue_.front());
                    queue_.pop_front();
                }
                task();
            }
        }).detach();
    }

    std::future<io::Image> post(std::function<io::Image()> f) {
        std::packaged_task<io::Image()> task(std::move(f));
        std::future<io::Image> result = task.get_future();
        {
            std::lock_guard<std::mutex> lock(mutex_);
            queue_.push_back(std::move(task));
        }
        ready_.notify_one();
        return result;
    }

    /// The renderer for `egl` (render thread only), opened on first use or when `egl` changes.
    Renderer& renderer(const EglOptions& egl) {
        if (!renderer_ || renderer_device_ != egl.device) {
            renderer_.reset();
            renderer_ = std::make_unique<Renderer>(egl);
            renderer_device_ = egl.device;
        }
        return *renderer_;
    }

    std::mutex mutex_;
    std::condition_variable ready_;
    std::deque<std::packaged_task<io::Image()>> queue_;
    std::unique_ptr<Renderer> renderer_;  // render thread only
    int renderer_device_ = -1;
};

}  // namespace

Placement parse_placement(const std::string& text) {
    if (text == "floor") return Placement::floor;
    if (text == "centre" || text == "center") return Placement::centre;
    throw Error(ErrorKind::usage, "placement must be floor or centre, not '" + text + "'");
}

const char* to_string(Placement placement) {
    return placement == Placement::floor ? "floor" : "centre";
}

namespace {

/// The kit with every part posed by `poses` (fixed parts where they are), placed as asked;
/// `kit_to_assembled` gets each part's kit -> assembled transform.
io::Scene compose(const io::Scene& kit, const PreparedKit& prepared, const io::PoseMatrix& poses,
                  const std::vector<int>& fixed, Placement placement,
                  std::vector<Eigen::Matrix4d>& kit_to_assembled) {
    const std::size_t p = kit.parts.size();
    // With fixed parts the poses live in the kit's normalized space (PoseProvider::predict).
    const Eigen::Vector3d base = fixed.empty() ? Eigen::Vector3d::Zero() : prepared.record.centre;
    kit_to_assembled.resize(p);
    for (std::size_t i = 0; i < p; ++i)
        kit_to_assembled[i] =
            pipeline::kit_to_assembled(prepared, i, poses.row(Eigen::Index(i)), base);
    for (int i : fixed) kit_to_assembled[std::size_t(i)] = Eigen::Matrix4d::Identity();

    io::Scene assembled = kit;
    assembled.up_axis = fixed.empty() ? io::UpAxis::y : kit.up_axis;
    for (std::size_t i = 0; i < p; ++i)
        assembled.parts[i].transform = kit_to_assembled[i] * kit.parts[i].transform;
    if (fixed.empty() && placement == Placement::floor) {
        const io::Bounds b = io::world_bounds(assembled);
        Eigen::Matrix4d shift = Eigen::Matrix4d::Identity();
        shift.topRightCorner<3, 1>() = -Eigen::Vector3d(b.center().x(), b.min.y(), b.center().z());
        for (std::size_t i = 0; i < p; ++i) {
            kit_to_assembled[i] = shift * kit_to_assembled[i];
            assembled.parts[i].transform = shift * assembled.parts[i].transform;
        }
    }
    return assembled;
}

}  // namespace

AssemblyResult assemble_kit(const io::Scene& kit, PoseProvider& provider,
                            const AssembleOptions& options) {
    AssemblyResult result;
    result.model = provider.name();
    const std::size_t p = kit.parts.size();
    std::vector<int> fixed;
    in_stage("parts", [&] {
        if (p == 0) throw Error(ErrorKind::format, "kit has no parts");
        if (provider.max_parts() > 0 && p > provider.max_parts())
            throw Error(
                ErrorKind::input,
                "kit has " + std::to_string(p) + " parts; " + provider.name() +
                    " assembles at most " + std::to_string(provider.max_parts()) +
                    " (merge small parts, or import with a coarser --split; docs/assembly.md)");
        if (options.samples < 1) throw Error(ErrorKind::usage, "--samples must be at least 1");
        for (const std::string& name : options.fixed) {
            const int i = kit.find_part(name);
            if (i < 0) throw Error(ErrorKind::input, "--fixed: the kit has no part '" + name + "'");
            fixed.push_back(i);
        }
        if (!fixed.empty() && !provider.supports_fixed())
            throw Error(ErrorKind::usage, "--fixed needs a model with an in-process decoder; " +
                                              provider.name() + " has none");
        if (!fixed.empty() && fixed.size() == p)
            throw Error(ErrorKind::usage, "--fixed names every part: nothing to place");
    });
    KitOptions kit_options = options.kit;
    if (provider.points() > 0) kit_options.points = provider.points();
    PreparedKit prepared = in_stage("prepare", [&] { return prepare_kit(kit, kit_options); });
    if (!options.category.empty()) prepared.record.category = options.category;
    for (const auto& t : prepared.timings_ms) result.timings_ms.push_back(t);
    result.classes.assign(prepared.record.equivalence.begin(), prepared.record.equivalence.end());

    PoseRequest request;
    request.samples = options.samples;
    request.seed = options.seed;
    request.fixed = fixed;
    const std::vector<io::PoseMatrix> candidates = timed("inference", result.timings_ms, [&] {
        return provider.predict_with_sources(prepared, request, result.sources);
    });
    if (candidates.empty())
        throw StageError("inference", Error(ErrorKind::model, provider.name() + " gave no poses"));
    for (const io::PoseMatrix& c : candidates) {
        if (std::size_t(c.rows()) != p)
            throw StageError(
                "inference",
                Error(ErrorKind::model, provider.name() + " gave " + std::to_string(c.rows()) +
                                            " poses for " + std::to_string(p) + " parts"));
        if (!c.allFinite())
            throw StageError("inference",
                             Error(ErrorKind::model, provider.name() + " gave non-finite poses"));
    }

    if (result.sources.size() != candidates.size()) result.sources.clear();

    if (candidates.size() > 1) {
        timed("selection", result.timings_ms, [&] {
            result.scores = score_candidates(prepared, candidates, options.selection,
                                             options.selection.rule == SelectionRule::consensus);
            result.selected =
                select_assembly(result.scores, options.selection.rule, options.selection);
            result.selection_rule = options.selection.rule;
            for (std::size_t k = 0; k < result.scores.size(); ++k) {
                const AssemblyScore& s = result.scores[k];
                spdlog::debug(
                    "assemble: sample {}: {} interpenetrating pairs, {} contact pairs, {} "
                    "components, "
                    "asymmetry {:.3g}, agreement {:.3f}, mean gap {:.3g}, deepest {:.3g}{}",
                    k, s.penetrating_pairs, s.contact_pairs, s.components, s.asymmetry, s.agreement,
                    s.mean_gap, s.max_penetration, int(k) == result.selected ? " (chosen)" : "");
            }
        });
    }
    result.poses = candidates[std::size_t(result.selected)];
    if (options.refine.any() && fixed.empty()) {
        timed("refine", result.timings_ms, [&] {
            result.refine_steps = refine_steps_text(options.refine);
            result.before_refine = score_assembly(prepared, result.poses, options.selection);
            result.poses =
                refine_poses(prepared.record, result.poses, options.refine, &result.refine);
            result.after_refine = score_assembly(prepared, result.poses, options.selection);
        });
    }

    timed("compose", result.timings_ms, [&] {
        result.assembled =
            compose(kit, prepared, result.poses, fixed, options.placement, result.kit_to_assembled);
        if (options.keep_candidates) {
            std::vector<Eigen::Matrix4d> unused;
            for (const io::PoseMatrix& c : candidates)
                result.candidates.push_back(
                    compose(kit, prepared, c, fixed, options.placement, unused));
        }
    });
    return result;
}

io::AssemblyReport make_assembly_report(const AssemblyResult& result) {
    io::AssemblyReport r;
    r.model = result.model;
    if (const io::TemplateSource* s = result.source()) r.source = *s;
    for (std::size_t i = 0; i < result.assembled.parts.size(); ++i)
        r.parts.push_back({result.assembled.parts[i].name, result.kit_to_assembled[i],
                           i < result.classes.size() ? result.classes[i] : 0});
    r.timings_ms = result.timings_ms;
    if (!result.refine_steps.empty()) {
        const auto score = [](const AssemblyScore& s) {
            return io::AssemblyReport::Candidate{
                s.penetrating_pairs, s.contact_pairs, s.components,      s.asymmetry, 0.0,
                s.mean_gap,          s.max_gap,       s.max_penetration, std::nullopt};
        };
        r.refine = {result.refine_steps,           result.refine.snapped,
                    result.refine.contacts_closed, result.refine.symmetrized,
                    result.refine.aligned,         result.refine.floored,
                    score(result.before_refine),   score(result.after_refine)};
    }
    if (!result.scores.empty()) {
        r.selection.rule = to_string(result.selection_rule);
        r.selection.chosen = result.selected;
        const bool sourced = result.sources.size() == result.scores.size();
        for (std::size_t k = 0; k < result.scores.size(); ++k) {
            const AssemblyScore& s = result.scores[k];
            r.selection.candidates.push_back(
                {s.penetrating_pairs, s.contact_pairs, s.components, s.asymmetry, s.agreement,
                 s.mean_gap, s.max_gap, s.max_penetration,
                 sourced ? std::optional<io::TemplateSource>(result.sources[k]) : std::nullopt});
        }
    }
    return r;
}

AssemblyResult run_assembly(const AssembleJob& job, PoseProvider& provider) {
    StageTimings timings;
    in_stage("export", [&] { io::export_format_for(job.output); });
    if (!job.thumbnail.empty()) RenderThread::instance().warm_up(job.egl, job.thumbnail_options);
    const io::Scene kit =
        timed("import", timings, [&] { return io::import_scene(job.kit, job.import); });
    AssembleOptions options = job.options;
    options.keep_candidates = options.keep_candidates || !job.candidates_dir.empty();
    AssemblyResult result = assemble_kit(kit, provider, options);
    timings.insert(timings.end(), result.timings_ms.begin(), result.timings_ms.end());
    io::Image thumbnail;
    if (!job.thumbnail.empty())
        thumbnail = timed("thumbnail", timings, [&] {
            return RenderThread::instance().render(result.assembled, job.thumbnail_options,
                                                   job.egl);
        });
    timed("export", timings, [&] {
        io::export_scene(result.assembled, job.output);
        if (!job.thumbnail.empty()) io::write_png(thumbnail, job.thumbnail);
        if (!job.candidates_dir.empty()) {
            std::error_code ec;
            std::filesystem::create_directories(job.candidates_dir, ec);
            if (ec)
                throw Error(ErrorKind::output,
                            job.candidates_dir + ": cannot create the folder: " + ec.message());
            const std::string ext = std::filesystem::path(job.output).extension().string();
            const int digits =
                int(std::to_string(std::max<std::size_t>(1, result.candidates.size()) - 1).size());
            for (std::size_t k = 0; k < result.candidates.size(); ++k)
                io::export_scene(result.candidates[k],
                                 (std::filesystem::path(job.candidates_dir) /
                                  fmt::format("candidate-{:0{}}{}", k, digits, ext))
                                     .string());
        }
    });
    result.timings_ms = timings;
    if (!job.report.empty())
        in_stage("report",
                 [&] { io::write_assembly_report(make_assembly_report(result), job.report); });
    return result;
}

}  // namespace partasm::pipeline

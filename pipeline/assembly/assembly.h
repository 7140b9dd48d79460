// Kit -> assembled model: `partasm assemble` (docs/assembly.md).
//
// import -> prepare_kit (canonical frames, sampling, equivalence) -> PoseProvider (candidate
// poses) -> selection among candidates (pipeline/assembly/score.h) -> refinement
// (pipeline/assembly/refine.h) -> each part's pose composed
// with its canonical transform -> the ORIGINAL meshes with their materials, one node per part
// with the kit's names, file units, +Y up -> thumbnail, report (io/assembly_report.h).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "io/assembly_report.h"
#include "io/import.h"
#include "io/scene.h"
#include "pipeline/assembly/kit.h"
#include "pipeline/assembly/score.h"
#include "pipeline/assembly/pose_provider.h"
#include "pipeline/assembly/refine.h"
#include "pipeline/render/renderer.h"

namespace partasm::pipeline {

/// Where the assembled model is put in its frame (without fixed parts).
enum class Placement {
    /// Standing on the floor: the bottom centre of its bounding box (centre in x and z,
    /// minimum y) at the origin. The default.
    floor,
    /// The predicted normalized origin at the origin (x = scale * x_norm).
    centre,
};
/// "floor" / "centre"; throws Error(usage) otherwise.
Placement parse_placement(const std::string& text);
const char* to_string(Placement placement);

struct AssembleOptions {
    /// Kit preparation; kit.points is replaced by provider.points() when that is non-zero.
    KitOptions kit;
    /// Candidate assemblies asked from the provider (>= 1); with more than one the best by
    /// select_assembly is kept.
    int samples = 1;
    /// Seed of the provider's noise (the sampling seed is kit.seed).
    std::uint64_t seed = 0;
    /// Names of parts that stay where they are in the kit; the others are placed around them by
    /// the provider's in-process decoder. The result is then in the kit's frame (no placement).
    std::vector<std::string> fixed;
    /// What the kit is ("chair", ...; `assemble --out-dir --by-category` sets each kit's own). A
    /// template library then lets only its templates of that category compete, where it holds
    /// the category, and every template otherwise (the kit record's category, which
    /// model::PredictorPoseProvider passes on as PredictOptions::own_category). Empty: every
    /// template.
    std::string category;
    Placement placement = Placement::floor;
    SelectionOptions selection;
    /// Refinement of the chosen candidate (not with fixed parts, whose poses live in the kit's
    /// space). Default: every step off; `partasm assemble` sets its own default (--refine).
    RefineOptions refine = with_refine_steps("none");
    /// Also compose every candidate (AssemblyResult::candidates), placed as the result is but
    /// not refined. Default off.
    bool keep_candidates = false;
};

struct AssemblyResult {
    /// The kit's parts with their original meshes and materials, transforms replaced by the
    /// assembled ones (node -> assembled frame), up axis +Y (the kit's with fixed parts).
    io::Scene assembled;
    /// Per part, kit scene frame -> assembled frame (the report's "matrix").
    std::vector<Eigen::Matrix4d> kit_to_assembled;
    std::vector<int> classes;  ///< equivalence class per part
    io::PoseMatrix poses;  ///< the chosen candidate's poses (normalized, canonical -> assembled)
    std::string model;     ///< provider name
    /// Per candidate, the template it copied (a template library); empty for other providers
    /// (and whenever a provider's list does not match its candidates).
    std::vector<io::TemplateSource> sources;
    int selected = 0;      ///< index of the chosen candidate
    std::vector<AssemblyScore> scores;  ///< one per candidate when samples > 1, else empty
    SelectionRule selection_rule = SelectionRule::symmetry;  ///< the rule that chose `selected`
    /// The refinement: steps that ran ("" when none), what changed, the scores before and after.
    std::string refine_steps;
    RefineSummary refine;
    AssemblyScore before_refine, after_refine;
    StageTimings
        timings_ms;  ///< frames, sampling, equivalence, inference, selection, refine, compose
    /// With AssembleOptions::keep_candidates: every candidate composed and placed like
    /// `assembled` (before refinement), in candidate order (k as the report's
    /// selection.candidates); empty otherwise.
    std::vector<io::Scene> candidates;

    /// The template the kept candidate copied, or nullptr (not a template library).
    const io::TemplateSource* source() const {
        return std::size_t(selected) < sources.size() ? &sources[std::size_t(selected)] : nullptr;
    }
};

/// Assembles a kit in memory. Throws Error(input) for a kit with more parts than
/// provider.max_parts() or an unknown --fixed name, Error(usage) for --fixed with a provider that
/// cannot keep parts, and the Errors of the stages (pipeline/batch/batch_driver.h StageError names
/// the stage: "parts", "prepare", "inference", "selection", "compose").
AssemblyResult assemble_kit(const io::Scene& kit, PoseProvider& provider,
                            const AssembleOptions& options);

/// The report of a result (timings as given).
io::AssemblyReport make_assembly_report(const AssemblyResult& result);

/// One `partasm assemble` run over files.
struct AssembleJob {
    std::string kit;  ///< model file or folder of part files
    io::ImportOptions import;
    std::string output;     ///< .glb, .gltf or .obj
    std::string thumbnail;  ///< PNG path, or empty
    std::string report;     ///< JSON path, or empty
    /// Folder for every candidate as candidate-<k>.<the output's extension> (k zero-padded to
    /// the digits of samples - 1, so that names sort), or empty. Sets options.keep_candidates;
    /// written after the output, each file atomically; the folder is created.
    std::string candidates_dir;
    AssembleOptions options;
    /// Thumbnail camera and colours (default: 512 x 512 iso view, colours by part).
    RenderOptions thumbnail_options;
    EglOptions egl;
};

/// import -> assemble_kit -> thumbnail (rendered before anything is written) -> export ->
/// thumbnail file -> candidates (AssembleJob::candidates_dir) -> report. The report's timings are
/// import, the assemble_kit stages, thumbnail and export. Every file is written atomically, and a
/// failure before the export writes nothing.
/// Errors are StageErrors naming the stage ("import", ..., "thumbnail", "export", "report").
/// Thread-safe; thumbnails of concurrent calls are rendered one at a time on one render thread
/// (EGL contexts on many threads corrupt Mesa's state).
AssemblyResult run_assembly(const AssembleJob& job, PoseProvider& provider);

}  // namespace partasm::pipeline

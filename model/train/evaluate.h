// `partasm eval`: a trained model on a preprocessed dataset split, with the reference's metrics
// (REFERENCE.md "Metrics", docs/evaluation.md): corrected and DGL-compatible SCD, PA pooled and
// per shape, CA; Min-of-N over K noise samples (best per metric, as the reference, and one sample
// per shape by SCD, as the paper's matching distance) and the zero-noise single sample; in-process
// metrics (paper Eq. 12) for models with a decoder; per-category rows; an ablation table over a
// folder of runs; JSON + Markdown + HTML with truth-beside-prediction thumbnails.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/shape_record.h"
#include "model/train/metrics.h"
#include "pipeline/assembly/refine.h"
#include "pipeline/batch/progress.h"
#include "pipeline/report/eval_report.h"

namespace partasm::model {

struct EvalOptions {
    std::string model;           ///< run folder or model.json; with `ablation` a folder of runs
    std::string data;            ///< dataset folder (manifest.json)
    std::string split = "test";  ///< "train", "val", "test", or "all" (every shape of the dataset)
    int samples = 10;            ///< K noise samples per shape (sample 0 has zero noise)
    std::uint64_t seed = 0;      ///< noise seed
    std::string report_dir;      ///< report.json/.md/.html + thumbs/; empty: no files
    /// JSONL file with one line per shape: every sample's metrics against the truth beside the
    /// scores that choose a sample without it (pipeline/assembly/score.h), for studying
    /// selection rules. Empty: not written.
    std::string candidates_file;
    /// >= 0: every shape's parts are put in a random order first (seeded by this and the shape
    /// id), as a kit's file order is arbitrary; -1: the dataset's order.
    std::int64_t shuffle_parts = -1;
    /// Evaluate every run folder (with a model.json) inside `model` and tabulate them.
    bool ablation = false;
    /// In-process metrics (paper Eq. 12) when the model has a decoder.
    bool inprocess = true;
    int gallery = 4;             ///< best and worst shapes with thumbnails (0: none)
    std::size_t max_shapes = 0;  ///< evaluate at most this many shapes of the split; 0 = all
    std::string device = "auto";
    int batch_size = 16;
    /// Progress on stderr (shapes done, rate, ETA) of the pass over the split and of the
    /// in-process pass: a bar on a terminal, lines every 10 s otherwise (automatic).
    pipeline::ProgressMode progress = pipeline::ProgressMode::automatic;
    MetricOptions metrics;
    /// Refinement of every sample's final poses before they are scored
    /// (pipeline/assembly/refine.h); all steps off (the default): the network's poses as they are.
    pipeline::RefineOptions refine = pipeline::with_refine_steps("none");
    /// A template library matches each shape only against the templates of its own category,
    /// where it holds that category (PredictOptions::own_category; the paper's per-category
    /// protocol). A network ignores it.
    bool by_category = false;
    /// A template library evaluated on shapes it was made of: each shape's own template (same
    /// shape id, from this data set: TemplateLibrary::template_of) does not compete, so the shape
    /// is assembled like the nearest *other* design (PredictOptions::leave_out_dataset). Throws
    /// Error(usage) for a network, with `ablation`, or when the library holds no shape of `data`.
    bool leave_one_out = false;
};

/// The reference's SCD (DGL-Net's shape_chamfer_dist): the Chamfer between the assembled shapes
/// averaged over max_parts slots of n points (evaluate passes 20, the reference's padding) instead
/// of the real parts' points, the padded slots being points at the origin on both sides.
/// pred/truth: the shapes' posed points (P*n x 3 each, normalized units). This is what the
/// published tables report (REFERENCE.md "Known reference bug").
double dgl_shape_chamfer(const io::PointMatrix& pred, const io::PointMatrix& truth, int max_parts,
                         int n);

/// A record's points posed by `poses` (P x 7), P*n x 3.
io::PointMatrix posed_points(const io::ShapeRecord& record, const io::PoseMatrix& poses,
                             int points = 0);

/// Runs the evaluation; writes the report when report_dir is set. Throws Error(input/format) for
/// the dataset, Error(input/format) for the model file, Error(usage) for an empty split.
pipeline::EvalReport evaluate(const EvalOptions& options);

}  // namespace partasm::model

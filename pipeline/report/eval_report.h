// The report of `partasm eval` (docs/evaluation.md): report.json, report.md and report.html in one
// folder, with thumbnails (truth beside prediction) of the best and worst shapes.
// Model-independent: the evaluation in model/ fills the tables, this writes them.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "io/assembly_report.h"
#include "io/image.h"
#include "io/shape_record.h"
#include "pipeline/render/renderer.h"

namespace partasm::pipeline {

/// One row of a metric table (a category, "all", or an ablation variant).
struct MetricRow {
    std::string name;
    std::size_t shapes = 0;
    long long parts = 0;     ///< real parts over the shapes
    long long contacts = 0;  ///< ordered contact pairs over the shapes
    double scd = 0.0;  ///< shape Chamfer, averaged over the real parts' points, mean over shapes
    double scd_dgl =
        0.0;          ///< the reference's SCD (20 padded slots; REFERENCE.md "Known reference bug")
    double pa = 0.0;  ///< part accuracy pooled over all parts (reference), 0..1
    double pa_per_shape = 0.0;  ///< part accuracy averaged per shape, 0..1
    double ca = 0.0;            ///< connectivity accuracy over ordered contact pairs, 0..1
    double ca_sym = 0.0;        ///< the same modulo each part's symmetries, 0..1
};

struct MetricTable {
    std::string title;  ///< "Min-of-10, best per metric", "Zero noise", "In-process", "Ablation"
    std::string note;   ///< one line: how the numbers were made
    std::vector<MetricRow> rows;
};

/// One shape in a gallery: its scores and its image (a path relative to the report folder).
struct GalleryShape {
    std::string shape_id;
    std::string category;
    double scd = 0.0, pa = 0.0, ca = 0.0;
    std::string image;  ///< "thumbs/<id>.png": truth (left) beside prediction (right)
};

struct GallerySection {
    std::string title;  ///< "Best", "Worst"
    std::vector<GalleryShape> shapes;
};

/// One evaluated shape: the Min-of-N sample chosen by SCD (all metrics of that sample).
struct ShapeRow {
    std::string shape_id;
    std::string category;
    int parts = 0;
    int sample = 0;  ///< the chosen noise sample (0: zero noise)
    double scd = 0.0, pa = 0.0, ca = 0.0;
    int contacts = 0;  ///< true contact pairs (ordered); ca is 0 when there are none
    /// Per part, in the data set's part order: the Chamfer of the PA test (correct below 0.01).
    std::vector<double> part_cd;
    /// The same for the zero-noise sample with each part's true translation and its own rotation
    /// ("rotations"), and with its true rotation and its own translation ("translations"), the
    /// two swap tables' per part: which half of a wrong part's pose is wrong. Empty: not
    /// measured (no key).
    std::vector<double> part_cd_rotations, part_cd_translations;
    /// The template the sample copied and its match cost (a template library); none for a
    /// network (no key).
    std::optional<io::TemplateSource> source;
};

struct EvalReport {
    std::string model;
    std::string data;
    std::string split;
    int samples = 0;
    /// `eval --by-category`: each shape matched only against templates of its own category.
    bool by_category = false;
    /// `eval --leave-one-out`: each shape's own template left out of the library's matching.
    bool leave_one_out = false;
    std::vector<MetricTable> tables;
    std::vector<GallerySection> galleries;
    /// Every evaluated shape of a single model, in dataset order (empty for --ablation).
    std::vector<ShapeRow> shapes;
};

/// {"schema": "partasm.eval/1", "model", "data", "split", "samples", "by_category" and
/// "leave_one_out" (each only when true), "tables": [{"title", "note",
/// "rows": [{"name", "shapes", "parts", "contacts", "scd", "scd_dgl", "pa", "pa_per_shape",
/// "ca"}]}], "galleries": [{"title", "shapes": [{"shape_id", "category", "scd", "pa", "ca",
/// "image"}]}], "shapes": [{"shape_id", "category", "parts", "sample", "scd", "pa", "ca",
/// "contacts", "part_cd": [per part], "part_cd_rotations" and "part_cd_translations" (per part,
/// ShapeRow), "template" (a template library: {"id", "category", "cost", "unlike"} of the
/// template copied, as in an assembly report)}]}
std::string eval_report_json(const EvalReport& report);
/// GitHub-flavoured Markdown: one table per MetricTable (SCD x 1e3, PA and CA in %).
std::string eval_report_markdown(const EvalReport& report);
/// A self-contained HTML page (inline CSS; images by relative path). A small script marks
/// <body> with data-images-loaded / data-images-total / data-tables-rendered once loaded (the
/// headless-browser test reads them).
std::string eval_report_html(const EvalReport& report);

/// Writes report.json, report.md and report.html into `dir` (created), atomically each.
/// Throws Error(output).
void write_eval_report(const EvalReport& report, const std::string& dir);

/// A scene of a shape's point clouds posed by `poses` (P x 7, canonical -> normalized), each
/// point a small octahedron of radius `point_radius` (normalized units), one part per record
/// part, shifted by `offset`. For thumbnails of dataset shapes, which have no meshes.
io::Scene posed_cloud_scene(const io::ShapeRecord& record, const io::PoseMatrix& poses,
                            double point_radius,
                            const Eigen::Vector3d& offset = Eigen::Vector3d::Zero());

/// Truth (left, record.poses) beside prediction (right) in one image, parts coloured alike on
/// both sides, +Y up. Uses `renderer`; options.color is forced to class colours by part index.
io::Image render_truth_beside_prediction(Renderer& renderer, const io::ShapeRecord& record,
                                         const io::PoseMatrix& predicted,
                                         RenderOptions options = {});

}  // namespace partasm::pipeline

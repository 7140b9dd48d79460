// What inference takes and gives, shared by the libtorch model (model/train/assembly_model.h) and
// the torch-free engine (model/engine/engine.h). No torch types.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/assembly_report.h"
#include "io/shape_record.h"

namespace partasm::model {

struct PredictOptions {
    int samples = 1;         ///< noise samples per shape (the reference evaluates 10)
    std::uint64_t seed = 0;  ///< noise seed; sample s of the shape at position i in the call
                             ///< gets the same noise whatever batch_size is
    int batch_size = 16;     ///< shapes per forward pass (memory vs speed only)
    /// Sample 0 gets zero noise: the deterministic single-sample prediction (paper Fig. 8 "zero
    /// noise"); samples 1.. keep their noise.
    bool zero_noise_first = false;
    std::string device =
        "auto";  ///< "cpu", "cuda" or "auto" (libtorch: CUDA when present; the engine: CPU)
    /// Template libraries only (a network ignores both): draw only templates of this category
    /// (`assemble --category`); a category the library does not hold is Error(usage). Empty:
    /// every template.
    std::string category;
    /// Template libraries only: each shape draws only templates of its own category
    /// (ShapeRecord::category, `eval --by-category`), where the library holds that category;
    /// otherwise every template. `category` wins when it is set.
    bool own_category = false;
    /// Template libraries only: the manifest_sha256 of the data set the shapes come from. Each
    /// shape's own template (TemplateLibrary::template_of: its shape id, from that data set) does
    /// not compete, so that a library can be evaluated on the shapes it was made of
    /// (leave-one-out, `eval --leave-one-out`). Empty: every template competes.
    std::string leave_out_dataset;
    /// Template libraries only: metres per unit of the shapes' `scale` (ShapeRecord::scale), so
    /// that a kit's real size can be compared with the templates' (RetrievalOptions::
    /// scale_weight). 1 for data sets (partasm makes them in metres) and for a kit whose file does
    /// not say its units; `assemble` passes the kit file's (io::Scene::unit_scale: 0.01 for a
    /// centimetre FBX). 0 or less: sizes unknown, not compared.
    double metres_per_unit = 1.0;
};

/// The network's poses for one shape: poses[sample][layer] is P x 7 ([tx, ty, tz, qw, qx, qy,
/// qz], part canonical frame -> normalized object space), rows in the record's part order. The
/// last layer is the final prediction (REFERENCE.md: only it is evaluated).
struct ShapePrediction {
    std::vector<std::vector<io::PoseMatrix>> poses;
    /// Per sample, the template it copied (a template library, model/engine/retrieval.h); empty
    /// for a network.
    std::vector<io::TemplateSource> sources;
    const io::PoseMatrix& final_poses(std::size_t sample) const { return poses.at(sample).back(); }
};

/// The Min-of-N noise of the shape at position `index` of a predict call: samples x max_parts x
/// noise_dim floats, row-major, standard normal from partasm's own seeded stream
/// (pipeline/random.h), so that the libtorch model and the engine draw the same noise for a seed
/// and a shape's noise does not depend on the batch it is grouped with. With zero_first, sample 0
/// is all zeros.
std::vector<float> shape_noise(std::uint64_t seed, std::size_t index, int samples, int max_parts,
                               int noise_dim, bool zero_first);

/// The placed-masks of an in-process call: one per shape, one entry per part, and at least one
/// placed part (with none the decoder would attend to an empty memory). Throws Error(usage)
/// naming the shape.
void check_placed_masks(const std::vector<const io::ShapeRecord*>& shapes,
                        const std::vector<std::vector<bool>>& placed);

}  // namespace partasm::model

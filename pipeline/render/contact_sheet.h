// Contact sheets: grids of rendered views with captions, for evaluation galleries and
// dataset previews.
#pragma once

#include <string>
#include <vector>

#include "io/error.h"
#include "io/image.h"
#include "io/import.h"
#include "io/scene.h"
#include "pipeline/render/renderer.h"

namespace partasm::pipeline {

struct ContactSheetOptions {
    /// Cells per row; 0 (default): ceil(sqrt(cell count)), or the number of views for a sheet
    /// of several models with several views (one row per model).
    int columns = 0;
    /// Pixels between cells and around the grid.
    int padding = 8;
    /// A caption line under each cell (file stem and/or view name).
    bool captions = true;
    /// Integer scale of the caption font (pipeline/render/image_text.h); 0 (default): cell width /
    /// 256, at least 1.
    int caption_scale = 0;
    /// Sheet background (white, or transparent between the cells).
    Background background = Background::white;
    /// render_model_sheet with several files: a file that cannot be imported or rendered
    /// becomes a grey cell captioned "<stem> (failed)" and a SheetFailure, and the sheet goes
    /// on (default). false: the first failure throws.
    bool keep_going = true;
};

/// A model that render_model_sheet could not draw.
struct SheetFailure {
    std::string path;
    ErrorKind kind = ErrorKind::input;
    std::string message;  ///< the error, with the path in front
};

/// One cell: an image and its caption (ASCII; longer captions are shortened with "...").
struct SheetCell {
    io::Image image;
    std::string caption;
};

/// Lays cells out row by row, left to right. Every cell slot is as large as the largest cell
/// image; smaller images sit in its top-left corner. Throws Error(usage) for no cells.
io::Image compose_contact_sheet(const std::vector<SheetCell>& cells,
                                const ContactSheetOptions& options = {});

/// A grid of views of one scene, captioned with the view names. `options.view` is ignored.
io::Image render_view_sheet(Renderer& renderer, const io::Scene& scene,
                            const std::vector<View>& views, const RenderOptions& options,
                            const ContactSheetOptions& sheet = {});

/// A grid of many model files, each imported (io::import_scene) and rendered in every view,
/// one at a time so that only one scene is held in memory; captions are the file names
/// without folder and extension (plus the view with several views). Class ids cannot be
/// given for several models (Error(usage)); errors from a file carry its path. Failing files
/// follow sheet.keep_going and are appended to `failures` when given; when every file fails,
/// the first failure is thrown.
io::Image render_model_sheet(Renderer& renderer, const std::vector<std::string>& paths,
                             const io::ImportOptions& import, const std::vector<View>& views,
                             const RenderOptions& options, const ContactSheetOptions& sheet = {},
                             std::vector<SheetFailure>* failures = nullptr);

}  // namespace partasm::pipeline

// Contact sheets: many renders tiled in a grid with captions.
#include "pipeline/render/contact_sheet.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "io/error.h"
#include "pipeline/render/image_text.h"

namespace partasm::pipeline {

io::Image compose_contact_sheet(const std::vector<SheetCell>& cells,
                                const ContactSheetOptions& options) {
    if (cells.empty()) throw Error(ErrorKind::usage, "contact sheet: no cells");
    if (options.padding < 0) throw Error(ErrorKind::usage, "contact sheet: negative padding");
    int cell_w = 0, cell_h = 0;
    for (const SheetCell& c : cells) {
        cell_w = std::max(cell_w, c.image.width);
        cell_h = std::max(cell_h, c.image.height);
    }
    const int n = static_cast<int>(cells.size());
    const int columns = options.columns > 0
                            ? std::min(options.columns, n)
                            : static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
    const int rows = (n + columns - 1) / columns;
    const int scale = options.caption_scale > 0 ? options.caption_scale : std::max(1, cell_w / 256);
    const int caption_h = options.captions ? text_line_height(scale) + 2 * scale : 0;
    const int pad = options.padding;
    const long long width = static_cast<long long>(columns) * (cell_w + pad) + pad;
    const long long height = static_cast<long long>(rows) * (cell_h + caption_h + pad) + pad;
    if (width > 32768 || height > 32768)
        throw Error(
            ErrorKind::usage,
            fmt::format("contact sheet: {} x {} pixels is too large (at most 32768 a side); "
                        "use a smaller size or more columns",
                        width, height));
    const bool white = options.background == Background::white;
    io::Image sheet(static_cast<int>(width), static_cast<int>(height),
                    white ? std::array<std::uint8_t, 4>{255, 255, 255, 255}
                          : std::array<std::uint8_t, 4>{0, 0, 0, 0});
    const TextStyle style{scale, {40, 40, 40, 255}};
    for (int i = 0; i < n; ++i) {
        const int x = pad + (i % columns) * (cell_w + pad);
        const int y = pad + (i / columns) * (cell_h + caption_h + pad);
        io::blit(sheet, cells[i].image, x, y);
        if (!options.captions || cells[i].caption.empty()) continue;
        const std::string text = fit_text(cells[i].caption, cell_w, scale);
        const int tx = x + (cell_w - text_width(text, scale)) / 2;
        draw_text(sheet, tx, y + cell_h + scale, text, style);
    }
    return sheet;
}

io::Image render_view_sheet(Renderer& renderer, const io::Scene& scene,
                            const std::vector<View>& views, const RenderOptions& options,
                            const ContactSheetOptions& sheet) {
    std::vector<io::Image> images = renderer.render_views(scene, views, options);
    std::vector<SheetCell> cells;
    for (std::size_t i = 0; i < views.size(); ++i)
        cells.push_back({std::move(images[i]), to_string(views[i])});
    return compose_contact_sheet(cells, sheet);
}

io::Image render_model_sheet(Renderer& renderer, const std::vector<std::string>& paths,
                             const io::ImportOptions& import, const std::vector<View>& views,
                             const RenderOptions& options, const ContactSheetOptions& sheet,
                             std::vector<SheetFailure>* failures) {
    if (paths.empty()) throw Error(ErrorKind::usage, "contact sheet: no model files");
    if (views.empty()) throw Error(ErrorKind::usage, "contact sheet: no views");
    if (!options.class_ids.empty() && paths.size() > 1)
        throw Error(ErrorKind::usage, "class ids can only be given for a single model");
    std::vector<SheetCell> cells;
    cells.reserve(paths.size() * views.size());
    std::vector<SheetFailure> failed;
    for (std::size_t m = 0; m < paths.size(); ++m) {
        const std::string& path = paths[m];
        spdlog::debug("contact sheet: {} ({}/{})", path, m + 1, paths.size());
        const std::string stem = std::filesystem::path(path).stem().string();
        std::vector<io::Image> images;
        try {
            images = with_context(path, [&] {
                const io::Scene scene = io::import_scene(path, import);
                return renderer.render_views(scene, views, options);
            });
        } catch (const Error& e) {
            if (!sheet.keep_going || paths.size() == 1) throw;
            spdlog::warn("contact sheet: {}", e.what());
            failed.push_back({path, e.kind(), e.what()});
            // A grey cell in place of the views, so that the grid keeps its layout.
            images.assign(views.size(),
                          io::Image(options.width, options.height, {200, 200, 200, 255}));
            for (std::size_t v = 0; v < views.size(); ++v)
                cells.push_back({std::move(images[v]),
                                 views.size() > 1 ? stem + " (" + to_string(views[v]) + ", failed)"
                                                  : stem + " (failed)"});
            continue;
        }
        for (std::size_t v = 0; v < views.size(); ++v)
            cells.push_back({std::move(images[v]),
                             views.size() > 1 ? stem + " (" + to_string(views[v]) + ")" : stem});
    }
    if (failed.size() == paths.size()) throw Error(failed.front().kind, failed.front().message);
    if (failures) failures->insert(failures->end(), failed.begin(), failed.end());
    ContactSheetOptions layout = sheet;
    if (layout.columns <= 0 && views.size() > 1 && paths.size() > 1)
        layout.columns = static_cast<int>(views.size());
    return compose_contact_sheet(cells, layout);
}

}  // namespace partasm::pipeline

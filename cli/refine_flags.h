// Command-line options of the pose refinement (pipeline/assembly/refine.h), shared by `assemble`
// and `eval`: --refine / --no-refine, --refine-steps LIST, --snap-degrees D.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "pipeline/assembly/refine.h"

namespace partasm::cli {

struct RefineFlags {
    bool on = false, off = false;
    std::string steps;  ///< empty: not given
    double snap_degrees = pipeline::RefineOptions{}.snap_degrees;

    /// The refinement asked for; `default_steps` when neither --refine, --no-refine nor
    /// --refine-steps is given (--refine alone: every step).
    pipeline::RefineOptions options(const std::string& default_steps) const {
        pipeline::RefineOptions base;
        base.snap_degrees = snap_degrees;
        if (off) return pipeline::with_refine_steps("none", base);
        if (!steps.empty()) return pipeline::with_refine_steps(steps, base);
        if (on) return pipeline::with_refine_steps("snap,contact,symmetry,floor", base);
        return pipeline::with_refine_steps(default_steps, base);
    }
};

/// Declares the flags; `default_steps` is what the command does without them (for the help).
inline void add_refine_flags(CLI::App& app, RefineFlags& f, const std::string& default_steps) {
    auto* on = app.add_flag("--refine", f.on,
                            "Refine the poses with every step (snap, contact, symmetry, floor)");
    auto* off = app.add_flag("--no-refine", f.off, "The network's poses as they are");
    on->excludes(off);
    app.add_option(
           "--refine-steps", f.steps,
           "Refinement steps, comma-separated: snap, contact, symmetry, floor, or none (default: " +
               default_steps + ")")
        ->excludes(off);
    app.add_option("--snap-degrees", f.snap_degrees,
                   "Largest angle to an axis-aligned rotation that snaps")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 45.0));
}

}  // namespace partasm::cli

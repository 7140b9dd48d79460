// Command-line options of the pose refinement (pipeline/assembly/refine.h), shared by `assemble`
// and `eval`: --refine / --no-refine, --refine-steps LIST, and each step's distance:
// --snap-degrees, --contact-gap, --symmetry-tolerance, --align-tolerance, --floor-gap.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "pipeline/assembly/refine.h"

namespace partasm::cli {

struct RefineFlags {
    bool on = false, off = false;
    std::string steps;  ///< empty: not given
    double snap_degrees = pipeline::RefineOptions{}.snap_degrees;
    double contact_gap = pipeline::RefineOptions{}.contact_gap;
    double symmetry_tolerance = pipeline::RefineOptions{}.symmetry_tolerance;
    double floor_gap = pipeline::RefineOptions{}.floor_gap;
    double align_tolerance = pipeline::RefineOptions{}.align_tolerance;

    /// The refinement asked for; `default_steps` when neither --refine, --no-refine nor
    /// --refine-steps is given (--refine alone: every step).
    pipeline::RefineOptions options(const std::string& default_steps) const {
        pipeline::RefineOptions base;
        base.snap_degrees = snap_degrees;
        base.contact_gap = contact_gap;
        base.symmetry_tolerance = symmetry_tolerance;
        base.floor_gap = floor_gap;
        base.align_tolerance = align_tolerance;
        if (off) return pipeline::with_refine_steps("none", base);
        if (!steps.empty()) return pipeline::with_refine_steps(steps, base);
        if (on) return pipeline::with_refine_steps("snap,contact,symmetry,align,floor", base);
        return pipeline::with_refine_steps(default_steps, base);
    }
};

/// Declares the flags; `default_steps` is what the command does without them (for the help).
inline void add_refine_flags(CLI::App& app, RefineFlags& f, const std::string& default_steps) {
    auto* on =
        app.add_flag("--refine", f.on,
                     "Refine the poses with every step (snap, contact, symmetry, align, floor)");
    auto* off = app.add_flag("--no-refine", f.off, "The network's poses as they are");
    on->excludes(off);
    app.add_option(
           "--refine-steps", f.steps,
           "Refinement steps, comma-separated: snap, contact, symmetry, align, floor, or none "
           "(default: " +
               default_steps + ")")
        ->excludes(off);
    // Each step's distance: a number in [0, max], its default shown in --help.
    const auto distance = [&app](const char* name, double& value, const std::string& help,
                                 double max) {
        app.add_option(name, value, help)->capture_default_str()->check(CLI::Range(0.0, max));
    };
    distance("--snap-degrees", f.snap_degrees,
             "Largest angle to an axis-aligned rotation that snaps", 45.0);
    distance("--contact-gap", f.contact_gap,
             "contact: parts nearer than this (normalized units) but not touching are moved to "
             "touch",
             1.0);
    distance("--symmetry-tolerance", f.symmetry_tolerance,
             "symmetry: how far from mirror-wise (normalized units) a pair of one class may be to "
             "be made exactly mirror-wise",
             1.0);
    distance("--align-tolerance", f.align_tolerance,
             "align: class mates whose centres are nearer than this along an axis (normalized "
             "units) share that coordinate",
             1.0);
    distance("--floor-gap", f.floor_gap,
             "floor: parts whose bottom is within this of the lowest part's are put on the floor",
             1.0);
}

}  // namespace partasm::cli

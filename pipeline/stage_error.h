// Errors that know which stage of an item's processing raised them (import, sampling, ...):
// the batch driver records the stage in its failure records, the assembly driver in its timings.
#pragma once

#include <string>
#include <utility>

#include "io/error.h"

namespace partasm::pipeline {

/// An Error raised inside a named stage of an item's processing; the driver records the stage.
class StageError : public Error {
public:
    StageError(std::string stage, const Error& error) : Error(error), stage_(std::move(stage)) {}
    const std::string& stage() const { return stage_; }

private:
    std::string stage_;
};

/// Runs f(); an Error escaping it (not already a StageError) becomes a StageError of `stage`.
template <class F>
decltype(auto) in_stage(const char* stage, F&& f) {
    try {
        return f();
    } catch (const StageError&) {
        throw;
    } catch (const Error& e) {
        throw StageError(stage, e);
    }
}

}  // namespace partasm::pipeline

// Private to eval: the run-file naming shared by the Monte-Carlo runner (montecarlo.cc) and the
// batch bookkeeping (batch.cc), so both name run files the same way.
#pragma once

#include <string>

namespace shapetrack::eval::internal {

/// File name of run `run` inside a batch's runs/ folder: "run-%06d.json".
std::string RunFileName(int run);

}  // namespace shapetrack::eval::internal

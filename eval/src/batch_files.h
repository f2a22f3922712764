// Private to eval: file helpers shared by the Monte-Carlo runner (montecarlo.cc) and the batch
// bookkeeping (batch.cc), so both read and name run files the same way.
#pragma once

#include <string>

namespace shapetrack::eval::internal {

/// The whole file as bytes; throws tracker::InputError(path, 0, "cannot read file").
std::string ReadFile(const std::string& path);

/// File name of run `run` inside a batch's runs/ folder: "run-%06d.json".
std::string RunFileName(int run);

}  // namespace shapetrack::eval::internal

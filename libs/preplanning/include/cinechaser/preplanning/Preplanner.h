#pragma once
// Preplanner (paper §IV): viewpoint sequence sigma and chasing corridor by an exact search
// of the time-layered graph of eq. (5).
#include <cinechaser/preplanning/PreplanInput.h>
#include <cinechaser/preplanning/PreplanOptions.h>
#include <cinechaser/preplanning/PreplanResult.h>

#include <ostream>

namespace cinechaser {

/// Computes sigma = argmin of eq. (5) over the layered graph and its corridor boxes.
/// Never throws: bad input or invalid options give PreplanStatus::kInvalidInput.
PreplanResult preplan(const PreplanInput& input, const PreplanOptions& options);

/// Graphviz export of result.graph (needs keep_graph): nodes named by layer, optimal path bold.
void writeGraphviz(const PreplanResult& result, std::ostream& out);

}  // namespace cinechaser

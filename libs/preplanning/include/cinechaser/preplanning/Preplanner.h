#pragma once
// Preplanner (paper §IV): viewpoint sequence sigma and chasing corridor by an exact search
// of the time-layered graph of eq. (5).
#include <cinechaser/preplanning/PreplanInput.h>
#include <cinechaser/preplanning/PreplanOptions.h>
#include <cinechaser/preplanning/PreplanResult.h>

#include <ostream>
#include <vector>

namespace cinechaser {

/// Computes sigma = argmin of eq. (5) over the layered graph and its corridor boxes.
/// Bad data (no target point, NaN, a chaser outside the map) gives PreplanStatus::kInvalidInput.
/// Throws ConfigError (from options.validate("preplanner")) when the options break a rule,
/// and std::invalid_argument when input.collision is null or empty or input.visibility is empty.
PreplanResult preplan(const PreplanInput& input, const PreplanOptions& options);

/// Forward dynamic program over a layered graph whose node ids grow with the layer (as in
/// PreplanResult): one pass over the edges in (tail, head) order, O(edges). Returns the least
/// cost from node 0 to a node of the last layer (infinity if none) and, optionally, its path.
double searchLayeredGraph(const PreplanGraph& graph, const std::vector<PreplanNode>& nodes,
                          std::vector<mrpt::graphs::TNodeID>* path = nullptr);

/// Graphviz export of result.graph (needs keep_graph): nodes named by layer, optimal path bold.
void writeGraphviz(const PreplanResult& result, std::ostream& out);

}  // namespace cinechaser

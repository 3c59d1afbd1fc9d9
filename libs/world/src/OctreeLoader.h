#pragma once
// Private: reading OctoMap .bt files without octomap's console output and without
// handing corrupt data to octomap (whose reader does not detect truncation).
#include <octomap/OcTree.h>

#include <memory>
#include <string>

namespace cinechaser {

/// First line of an OctoMap binary OcTree (.bt) file.
inline constexpr const char* kOctoMapBinaryHeader = "# Octomap OcTree binary file";

/// Reads an OctoMap binary OcTree file. The header and the whole node stream are checked
/// before octomap parses them; throws MapLoadError naming the file when it is missing,
/// not a binary OcTree, truncated, or inconsistent with its header.
std::unique_ptr<octomap::OcTree> readOcTreeFile(const std::string& path);
/// The same checks and parse on the bytes of a .bt file; `path` names them in the errors.
std::unique_ptr<octomap::OcTree> readOcTreeBytes(const std::string& bytes, const std::string& path);

}  // namespace cinechaser

#include "OctreeLoader.h"

#include <cinechaser/world/WorldMap.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

namespace cinechaser {
namespace {

constexpr const char* kBinaryHeader = kOctoMapBinaryHeader;
constexpr const char* kFullHeader = "# Octomap OcTree file";
constexpr int kTreeDepth = 16;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw MapLoadError("OctoMap file '" + path + "': " + what);
}

std::string printable(const std::string& s) {
  std::string out;
  for (char c : s.substr(0, 60)) out += (c >= 32 && c < 127) ? c : '?';
  return out;
}

/// Walks the node stream of readBinaryNode (2 bytes per inner node, 2 bits per child,
/// low bit first: 1 free leaf, 2 occupied leaf, 3 inner node, 0 none) and counts nodes, without
/// reading past `end`. Returns false when the data ends early or nests too deep.
bool walkNode(const unsigned char* data, std::size_t end, std::size_t& pos, int depth,
              std::size_t& nodes, std::string& why) {
  if (pos + 2 > end) {
    why = "data ends inside node " + std::to_string(nodes);
    return false;
  }
  const unsigned bits = data[pos] | (static_cast<unsigned>(data[pos + 1]) << 8);
  pos += 2;
  int n_inner = 0;
  for (int child = 0; child < 8; ++child) {
    const unsigned code = (bits >> (2 * child)) & 3u;
    if (code != 0) ++nodes;
    if (code == 3) ++n_inner;
  }
  if (n_inner > 0 && depth + 1 >= kTreeDepth) {
    why = "inner node below the maximum tree depth " + std::to_string(kTreeDepth);
    return false;
  }
  for (int c = 0; c < n_inner; ++c)
    if (!walkNode(data, end, pos, depth + 1, nodes, why)) return false;
  return true;
}

}  // namespace

std::unique_ptr<octomap::OcTree> readOcTreeFile(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) fail(path, "file does not exist");
  if (!fs::is_regular_file(path, ec)) fail(path, "not a regular file");
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path, "cannot be opened for reading");
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) fail(path, "read error");
  return readOcTreeBytes(bytes, path);
}

std::unique_ptr<octomap::OcTree> readOcTreeBytes(const std::string& bytes,
                                                 const std::string& path) {
  if (bytes.empty()) fail(path, "file is empty (not an OctoMap binary OcTree)");

  // First line, exactly as octomap's AbstractOccupancyOcTree::readBinary checks it.
  std::size_t pos = bytes.find('\n');
  const std::string first = bytes.substr(0, pos);
  if (first.compare(0, std::string(kBinaryHeader).size(), kBinaryHeader) != 0) {
    if (first.compare(0, std::string(kFullHeader).size(), kFullHeader) == 0)
      fail(path, "is an OctoMap .ot (full) file; a binary .bt OcTree is expected");
    fail(path, "not an OctoMap binary OcTree (first line reads '" + printable(first) +
                   "', expected '" + kBinaryHeader + "')");
  }
  if (pos == std::string::npos) fail(path, "truncated: the header ends after its first line");

  // Header keywords up to "data" (octomap's readBinaryFileHeader).
  std::string id;
  double res = 0;
  long long size = -1;
  bool have_data = false;
  ++pos;
  while (pos < bytes.size() && !have_data) {
    const std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string::npos)
      fail(path,
           "truncated: the header ends inside the line '" + printable(bytes.substr(pos)) + "'");
    std::istringstream line(bytes.substr(pos, eol - pos));
    pos = eol + 1;
    std::string key;
    if (!(line >> key) || key[0] == '#') continue;
    if (key == "data") {
      have_data = true;
    } else if (key == "id") {
      line >> id;
    } else if (key == "res") {
      if (!(line >> res) || !(res > 0) || !std::isfinite(res))
        fail(path, "header has an invalid resolution 'res' (must be > 0)");
    } else if (key == "size") {
      if (!(line >> size) || size < 0) fail(path, "header has an invalid node count 'size'");
    } else {
      fail(path, "unknown header keyword '" + printable(key) + "'");
    }
  }
  if (!have_data) fail(path, "truncated: the header has no 'data' line");
  if (id != "OcTree")
    fail(path, "holds an OctoMap tree of type '" + printable(id) + "', expected 'OcTree'");
  if (!(res > 0)) fail(path, "header has no resolution 'res'");
  if (size < 0) fail(path, "header has no node count 'size'");
  if (size == 0) fail(path, "holds an empty tree (size 0)");
  pos = std::min(pos, bytes.size());

  // Check the node stream completely before octomap reads it.
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  std::size_t cursor = pos, nodes = 1;
  std::string why;
  if (!walkNode(data, bytes.size(), cursor, 0, nodes, why)) {
    std::ostringstream os;
    os << "truncated or corrupt: " << why << " (header announces " << size << " nodes, file has "
       << bytes.size() << " bytes)";
    fail(path, os.str());
  }
  if (static_cast<long long>(nodes) != size) {
    std::ostringstream os;
    os << "corrupt: header announces " << size << " nodes but the data holds " << nodes;
    fail(path, os.str());
  }
  if (cursor != bytes.size()) {
    std::ostringstream os;
    os << "corrupt: " << (bytes.size() - cursor) << " unexpected bytes after the tree data";
    fail(path, os.str());
  }

  auto tree = std::make_unique<octomap::OcTree>(res);
  std::istringstream stream(bytes.substr(pos));
  tree->readBinaryData(stream);
  if (static_cast<long long>(tree->size()) != size) {
    std::ostringstream os;
    os << "octomap read " << tree->size() << " nodes, header announces " << size;
    fail(path, os.str());
  }
  return tree;
}

}  // namespace cinechaser

#include "scene/output_path.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string_view>

#include "scene/error.h"

namespace facerad {

namespace fs = std::filesystem;

bool is_same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) {
    bool same = fs::equivalent(a, b, ec);
    if (!ec) return same;
  }
  // Not both there (e.g. the output is new): compare where they would be. weakly_canonical
  // resolves the existing prefix's symlinks and "..", so "dir/../x.exr" equals "x.exr".
  const fs::path ca = fs::weakly_canonical(fs::absolute(a, ec), ec);
  const fs::path cb = fs::weakly_canonical(fs::absolute(b, ec), ec);
  return !ca.empty() && ca == cb;
}

namespace {

// The `mtllib` names of an OBJ, found with a search for the keyword rather than a second parse:
// a 50 MB OBJ is scanned at memchr speed, and only lines that start with the keyword count.
void append_mtl_libraries(const fs::path& obj, std::vector<fs::path>& files) {
  std::ifstream in(obj, std::ios::binary);
  if (!in) return;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  constexpr std::string_view kKey = "mtllib";
  for (size_t at = text.find(kKey); at != std::string::npos; at = text.find(kKey, at + kKey.size())) {
    size_t line_start = at;
    while (line_start > 0 && (text[line_start - 1] == ' ' || text[line_start - 1] == '\t')) --line_start;
    if (line_start > 0 && text[line_start - 1] != '\n') continue;  // not the line's keyword
    size_t p = at + kKey.size();
    if (p < text.size() && text[p] != ' ' && text[p] != '\t') continue;  // e.g. "mtllibx"
    size_t end = text.find('\n', p);
    if (end == std::string::npos) end = text.size();
    // Names are separated by blanks, as the loader reads them.
    while (p < end) {
      while (p < end && (text[p] == ' ' || text[p] == '\t' || text[p] == '\r')) ++p;
      size_t q = p;
      while (q < end && text[q] != ' ' && text[q] != '\t' && text[q] != '\r') ++q;
      if (q > p) files.push_back(obj.parent_path() / text.substr(p, q - p));
      p = q;
    }
    // The loader also accepts a single name containing blanks: list the whole rest as well.
    std::string rest = text.substr(at + kKey.size(), end - at - kKey.size());
    while (!rest.empty() && (rest.front() == ' ' || rest.front() == '\t')) rest.erase(rest.begin());
    while (!rest.empty() && (rest.back() == ' ' || rest.back() == '\t' || rest.back() == '\r')) rest.pop_back();
    if (!rest.empty()) files.push_back(obj.parent_path() / rest);
  }
}

bool has_obj_extension(const fs::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".obj";
}

}  // namespace

std::vector<fs::path> scene_input_files(const Scene& scene) {
  std::vector<fs::path> files;
  if (!scene.path.empty()) files.emplace_back(scene.path);
  for (const SceneObject& object : scene.objects)
    if (!object.source.empty()) files.emplace_back(object.source);
  const size_t sources = files.size();
  for (size_t i = 0; i < sources; ++i) {
    // A copy: appending to `files` may reallocate it under a reference to files[i].
    const fs::path obj = files[i];
    if (has_obj_extension(obj)) append_mtl_libraries(obj, files);
  }
  std::sort(files.begin(), files.end());
  files.erase(std::unique(files.begin(), files.end()), files.end());
  return files;
}

void check_output_path(const fs::path& output, const std::vector<fs::path>& inputs, const std::string& option) {
  for (const fs::path& input : inputs)
    if (is_same_file(output, input))
      throw InputError(option + " " + output.string() + ": refusing to overwrite " + input.string() +
                       ", which is an input of the scene");
}

}  // namespace facerad

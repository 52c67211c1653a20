#include "scene/obj_loader.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string_view>
#include <unordered_map>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "scene/error.h"
#include "scene/log.h"

namespace facerad {

namespace {

// The whole file, mapped read-only: no copy and no zero-filled buffer, which matters for a 50 MB OBJ
// on a virtual machine where every fresh page costs a fault.
class MappedFile {
 public:
  MappedFile(const std::filesystem::path& path, const std::string& shown_name) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw_input_error(shown_name, 0, "is a directory, not a file");
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw_input_error(shown_name, 0, std::string("cannot open: ") + std::strerror(errno));
    struct stat info;
    if (::fstat(fd_, &info) != 0 || !S_ISREG(info.st_mode)) {
      ::close(fd_);
      throw_input_error(shown_name, 0, "cannot read (not a regular file)");
    }
    size_ = size_t(info.st_size);
    if (size_ > 0) {
      void* data = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd_, 0);
      if (data == MAP_FAILED) {
        ::close(fd_);
        throw_input_error(shown_name, 0, std::string("cannot read: ") + std::strerror(errno));
      }
      data_ = static_cast<const char*>(data);
    }
  }
  ~MappedFile() {
    if (data_) ::munmap(const_cast<char*>(data_), size_);
    if (fd_ >= 0) ::close(fd_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  std::string_view text() const { return {data_ ? data_ : "", size_}; }

 private:
  int fd_ = -1;
  const char* data_ = nullptr;
  size_t size_ = 0;
};

inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// The next whitespace-separated token of [p, end), advancing p; empty at the end of the line.
inline std::string_view next_token(const char*& p, const char* end) {
  while (p < end && is_blank(*p)) ++p;
  const char* start = p;
  while (p < end && !is_blank(*p)) ++p;
  return {start, size_t(p - start)};
}

inline std::string_view trimmed(const char* p, const char* end) {
  while (p < end && is_blank(*p)) ++p;
  while (end > p && is_blank(end[-1])) --end;
  return {p, size_t(end - p)};
}

// A whole token as a float. from_chars rejects a leading '+', which OBJ writers do emit.
inline bool parse_float(std::string_view token, float& value) {
  const char* b = token.data();
  const char* e = b + token.size();
  if (e - b > 1 && *b == '+' && b[1] != '-') ++b;
  auto [ptr, ec] = std::from_chars(b, e, value);
  return ec == std::errc() && ptr == e;
}

// Calls `each(std::string_view line, size_t line_number)` for every line with its comment removed.
template <class F>
void for_each_line(std::string_view data, const std::string& file, F&& each) {
  const char* p = data.data();
  const char* end = p + data.size();
  // A UTF-8 byte order mark (Windows editors write one) is not part of the first statement.
  if (data.starts_with("\xEF\xBB\xBF")) p += 3;
  size_t line = 0;
  while (p < end) {
    const char* newline = static_cast<const char*>(std::memchr(p, '\n', size_t(end - p)));
    const char* line_end = newline ? newline : end;
    ++line;
    const char* hash = static_cast<const char*>(std::memchr(p, '#', size_t(line_end - p)));
    const char* content_end = hash ? hash : line_end;
    std::string_view content = trimmed(p, content_end);
    if (!content.empty()) {
      if (content.back() == '\\') throw_input_error(file, line, "line continuation ('\\') is not supported");
      each(content, line);
    }
    p = newline ? newline + 1 : end;
  }
}

// A token for a message: at most 40 characters, control and non-ASCII bytes shown as \xNN, so the
// message stays one readable line even for a binary file.
std::string quoted(std::string_view s) {
  constexpr size_t kMax = 40;
  std::string out = "'";
  for (unsigned char c : s.substr(0, kMax)) {
    if (c >= 0x20 && c < 0x7f) {
      out += char(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    }
  }
  if (s.size() > kMax) out += "...";
  return out + "'";
}

// Reads 1 or 3 numbers (MTL allows "Kd r" for grey) into an Rgb.
Rgb parse_mtl_rgb(const char* p, const char* end, const std::string& file, size_t line, std::string_view key) {
  float values[3];
  int count = 0;
  for (std::string_view token = next_token(p, end); !token.empty(); token = next_token(p, end)) {
    if (token == "spectral" || token == "xyz")
      throw_input_error(file, line, std::string(key) + " " + std::string(token) + " is not supported (give RGB)");
    if (count == 3) throw_input_error(file, line, std::string(key) + ": expected 1 or 3 numbers, got more");
    if (!parse_float(token, values[count]))
      throw_input_error(file, line, std::string(key) + ": malformed number " + quoted(token));
    if (!std::isfinite(values[count]))
      throw_input_error(file, line, std::string(key) + ": non-finite value " + quoted(token));
    ++count;
  }
  if (count == 1) return Rgb::Constant(values[0]);
  if (count == 3) return Rgb(values[0], values[1], values[2]);
  throw_input_error(file, line, std::string(key) + ": expected 1 or 3 numbers, got " + std::to_string(count));
}

bool is_ignored_mtl_statement(std::string_view key) {
  static constexpr std::string_view kIgnored[] = {
      "Ka", "Ks", "Ns", "Ni", "d", "Tr", "Tf", "illum", "sharpness", "Pr", "Pm", "Ps", "Pc", "Pcr",
      "aniso", "anisor", "Km", "bump", "disp", "decal", "refl", "norm"};
  return std::find(std::begin(kIgnored), std::end(kIgnored), key) != std::end(kIgnored);
}

// OBJ statements a diffuse polygon renderer reads past: texture/normal data, smoothing, merging
// groups, display attributes, and free-form geometry (counted, and reported once).
bool is_ignored_obj_statement(std::string_view key, bool& is_unsupported_geometry) {
  static constexpr std::string_view kAttributes[] = {"s", "mg", "bevel", "c_interp", "d_interp", "lod",
                                                      "usemap", "maplib", "shadow_obj", "trace_obj",
                                                      "ctech", "stech", "vp"};
  static constexpr std::string_view kGeometry[] = {"l", "p", "cstype", "deg", "bmat", "step", "curv",
                                                    "curv2", "surf", "parm", "trim", "hole", "scrv",
                                                    "sp", "end", "con", "call", "csh"};
  if (std::find(std::begin(kAttributes), std::end(kAttributes), key) != std::end(kAttributes)) return true;
  if (std::find(std::begin(kGeometry), std::end(kGeometry), key) != std::end(kGeometry)) {
    is_unsupported_geometry = true;
    return true;
  }
  return false;
}

// A positive OBJ index may name a vertex defined later in the file, so its range is checked once
// the whole file is read; this remembers the largest one and where it was.
struct DeferredRange {
  long long largest = 0;
  size_t line = 0;
  void note(long long index, size_t at_line) {
    if (index > largest) {
      largest = index;
      line = at_line;
    }
  }
  void check(size_t count, const std::string& file, const char* what, const char* what_plural) const {
    if (largest > 0 && size_t(largest) > count)
      throw_input_error(file, line, std::string(what) + " index " + std::to_string(largest) +
                                        " out of range (the file has " + std::to_string(count) + " " +
                                        (count == 1 ? what : what_plural) + ")");
  }
};

}  // namespace

Material default_obj_material() {
  Material m;
  m.name = "default";
  m.reflectance = Rgb::Constant(0.5f);
  m.emission_radiance = Rgb::Zero();
  m.two_sided = false;
  return m;
}

std::vector<Material> load_mtl(const std::filesystem::path& path) {
  const std::string file = path.string();
  const MappedFile mapped(path, file);
  const std::string_view data = mapped.text();
  std::vector<Material> materials;
  bool warned_unknown = false, warned_texture = false;
  for_each_line(data, file, [&](std::string_view content, size_t line) {
    const char* p = content.data();
    const char* end = p + content.size();
    std::string_view key = next_token(p, end);
    if (key == "newmtl") {
      std::string_view name = trimmed(p, end);
      if (name.empty()) throw_input_error(file, line, "newmtl without a name");
      Material m;  // an MTL material without Kd keeps Material's default reflectance (0.5)
      m.name = std::string(name);
      materials.push_back(std::move(m));
      return;
    }
    const bool known = key == "Kd" || key == "Ke" || is_ignored_mtl_statement(key) || key.starts_with("map_");
    // Unknown statements are only warned about (MTL has many vendor extensions), but a keyword
    // with control or non-ASCII bytes is no statement at all: the file is not a text MTL.
    if (!known && std::any_of(key.begin(), key.end(), [](char c) { return (unsigned char)(c) < 0x20 || (unsigned char)(c) >= 0x7f; }))
      throw_input_error(file, line, "not a text MTL statement " + quoted(key) + " (binary data?)");
    if (!known) {
      if (!warned_unknown)
        log_warning(located_message(file, line, "unknown MTL statement " + quoted(key) + " ignored"));
      warned_unknown = true;
      return;
    }
    if (materials.empty())
      throw_input_error(file, line, quoted(key) + " before any newmtl");
    Material& m = materials.back();
    if (key == "Kd") {
      Rgb kd = parse_mtl_rgb(p, end, file, line, key);
      if ((kd < 0.0f).any() || (kd > 1.0f).any())
        throw_input_error(file, line, "material '" + m.name + "': Kd (reflectance) outside [0, 1]");
      m.reflectance = kd;
    } else if (key == "Ke") {
      Rgb ke = parse_mtl_rgb(p, end, file, line, key);
      if ((ke < 0.0f).any())
        throw_input_error(file, line, "material '" + m.name + "': negative Ke (emitted radiance)");
      m.emission_radiance = ke;
    } else if (key.starts_with("map_") && !warned_texture) {
      log_warning(located_message(file, line, "texture maps are not supported and are ignored"));
      warned_texture = true;
    }
  });
  return materials;
}

Scene load_obj(const std::filesystem::path& path, const LoadOptions& options) {
  const std::string file = path.string();
  const MappedFile mapped(path, file);
  const std::string_view data = mapped.text();
  const std::string default_name = path.stem().string();

  Scene scene;
  scene.path = file;
  TriangleMesh& mesh = scene.mesh;
  // ~40 bytes per vertex line and ~25 per face line in typical files: reserving avoids regrowth.
  mesh.positions.reserve(data.size() / 60);
  mesh.indices.reserve(data.size() / 12);

  std::unordered_map<std::string, uint32_t> material_by_name;
  std::vector<std::string> libraries;
  uint32_t current_material = kInvalidIndex;
  uint32_t default_material = kInvalidIndex;
  size_t texcoord_count = 0, normal_count = 0;
  DeferredRange vertex_range, texcoord_range, normal_range;
  size_t unsupported_geometry = 0, unsupported_line = 0;
  uint32_t face_in_object = 0;
  std::vector<uint32_t> polygon;  // reused: the hot loop does not allocate once it has grown

  auto start_object = [&](std::string name) {
    if (name.empty()) name = default_name;
    if (!scene.objects.empty() && scene.objects.back().first_triangle == mesh.triangle_count()) {
      scene.objects.back().name = std::move(name);  // the previous group got no faces: rename it
      return;
    }
    SceneObject object;
    object.name = std::move(name);
    object.source = file;
    object.first_triangle = uint32_t(mesh.triangle_count());
    scene.objects.push_back(std::move(object));
    face_in_object = 0;
  };

  // Resolves one OBJ index (1-based, or negative = relative to the end so far) to 0-based.
  auto resolve = [&](long long index, size_t count_so_far, DeferredRange& range, size_t line,
                     const char* what) -> uint32_t {
    if (index > 0) {
      if (index > (long long)kInvalidIndex) throw_input_error(file, line, std::string(what) + " index too large");
      range.note(index, line);
      return uint32_t(index - 1);
    }
    if (index < 0) {
      if (size_t(-index) > count_so_far)
        throw_input_error(file, line, "relative " + std::string(what) + " index " + std::to_string(index) +
                                          " out of range (only " + std::to_string(count_so_far) +
                                          " defined so far)");
      return uint32_t(static_cast<long long>(count_so_far) + index);
    }
    throw_input_error(file, line, std::string(what) + " index 0 (OBJ indices start at 1)");
  };

  auto parse_index = [&](const char*& p, const char* end, size_t line, std::string_view token,
                         long long& value) {
    if (end - p > 1 && *p == '+' && p[1] != '-') ++p;
    auto [ptr, ec] = std::from_chars(p, end, value);
    if (ec != std::errc() || ptr == p) throw_input_error(file, line, "malformed face vertex " + quoted(token));
    p = ptr;
  };

  for_each_line(data, file, [&](std::string_view content, size_t line) {
    const char* p = content.data();
    const char* end = p + content.size();
    std::string_view key = next_token(p, end);

    if (key == "v") {
      float xyz[3];
      int count = 0;
      for (std::string_view token = next_token(p, end); !token.empty(); token = next_token(p, end), ++count) {
        float value;
        if (!parse_float(token, value)) throw_input_error(file, line, "malformed number " + quoted(token));
        if (!std::isfinite(value)) throw_input_error(file, line, "non-finite vertex coordinate " + quoted(token));
        if (count < 3) xyz[count] = value;
      }
      // x y z, x y z w (rational weight), x y z r g b (vertex colour), x y z w r g b: position kept.
      if (count != 3 && count != 4 && count != 6 && count != 7)
        throw_input_error(file, line, "a vertex needs 3 coordinates (got " + std::to_string(count) + ")");
      mesh.positions.emplace_back(xyz[0], xyz[1], xyz[2]);
    } else if (key == "f" || key == "fo") {
      polygon.clear();
      for (std::string_view token = next_token(p, end); !token.empty(); token = next_token(p, end)) {
        const char* q = token.data();
        const char* token_end = q + token.size();
        long long index;
        parse_index(q, token_end, line, token, index);
        polygon.push_back(resolve(index, mesh.positions.size(), vertex_range, line, "vertex"));
        if (q < token_end && *q == '/') {  // v/vt, v//vn, v/vt/vn
          ++q;
          if (q < token_end && *q != '/') {
            parse_index(q, token_end, line, token, index);
            resolve(index, texcoord_count, texcoord_range, line, "texture coordinate");
          }
          if (q < token_end && *q == '/') {
            ++q;
            parse_index(q, token_end, line, token, index);
            resolve(index, normal_count, normal_range, line, "normal");
          }
        }
        if (q != token_end) throw_input_error(file, line, "malformed face vertex " + quoted(token));
      }
      if (polygon.size() < 3)
        throw_input_error(file, line, "a face needs at least 3 vertices (got " + std::to_string(polygon.size()) + ")");
      // A corner written twice in a row ("f 1 2 2 3 4", cyclically too) is the same polygon with
      // one corner fewer. The fan as written has the same real triangles plus a zero-area one,
      // which the loader would then drop and report as a degenerate face although the face is
      // not degenerate. Faces left with fewer than 3 distinct corners are kept as written, so
      // that they are dropped and counted as degenerate like any zero-area face.
      {
        size_t distinct = 0;
        for (size_t k = 0; k < polygon.size(); ++k)
          distinct += polygon[k] != polygon[(k + 1) % polygon.size()] ? 1 : 0;
        if (distinct >= 3 && distinct < polygon.size()) {
          const uint32_t first = polygon[0];  // read again at the end, after [0] may be overwritten
          size_t kept = 0;
          for (size_t k = 0; k < polygon.size(); ++k)
            if (polygon[k] != (k + 1 < polygon.size() ? polygon[k + 1] : first)) polygon[kept++] = polygon[k];
          polygon.resize(kept);
        }
      }
      if (scene.objects.empty()) start_object(default_name);
      if (current_material == kInvalidIndex) {
        if (default_material == kInvalidIndex) {
          default_material = uint32_t(scene.materials.size());
          scene.materials.push_back(default_obj_material());
        }
        current_material = default_material;
      }
      // Fan triangulation: exact for the convex polygons OBJ exporters write.
      for (size_t k = 1; k + 1 < polygon.size(); ++k) {
        mesh.indices.insert(mesh.indices.end(), {polygon[0], polygon[k], polygon[k + 1]});
        mesh.material.push_back(current_material);
        mesh.object.push_back(uint32_t(scene.objects.size() - 1));
        mesh.source_face.push_back(face_in_object);
      }
      ++face_in_object;
    } else if (key == "vt") {
      ++texcoord_count;
    } else if (key == "vn") {
      ++normal_count;
    } else if (key == "o" || key == "g") {
      start_object(std::string(trimmed(p, end)));
    } else if (key == "usemtl") {
      std::string name(trimmed(p, end));
      if (name.empty()) throw_input_error(file, line, "usemtl without a name");
      auto it = material_by_name.find(name);
      if (it == material_by_name.end()) {
        if (libraries.empty())
          throw_input_error(file, line, "usemtl '" + name + "' but no mtllib was given before it");
        std::string names;
        for (const auto& lib : libraries) names += (names.empty() ? "" : ", ") + lib;
        throw_input_error(file, line, "material '" + name + "' is not defined in " + names);
      }
      current_material = it->second;
    } else if (key == "mtllib") {
      std::string_view rest = trimmed(p, end);
      if (rest.empty()) throw_input_error(file, line, "mtllib without a file name");
      // A library name may contain spaces; otherwise the line may list several libraries.
      std::vector<std::string> names;
      std::error_code ec;
      if (std::filesystem::is_regular_file(path.parent_path() / std::string(rest), ec)) {
        names.emplace_back(rest);
      } else {
        const char* r = rest.data();
        for (std::string_view token = next_token(r, rest.data() + rest.size()); !token.empty();
             token = next_token(r, rest.data() + rest.size()))
          names.emplace_back(token);
      }
      for (const std::string& name : names) {
        std::filesystem::path library = path.parent_path() / name;
        std::error_code exists_ec;
        if (!std::filesystem::exists(library, exists_ec))
          throw_input_error(file, line, "material library '" + name + "' not found (looked for " +
                                            library.string() + ")");
        libraries.push_back(name);
        for (Material& m : load_mtl(library)) {
          auto [it, inserted] = material_by_name.try_emplace(m.name, uint32_t(scene.materials.size()));
          if (inserted) {
            scene.materials.push_back(std::move(m));
          } else {
            scene.materials[it->second] = std::move(m);  // a later definition replaces an earlier one
          }
        }
      }
    } else {
      bool geometry = false;
      if (!is_ignored_obj_statement(key, geometry)) throw_input_error(file, line, "unknown statement " + quoted(key));
      if (geometry && unsupported_geometry++ == 0) unsupported_line = line;
    }
  });

  vertex_range.check(mesh.positions.size(), file, "vertex", "vertices");
  texcoord_range.check(texcoord_count, file, "texture coordinate", "texture coordinates");
  normal_range.check(normal_count, file, "normal", "normals");
  if (unsupported_geometry > 0)
    log_warning(located_message(file, unsupported_line,
                                std::to_string(unsupported_geometry) +
                                    " line/point/free-form statement(s) ignored (only polygons are rendered)"));
  if (mesh.triangle_count() == 0) throw_input_error(file, 0, "no faces (the scene is empty)");

  // Close the object ranges; a trailing group that got no faces is dropped.
  if (scene.objects.back().first_triangle == mesh.triangle_count()) scene.objects.pop_back();
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    uint32_t next = i + 1 < scene.objects.size() ? scene.objects[i + 1].first_triangle : uint32_t(mesh.triangle_count());
    scene.objects[i].triangle_count = next - scene.objects[i].first_triangle;
  }

  // Keep only the materials some face uses, in first-definition order.
  std::vector<uint32_t> remap(scene.materials.size(), kInvalidIndex);
  for (uint32_t m : mesh.material) remap[m] = 0;
  std::vector<Material> used;
  for (size_t m = 0; m < scene.materials.size(); ++m) {
    if (remap[m] == kInvalidIndex) continue;
    remap[m] = uint32_t(used.size());
    used.push_back(std::move(scene.materials[m]));
  }
  scene.materials = std::move(used);
  for (uint32_t& m : mesh.material) m = remap[m];
  (void)options;
  return scene;
}

}  // namespace facerad

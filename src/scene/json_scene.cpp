#include "scene/json_scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "scene/error.h"
#include "scene/mgf_loader.h"
#include "scene/obj_loader.h"

namespace facerad {

namespace {

using nlohmann::json;

// Field access that names the field in every error: `where` is the path, e.g. "objects[1].material".
class JsonReader {
 public:
  explicit JsonReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& where, const std::string& message) const {
    throw_input_error(file_, 0, where + ": " + message);
  }

  static std::string child(const std::string& where, const std::string& key) {
    return where.empty() ? key : where + "." + key;
  }

  void expect_object(const json& value, const std::string& where,
                     std::initializer_list<const char*> allowed_keys) const {
    if (!value.is_object()) fail(where.empty() ? "(top level)" : where, "expected an object");
    for (const auto& item : value.items()) {
      bool allowed = std::any_of(allowed_keys.begin(), allowed_keys.end(),
                                 [&](const char* key) { return item.key() == key; });
      if (!allowed) {
        std::string known;
        for (const char* key : allowed_keys) known += (known.empty() ? "" : ", ") + std::string(key);
        fail(child(where, item.key()), "unknown key (expected one of: " + known + ")");
      }
    }
  }

  float number(const json& value, const std::string& where) const {
    if (!value.is_number()) fail(where, "expected a number");
    double d = value.get<double>();
    if (!std::isfinite(d) || std::fabs(d) > 3.0e38) fail(where, "expected a finite number");
    return float(d);
  }

  int integer(const json& value, const std::string& where) const {
    if (!value.is_number_integer()) fail(where, "expected an integer");
    long long i = value.get<long long>();
    if (i < -(1LL << 30) || i > (1LL << 30)) fail(where, "integer out of range");
    return int(i);
  }

  bool boolean(const json& value, const std::string& where) const {
    if (!value.is_boolean()) fail(where, "expected true or false");
    return value.get<bool>();
  }

  std::string string(const json& value, const std::string& where) const {
    if (!value.is_string()) fail(where, "expected a string");
    return value.get<std::string>();
  }

  std::vector<float> numbers(const json& value, const std::string& where, size_t count) const {
    if (!value.is_array() || value.size() != count)
      fail(where, "expected an array of " + std::to_string(count) + " numbers");
    std::vector<float> out(count);
    for (size_t i = 0; i < count; ++i) out[i] = number(value[i], where + "[" + std::to_string(i) + "]");
    return out;
  }

  Vec3f vec3(const json& value, const std::string& where) const {
    std::vector<float> v = numbers(value, where, 3);
    return Vec3f(v[0], v[1], v[2]);
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

Camera read_camera(const JsonReader& in, const json& value) {
  const std::string where = "camera";
  in.expect_object(value, where, {"eye", "look_at", "up", "fov_y_deg", "width", "height"});
  Camera camera;
  if (!value.contains("eye")) in.fail(where + ".eye", "missing");
  if (!value.contains("look_at")) in.fail(where + ".look_at", "missing");
  camera.eye = in.vec3(value["eye"], where + ".eye");
  camera.look_at = in.vec3(value["look_at"], where + ".look_at");
  if (value.contains("up")) camera.up = in.vec3(value["up"], where + ".up");
  if (value.contains("fov_y_deg")) camera.fov_y_deg = in.number(value["fov_y_deg"], where + ".fov_y_deg");
  if (value.contains("width")) camera.width = in.integer(value["width"], where + ".width");
  if (value.contains("height")) camera.height = in.integer(value["height"], where + ".height");
  camera.validate(in.file() + ": " + where);
  return camera;
}

struct MaterialOverride {
  std::optional<Rgb> reflectance, emission;
  std::optional<bool> two_sided;
  std::optional<std::string> name;

  void apply(Material& m) const {
    if (reflectance) m.reflectance = *reflectance;
    if (emission) m.emission_radiance = *emission;
    if (two_sided) m.two_sided = *two_sided;
    if (name) m.name = *name;
  }
};

MaterialOverride read_material(const JsonReader& in, const json& value, const std::string& where) {
  in.expect_object(value, where, {"reflectance", "emission", "two_sided", "name"});
  MaterialOverride o;
  if (value.contains("reflectance")) {
    Vec3f r = in.vec3(value["reflectance"], where + ".reflectance");
    if ((r.array() < 0.0f).any() || (r.array() > 1.0f).any()) in.fail(where + ".reflectance", "outside [0, 1]");
    o.reflectance = r.array();
  }
  if (value.contains("emission")) {
    Vec3f e = in.vec3(value["emission"], where + ".emission");
    if ((e.array() < 0.0f).any()) in.fail(where + ".emission", "negative emission (it is a radiance, >= 0)");
    o.emission = e.array();
  }
  if (value.contains("two_sided")) o.two_sided = in.boolean(value["two_sided"], where + ".two_sided");
  if (value.contains("name")) o.name = in.string(value["name"], where + ".name");
  return o;
}

// Row-major 4x4 acting on column vectors; only affine transforms are meaningful for meshes.
struct Affine {
  Mat3d linear = Mat3d::Identity();
  Vec3d translation = Vec3d::Zero();
};

Affine read_transform(const JsonReader& in, const json& value, const std::string& where) {
  std::vector<float> m = in.numbers(value, where, 16);
  if (m[12] != 0.0f || m[13] != 0.0f || m[14] != 0.0f || m[15] != 1.0f)
    in.fail(where, "the last row must be [0, 0, 0, 1] (projective transforms are not supported)");
  Affine a;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) a.linear(r, c) = m[4 * r + c];
    a.translation[r] = m[4 * r + 3];
  }
  double det = a.linear.determinant();
  double scale = a.linear.cwiseAbs().maxCoeff();
  // Relative to the matrix's scale cubed: a determinant this small flattens the mesh to a plane.
  if (!(std::fabs(det) > 1e-12 * scale * scale * scale)) in.fail(where, "singular transform (determinant 0)");
  return a;
}

void transform_mesh(TriangleMesh& mesh, const Affine& a) {
  for (Vec3f& p : mesh.positions) p = (a.linear * p.cast<double>() + a.translation).cast<float>();
  if (a.linear.determinant() < 0.0) {
    // A mirror turns counter-clockwise into clockwise: swap two corners to keep the front the front.
    for (size_t t = 0; t < mesh.triangle_count(); ++t) std::swap(mesh.indices[3 * t + 1], mesh.indices[3 * t + 2]);
  }
}

void append_scene(Scene& into, Scene&& part) {
  const uint32_t vertex_offset = uint32_t(into.mesh.positions.size());
  const uint32_t material_offset = uint32_t(into.materials.size());
  const uint32_t object_offset = uint32_t(into.objects.size());
  const uint32_t triangle_offset = uint32_t(into.mesh.triangle_count());
  TriangleMesh& m = into.mesh;
  m.positions.insert(m.positions.end(), part.mesh.positions.begin(), part.mesh.positions.end());
  for (uint32_t v : part.mesh.indices) m.indices.push_back(v + vertex_offset);
  for (uint32_t i : part.mesh.material) m.material.push_back(i + material_offset);
  if (part.mesh.object.size() == part.mesh.triangle_count()) {
    for (uint32_t i : part.mesh.object) m.object.push_back(i + object_offset);
  } else {
    m.object.resize(m.object.size() + part.mesh.triangle_count(), object_offset);
  }
  if (part.mesh.source_face.size() == part.mesh.triangle_count()) {
    m.source_face.insert(m.source_face.end(), part.mesh.source_face.begin(), part.mesh.source_face.end());
  } else {
    for (size_t t = 0; t < part.mesh.triangle_count(); ++t) m.source_face.push_back(uint32_t(t));
  }
  m.dropped_degenerate_faces += part.mesh.dropped_degenerate_faces;
  for (Material& mat : part.materials) into.materials.push_back(std::move(mat));
  for (SceneObject& o : part.objects) {
    o.first_triangle += triangle_offset;
    into.objects.push_back(std::move(o));
  }
}

std::string read_text(const std::filesystem::path& path, const std::string& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw_input_error(file, 0, "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_input_error(file, 0, std::string("cannot open: ") + std::strerror(errno));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

Scene load_json_scene(const std::filesystem::path& path, const LoadOptions& options) {
  const std::string file = path.string();
  const std::string text = read_text(path, file);
  json root;
  // nlohmann keeps the last of two equal keys; a repeated key is as much a typo as an unknown one.
  std::vector<std::vector<std::string>> keys_per_object;
  std::string duplicate;
  auto reject_duplicates = [&](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) keys_per_object.emplace_back();
    if (event == json::parse_event_t::object_end) keys_per_object.pop_back();
    if (event == json::parse_event_t::key && duplicate.empty()) {
      auto& keys = keys_per_object.back();
      const std::string& key = parsed.get_ref<const std::string&>();
      if (std::find(keys.begin(), keys.end(), key) != keys.end()) duplicate = key;
      keys.push_back(key);
    }
    return true;
  };
  try {
    root = json::parse(text, reject_duplicates);
    if (!duplicate.empty()) throw_input_error(file, 0, "key '" + duplicate + "' given twice in one object");
  } catch (const json::parse_error& e) {
    size_t byte = std::min<size_t>(e.byte, text.size());
    size_t line = 1 + size_t(std::count(text.begin(), text.begin() + std::ptrdiff_t(byte > 0 ? byte - 1 : 0), '\n'));
    std::string what = e.what();
    // nlohmann's message is "[json.exception.parse_error.101] parse error at line L, column C: ...".
    size_t colon = what.find(": ");
    throw_input_error(file, line, "JSON syntax error: " + (colon == std::string::npos ? what : what.substr(colon + 2)));
  } catch (const json::out_of_range& e) {
    // A number beyond double ("1E99999", found by fuzzing): nlohmann throws out_of_range 406
    // "number overflow parsing '<token>'" with no position; the token's first occurrence gives
    // the line. Any other out_of_range is reported the same way, without a line.
    const std::string what = e.what();
    const size_t open = what.find("parsing '"), close = what.rfind('\'');
    size_t line = 0;
    std::string token;
    if (open != std::string::npos && close > open + 9) {
      token = what.substr(open + 9, close - open - 9);
      const size_t at = text.find(token);
      if (at != std::string::npos) line = 1 + size_t(std::count(text.begin(), text.begin() + std::ptrdiff_t(at), '\n'));
    }
    if (token.size() > 40) token = token.substr(0, 40) + "...";
    throw_input_error(file, line, token.empty() ? std::string("JSON number out of range")
                                                : "JSON number out of range: '" + token + "'");
  }

  JsonReader in(file);
  in.expect_object(root, "", {"camera", "objects", "description"});
  Scene scene;
  scene.path = file;
  if (root.contains("camera")) scene.camera = read_camera(in, root["camera"]);
  if (root.contains("description")) in.string(root["description"], "description");

  if (!root.contains("objects")) in.fail("objects", "missing (a scene needs at least one mesh)");
  const json& objects = root["objects"];
  if (!objects.is_array()) in.fail("objects", "expected an array of objects");
  if (objects.empty()) in.fail("objects", "empty (the scene is empty)");

  std::map<std::filesystem::path, Scene> loaded;  // a mesh used several times is read once
  for (size_t i = 0; i < objects.size(); ++i) {
    const std::string where = "objects[" + std::to_string(i) + "]";
    const json& object = objects[i];
    in.expect_object(object, where, {"mesh", "name", "transform", "material"});
    if (!object.contains("mesh")) in.fail(where + ".mesh", "missing");
    const std::string mesh_name = in.string(object["mesh"], where + ".mesh");
    std::filesystem::path mesh_path = path.parent_path() / mesh_name;
    std::string ext = mesh_path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext != ".obj" && ext != ".mgf") in.fail(where + ".mesh", "'" + mesh_name + "' is not an .obj or .mgf file");
    std::error_code ec;
    if (!std::filesystem::exists(mesh_path, ec))
      in.fail(where + ".mesh", "'" + mesh_name + "' not found (looked for " + mesh_path.string() + ")");

    std::optional<Affine> transform;
    if (object.contains("transform")) transform = read_transform(in, object["transform"], where + ".transform");
    std::optional<MaterialOverride> material;
    if (object.contains("material")) material = read_material(in, object["material"], where + ".material");
    std::optional<std::string> name;
    if (object.contains("name")) name = in.string(object["name"], where + ".name");

    auto it = loaded.find(mesh_path);
    if (it == loaded.end())
      it = loaded.emplace(mesh_path, ext == ".obj" ? load_obj(mesh_path, options) : load_mgf(mesh_path, options)).first;
    Scene part = it->second;
    if (transform) transform_mesh(part.mesh, *transform);
    if (material)
      for (Material& m : part.materials) material->apply(m);
    for (SceneObject& o : part.objects) {
      if (name) o.name = part.objects.size() == 1 ? *name : *name + "/" + o.name;
    }
    append_scene(scene, std::move(part));
  }
  return scene;
}

}  // namespace facerad

// Private: typed access to a JSON document with JSON-path error messages.
#pragma once

#include "lightwell/scene.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <string>

namespace lw::detail {

// A JSON value together with its path in the document ("/materials/white/diffuse") and
// the file it came from, so that every error names both.
class JsonNode {
public:
  JsonNode(const nlohmann::json &j, std::string file, std::string path)
      : j_(&j), file_(std::move(file)), path_(std::move(path)) {}

  const nlohmann::json &raw() const { return *j_; }
  const std::string &path() const { return path_; }
  const std::string &file() const { return file_; }

  [[noreturn]] void fail(const std::string &what) const {
    throw InputError(file_, path_.empty() ? "/" : path_, what);
  }

  bool is_object() const { return j_->is_object(); }
  bool is_array() const { return j_->is_array(); }
  bool is_string() const { return j_->is_string(); }
  bool has(const char *key) const { return j_->is_object() && j_->contains(key); }

  JsonNode at(const std::string &key) const {
    if (!j_->is_object()) fail("expected an object");
    auto it = j_->find(key);
    if (it == j_->end()) JsonNode(*j_, file_, path_ + "/" + key).fail("missing required field");
    return JsonNode(*it, file_, path_ + "/" + key);
  }
  JsonNode at(std::size_t i) const { return JsonNode((*j_)[i], file_, path_ + "/" + std::to_string(i)); }
  std::size_t size() const { return j_->size(); }

  // Every key of an object must be one of `known`: a misspelt field is an error, not a
  // silently ignored default.
  void expect_keys(std::initializer_list<const char *> known) const {
    if (!j_->is_object()) fail("expected an object");
    for (auto it = j_->begin(); it != j_->end(); ++it) {
      bool ok = false;
      for (const char *k : known) ok = ok || it.key() == k;
      if (!ok) JsonNode(*it, file_, path_ + "/" + it.key()).fail("unknown field \"" + it.key() + "\"");
    }
  }

  double number() const {
    if (!j_->is_number()) fail("expected a number");
    double v = j_->get<double>();
    if (!std::isfinite(v)) fail("expected a finite number");
    return v;
  }
  double number_in(double lo, double hi, const std::string &why = "") const {
    double v = number();
    if (!(v >= lo && v <= hi))
      fail("value " + fmt(v) + " is outside [" + fmt(lo) + ", " + fmt(hi) + "]" + why);
    return v;
  }
  double positive(const std::string &what = "value") const {
    double v = number();
    if (!(v > 0)) fail(what + " must be positive, got " + fmt(v));
    return v;
  }
  long long integer(long long lo, long long hi) const {
    if (!j_->is_number_integer() && !j_->is_number_unsigned()) fail("expected an integer");
    long long v = j_->get<long long>();
    if (v < lo || v > hi)
      fail("value " + std::to_string(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }
  std::string string() const {
    if (!j_->is_string()) fail("expected a string");
    return j_->get<std::string>();
  }
  bool boolean() const {
    if (!j_->is_boolean()) fail("expected true or false");
    return j_->get<bool>();
  }
  Vec3 vec3() const {
    if (!j_->is_array() || j_->size() != 3) fail("expected an array of 3 numbers");
    return {at(0).number(), at(1).number(), at(2).number()};
  }
  Vec3 unit_vec3() const {
    Vec3 v = vec3();
    if (!(v.norm() > 1e-12)) fail("expected a non-zero direction");
    return v.normalized();
  }
  Rgb rgb() const {
    if (j_->is_number()) {
      double v = number();
      return {v, v, v};
    }
    Vec3 v = vec3();
    return {v[0], v[1], v[2]};
  }

  static std::string fmt(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
  }

private:
  const nlohmann::json *j_;
  std::string file_, path_;
};

// A colour (RGB, non-negative, positive Y) normalised to Y = 1: a chromaticity.
inline Rgb normalise_to_y1(const JsonNode &n) {
  Rgb c = n.rgb();
  if ((c < 0).any()) n.fail("a colour cannot be negative");
  const double y = luminance_y(c);
  if (!(y > 0)) n.fail("a colour must have positive luminance Y");
  return c / y;
}

// The whole of a file; an InputError if it cannot be read.
std::string read_text(const std::filesystem::path &path);
// Parses a JSON document; a syntax error names its line and column in `file`.
nlohmann::json parse_json(const std::string &text, const std::string &file);

}  // namespace lw::detail

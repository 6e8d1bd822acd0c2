#include "toml_reader.hpp"

#include <cfloat>
#include <cmath>
#include <sstream>

namespace vfsim {
namespace {

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date/time";
  }
}

// "[0, 1]", "(0, 10] (m/s)/N": a row's range and unit.
std::string range_text(const vf::ParamInfo& p) {
  std::string s = p.range;
  if (std::string(p.unit) != "1") s += std::string(" ") + p.unit;
  return s;
}

}  // namespace

TomlReader::TomlReader(std::string path) : path_(std::move(path)) {
  try {
    root_ = toml::parse_file(path_);
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << path_ << ":" << e.source().begin.line << ":" << e.source().begin.column
        << ": TOML syntax error: " << e.description();
    throw ConfigError(msg.str());
  }
}

void TomlReader::fail(const toml::node* at, std::string_view where, std::string_view key,
                      const std::string& message) const {
  std::ostringstream msg;
  msg << path_;
  if (at != nullptr && at->source().begin.line > 0) msg << ":" << at->source().begin.line;
  msg << ": " << where;
  if (!key.empty()) msg << "." << key;
  msg << ": " << message;
  throw ConfigError(msg.str());
}

const toml::table* TomlReader::table(const toml::table& parent, std::string_view key,
                                     std::string_view where, bool required) const {
  const toml::node* n = parent.get(key);
  if (n == nullptr) {
    if (required) fail(&parent, where, "", "missing required table [" + std::string(key) + "]");
    return nullptr;
  }
  if (!n->is_table()) fail(n, where, key, "expected a table, got " + type_name(*n));
  return n->as_table();
}

void TomlReader::check_keys(const toml::table& t, std::string_view where,
                            std::initializer_list<std::string_view> allowed) const {
  for (const auto& [k, v] : t) {
    bool known = false;
    for (std::string_view a : allowed) known = known || a == k.str();
    if (!known) {
      std::string list;
      for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      fail(&v, where, k.str(), "unknown key (allowed here: " + list + ")");
    }
  }
}

double TomlReader::number(const toml::table& t, std::string_view where, std::string_view key) const {
  const toml::node* n = t.get(key);
  if (n == nullptr) fail(&t, where, key, "missing required key");
  double value = 0;
  if (const auto* i = n->as_integer()) {
    value = static_cast<double>(i->get());
  } else if (const auto* f = n->as_floating_point()) {
    value = f->get();
  } else {
    fail(n, where, key, "expected a number, got " + type_name(*n));
  }
  if (!std::isfinite(value)) fail(n, where, key, "must be finite (got " + std::to_string(value) + ")");
  check_single(n, where, key, value);
  return value;
}

void TomlReader::check_single(const toml::node* at, std::string_view where, std::string_view key, double v) const {
  if (!(std::fabs(v) <= static_cast<double>(FLT_MAX))) {
    std::ostringstream msg;
    msg << "value " << v << " does not fit single precision (|x| <= " << FLT_MAX << ")";
    fail(at, where, key, msg.str());
  }
}

double TomlReader::param(const toml::table& t, std::string_view where, std::string_view key,
                         vf::ParamKey row) const {
  const double v = number(t, where, key);
  const vf::ParamInfo& p = vf::param_info(row);
  if (!vf::param_ok(p, static_cast<vf::Real>(v))) {
    std::ostringstream msg;
    msg << "value " << v << " is out of range " << range_text(p);
    fail(t.get(key), where, key, msg.str());
  }
  return v;
}

double TomlReader::param_or(const toml::table& t, std::string_view where, std::string_view key,
                            vf::ParamKey row, double fallback) const {
  return t.contains(key) ? param(t, where, key, row) : fallback;
}

std::int64_t TomlReader::integer_param(const toml::table& t, std::string_view where, std::string_view key,
                                       vf::ParamKey row) const {
  const std::int64_t v = integer(t, where, key);
  const vf::ParamInfo& p = vf::param_info(row);
  if (v < static_cast<std::int64_t>(p.min) || v > static_cast<std::int64_t>(p.max)) {
    fail(t.get(key), where, key, "value " + std::to_string(v) + " is out of range " + range_text(p));
  }
  return v;
}

vf::Vec3 TomlReader::vec3_param(const toml::table& t, std::string_view where, std::string_view key,
                                vf::ParamKey row) const {
  const vf::Vec3 v = vec3(t, where, key);
  const vf::ParamInfo& p = vf::param_info(row);
  for (int i = 0; i < 3; ++i) {
    if (!vf::param_ok(p, v(i))) {
      std::ostringstream msg;
      msg << "element " << i << " = " << v(i) << " is out of range " << range_text(p);
      fail(t.get(key), where, key, msg.str());
    }
  }
  return v;
}

double TomlReader::number_or(const toml::table& t, std::string_view where, std::string_view key,
                             double fallback) const {
  return t.contains(key) ? number(t, where, key) : fallback;
}

double TomlReader::number_in(const toml::table& t, std::string_view where, std::string_view key,
                             double lo, double hi, bool lo_open, bool hi_open) const {
  const double v = number(t, where, key);
  const bool below = lo_open ? !(v > lo) : !(v >= lo);
  const bool above = hi_open ? !(v < hi) : !(v <= hi);
  if (below || above) {
    std::ostringstream msg;
    msg << "value " << v << " is out of range " << (lo_open ? "(" : "[") << lo << ", " << hi
        << (hi_open ? ")" : "]");
    fail(t.get(key), where, key, msg.str());
  }
  return v;
}

std::int64_t TomlReader::integer(const toml::table& t, std::string_view where,
                                 std::string_view key) const {
  const toml::node* n = t.get(key);
  if (n == nullptr) fail(&t, where, key, "missing required key");
  const auto* i = n->as_integer();
  if (i == nullptr) fail(n, where, key, "expected an integer, got " + type_name(*n));
  return i->get();
}

std::string TomlReader::string(const toml::table& t, std::string_view where,
                               std::string_view key) const {
  const toml::node* n = t.get(key);
  if (n == nullptr) fail(&t, where, key, "missing required key");
  const auto* s = n->as_string();
  if (s == nullptr) fail(n, where, key, "expected a string, got " + type_name(*n));
  return s->get();
}

bool TomlReader::boolean_or(const toml::table& t, std::string_view where, std::string_view key,
                            bool fallback) const {
  const toml::node* n = t.get(key);
  if (n == nullptr) return fallback;
  const auto* b = n->as_boolean();
  if (b == nullptr) fail(n, where, key, "expected true or false, got " + type_name(*n));
  return b->get();
}

namespace {

vf::Vec3 read_vector(const TomlReader& r, const toml::node& n, std::string_view where,
                     const std::string& key) {
  const auto* a = n.as_array();
  if (a == nullptr) r.fail(&n, where, key, "expected an array of 2 or 3 numbers, got " + type_name(n));
  if (a->size() != 2 && a->size() != 3)
    r.fail(&n, where, key, "expected 2 or 3 numbers, got " + std::to_string(a->size()));
  vf::Vec3 v = vf::Vec3::Zero();
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    double x = 0;
    if (const auto* in = e.as_integer()) {
      x = static_cast<double>(in->get());
    } else if (const auto* f = e.as_floating_point()) {
      x = f->get();
    } else {
      r.fail(&e, where, key, "element " + std::to_string(i) + " is " + type_name(e) + ", expected a number");
    }
    if (!std::isfinite(x)) r.fail(&e, where, key, "element " + std::to_string(i) + " is not finite");
    r.check_single(&e, where, key + "[" + std::to_string(i) + "]", x);
    v(static_cast<Eigen::Index>(i)) = static_cast<vf::Real>(x);
  }
  return v;
}

}  // namespace

vf::Vec3 TomlReader::vec3(const toml::table& t, std::string_view where, std::string_view key) const {
  const toml::node* n = t.get(key);
  if (n == nullptr) fail(&t, where, key, "missing required key");
  return read_vector(*this, *n, where, std::string(key));
}

std::vector<vf::Vec3> TomlReader::points(const toml::table& t, std::string_view where,
                                         std::string_view key, std::size_t max_count) const {
  const toml::node* n = t.get(key);
  if (n == nullptr) fail(&t, where, key, "missing required key");
  const auto* a = n->as_array();
  if (a == nullptr) fail(n, where, key, "expected an array of points, got " + type_name(*n));
  if (a->size() > max_count)
    fail(n, where, key, "too many points: " + std::to_string(a->size()) + " (the capacity is " +
                            std::to_string(max_count) + ")");
  std::vector<vf::Vec3> out;
  out.reserve(a->size());
  for (std::size_t i = 0; i < a->size(); ++i) {
    out.push_back(read_vector(*this, *a->get(i), where, std::string(key) + "[" + std::to_string(i) + "]"));
  }
  return out;
}

}  // namespace vfsim

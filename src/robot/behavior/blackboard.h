// The blackboard of a behaviour tree (BehaviorTree.CPP v4 semantics): typed entries shared by the ports of the
// nodes. Each <BehaviorTree> instance has its own blackboard; a SubTree's blackboard forwards a key to its
// parent's when the key is remapped (`child="{parent_key}"`) or auto-remapped (`_autoremap="true"`, keys not
// starting with '_'), as BT.CPP's Blackboard::getEntry/createEntryImpl do.
//
// Types are fixed when an entry is created (by the first port bound to it at load time, or by set<T>()), so a
// port reads and writes its entry through a pointer resolved at load: no lookup, no allocation while ticking.
// A port of a type other than the entry's is a load error; get<T> of another type returns false.
#pragma once

#include <Eigen/Core>
#include <cctype>
#include <charconv>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace sag::behavior {

// The types a port may have; the order is that of PortValue's alternatives (Untyped = std::monostate).
enum class PortType { Untyped, Bool, Int, Double, String, Vector3 };
using PortValue = std::variant<std::monostate, bool, int, double, std::string, Eigen::Vector3d>;

template <class T>
constexpr PortType portTypeOf() {
  if constexpr (std::is_same_v<T, bool>)
    return PortType::Bool;
  else if constexpr (std::is_same_v<T, int>)
    return PortType::Int;
  else if constexpr (std::is_same_v<T, double>)
    return PortType::Double;
  else if constexpr (std::is_same_v<T, std::string>)
    return PortType::String;
  else if constexpr (std::is_same_v<T, Eigen::Vector3d>)
    return PortType::Vector3;
  else
    static_assert(sizeof(T) == 0, "port types: bool, int, double, std::string, Eigen::Vector3d");
}

// "bool", "int", "double", "std::string", "Eigen::Vector3d" (the type names of a TreeNodesModel).
inline const char* typeName(PortType t);
// A literal as written in the XML: bool true/false/1/0, int and double in C syntax, a 3-vector "x;y;z" (BT.CPP's
// separator; ',' is accepted too). nullopt if `text` is not one.
inline std::optional<PortValue> parseLiteral(PortType t, std::string_view text);
// The inverse of parseLiteral (shortest round-trip for doubles); "" for an unset value.
inline std::string formatValue(const PortValue& v);

struct Entry {
  PortType type = PortType::Untyped;  // Untyped until a port or set<T>() gives it a type
  PortValue value;                    // std::monostate until first written
  // A SubTree literal (`<SubTree ID="X" speed="0.3"/>`): kept as text and parsed when a port gives the entry
  // its type, at load time. `literal_line` is the SubTree's line, for the error.
  std::optional<std::string> literal;
  int literal_line = 0;
};

class Blackboard {
 public:
  explicit Blackboard(Blackboard* parent = nullptr) : parent_(parent) {}
  Blackboard(const Blackboard&) = delete;
  Blackboard& operator=(const Blackboard&) = delete;

  // Writes `key` (created with type T if new). Throws std::logic_error if the entry has another type (an int
  // is accepted into a double entry).
  template <class T>
  void set(std::string_view key, const T& v);
  // False if the key does not exist, is not set yet or has another type.
  template <class T>
  bool get(std::string_view key, T& out) const;
  template <class T>
  std::optional<T> get(std::string_view key) const {
    T v{};
    return get(key, v) ? std::optional<T>(v) : std::nullopt;
  }

  // The entry of `key` following remapping and auto-remapping; nullptr if none.
  const Entry* entry(std::string_view key) const;
  // The same, creating an untyped entry where BT.CPP would (in the parent scope when remapped).
  std::shared_ptr<Entry> getOrCreate(std::string_view key);
  std::vector<std::string> keys() const;  // the keys stored in this scope

  // Load time (SubTree instantiation).
  void addRemapping(std::string_view internal, std::string_view external) {
    remap_.emplace(std::string(internal), std::string(external));
  }
  void enableAutoRemapping(bool on) { autoremap_ = on; }
  void setLiteral(std::string_view key, std::string_view text, int line);  // local, never remapped (as v4)

 private:
  std::shared_ptr<Entry> find(std::string_view key) const;
  Blackboard* parent_;
  bool autoremap_ = false;
  std::map<std::string, std::shared_ptr<Entry>, std::less<>> storage_;  // transparent: string_view lookups
  std::map<std::string, std::string, std::less<>> remap_;               // internal key -> parent key
};

template <class T>
void Blackboard::set(std::string_view key, const T& v) {
  constexpr PortType type = portTypeOf<T>();
  Entry& e = *getOrCreate(key);
  if (e.type == PortType::Untyped) e.type = type;
  if constexpr (std::is_same_v<T, int>) {
    if (e.type == PortType::Double) {
      e.value = static_cast<double>(v);
      return;
    }
  }
  if (e.type != type) {
    throw std::logic_error("blackboard entry '" + std::string(key) + "' is " + typeName(e.type) + ", not " +
                           typeName(type));
  }
  if (T* p = std::get_if<T>(&e.value)) {
    *p = v;  // in place: a string keeps its capacity
  } else {
    e.value.template emplace<T>(v);
  }
}

template <class T>
bool Blackboard::get(std::string_view key, T& out) const {
  const Entry* e = entry(key);
  if (!e) return false;
  const T* p = std::get_if<T>(&e->value);
  if (!p) return false;
  out = *p;
  return true;
}

// ---- Literals and the blackboard, inline (run at load time or by the application) -------------------------

inline const char* typeName(PortType t) {
  switch (t) {
    case PortType::Untyped: return "untyped";
    case PortType::Bool: return "bool";
    case PortType::Int: return "int";
    case PortType::Double: return "double";
    case PortType::String: return "std::string";
    case PortType::Vector3: return "Eigen::Vector3d";
  }
  return "?";
}

namespace detail {

inline bool isPrivate(std::string_view key) { return !key.empty() && key[0] == '_'; }  // never auto-remapped

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

template <class T>
bool parseNumber(std::string_view s, T& out) {
  s = trim(s);
  if (s.size() > 1 && s.front() == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return !s.empty() && ec == std::errc() && end == s.data() + s.size();
}

}  // namespace detail

inline std::optional<PortValue> parseLiteral(PortType t, std::string_view text) {
  switch (t) {
    case PortType::Bool: {
      const std::string_view s = detail::trim(text);
      if (s == "true" || s == "True" || s == "TRUE" || s == "1") return PortValue(true);
      if (s == "false" || s == "False" || s == "FALSE" || s == "0") return PortValue(false);
      return std::nullopt;
    }
    case PortType::Int: {
      int v = 0;
      return detail::parseNumber(text, v) ? std::optional<PortValue>(v) : std::nullopt;
    }
    case PortType::Double: {
      double v = 0;
      return detail::parseNumber(text, v) ? std::optional<PortValue>(v) : std::nullopt;
    }
    case PortType::String: return PortValue(std::string(text));
    case PortType::Vector3: {
      const char sep = text.find(';') != std::string_view::npos ? ';' : ',';
      Eigen::Vector3d v;
      for (int i = 0; i < 3; ++i) {
        const size_t cut = text.find(sep);
        if ((cut == std::string_view::npos) != (i == 2) || !detail::parseNumber(text.substr(0, cut), v[i])) {
          return std::nullopt;
        }
        text = cut == std::string_view::npos ? std::string_view() : text.substr(cut + 1);
      }
      return PortValue(v);
    }
    case PortType::Untyped: break;
  }
  return std::nullopt;
}

inline std::string formatValue(const PortValue& v) {
  auto number = [](double x) {
    char buf[32];
    return std::string(buf, std::to_chars(buf, buf + sizeof buf, x).ptr);
  };
  switch (static_cast<PortType>(v.index())) {
    case PortType::Untyped: return "";
    case PortType::Bool: return std::get<bool>(v) ? "true" : "false";
    case PortType::Int: return std::to_string(std::get<int>(v));
    case PortType::Double: return number(std::get<double>(v));
    case PortType::String: return std::get<std::string>(v);
    case PortType::Vector3: {
      const Eigen::Vector3d& x = std::get<Eigen::Vector3d>(v);
      return number(x[0]) + ";" + number(x[1]) + ";" + number(x[2]);
    }
  }
  return "";
}

// Blackboard: BT.CPP blackboard.cpp's lookup rules.

inline std::shared_ptr<Entry> Blackboard::find(std::string_view key) const {
  if (const auto it = storage_.find(key); it != storage_.end()) return it->second;
  if (!parent_) return nullptr;
  if (const auto r = remap_.find(key); r != remap_.end()) return parent_->find(r->second);
  if (autoremap_ && !detail::isPrivate(key)) return parent_->find(key);  // '_' keys are private
  return nullptr;
}

inline const Entry* Blackboard::entry(std::string_view key) const { return find(key).get(); }

inline std::shared_ptr<Entry> Blackboard::getOrCreate(std::string_view key) {
  if (auto e = find(key)) return e;
  if (parent_) {  // created where BT.CPP's createEntryImpl creates it
    if (const auto r = remap_.find(key); r != remap_.end()) return parent_->getOrCreate(r->second);
    if (autoremap_ && !detail::isPrivate(key)) return parent_->getOrCreate(key);
  }
  return storage_.emplace(std::string(key), std::make_shared<Entry>()).first->second;
}

inline void Blackboard::setLiteral(std::string_view key, std::string_view text, int line) {
  auto e = std::make_shared<Entry>();
  e->literal = std::string(text);
  e->literal_line = line;
  storage_.insert_or_assign(std::string(key), std::move(e));
}

inline std::vector<std::string> Blackboard::keys() const {
  std::vector<std::string> out;
  for (const auto& [k, e] : storage_) out.push_back(k);
  return out;
}

}  // namespace sag::behavior

#include "robot/behavior/bt_xml.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/config.h"

namespace sag::behavior {

namespace {

// "{key}" -> key, "{=}" or "=" -> the port's own name (BT.CPP TreeNode::getRemappedKey).
bool blackboardKey(std::string_view text, std::string_view port, std::string& key) {
  text = detail::trim(text);
  if (text == "=" || text == "{=}") {
    key = port;
    return true;
  }
  if (text.size() < 3 || text.front() != '{' || text.back() != '}') return false;
  key = detail::trim(text.substr(1, text.size() - 2));
  return true;
}

std::string aType(PortType t) {  // "a double", "an int"
  const std::string name = typeName(t);
  return (name[0] == 'i' || name[0] == 'E' ? "an " : "a ") + name;
}

std::string portNames(const PortsList& ports) {
  if (ports.empty()) return " (it has no ports)";
  std::string s = " (its ports:";
  for (const auto& [name, p] : ports) s += " " + name;
  return s + ")";
}

int childCount(const tinyxml2::XMLElement* e) {
  int n = 0;
  for (auto* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) ++n;
  return n;
}

std::string v3Name(const std::string& id) {
  if (id == "SequenceStar") return "SequenceWithMemory";
  if (id == "RetryUntilSuccesful") return "RetryUntilSuccessful";  // sic, v3 < 3.7
  return id;
}

// XML 1.0 (2.5) forbids "--" inside a comment; tinyxml2 lets it pass, strict parsers (expat, libxml2, Groot2's
// Qt) reject the file: so do we. The first offending comment, or nullptr.
const tinyxml2::XMLComment* commentWithDoubleHyphen(const tinyxml2::XMLNode* n) {
  for (const tinyxml2::XMLNode* c = n->FirstChild(); c; c = c->NextSibling()) {
    const tinyxml2::XMLComment* com = c->ToComment();
    if (com && std::string_view(com->Value()).find("--") != std::string_view::npos) return com;
    if (const tinyxml2::XMLComment* inner = commentWithDoubleHyphen(c)) return inner;
  }
  return nullptr;
}

}  // namespace

const tinyxml2::XMLElement* TreeBuilder::parse(const std::string& xml, const std::string& source) {
  auto& doc = *docs_.emplace_back(std::make_unique<tinyxml2::XMLDocument>());
  sources_[&doc] = source;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) {
    throw InputError(source + ":" + std::to_string(doc.ErrorLineNum()) + ": malformed XML: " + doc.ErrorStr());
  }
  if (const tinyxml2::XMLComment* c = commentWithDoubleHyphen(&doc)) {
    throw InputError(source + ":" + std::to_string(c->GetLineNum()) +
                     ": malformed XML: '--' inside a comment (XML 1.0 forbids it; strict parsers reject the file)");
  }
  const El* root = doc.RootElement();
  if (!root || std::string_view(root->Name()) != "root") {
    throw InputError(source + ":" + std::to_string(root ? root->GetLineNum() : 1) + ": expected a <root> element");
  }
  return root;
}

void TreeBuilder::collect(const El* root, const std::string& source, int depth) {
  for (const El* c = root->FirstChildElement(); c; c = c->NextSiblingElement()) {
    const std::string_view tag = c->Name();
    if (tag == "BehaviorTree") {
      const char* id = c->Attribute("ID");
      const std::string key = id ? id : "BehaviorTree_" + std::to_string(trees_.size());  // as BT.CPP
      if (!trees_.emplace(key, c).second) fail(c, "a second <BehaviorTree ID=\"" + key + "\">");
    } else if (tag == "TreeNodesModel") {
      if (models_) fail(c, "only one <TreeNodesModel> is allowed");
      models_ = c;
    } else if (tag == "include") {
      include(c, source, depth);
    } else {
      fail(c, "unexpected <" + std::string(tag) + "> in <root> (<BehaviorTree>, <TreeNodesModel> or <include>)");
    }
  }
}

// BT.CPP v4 <include path="..."/>: another file's trees, its path relative to the including file's folder.
void TreeBuilder::include(const El* e, const std::string& source, int depth) {
  namespace fs = std::filesystem;
  const char* path = e->Attribute("path");
  if (e->Attribute("ros_pkg")) fail(e, "<include ros_pkg=...>: ROS packages are not supported, give a path");
  if (!path || !path[0]) fail(e, "<include> needs a path attribute");
  if (depth >= 16) fail(e, "<include> nested more than 16 deep");
  const fs::path file = fs::path(path).is_absolute() ? fs::path(path) : fs::path(source).parent_path() / path;
  std::error_code ec;
  const fs::path canon = fs::canonical(file, ec);
  if (ec) fail(e, "<include path=\"" + std::string(path) + "\">: no such file " + file.string());
  if (!included_.insert(canon.string()).second) fail(e, "<include path=\"" + std::string(path) + "\">: included twice (or a cycle)");
  std::ifstream in(canon);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) fail(e, "<include path=\"" + std::string(path) + "\">: cannot read " + canon.string());
  const El* root = parse(text.str(), file.string());
  const char* format = root->Attribute("BTCPP_format");
  if ((format ? std::string_view(format) == "3" : true) != v3_) {
    fail(root, "BTCPP_format differs from the including file's (" + std::string(v3_ ? "3" : "4") + ")");
  }
  collect(root, file.string(), depth + 1);
}

Tree TreeBuilder::build(const std::string& xml) {
  const El* root = parse(xml, source_);
  included_.insert(source_);
  {
    std::error_code ec;
    const auto canon = std::filesystem::canonical(source_, ec);
    if (!ec) included_.insert(canon.string());
  }
  const char* format = root->Attribute("BTCPP_format");
  v3_ = !format || std::string_view(format) == "3";
  if (!v3_ && std::string_view(format) != "4")
    fail(root, "BTCPP_format=\"" + std::string(format) + "\": expected 3 or 4");
  collect(root, source_, 0);
  const El* models = models_;
  if (trees_.empty()) fail(root, "no <BehaviorTree> in <root>");
  if (models) readModels(models);

  std::string main;
  if (!main_override_.empty()) {
    main = main_override_;
    if (!trees_.count(main)) fail(root, "no <BehaviorTree ID=\"" + main + "\"> to run as the main tree");
  } else if (const char* m = root->Attribute("main_tree_to_execute")) {
    main = m;
    if (!trees_.count(main)) fail(root, "main_tree_to_execute=\"" + main + "\": no <BehaviorTree ID=\"" + main + "\">");
  } else if (trees_.size() == 1) {
    main = trees_.begin()->first;
  } else {
    fail(root, "several <BehaviorTree>s and no main_tree_to_execute=\"...\" in <root>");
  }

  Tree t;
  t.blackboards_.push_back(std::make_unique<Blackboard>());
  used_.insert(main);
  buildTree(t, main, *t.blackboards_.front(), "");
  // The trees the main one does not use are checked too (BT.CPP's VerifyXML checks every tree).
  for (const auto& [id, e] : trees_) {
    if (used_.count(id)) continue;
    Tree scratch;
    scratch.blackboards_.push_back(std::make_unique<Blackboard>());
    used_.insert(id);
    buildTree(scratch, id, *scratch.blackboards_.front(), "");
  }
  return t;
}

// <TreeNodesModel> is for Groot2; here it is checked against the registered nodes (it must describe the C++
// nodes exactly) and its SubTree ports give defaults and required remappings, as in BT.CPP.
void TreeBuilder::readModels(const El* models) {
  static const std::map<std::string_view, PortDirection> directions = {{"input_port", PortDirection::Input},
                                                                       {"output_port", PortDirection::Output},
                                                                       {"inout_port", PortDirection::InOut}};
  for (const El* m = models->FirstChildElement(); m; m = m->NextSiblingElement()) {
    const std::string tag = m->Name();
    const char* idv = m->Attribute("ID");
    if (!idv) fail(m, "<TreeNodesModel>: <" + tag + "> needs an ID attribute");
    const std::string id = idv;
    const NodeManifest* reg = tag == "SubTree" ? nullptr : f_.manifest(id);
    if (tag == "SubTree") {
      if (!trees_.count(id)) fail(m, "<TreeNodesModel>: SubTree '" + id + "' has no <BehaviorTree ID=\"" + id + "\">");
      subtree_models_[id];  // declared, maybe without ports
    } else if (tag != "Action" && tag != "Condition" && tag != "Control" && tag != "Decorator") {
      fail(m, "<TreeNodesModel>: unexpected <" + tag + ">");
    } else if (!reg) {
      fail(m, "<TreeNodesModel>: node '" + id + "' is not registered");
    } else if (tag != toString(reg->kind)) {
      fail(m, "<TreeNodesModel>: node '" + id + "' is declared a " + tag + " but registered as " + toString(reg->kind));
    }
    std::set<std::string> declared;
    for (const El* p = m->FirstChildElement(); p; p = p->NextSiblingElement()) {
      const auto dir = directions.find(p->Name());
      const char* name = p->Attribute("name");
      if (dir == directions.end() || !name)
        fail(p, "<TreeNodesModel>: " + id + ": expected <input_port name=...> etc.");
      if (!reg) {
        const char* def = p->Attribute("default");
        subtree_models_[id][name] = def ? std::optional<std::string>(def) : std::nullopt;
        continue;
      }
      const auto it = reg->ports.find(name);
      if (it == reg->ports.end())
        fail(p, "<TreeNodesModel>: node '" + id + "' has no port '" + name + "'" + portNames(reg->ports));
      if (it->second.direction != dir->second) {
        fail(p, "<TreeNodesModel>: port '" + std::string(name) + "' of '" + id + "' is an " +
                    portElement(it->second.direction));
      }
      const char* type = p->Attribute("type");
      if (type && std::string_view(type) != typeName(it->second.type)) {
        fail(p, "<TreeNodesModel>: port '" + std::string(name) + "' of '" + id + "' is " + typeName(it->second.type) +
                    ", not " + type);
      }
      declared.insert(name);
    }
    if (reg) {
      for (const auto& [name, p] : reg->ports) {
        if (!declared.count(name)) fail(m, "<TreeNodesModel>: node '" + id + "' lacks its port '" + name + "'");
      }
    }
  }
}

TreeNode* TreeBuilder::buildTree(Tree& t, const std::string& id, Blackboard& bb, const std::string& prefix) {
  const El* bt = trees_.find(id)->second;
  if (childCount(bt) != 1) fail(bt, "<BehaviorTree ID=\"" + id + "\"> must hold exactly one root node");
  expanding_.push_back(id);
  TreeNode* root = buildNode(t, bt->FirstChildElement(), bb, prefix);
  expanding_.pop_back();
  return root;
}

NodeConfig TreeBuilder::config(Tree& t, const El* e, const std::string& id, const std::string& name,
                               const std::string& prefix, Blackboard& bb) const {
  NodeConfig c;
  c.registration_id = id;
  c.uid = static_cast<std::uint16_t>(t.nodes_.size() + 1);
  c.path = prefix + name + (name == id ? "::" + std::to_string(c.uid) : "");  // unique even when unnamed
  c.line = e->GetLineNum();
  c.blackboard = &bb;
  c.context = t.ctx_.get();
  return c;
}

TreeNode* TreeBuilder::buildNode(Tree& t, const El* e, Blackboard& bb, const std::string& prefix) {
  const Nested nested(*this, e);
  const std::string tag = e->Name();
  if (tag == "SubTree" || (v3_ && tag == "SubTreePlus")) return buildSubTree(t, e, bb, prefix);
  const bool explicit_form = tag == "Action" || tag == "Condition" || tag == "Control" || tag == "Decorator";
  std::string id = tag;
  if (explicit_form) {  // v3: <Action ID="X"/>
    const char* v = e->Attribute("ID");
    if (!v) fail(e, "<" + tag + "> needs an ID attribute");
    id = v;
  }
  if (v3_) id = v3Name(id);
  const char* name_attr = e->Attribute("name");
  const std::string name = name_attr ? name_attr : id;
  const std::string who = "node '" + name + "' (" + id + "): ";
  const NodeManifest* m = f_.manifest(id);
  if (!m) fail(e, who + "unknown node ID '" + id + "' (neither built in nor registered)");

  const int n = childCount(e);
  if (m->kind == NodeKind::Control && n == 0) fail(e, who + "a control node needs at least one child");
  if (m->kind == NodeKind::Decorator && n != 1)
    fail(e, who + "a decorator needs exactly one child, not " + std::to_string(n));
  if ((m->kind == NodeKind::Action || m->kind == NodeKind::Condition) && n != 0) {
    fail(e, who + "a leaf node cannot have children (" + std::to_string(n) + " given)");
  }

  std::map<std::string, std::string, std::less<>> given;
  for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
    std::string key = a->Name();
    if (key == "name" || (explicit_form && key == "ID") || key == "_description") continue;
    if (v3_ && id == "Parallel" && key == "success_threshold") key = "success_count";
    if (v3_ && id == "Parallel" && key == "failure_threshold") key = "failure_count";
    if (!m->ports.count(key)) fail(e, who + "attribute '" + key + "' is not a port of " + id + portNames(m->ports));
    given[key] = a->Value();
  }
  NodeConfig c = config(t, e, id, name, prefix, bb);
  for (const auto& [port, info] : m->ports) {  // sorted by name, as findPort needs
    const auto g = given.find(port);
    if (g == given.end() && !info.has_default) fail(e, who + "missing required port '" + port + "'");
    c.ports.push_back(bind(e, who, port, info, g != given.end() ? g->second : info.default_text, bb));
  }

  TreeNode* node = t.nodes_.emplace_back(f_.instantiate(id, name, c)).get();
  for (const El* ce = e->FirstChildElement(); ce; ce = ce->NextSiblingElement()) {
    TreeNode* child = buildNode(t, ce, bb, prefix);
    if (auto* control = dynamic_cast<ControlNode*>(node)) {
      control->addChild(child);
    } else if (auto* decorator = dynamic_cast<DecoratorNode*>(node)) {
      decorator->setChild(child);
    } else {
      throw std::logic_error("node '" + id + "' is registered as a " + toString(m->kind) + " but is not one in C++");
    }
  }
  return node;
}

// Literals are parsed to the port's type now; a {key} is resolved to its entry, which takes the port's type.
PortBinding TreeBuilder::bind(const El* e, const std::string& who, const std::string& port, const PortInfo& info,
                              const std::string& text, Blackboard& bb) const {
  PortBinding b{port, info.direction, info.type, text, nullptr, {}};
  std::string key;
  if (info.type == PortType::Untyped) {  // any type (BT.CPP's AnyTypeAllowed): the entry keeps its own
    if (blackboardKey(text, port, key)) b.entry = bb.getOrCreate(key).get();
    return b;  // a literal is kept as text
  }
  if (blackboardKey(text, port, key)) {
    Entry& entry = *bb.getOrCreate(key);
    if (entry.type == PortType::Untyped && entry.literal) {  // a SubTree literal: typed by its first reader
      auto v = parseLiteral(info.type, *entry.literal);
      if (!v) {
        throw InputError(source_ + ":" + std::to_string(entry.literal_line) + ": SubTree port '" + key + "': '" +
                         *entry.literal + "' is not " + aType(info.type) + " (as " + who + "port '" + port +
                         "' at line " + std::to_string(e->GetLineNum()) + " reads it)");
      }
      entry.value = std::move(*v);
      entry.literal.reset();
    }
    if (entry.type == PortType::Untyped) entry.type = info.type;
    if (entry.type != info.type) {
      fail(e, who + "port '" + port + "' is " + typeName(info.type) + " but blackboard entry {" + key +
                  "} is already " + typeName(entry.type));
    }
    b.entry = &entry;
    return b;
  }
  if (info.direction == PortDirection::Output)
    fail(e, who + "output port '" + port + "' needs a {key}, not '" + text + "'");
  auto v = parseLiteral(info.type, text);
  if (!v) fail(e, who + "port '" + port + "': '" + text + "' is not " + aType(info.type));
  b.literal = std::move(*v);
  return b;
}

// v4 <SubTree> and v3 <SubTreePlus>: child="{parent_key}" remaps, child="literal" sets, _autoremap forwards
// every other key; v3 <SubTree>: child="parent_key" remaps, __shared_blackboard="true" shares the parent's.
TreeNode* TreeBuilder::buildSubTree(Tree& t, const El* e, Blackboard& bb, const std::string& prefix) {
  const std::string tag = e->Name();
  const char* idv = e->Attribute("ID");
  if (!idv) fail(e, "<" + tag + "> needs an ID attribute");
  const std::string id = idv;
  const char* name_attr = e->Attribute("name");
  const std::string name = name_attr ? name_attr : id;
  const std::string who = "node '" + name + "' (" + tag + " " + id + "): ";
  if (childCount(e) != 0) fail(e, who + "a SubTree cannot have children");
  if (!trees_.count(id)) fail(e, who + "unknown SubTree ID '" + id + "' (no <BehaviorTree ID=\"" + id + "\">)");
  if (std::find(expanding_.begin(), expanding_.end(), id) != expanding_.end()) {
    std::string chain;
    for (const auto& s : expanding_) chain += s + " -> ";
    fail(e, who + "recursive SubTree: " + chain + id);
  }

  const bool classic_v3 = v3_ && tag == "SubTree";
  bool shared = false, autoremap = false;
  std::map<std::string, std::string, std::less<>> remaps;
  for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
    const std::string key = a->Name();
    if (key == "ID" || key == "name" || key == "_description") continue;
    const bool flag = classic_v3 ? key == "__shared_blackboard" : key == (v3_ ? "__autoremap" : "_autoremap");
    if (flag) {
      const auto v = parseLiteral(PortType::Bool, a->Value());
      if (!v) fail(e, who + key + "=\"" + a->Value() + "\": expected true or false");
      (classic_v3 ? shared : autoremap) = std::get<bool>(*v);
    } else if (key.starts_with('_')) {
      fail(e, who + "attribute '" + key + "' is not supported");
    } else {
      remaps[key] = a->Value();
    }
  }
  if (const auto model = subtree_models_.find(id); model != subtree_models_.end() && !autoremap && !shared) {
    for (const auto& [port, def] : model->second) {
      if (remaps.count(port)) continue;
      if (!def) fail(e, who + "missing required port '" + port + "' (declared in <TreeNodesModel>)");
      remaps[port] = *def;
    }
  }

  Blackboard* inner = &bb;
  if (!shared) {
    inner = t.blackboards_.emplace_back(std::make_unique<Blackboard>(&bb)).get();
    inner->enableAutoRemapping(autoremap);
  }
  NodeConfig c = config(t, e, "SubTree", name, prefix, bb);
  if (name == id) c.path = prefix + id + "::" + std::to_string(c.uid);
  c.subtree_id = id;
  for (const auto& [port, value] : remaps) {
    c.ports.push_back(PortBinding{port, PortDirection::InOut, PortType::Untyped, value, nullptr, {}});
    if (shared) continue;  // v3 ignores remappings of a shared blackboard
    std::string key;
    if (blackboardKey(value, port, key)) {
      inner->addRemapping(port, key);
    } else if (classic_v3) {
      inner->addRemapping(port, detail::trim(value));  // v3: the value names the parent's key
    } else {
      inner->setLiteral(port, value, e->GetLineNum());
    }
  }
  auto* node = static_cast<DecoratorNode*>(t.nodes_.emplace_back(detail::makeSubTreeNode(name, c)).get());
  used_.insert(id);
  node->setChild(buildTree(t, id, *inner, c.path + "/"));
  return node;
}

}  // namespace sag::behavior

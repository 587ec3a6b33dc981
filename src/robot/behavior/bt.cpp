#include "robot/behavior/bt.h"

#include <tinyxml2.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "common/config.h"
#include "robot/behavior/bt_xml.h"

namespace sag::behavior {

const char* toString(Status s) {
  switch (s) {
    case Status::Idle: return "IDLE";
    case Status::Running: return "RUNNING";
    case Status::Success: return "SUCCESS";
    case Status::Failure: return "FAILURE";
    case Status::Skipped: return "SKIPPED";
  }
  return "?";
}

const char* toString(NodeKind k) {
  switch (k) {
    case NodeKind::Action: return "Action";
    case NodeKind::Condition: return "Condition";
    case NodeKind::Control: return "Control";
    case NodeKind::Decorator: return "Decorator";
    case NodeKind::SubTree: return "SubTree";
  }
  return "?";
}

// ---- Factory --------------------------------------------------------------------------------------------

Factory::Factory() {
  registering_builtins_ = true;
  detail::registerBuiltinNodes(*this);
  detail::registerV4Nodes(*this);
  registering_builtins_ = false;
}

void Factory::registerBuilder(NodeManifest m, NodeBuilder b) {
  static const std::set<std::string, std::less<>> reserved = {"SubTree", "SubTreePlus", "Action",       "Condition",
                                                              "Control", "Decorator",   "BehaviorTree", "root"};
  if (m.id.empty() || reserved.count(m.id) || nodes_.count(m.id)) {
    throw std::logic_error("node ID '" + m.id + "' is reserved or already registered");
  }
  m.builtin = registering_builtins_;
  const std::string id = m.id;
  nodes_.emplace(id, Registered{std::move(m), std::move(b)});
}

const NodeManifest* Factory::manifest(std::string_view id) const {
  const auto it = nodes_.find(id);
  return it == nodes_.end() ? nullptr : &it->second.manifest;
}

std::unique_ptr<TreeNode> Factory::instantiate(std::string_view id, const std::string& name,
                                               const NodeConfig& c) const {
  return nodes_.find(id)->second.build(name, c);
}

std::string Factory::treeNodesModelXml() const {
  tinyxml2::XMLDocument doc;
  tinyxml2::XMLElement* root = doc.NewElement("root");
  root->SetAttribute("BTCPP_format", "4");
  doc.InsertFirstChild(root);
  tinyxml2::XMLElement* models = doc.NewElement("TreeNodesModel");
  root->InsertEndChild(models);
  for (const auto& [id, r] : nodes_) {  // sorted by ID, ports by name: a stable file
    if (r.manifest.builtin) continue;
    tinyxml2::XMLElement* node = doc.NewElement(toString(r.manifest.kind));
    node->SetAttribute("ID", id.c_str());
    for (const auto& [name, p] : r.manifest.ports) {
      tinyxml2::XMLElement* port = doc.NewElement(portElement(p.direction));
      port->SetAttribute("name", name.c_str());
      port->SetAttribute("type", typeName(p.type));
      if (p.has_default) port->SetAttribute("default", p.default_text.c_str());
      if (!p.description.empty()) port->SetText(p.description.c_str());
      node->InsertEndChild(port);
    }
    models->InsertEndChild(node);
  }
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

Tree Factory::createTreeFromText(const std::string& xml, const std::string& source,
                                 const std::string& main_tree) const {
  return Tree::fromXml(xml, *this, source, main_tree);
}
Tree Factory::createTreeFromFile(const std::string& path, const std::string& main_tree) const {
  return Tree::fromFile(path, *this, main_tree);
}


// ---- Tree -----------------------------------------------------------------------------------------------

Tree::Tree() : ctx_(std::make_unique<TreeContext>()) {}
Tree::Tree(Tree&&) noexcept = default;
Tree& Tree::operator=(Tree&& o) noexcept {
  if (this != &o) {
    haltSilently();
    nodes_.clear();
    blackboards_ = std::move(o.blackboards_);
    ctx_ = std::move(o.ctx_);
    nodes_ = std::move(o.nodes_);
  }
  return *this;
}
Tree::~Tree() { haltSilently(); }

void Tree::haltSilently() {
  if (nodes_.empty()) return;  // moved from
  ctx_->observer = nullptr;    // what the observer writes to may be gone already
  haltTree();
}

Tree Tree::fromXml(const std::string& xml, const Factory& f, const std::string& source, const std::string& main_tree) {
  return TreeBuilder(f, source, main_tree).build(xml);
}

Tree Tree::fromFile(const std::string& path, const Factory& f, const std::string& main_tree) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open file");
  std::stringstream text;
  text << in.rdbuf();
  return fromXml(text.str(), f, path, main_tree);
}

Status Tree::tick(double now_s, bool again_if_woken) {
  ctx_->now_s = now_s;
  ctx_->wake_up = false;
  Status s = root().executeTick();
  while (again_if_woken && s == Status::Running && ctx_->wake_up) {
    ctx_->wake_up = false;
    s = root().executeTick();
  }
  if (completed(s)) root().resetStatus();  // as BT.CPP's tickRoot: the next tick starts afresh
  return s;
}

void Tree::haltTree() {
  for (auto& n : nodes_) n->haltNode();  // parents first: they halt their running children
}

namespace {
void outlineNode(const TreeNode& n, int depth, std::string& out) {
  out.append(2 * depth, ' ');
  out += n.kind() == NodeKind::SubTree ? "SubTree[" + n.config().subtree_id + "]" : n.registrationID();
  out += " \"" + n.name() + "\"";
  for (const PortBinding& b : n.config().ports) out += " " + b.name + "=" + b.text;
  out += "\n";
  for (const TreeNode* c : n.children()) outlineNode(*c, depth + 1, out);
}
}  // namespace

std::string Tree::outline() const {
  std::string out;
  outlineNode(root(), 0, out);
  return out;
}

}  // namespace sag::behavior

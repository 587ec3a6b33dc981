// The XML loader of the behaviour trees (BT.CPP xml_parsing.cpp), shared by bt.cpp (Tree::fromXml) and
// bt_xml.cpp (its definitions). Internal to src/robot/behavior/.
#pragma once

#include <tinyxml2.h>

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/config.h"
#include "robot/behavior/bt.h"

namespace sag::behavior {

// The <TreeNodesModel> element of a port's direction.
inline const char* portElement(PortDirection d) {
  return d == PortDirection::Input ? "input_port" : d == PortDirection::Output ? "output_port" : "inout_port";
}

// ---- XML loader (BT.CPP xml_parsing.cpp: VerifyXML, createNodeFromXML, recursivelyCreateSubtree) ---------

class TreeBuilder {
 public:
  TreeBuilder(const Factory& f, const std::string& source, const std::string& main_tree)
      : f_(f), source_(source), main_override_(main_tree) {}
  Tree build(const std::string& xml);

 private:
  using El = tinyxml2::XMLElement;
  // The file of an element (the main file or one it includes).
  const std::string& sourceOf(const tinyxml2::XMLNode* n) const {
    const auto it = sources_.find(n->GetDocument());
    return it != sources_.end() ? it->second : source_;
  }
  [[noreturn]] void fail(const El* e, const std::string& what) const {
    throw InputError(sourceOf(e) + ":" + std::to_string(e->GetLineNum()) + ": " + what);
  }
  // Parses `xml` (the text of `source`) into a document kept for the build; returns its <root>.
  const El* parse(const std::string& xml, const std::string& source);
  // The <BehaviorTree>s and the <TreeNodesModel> of a <root>, and those of the files it <include>s.
  void collect(const El* root, const std::string& source, int depth);
  void include(const El* e, const std::string& source, int depth);
  void readModels(const El* models);
  TreeNode* buildTree(Tree& t, const std::string& id, Blackboard& bb, const std::string& prefix);
  TreeNode* buildNode(Tree& t, const El* e, Blackboard& bb, const std::string& prefix);
  TreeNode* buildSubTree(Tree& t, const El* e, Blackboard& bb, const std::string& prefix);
  PortBinding bind(const El* e, const std::string& who, const std::string& port, const PortInfo& info,
                   const std::string& text, Blackboard& bb) const;
  NodeConfig config(Tree& t, const El* e, const std::string& id, const std::string& name, const std::string& prefix,
                    Blackboard& bb) const;

  const Factory& f_;
  const std::string& source_;
  std::vector<std::unique_ptr<tinyxml2::XMLDocument>> docs_;  // the main file's and the included ones
  std::map<const tinyxml2::XMLDocument*, std::string> sources_;
  std::set<std::string> included_;  // canonical paths, against include cycles
  const El* models_ = nullptr;
  const std::string& main_override_;  // the tree to run instead of main_tree_to_execute ("": the file's)
  bool v3_ = false;
  std::map<std::string, const El*, std::less<>> trees_;
  std::map<std::string, std::map<std::string, std::optional<std::string>>, std::less<>> subtree_models_;
  std::vector<std::string> expanding_;  // SubTree IDs on the way down, for the recursion check
  std::set<std::string, std::less<>> used_;
  // Bounds on what a file may expand to (SubTrees that each use another one several times grow exponentially)
  // and on the nesting (the loader recurses): errors, not an exhausted memory or stack.
  static constexpr size_t kMaxNodes = 10000;
  static constexpr int kMaxDepth = 256;
  size_t built_ = 0;  // nodes instantiated so far, the unused trees' included
  int depth_ = 0;
  struct Nested {
    Nested(TreeBuilder& b, const El* e) : b_(b) {
      if (++b_.built_ > kMaxNodes) {
        b_.fail(e, "more than " + std::to_string(kMaxNodes) + " nodes with every SubTree expanded");
      }
      if (++b_.depth_ > kMaxDepth) {
        b_.fail(e, "nodes nested more than " + std::to_string(kMaxDepth) + " deep with every SubTree expanded");
      }
    }
    ~Nested() { --b_.depth_; }
    TreeBuilder& b_;
  };
};

}  // namespace sag::behavior

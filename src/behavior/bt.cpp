#include "behavior/bt.h"

#include <set>
#include <stdexcept>

#include <tinyxml2.h>

#include "common/config.h"

namespace sag::behavior {

const char* toString(Status s) {
  switch (s) {
    case Status::Idle: return "IDLE";
    case Status::Running: return "RUNNING";
    case Status::Success: return "SUCCESS";
    case Status::Failure: return "FAILURE";
  }
  return "?";
}

// ---- Node -----------------------------------------------------------------------------------------

void Node::setStatus(Status s) {
  if (s == status_) return;
  const Status prev = status_;
  status_ = s;
  if (observer && *observer) (*observer)(*this, prev, s);
}

Status Node::tick() {
  const Status s = onTick();
  setStatus(s);
  return s;
}

void Node::halt() {
  onHalt();  // every node resets its own state (a SequenceStar after a failure, too)
  haltChildren();
  setStatus(Status::Idle);
}

void Node::haltChildren(size_t from) {
  for (size_t i = from; i < children_.size(); ++i) children_[i]->halt();
}

Status StatefulActionNode::onTick() {
  const Status s = started_ ? onRunning() : onStart();
  started_ = s == Status::Running;
  return s;
}

void StatefulActionNode::onHalt() {
  if (started_) onHalted();
  started_ = false;
}

// ---- Controls -------------------------------------------------------------------------------------

namespace {

class Sequence : public Node {
 public:
  Sequence(std::string n, bool reset_on_failure) : Node(std::move(n)), reset_on_failure_(reset_on_failure) {}

 protected:
  Status onTick() override {
    while (idx_ < children_.size()) {
      const Status s = children_[idx_]->tick();
      if (s == Status::Running) return Status::Running;
      if (s == Status::Failure) {
        if (reset_on_failure_) {  // Sequence: restart; SequenceStar: tick the failed child again next time
          haltChildren();
          idx_ = 0;
        } else {
          haltChildren(idx_);
        }
        return Status::Failure;
      }
      ++idx_;
    }
    haltChildren();
    idx_ = 0;
    return Status::Success;
  }
  void onHalt() override { idx_ = 0; }

 private:
  bool reset_on_failure_;
  size_t idx_ = 0;
};

class Fallback : public Node {
 public:
  using Node::Node;

 protected:
  Status onTick() override {
    while (idx_ < children_.size()) {
      const Status s = children_[idx_]->tick();
      if (s == Status::Running) return Status::Running;
      if (s == Status::Success) {
        haltChildren();
        idx_ = 0;
        return Status::Success;
      }
      ++idx_;
    }
    haltChildren();
    idx_ = 0;
    return Status::Failure;
  }
  void onHalt() override { idx_ = 0; }

 private:
  size_t idx_ = 0;
};

// Re-ticks from the first child every tick; `stop` is the status that ends the loop (Failure for a sequence,
// Success for a fallback), the other one moves on.
class Reactive : public Node {
 public:
  Reactive(std::string n, Status stop) : Node(std::move(n)), stop_(stop) {}

 protected:
  Status onTick() override {
    for (size_t i = 0; i < children_.size(); ++i) {
      const Status s = children_[i]->tick();
      if (s == Status::Running) {
        haltChildren(i + 1);  // a later child that was running is interrupted
        return Status::Running;
      }
      if (s == stop_) {
        haltChildren();
        return stop_;
      }
    }
    haltChildren();
    return stop_ == Status::Failure ? Status::Success : Status::Failure;
  }

 private:
  Status stop_;
};

class Parallel : public Node {
 public:
  Parallel(std::string n, int success_threshold, int failure_threshold)
      : Node(std::move(n)), success_(success_threshold), failure_(failure_threshold) {}

 protected:
  Status onTick() override {
    const int n = static_cast<int>(children_.size());
    const int need_success = success_ < 0 ? n + success_ + 1 : success_;  // -1: all of them
    const int need_failure = failure_ < 0 ? n + failure_ + 1 : failure_;
    if (done_.size() != children_.size()) done_.assign(children_.size(), Status::Idle);
    int successes = 0, failures = 0;
    for (size_t i = 0; i < children_.size(); ++i) {
      if (done_[i] == Status::Idle) {
        const Status s = children_[i]->tick();
        if (s != Status::Running) done_[i] = s;
      }
      successes += done_[i] == Status::Success;
      failures += done_[i] == Status::Failure;
    }
    if (successes >= need_success || failures >= need_failure || successes + failures == n) {
      const Status out = successes >= need_success ? Status::Success : Status::Failure;
      haltChildren();
      done_.assign(children_.size(), Status::Idle);
      return out;
    }
    return Status::Running;
  }
  void onHalt() override { done_.assign(children_.size(), Status::Idle); }

 private:
  int success_, failure_;
  std::vector<Status> done_;
};

// ---- Decorators -----------------------------------------------------------------------------------

class Inverter : public Node {
 public:
  using Node::Node;

 protected:
  Status onTick() override {
    const Status s = children_[0]->tick();
    if (s == Status::Running) return s;
    children_[0]->halt();
    return s == Status::Success ? Status::Failure : Status::Success;
  }
};

class Force : public Node {
 public:
  Force(std::string n, Status forced) : Node(std::move(n)), forced_(forced) {}

 protected:
  Status onTick() override {
    const Status s = children_[0]->tick();
    if (s == Status::Running) return s;
    children_[0]->halt();
    return forced_;
  }

 private:
  Status forced_;
};

// RetryUntilSuccessful (on = Failure) and Repeat (on = Success): run the child up to `count` times within
// one tick while it finishes with `on`.
class Loop : public Node {
 public:
  Loop(std::string n, int count, Status on) : Node(std::move(n)), count_(count), on_(on) {}

 protected:
  Status onTick() override {
    while (done_ < count_) {
      const Status s = children_[0]->tick();
      if (s == Status::Running) return s;
      children_[0]->halt();
      if (s != on_) {  // Retry: a success ends it; Repeat: a failure ends it
        done_ = 0;
        return s;
      }
      ++done_;
    }
    done_ = 0;
    return on_;  // Retry: all attempts failed; Repeat: all cycles succeeded
  }
  void onHalt() override { done_ = 0; }

 private:
  int count_, done_ = 0;
  Status on_;
};

int intAttr(const Attributes& a, const std::string& key, int fallback) {
  const auto it = a.find(key);
  if (it == a.end()) return fallback;
  size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(it->second, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != it->second.size()) throw std::invalid_argument("attribute '" + key + "': expected an integer");
  return v;
}

}  // namespace

Factory::Factory() {
  registerBuilder("Sequence", NodeKind::Control, [](const std::string& n, const Attributes&) {
    return std::make_unique<Sequence>(n, true);
  });
  registerBuilder("SequenceStar", NodeKind::Control, [](const std::string& n, const Attributes&) {
    return std::make_unique<Sequence>(n, false);
  });
  registerBuilder("ReactiveSequence", NodeKind::Control, [](const std::string& n, const Attributes&) {
    return std::make_unique<Reactive>(n, Status::Failure);
  });
  registerBuilder("Fallback", NodeKind::Control,
                  [](const std::string& n, const Attributes&) { return std::make_unique<Fallback>(n); });
  registerBuilder("ReactiveFallback", NodeKind::Control, [](const std::string& n, const Attributes&) {
    return std::make_unique<Reactive>(n, Status::Success);
  });
  registerBuilder("Parallel", NodeKind::Control, [](const std::string& n, const Attributes& a) {
    return std::make_unique<Parallel>(n, intAttr(a, "success_threshold", -1), intAttr(a, "failure_threshold", 1));
  });
  registerBuilder("Inverter", NodeKind::Decorator,
                  [](const std::string& n, const Attributes&) { return std::make_unique<Inverter>(n); });
  registerBuilder("ForceSuccess", NodeKind::Decorator, [](const std::string& n, const Attributes&) {
    return std::make_unique<Force>(n, Status::Success);
  });
  registerBuilder("ForceFailure", NodeKind::Decorator, [](const std::string& n, const Attributes&) {
    return std::make_unique<Force>(n, Status::Failure);
  });
  registerBuilder("RetryUntilSuccessful", NodeKind::Decorator, [](const std::string& n, const Attributes& a) {
    return std::make_unique<Loop>(n, intAttr(a, "num_attempts", 1), Status::Failure);
  });
  registerBuilder("Repeat", NodeKind::Decorator, [](const std::string& n, const Attributes& a) {
    return std::make_unique<Loop>(n, intAttr(a, "num_cycles", 1), Status::Success);
  });
}

std::unique_ptr<Node> Factory::create(const std::string& id, const std::string& name, const Attributes& a) const {
  return builders_.at(id).build(name, a);
}

// ---- XML ------------------------------------------------------------------------------------------

namespace {

struct Parser {
  const Factory& f;
  const std::string& source;
  std::map<std::string, const tinyxml2::XMLElement*> trees;
  std::set<std::string> expanding;  // SubTree cycle detection

  [[noreturn]] void fail(const tinyxml2::XMLElement* e, const std::string& what) const {
    throw InputError(source + ":" + std::to_string(e->GetLineNum()) + ": " + what);
  }

  std::unique_ptr<Node> build(const tinyxml2::XMLElement* e) {
    std::string id = e->Name();
    if (id == "Action" || id == "Condition" || id == "Control" || id == "Decorator") {  // <Action ID="X"/>
      const char* v = e->Attribute("ID");
      if (!v) fail(e, "<" + id + "> needs an ID attribute");
      id = v;
    }
    if (id == "SubTree") {
      const char* v = e->Attribute("ID");
      if (!v) fail(e, "<SubTree> needs an ID attribute");
      const auto it = trees.find(v);
      if (it == trees.end()) fail(e, "SubTree '" + std::string(v) + "': no <BehaviorTree ID=\"" + v + "\">");
      if (!expanding.insert(v).second) fail(e, "SubTree '" + std::string(v) + "' includes itself");
      auto sub = buildTree(it->second);
      expanding.erase(v);
      return sub;
    }
    if (!f.has(id)) fail(e, "unknown node '" + id + "' (not a built-in control/decorator nor a registered node)");
    Attributes attrs;
    for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a; a = a->Next()) attrs[a->Name()] = a->Value();
    const std::string name = attrs.count("name") ? attrs["name"] : id;
    std::unique_ptr<Node> node;
    try {
      node = f.create(id, name, attrs);
    } catch (const std::invalid_argument& err) {
      fail(e, "node '" + name + "': " + err.what());
    }
    int n = 0;
    for (const tinyxml2::XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      node->addChild(build(c));
      ++n;
    }
    const NodeKind kind = f.kind(id);
    if (kind == NodeKind::Control && n == 0) fail(e, "control node '" + name + "' has no children");
    if (kind == NodeKind::Decorator && n != 1) fail(e, "decorator '" + name + "' needs exactly one child");
    if (kind == NodeKind::Leaf && n != 0) fail(e, "leaf node '" + name + "' cannot have children");
    return node;
  }

  std::unique_ptr<Node> buildTree(const tinyxml2::XMLElement* bt) {
    const tinyxml2::XMLElement* first = bt->FirstChildElement();
    if (!first || first->NextSiblingElement()) fail(bt, "a <BehaviorTree> holds exactly one root node");
    return build(first);
  }
};

}  // namespace

Tree Tree::fromXml(const std::string& xml, const Factory& f, const std::string& source) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) {
    throw InputError(source + ":" + std::to_string(doc.ErrorLineNum()) + ": malformed XML: " + doc.ErrorStr());
  }
  const tinyxml2::XMLElement* root = doc.FirstChildElement("root");
  if (!root) throw InputError(source + ": expected a <root> element (BehaviorTree.CPP v3 format)");
  Parser p{f, source, {}, {}};
  for (const tinyxml2::XMLElement* bt = root->FirstChildElement("BehaviorTree"); bt;
       bt = bt->NextSiblingElement("BehaviorTree")) {
    const char* id = bt->Attribute("ID");
    p.trees[id ? id : ""] = bt;
  }
  if (p.trees.empty()) throw InputError(source + ": no <BehaviorTree> in <root>");
  std::string main;
  if (const char* m = root->Attribute("main_tree_to_execute")) {
    main = m;
  } else if (p.trees.size() == 1) {
    main = p.trees.begin()->first;
  } else {
    throw InputError(source + ": several <BehaviorTree>s and no main_tree_to_execute");
  }
  const auto it = p.trees.find(main);
  if (it == p.trees.end()) throw InputError(source + ": main_tree_to_execute '" + main + "' is not defined");
  Tree t;
  p.expanding.insert(main);
  t.root_ = p.buildTree(it->second);
  return t;
}

Tree Tree::fromFile(const std::string& path, const Factory& f) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(path.c_str()) == tinyxml2::XML_ERROR_FILE_NOT_FOUND) throw InputError(path + ": cannot open file");
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  if (doc.Error()) {
    throw InputError(path + ":" + std::to_string(doc.ErrorLineNum()) + ": malformed XML: " + doc.ErrorStr());
  }
  return fromXml(printer.CStr(), f, path);
}

namespace {
void attach(Node& n, std::function<void(const Node&, Status, Status)>* obs) {
  n.observer = obs;
  for (const auto& c : n.children()) attach(*c, obs);
}
}  // namespace

void Tree::setObserver(std::function<void(const Node&, Status, Status)> f) {
  observer_ = std::make_unique<std::function<void(const Node&, Status, Status)>>(std::move(f));
  attach(*root_, observer_.get());
}

}  // namespace sag::behavior

// Loads tampbt's generated trees in the real BehaviorTree.CPP (4.x): registers trivial
// stand-ins for the node catalogue with its exact ports (src/tampbt/generate/nodes.py; the
// test tests/test_btcpp_harness.py keeps the two in step), then creates and ticks each tree.
// Usage: harness tree MAIN.xml...   |   harness file ACTION.xml...   (see check.sh)
//        harness bench SECONDS [--mode=N] TREE.xml...   (bench/bt_tick.py: ns per node
//        tick; the catalogue stand-ins in mode N, default 0, and the Bench* user leaves)
//        harness case NAME.xml NAME.input.json  (a ../shared/btcpp-conformance case: prints
//        its trace as JSON, the schema of NAME.trace.json; input blackboard values may also
//        be {"queue": T, "values": [...]} (SharedQueue<T>) or {"vector": T, "values": [...]}
//        (std::vector<T>), T one of int bool double string; "enums": {"NAME": int} registers
//        scripting enums; see tests/data/btcpp-cases/README.md)
//        harness models  (writeTreeNodesModelXML of the built-in nodes)
//        harness btlog MAIN.xml OUT.btlog  (BT.CPP's own FileLogger2 while MAIN.xml is
//        ticked once all-SUCCESS and halted: tests/test_btlog_conformance.py)
#include <behaviortree_cpp/bt_factory.h>
#include <behaviortree_cpp/contrib/json.hpp>
#include <behaviortree_cpp/decorators/loop_node.h>
#include <behaviortree_cpp/loggers/abstract_logger.h>
#include <behaviortree_cpp/loggers/bt_file_logger_v2.h>
#include <behaviortree_cpp/xml_parsing.h>
#include <fstream>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <string>
#include <thread>

using namespace BT;

// mode 0: every custom node returns SUCCESS and writes nothing (the brief's trivial stand-ins)
// mode 1: "exercise": PlanConsistent writes plan_step=1, reason=""; every other condition
//         returns FAILURE so the fallbacks run ReplanMotion and the action sequences.
// mode 2: "execute" (bench only): PlanConsistent writes plan_step=1, reason=""; GoalReached
//         returns FAILURE, every other node SUCCESS, so the whole action plan is ticked.
static int g_mode = 0;
static std::map<std::string, int> g_ticks;

static void registerCatalogue(BehaviorTreeFactory& f)
{
  auto cond = [&](const std::string& id, PortsList ports) {
    f.registerSimpleCondition(id, [id](TreeNode& self) {
      g_ticks[id]++;
      if(id == "PlanConsistent")
      {
        if(g_mode == 1 || g_mode == 2)
        {
          self.setOutput("plan_step", 1);
          self.setOutput("reason", std::string(""));
        }
        return NodeStatus::SUCCESS;
      }
      if(g_mode == 2) return id == "GoalReached" ? NodeStatus::FAILURE : NodeStatus::SUCCESS;
      return g_mode == 1 ? NodeStatus::FAILURE : NodeStatus::SUCCESS;
    }, ports);
  };
  auto act = [&](const std::string& id, PortsList ports) {
    f.registerSimpleAction(id, [id](TreeNode& self) {
      g_ticks[id]++;
      // read every input port, to check the values convert to the declared types
      for(const auto& [name, info] : static_cast<const TreeNode&>(self).config().manifest->ports)
      {
        if(info.direction() != PortDirection::INPUT) continue;
        if(id == "ReplanMotion" && name == "step")
        {
          auto v = self.getInput<int>(name);
          if(!v) throw RuntimeError("ReplanMotion.step: ", v.error());
        }
        else
        {
          auto v = self.getInput<std::string>(name);
          if(!v) throw RuntimeError(id, ".", name, ": ", v.error());
        }
      }
      return NodeStatus::SUCCESS;
    }, ports);
  };
  cond("PlanConsistent", { OutputPort<int>("plan_step", "current plan step 1..n+1 (n+1: the goal holds)"),
                           OutputPort<std::string>("reason", "why no suffix of the plan fits the perceived state") });
  act("ReplanTasks", { InputPort<std::string>("reason", "why the plan no longer fits") });
  cond("GoalReached", {});
  cond("ObjectAtPose", { InputPort<std::string>("object", "scene label of the object"),
                         InputPort<std::string>("pose", "nominal pose 'x y z qx qy qz qw' (world frame, m)"),
                         InputPort<double>("tolerance", 0.02, "allowed position error (m)") });
  cond("IsHolding", { InputPort<std::string>("object", "scene label of the object") });
  cond("HandEmpty", {});
  cond("ObjectInRegion", { InputPort<std::string>("object", "scene label of the object"),
                           InputPort<std::string>("region", "scene label of the region") });
  cond("RobotAtRegion", { InputPort<std::string>("region", "scene label of the base region (empty: anywhere)") });
  cond("StateHolds", { InputPort<std::string>("literals", "ground PDDL literals") });
  act("ReplanMotion", { InputPort<int>("step", "plan step (1-based) whose motions are replanned") });
  // every motion names its plan step and whether it is the step's last motion
  act("FollowTrajectory", { InputPort<std::string>("trajectory", "encoded trajectory"),
                            InputPort<int>("step", 0, "plan step (1-based) the motion belongs to"),
                            InputPort<bool>("last", false, "the step's last motion") });
  act("CloseGripper", { InputPort<std::string>("object", "scene label of the object grasped"),
                        InputPort<int>("step", 0, "plan step (1-based) the motion belongs to"),
                        InputPort<bool>("last", false, "the step's last motion") });
  act("OpenGripper", { InputPort<std::string>("object", "scene label of the object released"),
                       InputPort<int>("step", 0, "plan step (1-based) the motion belongs to"),
                       InputPort<bool>("last", false, "the step's last motion") });
}

static size_t countNodes(Tree& tree)
{
  size_t n = 0;
  tree.applyVisitor([&](TreeNode*) { n++; });
  return n;
}

static void printTicks()
{
  std::cout << "    custom-node ticks:";
  for(auto& [k, v] : g_ticks) std::cout << " " << k << "=" << v;
  std::cout << "\n";
}

// ---- user leaves of bench/bt_tick.py (the same classes are written there in Python): a
// user's class-based nodes, as opposed to the simple-function catalogue stand-ins above
class BenchAction : public SyncActionNode
{
public:
  using SyncActionNode::SyncActionNode;
  static PortsList providedPorts() { return {}; }
  NodeStatus tick() override { return NodeStatus::SUCCESS; }
};

class BenchCondition : public ConditionNode
{
public:
  using ConditionNode::ConditionNode;
  static PortsList providedPorts() { return {}; }
  NodeStatus tick() override { return NodeStatus::SUCCESS; }
};

// RUNNING on the first tick, SUCCESS on the next
class BenchStateful : public StatefulActionNode
{
public:
  using StatefulActionNode::StatefulActionNode;
  static PortsList providedPorts() { return {}; }
  NodeStatus onStart() override { return NodeStatus::RUNNING; }
  NodeStatus onRunning() override { return NodeStatus::SUCCESS; }
  void onHalted() override {}
};

// reads its input port on every tick (a missing or unconvertible value is an error)
template <typename T>
class BenchRead : public SyncActionNode
{
public:
  using SyncActionNode::SyncActionNode;
  static PortsList providedPorts() { return { InputPort<T>("value") }; }
  NodeStatus tick() override
  {
    auto v = getInput<T>("value");
    if(!v) throw RuntimeError("BenchRead: ", v.error());
    return NodeStatus::SUCCESS;
  }
};

// writes 7 to its output port on every tick
class BenchWriteInt : public SyncActionNode
{
public:
  using SyncActionNode::SyncActionNode;
  static PortsList providedPorts() { return { OutputPort<int>("value") }; }
  NodeStatus tick() override
  {
    auto res = setOutput("value", 7);
    if(!res) throw RuntimeError("BenchWriteInt: ", res.error());
    return NodeStatus::SUCCESS;
  }
};

static void registerBenchLeaves(BehaviorTreeFactory& f)
{
  f.registerNodeType<BenchAction>("BenchAction");
  f.registerNodeType<BenchCondition>("BenchCondition");
  f.registerNodeType<BenchStateful>("BenchStateful");
  f.registerNodeType<BenchRead<int>>("BenchReadInt");
  f.registerNodeType<BenchRead<std::string>>("BenchReadString");
  f.registerNodeType<BenchWriteInt>("BenchWriteInt");
}

// Best time of one tickOnce() over batches, measured as bench/bt_tick.py measures tampbt:
// batch size doubled until a batch takes > 2 ms (short batches: some run unpreempted on a
// busy machine), then batches repeated for `seconds`.
// Prints "bench PATH nodes=N ns_per_node=X status=S" per tree.
static int bench(double seconds, int argc, char** argv)
{
  using clock = std::chrono::steady_clock;
  int failures = 0;
  int first = 3;
  if(argc > 3 && std::string(argv[3]).rfind("--mode=", 0) == 0)
  {
    g_mode = std::stoi(std::string(argv[3]).substr(7));
    first = 4;
  }
  for(int i = first; i < argc; i++)
  {
    try
    {
      BehaviorTreeFactory factory;
      registerCatalogue(factory);
      registerBenchLeaves(factory);
      Tree tree = factory.createTreeFromFile(std::filesystem::absolute(argv[i]));
      const size_t nodes = countNodes(tree);
      NodeStatus status = tree.tickOnce();
      auto run = [&](long batch) {
        auto start = clock::now();
        for(long k = 0; k < batch; k++) status = tree.tickOnce();
        return std::chrono::duration<double>(clock::now() - start).count();
      };
      long batch = 1;
      while(run(batch) <= 0.002) batch *= 2;
      double best = std::numeric_limits<double>::infinity();
      auto deadline = clock::now() + std::chrono::duration<double>(seconds);
      do { best = std::min(best, run(batch) / batch); } while(clock::now() < deadline);
      std::cout << "bench " << argv[i] << " nodes=" << nodes
                << " ns_per_node=" << best * 1e9 / nodes << " status=" << toStr(status) << "\n";
    }
    catch(std::exception& e)
    {
      failures++;
      std::cout << "  ERROR: " << argv[i] << ": " << e.what() << "\n";
    }
  }
  return failures ? 1 : 0;
}


// ---- conformance cases: the three scripted leaves of ../shared/btcpp-conformance/README.md
using Json = nlohmann::json;
static Json* g_events = nullptr;                    // where events of the current step go
static std::map<std::string, std::vector<std::string>> g_scripts;
static std::map<std::string, int> g_calls;          // call counter per script id

static NodeStatus scriptedCall(TreeNode& self, const char* kind)
{
  if(!g_events) return NodeStatus::FAILURE;  // not while recording (cannot happen)
  Json ev = { { "type", "call" }, { "uid", self.UID() }, { "path", self.fullPath() } };
  std::string id = self.getInput<std::string>("id").value();
  ev["id"] = id;
  ev["kind"] = kind;
  if(static_cast<const TreeNode&>(self).config().input_ports.count("in"))
  {
    auto in = self.getInput<std::string>("in");
    if(in) ev["in"] = in.value();
    else { ev["in"] = nullptr; ev["in_error"] = in.error(); }
  }
  const auto& script = g_scripts.at(id);
  int n = g_calls[id];
  std::string status = script.at(std::min<size_t>(n, script.size() - 1));
  g_calls[id] = ++n;
  ev["n"] = n;
  if(static_cast<const TreeNode&>(self).config().output_ports.count("out"))
  {
    auto res = self.setOutput("out", id + ":" + std::to_string(n));
    ev["out"] = id + ":" + std::to_string(n);
    if(!res) ev["out_error"] = res.error();
  }
  ev["ret"] = status;
  g_events->push_back(ev);
  return convertFromString<NodeStatus>(status);
}

static PortsList scriptedPorts()
{
  return { InputPort<std::string>("id"), InputPort<std::string>("in"),
           OutputPort<std::string>("out") };
}

class ScriptedAction : public StatefulActionNode
{
public:
  using StatefulActionNode::StatefulActionNode;
  static PortsList providedPorts() { return scriptedPorts(); }
  NodeStatus onStart() override { return scriptedCall(*this, "onStart"); }
  NodeStatus onRunning() override { return scriptedCall(*this, "onRunning"); }
  void onHalted() override
  {
    if(!g_events) return;  // the tree halts its nodes when destroyed, after the trace
    g_events->push_back({ { "type", "call" }, { "uid", UID() }, { "path", fullPath() },
                          { "id", getInput<std::string>("id").value() }, { "kind", "onHalted" },
                          { "n", g_calls[getInput<std::string>("id").value()] } });
  }
};

class ScriptedCondition : public ConditionNode
{
public:
  using ConditionNode::ConditionNode;
  static PortsList providedPorts() { return scriptedPorts(); }
  NodeStatus tick() override { return scriptedCall(*this, "tick"); }
};

class ScriptedSyncAction : public SyncActionNode
{
public:
  using SyncActionNode::SyncActionNode;
  static PortsList providedPorts() { return scriptedPorts(); }
  NodeStatus tick() override { return scriptedCall(*this, "tick"); }
};

class EventLogger : public StatusChangeLogger
{
public:
  explicit EventLogger(TreeNode* root) : StatusChangeLogger(root) { enableTransitionToIdle(true); }
  void callback(Duration, const TreeNode& node, NodeStatus prev, NodeStatus status) override
  {
    if(!g_events) return;
    g_events->push_back({ { "type", "transition" }, { "uid", node.UID() },
                          { "path", node.fullPath() }, { "node", node.registrationName() },
                          { "from", toStr(prev) }, { "to", toStr(status) } });
  }
  void flush() override {}
};

// ---- trace contents beyond the events: node listing, blackboard snapshots, value types
template <typename T>
static Json queueJson(const Any& value, bool& done)
{
  done = false;
  if(value.type() == typeid(SharedQueue<T>))
  {
    done = true;
    auto queue = value.cast<SharedQueue<T>>();
    if(!queue) return nullptr;
    Json out = Json::array();
    for(const auto& item : *queue) out.push_back(item);
    return out;
  }
  if(value.type() == typeid(std::vector<T>))
  {
    done = true;
    Json out = Json::array();
    for(const auto& item : value.cast<std::vector<T>>()) out.push_back(static_cast<T>(item));
    return out;
  }
  return nullptr;
}

// an entry's value as JSON: string, bool, integer, double, a queue or vector as an array,
// null while empty; any other type as "<demangled type>"
static Json valueJson(const Any& value)
{
  if(value.empty()) return nullptr;
  const auto& type = value.type();
  if(type == typeid(std::string)) return value.cast<std::string>();
  if(type == typeid(bool)) return value.cast<bool>();
  if(type == typeid(double) || type == typeid(float)) return value.cast<double>();
  if(value.isIntegral()) return value.cast<int64_t>();
  bool done = false;
  Json out = queueJson<int>(value, done);
  if(!done) out = queueJson<bool>(value, done);
  if(!done) out = queueJson<double>(value, done);
  if(!done) out = queueJson<std::string>(value, done);
  if(done) return out;
  return "<" + demangle(type) + ">";
}

static Json snapshot(const Tree& tree, bool types)
{
  Json out = Json::object();
  for(const auto& subtree : tree.subtrees)
  {
    Json entries = Json::object();
    auto keys = subtree->blackboard->getKeys();
    std::vector<std::string> sorted(keys.begin(), keys.end());
    std::sort(sorted.begin(), sorted.end());
    for(const auto& key : sorted)
    {
      auto entry = subtree->blackboard->getEntry(key);
      if(!entry) continue;
      if(types) entries[key] = entry->value.empty() ? "empty" : demangle(entry->value.type());
      else entries[key] = valueJson(entry->value);
    }
    out[subtree->instance_name] = entries;
  }
  return out;
}

static void listNodes(const TreeNode* node, const TreeNode* parent, Json& out)
{
  Json item = { { "uid", node->UID() }, { "parent", nullptr }, { "path", node->fullPath() },
                { "name", node->name() }, { "node", node->registrationName() },
                { "kind", toStr(node->type()) } };
  if(parent) item["parent"] = parent->UID();
  Json ports = Json::object();
  for(const auto& [name, value] : node->config().input_ports) ports[name] = value;
  for(const auto& [name, value] : node->config().output_ports) ports[name] = value;
  if(!ports.empty()) item["ports"] = ports;
  out.push_back(item);
  if(auto control = dynamic_cast<const ControlNode*>(node))
  {
    for(const auto* child : control->children()) listNodes(child, node, out);
  }
  else if(auto decorator = dynamic_cast<const DecoratorNode*>(node))
  {
    if(decorator->child()) listNodes(decorator->child(), node, out);
  }
}

template <typename T>
static void setSequence(Blackboard& bb, const std::string& key, const Json& spec, bool queue)
{
  std::vector<T> items;
  for(const auto& item : spec.at("values")) items.push_back(item.get<T>());
  if(queue) bb.set(key, std::make_shared<std::deque<T>>(items.begin(), items.end()));
  else bb.set(key, items);
}

// a blackboard entry of the input: string -> std::string, bool, integer -> int,
// float -> double, {"queue"|"vector": T, "values": [...]} -> SharedQueue<T> / std::vector<T>
static void setInputEntry(Blackboard& bb, const std::string& key, const Json& value)
{
  if(value.is_string()) bb.set(key, value.get<std::string>());
  else if(value.is_boolean()) bb.set(key, value.get<bool>());
  else if(value.is_number_integer()) bb.set(key, value.get<int>());
  else if(value.is_number()) bb.set(key, value.get<double>());
  else if(value.is_object())
  {
    const bool queue = value.contains("queue");
    const std::string type = value.at(queue ? "queue" : "vector").get<std::string>();
    if(type == "int") setSequence<int>(bb, key, value, queue);
    else if(type == "bool") setSequence<bool>(bb, key, value, queue);
    else if(type == "double") setSequence<double>(bb, key, value, queue);
    else if(type == "string") setSequence<std::string>(bb, key, value, queue);
    else throw RuntimeError("blackboard entry ", key, ": unknown element type ", type);
  }
  else throw RuntimeError("blackboard entry ", key, ": unsupported JSON value");
}

static int runCase(const std::string& xml, const std::string& input_path)
{
  std::ifstream in(input_path);
  Json input = Json::parse(in);
  for(auto& [id, statuses] : input["scripts"].items())
    g_scripts[id] = statuses.get<std::vector<std::string>>();
  Json trace = Json::object();
  trace["format"] = "btcpp-conformance-trace/1";
  trace["btcpp_version"] = LibraryVersionString();
  trace["case"] = std::filesystem::path(xml).stem().string();
  trace["tick_fn"] = input.value("tick_fn", std::string("tickOnce"));
  trace["ticks"] = Json::array();
  BehaviorTreeFactory factory;
  factory.registerNodeType<ScriptedAction>("ScriptedAction");
  factory.registerNodeType<ScriptedCondition>("ScriptedCondition");
  factory.registerNodeType<ScriptedSyncAction>("ScriptedSyncAction");
  const Json enums = input.value("enums", Json::object());
  for(auto& [name, value] : enums.items()) factory.registerScriptingEnum(name, value.get<int>());
  auto bb = Blackboard::create();
  const Json entries = input.value("blackboard", Json::object());  // kept: items() refers to it
  for(auto& [key, value] : entries.items()) setInputEntry(*bb, key, value);
  Tree tree;
  try
  {
    tree = factory.createTreeFromFile(std::filesystem::absolute(xml), bb);
  }
  catch(std::exception& e)
  {
    trace["creation_error"] = e.what();
    trace["end"] = { { "reason", "creation_error" }, { "ticks_run", 0 } };
    std::cout << trace.dump() << "\n";
    return 0;
  }
  trace["nodes"] = Json::array();
  listNodes(tree.rootNode(), nullptr, trace["nodes"]);
  trace["subtrees"] = Json::array();
  for(const auto& subtree : tree.subtrees)
    trace["subtrees"].push_back({ { "instance_name", subtree->instance_name },
                                  { "tree_id", subtree->tree_ID } });
  trace["initial_blackboard"] = snapshot(tree, false);
  Json events = Json::array();
  g_events = &events;
  int executions = 0;
  tree.rootNode()->setPreTickFunction([&](TreeNode&) {
    g_events->push_back({ { "type", "root_tick" }, { "n", ++executions } });
    return NodeStatus::IDLE;  // IDLE: do not substitute the tick
  });
  EventLogger logger(tree.rootNode());
  const int ticks = input.value("ticks", 1);
  const bool exactly = input.value("tick_fn", std::string("tickOnce")) == "tickExactlyOnce";
  const bool keep_going = input.value("continue_after_done", false);
  const int halt_after = input["halt_after"].is_number() ? input["halt_after"].get<int>() : -1;
  std::string reason = "max_ticks";
  int run = 0;
  for(int i = 1; i <= ticks; i++)
  {
    events = Json::array();
    executions = 0;
    Json tick = { { "tick", i } };
    run = i;
    try
    {
      NodeStatus s = exactly ? tree.tickExactlyOnce() : tree.tickOnce();
      tick["root_status"] = toStr(s);
      tick["root_executions"] = executions;
      tick["events"] = events;
      tick["blackboard"] = snapshot(tree, false);
      if(i == halt_after)
      {
        events = Json::array();
        tree.haltTree();
        tick["halt"] = { { "events", events }, { "blackboard", snapshot(tree, false) } };
      }
      trace["ticks"].push_back(tick);
      if((s == NodeStatus::SUCCESS || s == NodeStatus::FAILURE) && !keep_going)
      {
        reason = "done";
        break;
      }
    }
    catch(std::exception& e)
    {
      tick["exception"] = e.what();
      tick["root_executions"] = executions;
      tick["events"] = events;
      tick["blackboard"] = snapshot(tree, false);
      trace["ticks"].push_back(tick);
      reason = "exception";
      break;
    }
  }
  trace["end"] = { { "reason", reason }, { "ticks_run", run } };
  trace["final_blackboard_types"] = snapshot(tree, true);
  g_events = nullptr;
  std::cout << trace.dump() << std::endl;
  return 0;
}

// "btlog" mode: the .btlog BT.CPP writes for a tree ticked once with every custom node
// SUCCESS (mode 0), then halted. FileLogger2's writer thread appends every <= 10 ms and its
// destructor can drop the last batch, so the logger is kept until the file holds every
// transition a second logger counted (bounded wait: 20 s).
struct CountingLogger : public StatusChangeLogger
{
  explicit CountingLogger(TreeNode* root) : StatusChangeLogger(root)
  {
    enableTransitionToIdle(true);
  }
  void callback(Duration, const TreeNode&, NodeStatus, NodeStatus) override
  {
    count++;
  }
  void flush() override {}
  size_t count = 0;
};

static int writeBtlog(const char* tree_xml, const char* out_path)
{
  try
  {
    g_mode = 0;
    BehaviorTreeFactory factory;
    registerCatalogue(factory);
    Tree tree = factory.createTreeFromFile(std::filesystem::absolute(tree_xml));
    const size_t header = 18 + 1 + 4 + WriteTreeToXML(tree, true, true).size() + 8;
    CountingLogger counter(tree.rootNode());
    {
      FileLogger2 logger(tree, out_path);
      NodeStatus s = tree.tickExactlyOnce();
      tree.haltTree();
      const size_t expected = header + 9 * counter.count;
      auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
      while(std::filesystem::file_size(out_path) < expected &&
            std::chrono::steady_clock::now() < deadline)
      {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      std::cout << "btlog " << out_path << " tickExactlyOnce -> " << toStr(s)
                << " transitions=" << counter.count << "\n";
    }
    return 0;
  }
  catch(std::exception& e)
  {
    std::cout << "  ERROR: " << e.what() << "\n";
    return 1;
  }
}

int main(int argc, char** argv)
{
  int failures = 0;
  std::string what = argc > 1 ? argv[1] : "";
  if(what == "case")
  {
    if(argc != 4)
    {
      std::cerr << "usage: harness case NAME.xml NAME.input.json\n";
      return 2;
    }
    return runCase(argv[2], argv[3]);
  }
  if(what == "models")
  {
    BehaviorTreeFactory factory;
    std::cout << writeTreeNodesModelXML(factory, true) << "\n";
    return 0;
  }
  if(what == "btlog")
  {
    if(argc != 4)
    {
      std::cerr << "usage: harness btlog MAIN.xml OUT.btlog\n";
      return 2;
    }
    return writeBtlog(argv[2], argv[3]);
  }
  if(what == "bench")
  {
    if(argc < 4)
    {
      std::cerr << "usage: harness bench SECONDS [--mode=N] TREE.xml...\n";
      return 2;
    }
    return bench(std::stod(argv[2]), argc, argv);
  }
  for(int i = 2; i < argc; i++)
  {
    // absolute: BT.CPP 4.x cannot load a bare file name (absolute() of an empty parent path)
    std::string path = std::filesystem::absolute(argv[i]).string();
    if(what == "tree")
    {
      std::cout << "== createTreeFromFile(" << path << ")\n";
      for(int mode = 0; mode < 2; mode++)
      {
        g_mode = mode; g_ticks.clear();
        try
        {
          BehaviorTreeFactory factory;
          registerCatalogue(factory);
          Tree tree = factory.createTreeFromFile(path);
          if(mode == 0)
            std::cout << "  LOADED OK: subtrees=" << tree.subtrees.size()
                      << " nodes=" << countNodes(tree) << "\n";
          NodeStatus s = tree.tickOnce();
          std::cout << "  tickOnce [" << (mode == 0 ? "all-SUCCESS" : "exercise") << "] -> "
                    << toStr(s) << "\n";
          printTicks();
          tree.haltTree();
        }
        catch(std::exception& e)
        {
          failures++;
          std::cout << "  ERROR [mode " << mode << "]: " << e.what() << "\n";
        }
      }
    }
    else  // "file": registerBehaviorTreeFromFile, then createTree of each registered ID
    {
      std::cout << "== registerBehaviorTreeFromFile(" << path << ")\n";
      try
      {
        BehaviorTreeFactory factory;
        registerCatalogue(factory);
        factory.registerBehaviorTreeFromFile(path);
        auto ids = factory.registeredBehaviorTrees();
        std::cout << "  REGISTERED OK:";
        for(auto& id : ids) std::cout << " " << id;
        std::cout << "\n";
        for(auto& id : ids)
        {
          g_mode = 1; g_ticks.clear();
          Tree tree = factory.createTree(id);
          std::cout << "  createTree(" << id << ") OK: nodes=" << countNodes(tree);
          NodeStatus s = tree.tickOnce();
          std::cout << "; tickOnce [exercise] -> " << toStr(s) << "\n";
          printTicks();
        }
      }
      catch(std::exception& e)
      {
        failures++;
        std::cout << "  ERROR: " << e.what() << "\n";
      }
    }
  }
  std::cout << "failures: " << failures << "\n";
  return failures ? 1 : 0;
}

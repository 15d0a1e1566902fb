// Loads tampbt's generated trees in the real BehaviorTree.CPP (4.x): registers trivial
// stand-ins for the node catalogue with its exact ports (src/tampbt/generate/nodes.py; the
// test tests/test_btcpp_harness.py keeps the two in step), then creates and ticks each tree.
// Usage: harness tree MAIN.xml...   |   harness file ACTION.xml...   (see check.sh)
#include <behaviortree_cpp/bt_factory.h>
#include <iostream>
#include <map>
#include <string>

using namespace BT;

// mode 0: every custom node returns SUCCESS and writes nothing (the brief's trivial stand-ins)
// mode 1: "exercise": PlanConsistent writes plan_step=1, reason=""; every other condition
//         returns FAILURE so the fallbacks run ReplanMotion and the action sequences.
static int g_mode = 0;
static std::map<std::string, int> g_ticks;

static void registerCatalogue(BehaviorTreeFactory& f)
{
  auto cond = [&](const std::string& id, PortsList ports) {
    f.registerSimpleCondition(id, [id](TreeNode& self) {
      g_ticks[id]++;
      if(id == "PlanConsistent")
      {
        if(g_mode == 1)
        {
          self.setOutput("plan_step", 1);
          self.setOutput("reason", std::string(""));
        }
        return NodeStatus::SUCCESS;
      }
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
  act("FollowTrajectory", { InputPort<std::string>("trajectory", "encoded trajectory") });
  act("CloseGripper", { InputPort<std::string>("object", "scene label of the object grasped") });
  act("OpenGripper", { InputPort<std::string>("object", "scene label of the object released") });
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

int main(int argc, char** argv)
{
  int failures = 0;
  std::string what = argc > 1 ? argv[1] : "";
  for(int i = 2; i < argc; i++)
  {
    std::string path = argv[i];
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
